"""The arm in motion (paper_figures.animation) and the sliders (paper_figures.widgets)."""
import dataclasses

import matplotlib
import numpy as np
import pytest

matplotlib.use("Agg")

from PIL import Image  # noqa: E402

from paper_figures.animation import ARM_COLOUR, animate, arm_frames, make  # noqa: E402
from paper_figures.explore import plot_sampled_design, plot_scenario  # noqa: E402
from robot.controller import VelocityAccelerationController  # noqa: E402
from robot.studies.metrics import scenario, sweep  # noqa: E402
from robot.model import paper_robot  # noqa: E402
from robot.simulate import simulate  # noqa: E402
from theory.error_dynamics import ErrorDynamics, sampled_design  # noqa: E402

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)


@pytest.fixture(scope="module")
def run():
    return simulate(CTRL, 2.0, hold="torque")


def _arm_mask(frame):
    """Pixels of the arm's colour, below the readout line at the top."""
    rgb = np.asarray(frame.convert("RGB"), dtype=int)[40:]
    target = np.array([int(ARM_COLOUR[i:i + 2], 16) for i in (1, 3, 5)])
    return np.abs(rgb - target).sum(axis=2) < 30


def test_gif_has_its_frames_and_size_and_the_arm_moves(run, tmp_path):
    path, = make(run, MODEL, tmp_path, n_frames=20, name="arm")
    im = Image.open(path)
    assert im.n_frames == 20 and im.size == (448, 400)
    im.seek(0)
    first = _arm_mask(im)
    im.seek(im.n_frames - 1)
    last = _arm_mask(im)
    assert first.sum() > 300 and last.sum() > 300          # the arm is drawn in both
    assert (first ^ last).sum() > 200                        # and it moved between them


def test_frames_follow_the_run(run):
    fr = arm_frames(run, MODEL, 5)
    np.testing.assert_allclose(fr.t, [0.0, 0.5, 1.0, 1.5, 2.0])
    np.testing.assert_allclose(fr.chain[:, -1], fr.p, atol=1e-12)    # the chain ends at p
    np.testing.assert_allclose(np.linalg.norm(fr.n, axis=1), 1.0, atol=1e-12)
    np.testing.assert_allclose(fr.err, np.linalg.norm(fr.p_star - fr.p, axis=1), atol=1e-9)
    assert len(arm_frames(run, MODEL, 10_000).t) == len(run.t)      # at most every sample
    with pytest.raises(ValueError, match="n_frames must be an integer ≥ 2"):
        arm_frames(run, MODEL, 1)


def test_inline_animation(run):
    anim = animate(arm_frames(run, MODEL, 4))
    html = anim.to_jshtml()
    assert html.count("data:image/png;base64") == 4
    import matplotlib.pyplot as plt
    plt.close(anim._fig)


def test_main_command_writes_the_gif(tmp_path):
    from paper_figures.__main__ import main
    assert main(["--only", "animation", "--fast", "--out", str(tmp_path), "--no-cache"]) == 0
    im = Image.open(tmp_path / "arm_catching.gif")
    assert im.n_frames == 41                 # the 2-s fast run has 41 samples (< 100)
    assert not (tmp_path / "fig2_position_error.png").exists()
    # the 3-D replay beside the GIF, where viser is installed (the test extra has it)
    from paper_figures import replay3d
    replay = tmp_path / "arm_catching_3d.html"
    assert replay.exists() == replay3d.available()
    if replay.exists():
        assert "__VISER_EMBED_DATA__" in replay.read_text(encoding="utf-8")


def test_sampled_design_against_closed_forms():
    d = sampled_design((3.0, 2.0), 0.05)
    assert d.stable and d.critical_period == pytest.approx(2 / 3, rel=1e-9)
    assert d.steady_lag == pytest.approx(ErrorDynamics((3, 2)).steady_state_circle(0.05)
                                         .at_samples, rel=1e-12)
    np.testing.assert_allclose(np.sort(d.poles.real), [-2, -1])
    unstable = sampled_design((3.0, 2.0), 0.7)
    assert not unstable.stable and unstable.steady_lag is None
    with pytest.raises(ValueError, match="sampling period T must be a positive number"):
        sampled_design((3.0, 2.0), 0.0)


def test_explore_figures():
    fig, d = plot_sampled_design(3.0, 2.0, 0.7)
    assert len(fig.axes) == 3 and "unstable" in fig._suptitle.get_text()
    r, p = scenario(CTRL, 0.05, t_final=4.0)
    fig2 = plot_scenario(r, p)
    assert len(fig2.axes) == 2 and p.outcome in fig2._suptitle.get_text()
    import matplotlib.pyplot as plt
    plt.close("all")


def test_sliders_drive_the_plain_functions():
    pytest.importorskip("ipywidgets")
    from paper_figures.widgets import sampled_design_explorer, scenario_explorer
    w = sampled_design_explorer()
    sliders = {c.description: c for c in w.children[:-1]}
    assert set(sliders) == {"λ1", "μ1", "T [s]"} and w.result.stable
    sliders["T [s]"].value = 0.8                        # beyond T_c = 2/3 s
    assert not w.result.stable and w.result.steady_lag is None
    sliders["μ1"].value = 1.0                           # T_c = min(2/3, 6) = 2/3 still
    assert w.result.critical_period == pytest.approx(2 / 3, rel=1e-6)

    s = scenario_explorer(CTRL, t_final=10.0)
    sliders = {c.description: c for c in s.children[:-1]}
    assert set(sliders) == {"T [s]", "λ2", "D_s"}
    from robot.studies.metrics import time_to_grasp
    assert s.result.time_to_grasp == time_to_grasp(simulate(CTRL, 10.0, hold="acceleration"))
    sliders["λ2"].value = 4.0
    # the same run by another path: a one-value sweep through simulate
    ref, = sweep(CTRL, "lam2", [4.0], t_final=10.0)
    assert s.result.time_to_grasp == ref.time_to_grasp
    sliders["D_s"].value = 0.005                        # its dead zone allows d_a = 0.1
    assert s.result.outcome == "never grasped"
    assert dataclasses.is_dataclass(s.result)


def test_blitted_frames_match_full_draws(run):
    """The GIF's frames, drawn over a copy of the still scene, are pixel for pixel the same
    frames drawn in full (and the frames differ from each other: the arm moves)."""
    import matplotlib.pyplot as plt

    from paper_figures.animation import _blitted, _figure
    fr = arm_frames(run, MODEL, 4)
    fig, draw = _figure(fr)
    blitted = list(_blitted(fig, draw, 4))
    for a in fig.moving:
        a.set_animated(False)
    for i, image in enumerate(blitted):
        draw(i)
        fig.canvas.draw()
        assert np.array_equal(np.asarray(fig.canvas.buffer_rgba())[..., :3], image), i
        assert i == 0 or (np.abs(image.astype(int) - blitted[0]).sum(axis=2) > 30).sum() > 500
    plt.close(fig)
