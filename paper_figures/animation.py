"""The arm catching the target, animated: the arm, the gripper direction n, the target
and its trail, and a readout of ‖p* − p‖ and d_a (matplotlib's FuncAnimation).

``python -m paper_figures`` writes ``arm_catching.gif`` (about 100 frames, from the Q-held
run) and its 3-D replay ``arm_catching_3d.html`` (:mod:`paper_figures.replay3d`);
``--all`` adds ``arm_catching_long.gif`` (every other sample of the 10-s run). The
notebooks show the same animation inline with ``animate(...).to_jshtml()``.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["ArmFrames", "arm_frames", "animate", "write_gif", "make"]

#: the arm's colour (the tests find its pixels by it)
ARM_COLOUR = "#404040"


@dataclass(frozen=True)
class ArmFrames:
    """What each frame draws: sample times, the chain's points (base, joint origins, p),
    the gripper direction n, the target p* and the readout values."""

    t: np.ndarray            # (F,)
    chain: np.ndarray        # (F, dof + 2, 3)
    n: np.ndarray            # (F, 3)
    p_star: np.ndarray       # (F, 3)
    p: np.ndarray            # (F, 3)
    err: np.ndarray          # (F,)
    d_a: np.ndarray          # (F,)
    trail: np.ndarray        # (N, 3) p* at every logged sample (the trail is cut per frame)
    trail_t: np.ndarray      # (N,)


def arm_frames(result, model, n_frames=100) -> ArmFrames:
    """Pick ``n_frames`` samples of a run evenly in time and compute the arm at each.

    Parameters
    ----------
    result : robot.results.SimulationResult
    model : robot.model.ArmModel
        The arm the run was made with.
    n_frames : int
        Number of frames (at most the number of logged samples).

    Returns
    -------
    ArmFrames
    """
    from robot import kinematics
    if not (isinstance(n_frames, (int, np.integer)) and 2 <= n_frames):
        raise ValueError(f"n_frames must be an integer ≥ 2, got {n_frames!r}")
    n_frames = min(int(n_frames), len(result.t))
    idx = np.unique(np.linspace(0, len(result.t) - 1, n_frames).round().astype(int))
    chains, ns = [], []
    for k in idx:
        f = kinematics.forward(model, result.theta[k])
        chains.append(np.vstack([np.zeros(3), f.o, f.p]))
        ns.append(kinematics.pointing(model, result.theta[k], result.phi[k], f)[0])
    return ArmFrames(result.t[idx], np.array(chains), np.array(ns), result.p_star[idx],
                     result.p[idx], result.err[idx], result.d_a[idx], result.p_star,
                     result.t)


def _figure(frames: ArmFrames, trail_seconds=2.0, figsize=(5.6, 5.0), dpi=80):
    """The figure and its ``draw(i)`` that sets frame i."""
    import matplotlib.pyplot as plt

    pts = np.vstack([frames.chain.reshape(-1, 3), frames.trail, frames.p + frames.n])
    lo, hi = pts.min(axis=0) - 0.4, pts.max(axis=0) + 0.4
    lo[2] = min(lo[2], 0.0)
    fig = plt.figure(figsize=figsize, dpi=dpi)
    ax = fig.add_subplot(projection="3d")
    ax.set(xlim=(lo[0], hi[0]), ylim=(lo[1], hi[1]), zlim=(lo[2], hi[2]),
           xlabel="x [m]", ylabel="y [m]", zlabel="z [m]")
    ax.set_box_aspect(hi - lo)
    ax.view_init(elev=18, azim=-60)
    arm, = ax.plot([], [], [], "o-", color=ARM_COLOUR, lw=3, ms=3, label="arm")
    pointer, = ax.plot([], [], [], "-", color="C3", lw=2, label="n (gripper)")
    trail, = ax.plot([], [], [], "--", color="C0", lw=1, label="target's trail")
    target, = ax.plot([], [], [], "o", color="C0", ms=6, label="target p*")
    legend = ax.legend(loc="upper right", fontsize=7)
    readout = fig.text(0.02, 0.96, "", fontsize=9, family="monospace", va="top")
    # what changes from frame to frame, then what is drawn over it (the legend), in order
    fig.moving = (arm, pointer, trail, target, legend, readout)

    def draw(i):
        c = frames.chain[i]
        arm.set_data_3d(c[:, 0], c[:, 1], c[:, 2])
        tip = frames.p[i] + frames.n[i]
        pointer.set_data_3d(*np.column_stack([frames.p[i], tip]))
        keep = (frames.trail_t <= frames.t[i]) & (frames.trail_t >= frames.t[i] - trail_seconds)
        tr = frames.trail[keep]
        trail.set_data_3d(tr[:, 0], tr[:, 1], tr[:, 2])
        target.set_data_3d([frames.p_star[i, 0]], [frames.p_star[i, 1]], [frames.p_star[i, 2]])
        readout.set_text(f"t = {frames.t[i]:5.2f} s   ‖p* − p‖ = {frames.err[i]:.3f} m   "
                         f"d_a = {frames.d_a[i]:.3f}")
        return arm, pointer, trail, target, readout

    return fig, draw


def animate(frames: ArmFrames, trail_seconds=2.0, interval_ms=100, figsize=(5.6, 5.0), dpi=80):
    """A FuncAnimation of ``frames`` (see :func:`arm_frames`), e.g. for ``.to_jshtml()``.

    Parameters
    ----------
    frames : ArmFrames
    trail_seconds : float
        How much of the target's past path is drawn behind it.
    interval_ms : int
        Delay between frames in milliseconds.
    figsize : (float, float)
        Figure size in inches.
    dpi : int
        Resolution (the image's size is figsize × dpi).

    Returns
    -------
    matplotlib.animation.FuncAnimation
        Close its figure (``plt.close(anim._fig)``) when done.
    """
    from matplotlib.animation import FuncAnimation
    fig, draw = _figure(frames, trail_seconds, figsize, dpi)
    return FuncAnimation(fig, draw, frames=len(frames.t), interval=interval_ms, blit=False)


def write_gif(frames: ArmFrames, path, fps=10, colours=128, **figure):
    """Write ``frames`` as a GIF; returns the path.

    The still scene (panes, grid, ticks, labels) is drawn once; each frame restores it and
    draws only what moves, then the legend over it (blitting: the main command's 100 frames
    took 3.5 s instead of 8.2 s, measured once; the frames match full draws, tested). Each
    frame is mapped onto one palette of ``colours`` colours taken from the first frame
    (whose legend holds every colour drawn), without dithering: faster than matplotlib's
    PillowWriter, which quantises every frame on its own, and half the file size (128
    colours keep the figure's colours exact; 64 merge them).

    Parameters
    ----------
    frames : ArmFrames
    path : str or pathlib.Path
    fps : float
        Frames per second.
    colours : int
        Palette size (≤ 256).
    **figure
        ``trail_seconds``, ``figsize``, ``dpi`` as in :func:`animate`.

    Returns
    -------
    pathlib.Path
        The GIF written.
    """
    import matplotlib.pyplot as plt
    from PIL import Image
    fig, draw = _figure(frames, **figure)
    images, palette = [], None
    try:
        for i, image in enumerate(_blitted(fig, draw, len(frames.t))):
            im = Image.fromarray(image)
            if palette is None:
                palette = im.quantize(colors=colours, method=Image.Quantize.MEDIANCUT)
            images.append(im.quantize(palette=palette, dither=Image.Dither.NONE))
    finally:
        plt.close(fig)
    images[0].save(path, save_all=True, append_images=images[1:],
                   duration=int(round(1000 / fps)), loop=0)
    return path


def _blitted(fig, draw, n):
    """The RGB images of frames 0 … n − 1: the still scene drawn once, each frame's moving
    artists (``fig.moving``) drawn over a copy of it."""
    canvas, ax = fig.canvas, fig.axes[0]
    for a in fig.moving:
        a.set_animated(True)
    canvas.draw()
    still = canvas.copy_from_bbox(fig.bbox)
    for i in range(n):
        canvas.restore_region(still)
        draw(i)
        for a in fig.moving:
            (fig if a.axes is None else ax).draw_artist(a)
        yield np.asarray(canvas.buffer_rgba())[..., :3].copy()


def make(result, model, out_dir, n_frames=100, name="arm_catching", replay=False):
    """Write ``out_dir/<name>.gif`` of ``result`` (a job of the main command), and with
    ``replay`` the 3-D replay of the same frames beside it, ``<name>_3d.html``
    (:mod:`paper_figures.replay3d`; skipped, with a note, where viser is not installed).

    Parameters
    ----------
    result : robot.results.SimulationResult
    model : robot.model.ArmModel
    out_dir : pathlib.Path
    n_frames : int
    name : str
        File name without the extension.
    replay : bool
        Also write the 3-D replay.

    Returns
    -------
    list of pathlib.Path
        The files written.
    """
    import matplotlib

    from .style import paper_style
    matplotlib.use("Agg")
    out_dir.mkdir(parents=True, exist_ok=True)
    frames = arm_frames(result, model, n_frames)
    with paper_style():
        paths = [write_gif(frames, out_dir / f"{name}.gif")]
    if replay:
        from . import replay3d
        if replay3d.available():
            paths += replay3d.make(frames, out_dir, f"{name}_3d")
        else:
            print(f"{name}_3d.html not written: the 3-D replay needs viser "
                  f"{replay3d.VISER_VERSION} (pip install viser=={replay3d.VISER_VERSION})")
    return paths
