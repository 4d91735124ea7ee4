"""The 3-D replay (paper_figures/replay3d.py): one HTML file, opened in headless Chromium
driven through its DevTools protocol (tests/devtools.py): no request leaves the machine,
the WebGL canvas draws the arm, and scrubbing the time line moves it."""

import numpy as np
import pytest

import devtools

from paper_figures import replay3d
from paper_figures.animation import arm_frames
from robot import paper_robot
from robot.controller import VelocityAccelerationController
from robot.simulate import simulate

pytestmark = pytest.mark.skipif(not replay3d.available(),
                                reason=f"viser {replay3d.VISER_VERSION} is not installed")

MODEL = paper_robot()
T_RUN = 4.0


@pytest.fixture(scope="module")
def frames():
    run = simulate(VelocityAccelerationController(MODEL), T_RUN)
    return arm_frames(run, MODEL, 41)


@pytest.fixture(scope="module")
def page(frames, tmp_path_factory):
    path = tmp_path_factory.mktemp("replay") / "arm_catching_3d.html"
    path.write_text(replay3d.scene_html(frames), encoding="utf-8")
    return path


def test_bad_input_is_named(frames):
    import dataclasses
    one = dataclasses.replace(frames, t=frames.t[:1])
    with pytest.raises(ValueError, match="at least 2 frames"):
        replay3d.scene_html(one)
    with pytest.raises(ValueError, match="pointer_length must be a positive"):
        replay3d.scene_html(frames, pointer_length=-1.0)


def test_the_file_holds_its_viewer_and_its_scene(page):
    html = page.read_text(encoding="utf-8")
    assert "__VISER_EMBED_DATA__" in html
    # the only address in the file is the SVG namespace (an identifier, never fetched)
    import re
    urls = set(re.findall(r"https?://[A-Za-z0-9./_-]+", html))
    assert urls <= {"http://www.w3.org/2000/svg"}, urls


def test_the_main_command_writes_the_replay_beside_the_gif(tmp_path, frames):
    (path,) = replay3d.make(frames, tmp_path)
    assert path.name == "arm_catching_3d.html" and path.stat().st_size > 100_000


def _browser():
    devtools.require_chromium()
    return devtools.Browser(width=1000, height=700)


#: the part of the page the scene draws in (below the viewer's notice, above its time line)
SCENE = (slice(170, 640), slice(0, 1000))


def _dark(img):
    """Pixels of the arm and its joints (dark grey to black) in the scene region."""
    return int((img[SCENE].max(axis=2) < 90).sum())


def _settled(b, timeout=20.0):
    """A screenshot once the scene shows the arm and two shots taken 0.2 s apart are the
    same (it has drawn, and holds still); the last one taken if that does not come within
    ``timeout`` seconds (the caller's assertions then say what is missing)."""
    import time
    deadline, last = time.monotonic() + timeout, b.screenshot()
    while time.monotonic() < deadline:
        b.pump(0.2)
        shot = b.screenshot()
        if np.array_equal(shot, last) and _dark(shot) > 300:
            break
        last = shot
    return last


@pytest.mark.slow
def test_replay_in_chromium_offline_draws_and_scrubs(page, tmp_path):
    with _browser() as b:
        b.load(page.as_uri())
        # the viewer is up: its canvas, its time line and the play button below the scene
        b.wait_for("document.querySelectorAll('canvas').length >= 1 && "
                   "document.querySelector('[role=slider]') !== null && "
                   "Array.from(document.querySelectorAll('button'))"
                   ".some(b => b.getBoundingClientRect().y > 600)")
        # nothing leaves the machine: the page itself and data: URLs only
        schemes = {u.split(":", 1)[0] for u in b.requests}
        assert schemes <= {"file", "data", "blob", "about"}, b.requests
        # the tab's title as the browser shows it (viser's client sets its own on load)
        b.wait_for(f"document.title === {replay3d.TITLE!r}", timeout=10.0)
        track = b.evaluate("""(() => { const s = document.querySelector('[role=slider]');
            const r = s.parentElement.getBoundingClientRect();
            return [r.x, r.y, r.width, r.height]; })()""")
        play = b.evaluate("""(() => { const b = Array.from(document.querySelectorAll('button'))
            .find(b => b.getBoundingClientRect().y > 600);
            const r = b.getBoundingClientRect(); return [r.x + r.width / 2, r.y + r.height / 2];
            })()""")
        for _ in range(150):                 # the scene has drawn the arm (it plays)
            if _dark(b.screenshot()) > 300:
                break
            b.pump(0.2)
        b.click(*play)                       # pause the playback
        b.pump(0.3)
        x, y, w, h = track
        shots, times = [], []
        for f in (0.1, 0.9):
            for _ in range(2):               # the first click may only focus the slider
                b.click(x + f * w, y + h / 2)
                b.pump(0.2)
            near = f"Math.abs(document.querySelector('input').value - {f * T_RUN}) < " \
                   f"{0.25 * T_RUN / 4}"
            try:
                b.wait_for(near, timeout=5.0)
            except TimeoutError:
                pass                         # the assertion below says where it went
            times.append(float(b.evaluate("document.querySelector('input').value")))
            shots.append(_settled(b))
        from PIL import Image
        for f, img in zip((0.1, 0.9), shots):
            Image.fromarray(img).save(tmp_path / f"replay_{f}.png")
        print("screenshots in", tmp_path)
        # the time line moved to where it was clicked (seconds of the run)
        np.testing.assert_allclose(times, [0.1 * T_RUN, 0.9 * T_RUN], atol=0.25 * T_RUN / 4)
        # the arm is drawn at both times, and not in the same place
        assert min(_dark(s) for s in shots) > 300, [_dark(s) for s in shots]
        moved = (np.abs(shots[0][SCENE].astype(int) - shots[1][SCENE].astype(int))
                 .sum(axis=2) > 60).sum()
        assert moved > 1000, moved
        assert {u.split(":", 1)[0] for u in b.requests} <= {"file", "data", "blob", "about"}


def test_inline_is_an_iframe_that_ipython_shows_without_a_warning(frames):
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        out = replay3d.inline(frames, height=300)
        html = out._repr_html_()
    assert '<iframe class="zh-replay3d"' in html and 'height="300"' in html
    assert "__VISER_EMBED_DATA__" in html


def test_the_replay_is_titled_and_prints_nothing_anywhere(frames, capfd):
    """viser prints its server's banner and "Server stopped" with rich's global console,
    which in Jupyter writes through IPython's display, past sys.stdout: with a console of
    our own standing in for Jupyter's, nothing reaches it, nor the process's stdout or
    stderr, and the console is restored afterwards. The page is titled for the replay."""
    import io

    import rich
    from rich.console import Console
    seen = io.StringIO()
    ours = Console(file=seen, force_terminal=False)
    saved, rich._console = rich.get_console(), ours
    try:
        html = replay3d.scene_html(frames)
        assert rich.get_console() is ours
    finally:
        rich._console = saved
    out, err = capfd.readouterr()
    assert seen.getvalue() == "" and "viser" not in out + err and "Websocket" not in out + err
    assert f"<title>{replay3d.TITLE}</title>" in html and "<title>Viser</title>" not in html
    # and the check sees the banner when it is not silenced
    import viser
    server = viser.ViserServer(host="127.0.0.1", port=0, verbose=False)
    rich._console = ours
    try:
        server.stop()
    finally:
        rich._console = saved
    assert "Server stopped" in seen.getvalue()


def test_without_viser_the_error_says_what_to_install(frames, monkeypatch):
    """Where viser is missing, the error names the package and version to install, a
    command that works outside a checkout too."""
    import sys
    monkeypatch.setitem(sys.modules, "viser", None)          # import viser raises
    with pytest.raises(ImportError, match=rf"pip install viser=={replay3d.VISER_VERSION} "):
        replay3d.scene_html(frames)
    assert not replay3d.available()
