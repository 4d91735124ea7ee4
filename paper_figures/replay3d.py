"""The catch in 3-D: the arm, the gripper direction n, the target and its trail, with a
time line to play and scrub, as one HTML file that needs no network.

The scene is built with viser (the ``replay`` extra, pinned at :data:`VISER_VERSION`) and
exported with its scene serializer: the file embeds viser's three.js client and the
recorded scene, and opens from disk in any browser with WebGL. The frames are the GIF's
(:func:`paper_figures.animation.arm_frames`): the chain of joint origins drawn as links,
the joints as points, n as a blue segment from p, p* as a red sphere, the whole path of p*
as a thin red curve and the path of p as a grey one; one recorded step per frame, so the
time line reads in the run's seconds.

``python -m paper_figures`` writes ``arm_catching_3d.html`` beside ``arm_catching.gif``
when viser is installed; lesson 04 shows it inline (:func:`inline`).
"""
from __future__ import annotations

import contextlib
import io

import numpy as np

__all__ = ["VISER_VERSION", "available", "scene_html", "inline"]

#: the viser release the scene is built and tested with (its client is embedded whole)
VISER_VERSION = "1.1.1"
#: colours (RGB 0–255): the arm as in the GIF, n blue, the target red, the paths
ARM, JOINTS, POINTER, TARGET = (64, 64, 64), (20, 20, 20), (30, 90, 220), (220, 40, 40)
#: the title of the replay's page and of its frame in a notebook
TITLE = "The catch in 3-D: the reconstructed arm, Q held, T = 0.05 s"
TARGET_PATH, GRIPPER_PATH = (235, 140, 140), (150, 150, 150)


def available() -> bool:
    """Whether viser, at the pinned version, can be imported.

    Returns
    -------
    bool
    """
    try:
        import viser
    except ImportError:
        return False
    return getattr(viser, "__version__", None) == VISER_VERSION


def _require():
    try:
        import viser
    except ImportError:
        raise ImportError(f"the 3-D replay needs viser: pip install viser=={VISER_VERSION} "
                          f"(in a checkout: pip install -e \".[replay]\")") from None
    if getattr(viser, "__version__", None) != VISER_VERSION:
        raise ImportError(f"the 3-D replay is built for viser {VISER_VERSION}, found "
                          f"{getattr(viser, '__version__', '?')}: pip install "
                          f"viser=={VISER_VERSION}")
    return viser


def _links(chain):
    """(links, 2, 3) segments between consecutive points of the chain."""
    return np.stack([chain[:-1], chain[1:]], axis=1).astype(np.float32)


def _pointer(p, n, length):
    return np.array([[p, p + length * n]], dtype=np.float32)


def scene_html(frames, pointer_length=1.0) -> str:
    """The replay of ``frames`` (:class:`paper_figures.animation.ArmFrames`) as one HTML
    document.

    Parameters
    ----------
    frames : paper_figures.animation.ArmFrames
    pointer_length : float
        Length of the drawn n, metres.

    Returns
    -------
    str
    """
    if len(frames.t) < 2:
        raise ValueError(f"frames must hold at least 2 frames, got {len(frames.t)}")
    if not (np.isfinite(pointer_length) and pointer_length > 0):
        raise ValueError(f"pointer_length must be a positive number of metres, got "
                         f"{pointer_length!r}")
    viser = _require()
    # a local server only to build the scene (nothing connects to it); port 0: any free
    # one. Its banner and its "Server stopped" are not the caller's output: viser prints
    # them with rich's global console, which in Jupyter writes through IPython's display,
    # past any redirection of sys.stdout; so rich's console is a quiet one meanwhile
    with _quiet():
        return _scene_html(viser, frames, pointer_length)


@contextlib.contextmanager
def _quiet():
    """sys.stdout, sys.stderr and rich's global console sent nowhere, then restored."""
    import rich
    from rich.console import Console
    saved = rich.get_console()
    rich._console = Console(file=io.StringIO(), force_jupyter=False, force_terminal=False)
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            yield
    finally:
        rich._console = saved


def _scene_html(viser, frames, pointer_length):
    pts = np.vstack([frames.chain.reshape(-1, 3), frames.trail])
    centre = 0.5 * (pts.min(axis=0) + pts.max(axis=0))
    size = float(np.ptp(pts, axis=0).max())
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    try:
        server.scene.set_up_direction("+z")
        server.initial_camera.look_at = tuple(map(float, centre))
        server.initial_camera.position = tuple(map(float, centre + size * np.array(
            [0.3, -0.85, 0.5])))
        server.scene.add_grid("/floor", width=1.2 * size, height=1.2 * size,
                              cell_size=0.5, section_size=2.5,
                              position=(float(centre[0]), float(centre[1]), 0.0))
        server.scene.add_line_segments("/target_path", points=_links(frames.trail),
                                       colors=TARGET_PATH, thickness=1.5,
                                       thickness_units="screen")
        server.scene.add_line_segments("/gripper_path", points=_links(frames.p),
                                       colors=GRIPPER_PATH, thickness=1.0,
                                       thickness_units="screen")
        serializer = server.get_scene_serializer()
        arm = server.scene.add_line_segments("/arm", points=_links(frames.chain[0]),
                                             colors=ARM, thickness=6.0,
                                             thickness_units="screen")
        joints = server.scene.add_point_cloud("/joints", points=frames.chain[0].astype(
            np.float32), colors=JOINTS, point_size=0.012 * size, point_shape="circle")
        target = server.scene.add_icosphere("/target", radius=0.02 * size, color=TARGET,
                                            position=tuple(map(float, frames.p_star[0])))
        pointer = server.scene.add_line_segments(
            "/n", points=_pointer(frames.p[0], frames.n[0], pointer_length), colors=POINTER,
            thickness=4.0, thickness_units="screen")
        for k in range(1, len(frames.t)):
            serializer.insert_sleep(float(frames.t[k] - frames.t[k - 1]))
            arm.points = _links(frames.chain[k])
            joints.points = frames.chain[k].astype(np.float32)
            target.position = tuple(map(float, frames.p_star[k]))
            pointer.points = _pointer(frames.p[k], frames.n[k], pointer_length)
        # the page's title: the replay's, not the library's
        return serializer.as_html().replace("<title>Viser</title>",
                                            f"<title>{TITLE}</title>", 1)
    finally:
        server.stop()


def inline(frames, height=480, **kwargs):
    """The replay for a notebook: an ``IPython.display.HTML`` holding it in an iframe.

    Parameters
    ----------
    frames : paper_figures.animation.ArmFrames
    height : int
        The iframe's height, pixels.
    **kwargs
        Passed to :func:`scene_html`.

    Returns
    -------
    IPython.display.HTML
    """
    import html

    from IPython.display import HTML
    doc = html.escape(scene_html(frames, **kwargs), quote=True)
    # inside a div: IPython warns about an HTML output that starts with an iframe
    return HTML(f'<div><iframe class="zh-replay3d" title="{TITLE}" srcdoc="{doc}" '
                f'width="100%" height="{int(height)}" style="border:1px solid #ccc">'
                f'</iframe></div>')


def make(frames, out_dir, name="arm_catching_3d"):
    """Write ``out_dir/<name>.html``; returns ``[path]``."""
    out_dir.mkdir(parents=True, exist_ok=True)
    path = out_dir / f"{name}.html"
    path.write_text(scene_html(frames), encoding="utf-8")
    return [path]
