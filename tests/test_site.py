"""The course site (notebooks/build_site.py): built offline from the executed notebooks, loaded
in headless Chromium, checked from the browser's DOM.

A script on every page writes onto ``<body>`` what the browser did (MathJax's typesetting of
each math span, the load of each image); the tests read those attributes back from one
headless Chromium driven through its DevTools pipe (tests/devtools.py), and show that the
check fails on a page with a broken formula and a missing image. With ``CI=true`` a missing
Chromium fails the browser tests instead of skipping them. Screenshots are written under
the test's ``tmp_path`` (the path is printed).
"""
import functools
import http.server
import importlib.util
import re
import subprocess
import threading
from pathlib import Path

import numpy as np
import pytest

# the course's extras, looked up without importing them (nbclient alone takes seconds)
_MISSING = [m for m in ("nbclient", "sphinx", "myst_nb") if importlib.util.find_spec(m) is None]
if _MISSING:
    pytest.skip(f"not installed: {', '.join(_MISSING)}", allow_module_level=True)

FOLDER = Path(__file__).parent.parent / "notebooks"
import devtools  # noqa: E402  (tests/devtools.py)
from notebooks import build, build_site  # noqa: E402

LESSONS = [p.stem for p in build.notebooks(FOLDER)]
PAGES = ["index.html", f"lessons/{LESSONS[1]}.html", f"lessons/{LESSONS[4]}.html",
         "api_theory.html", "guide/concordance.html", "guide/reproduction.html"]


def test_the_two_versions_cannot_share_a_folder(tmp_path):
    """Teacher and student sites go to OUT/teacher and OUT/student; a build refuses a folder
    that holds the other version's site, or that is itself a built version's folder."""
    teacher = build_site.site_folder(tmp_path, "teacher")
    student = build_site.site_folder(tmp_path, "student")
    assert teacher != student and teacher.parent == student.parent == tmp_path
    teacher.mkdir()
    (teacher / build_site.MARKER).write_text("teacher\n")
    with pytest.raises(SystemExit, match="holds the teacher site; pass the folder above it"):
        build_site.site_folder(teacher, "student")
    student.mkdir()
    (student / build_site.MARKER).write_text("teacher\n")
    with pytest.raises(SystemExit, match="not replacing it with the student one"):
        build_site.site_folder(tmp_path, "student")
    assert build_site.site_folder(tmp_path, "teacher") == teacher     # its own: rebuilt


@pytest.fixture(scope="module")
def sites(tmp_path_factory, executed):
    """The teacher and the student site, from the notebooks the notebook tests ran."""
    out = {}
    for version in ("teacher", "student"):
        folder = tmp_path_factory.mktemp(f"site-{version}")
        info = build_site.build_site(folder, version,
                                     runner=functools.partial(executed, version=version))
        print(f"{version} site: sphinx {info['sphinx_s']:.1f} s, {info['warnings']} warnings, "
              f"{info['html']}")
        out[version] = info
    return out


@pytest.fixture(scope="module")
def served(sites):
    """The teacher site on a local HTTP server (as a reader would serve it)."""
    handler = functools.partial(_QuietHandler, directory=str(sites["teacher"]["html"]))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield f"http://127.0.0.1:{server.server_address[1]}"
    server.shutdown()


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


#: what site_checks.js writes onto <body>, as ``data-…`` attributes
_CHECKED_JS = """(() => { const d = document.body.dataset;
  return ('mathRendered' in d && 'imagesOk' in d) ? Object.assign({}, d) : null; })()"""


def _checked(b, url, timeout=60.0):
    """Load ``url`` in the open browser ``b`` and return the attributes the page's checking
    script wrote onto ``<body>`` (``math-spans``, ``math-rendered``, ``math-errors``,
    ``images-ok``, ``images-broken``) once MathJax and the images are done."""
    b.load(url)
    body = b.wait_for(_CHECKED_JS, timeout)
    return {re.sub(r"[A-Z]", lambda m: "-" + m.group(0).lower(), k): v
            for k, v in body.items()}


def _html(sites, version, page):
    return (sites[version]["html"] / page).read_text(encoding="utf-8")


def test_pages_render_in_headless_chromium(sites, served, tmp_path):
    with devtools.Browser(width=1200, height=1600) as b:
        for page in PAGES:
            body = _checked(b, f"{served}/{page}")
            assert body.get("math-errors") == "0", (page, body)
            assert body.get("math-rendered") == body.get("math-spans", "0"), (page, body)
            if page.startswith("lessons/") or page.startswith("api_"):
                assert int(body["math-spans"]) > 5, (page, body)
            images = len(re.findall(r"<img\b", _html(sites, "teacher", page)))
            assert body.get("images-broken") == "", (page, body)
            assert body.get("images-ok") == str(images), (page, body)
            if page in PAGES[1:3]:
                from PIL import Image
                shot = b.screenshot()
                assert shot.shape == (1600, 1200, 3)
                assert len(np.unique(shot.reshape(-1, 3), axis=0)) > 200       # not blank
                path = tmp_path / (Path(page).stem + ".png")
                Image.fromarray(shot).save(path)
                print("screenshot:", path)


def test_the_browser_check_fails_on_a_broken_formula_and_a_missing_image(sites, served):
    html = sites["teacher"]["html"]
    page = _html(sites, "teacher", PAGES[1])
    spans = re.findall(r'<span class="math notranslate nohighlight">(.*?)</span>', page)
    assert spans
    broken = page.replace(spans[0], r"\(\frac{\lambda_1\)", 1)
    broken = re.sub(r'(<img[^>]*src=")[^"]+"', r'\1../_images/missing.png"', broken, count=1)
    (html / "lessons" / "broken.html").write_text(broken, encoding="utf-8")
    try:
        with devtools.Browser() as b:
            body = _checked(b, f"{served}/lessons/broken.html")
    finally:
        (html / "lessons" / "broken.html").unlink()
    assert int(body["math-errors"]) >= 1
    assert "missing.png" in body["images-broken"]


def test_every_page_has_its_version_marker_previous_contents_next_and_alt_texts(sites):
    order = ["index"] + [f"lessons/{name}" for name in LESSONS] + [
        f"guide/{name}" for name in build_site.GUIDE] + [
        "paper_figures/gallery/report",            # lesson 04 links it
        "api_theory", "api_robot", "api_robot_studies", "api_paper_figures"]
    for version in ("teacher", "student"):
        for i, doc in enumerate(order):
            page = _html(sites, version, doc + ".html")
            navs = re.findall(r'<nav class="course-nav".*?</nav>', page, flags=re.S)
            assert len(navs) == 2, doc                       # top and bottom
            # every page says which version it is, in words and in colour
            marker = re.search(r'<p class="course-version course-version-(\w+)">([^<]*)</p>',
                               page)
            assert marker and marker.group(1) == version, doc
            assert marker.group(2).startswith(f"{version} version"), (doc, marker.group(2))
            nav = navs[0]
            assert ">contents</a>" in nav, doc
            if i > 0:
                prev = re.search(r'rel="prev" href="([^"]+)"', nav).group(1)
                assert prev.split("#")[0].endswith(Path(order[i - 1]).name + ".html"), doc
            if i + 1 < len(order):
                nxt = re.search(r'rel="next" href="([^"]+)"', nav).group(1)
                assert nxt.split("#")[0].endswith(Path(order[i + 1]).name + ".html"), doc
            for img in re.findall(r"<img\b[^>]*>", page):
                alt = re.search(r'alt="([^"]*)"', img)
                assert alt and alt.group(1).strip() and not alt.group(1).startswith("_images"), \
                    (doc, img[:200])


def test_the_api_pages_are_the_packages_all(monkeypatch):
    """A package's page documents the modules that define ``__all__`` (the modules that
    define the package's own names first), and none without it; another API package's
    modules have a page of their own. Taking ``__all__`` from a module takes it off."""
    import importlib

    import theory.hurwitz
    theory_mods = build_site.api_modules("theory")
    assert theory_mods[:2] == ["theory.system", "theory.hurwitz"]    # TrackingSystem, …
    assert "theory.hurwitz" in theory_mods and "theory.symbolic" not in theory_mods
    robot_mods = build_site.api_modules("robot")
    assert "robot.law" in robot_mods and not any(m.startswith("robot.studies")
                                                   for m in robot_mods)
    figures = build_site.api_modules("paper_figures")
    assert "paper_figures.claims.registry" in figures
    assert not {"paper_figures.robot_runs", "paper_figures.fig1_robot"} & set(figures)
    # every module of the three packages that declares __all__ is on exactly one page
    import pkgutil

    import paper_figures
    import robot
    import theory
    declared = [info.name for pkg in (theory, robot, paper_figures)
                for info in pkgutil.walk_packages(pkg.__path__, pkg.__name__ + ".")
                if not any(p.startswith("_") for p in info.name.split("."))
                and "__all__" in vars(importlib.import_module(info.name))]
    pages = [m for package in build_site.API_PACKAGES for m in build_site.api_modules(package)]
    assert sorted(pages) == sorted(declared)
    monkeypatch.delattr(theory.hurwitz, "__all__")
    assert "theory.hurwitz" not in build_site.api_modules("theory")
    with pytest.raises(ValueError, match="package must be one of"):
        build_site.api_modules("numpy")


def test_every_name_a_package_exports_links_to_its_documentation(sites):
    """Each name of ``theory.__all__`` and ``robot.__all__`` (but the constants, whose
    value does not say where they were written) is listed on its package's page and links
    to the entry that documents it there."""
    import importlib
    import inspect
    for package in ("theory", "robot"):
        root = importlib.import_module(package)
        page = _html(sites, "teacher", f"api_{package}.html")
        for name in root.__all__:
            obj = getattr(root, name)
            if inspect.ismodule(obj):
                target = f"module-{obj.__name__}"
            elif getattr(obj, "__module__", None):
                target = f"{obj.__module__}.{name}"
            else:
                continue
            assert f'href="#{target}"' in page, (package, name)
            assert f'id="{target}"' in page, (package, name)


def test_sliders_are_static_figures_marked_live_in_jupyter(sites):
    assert sites["teacher"]["widgets"] == 2
    for lesson in (LESSONS[1], LESSONS[4]):
        page = _html(sites, "teacher", f"lessons/{lesson}.html")
        note = page.index("Live in Jupyter:")
        assert "<img" in page[note:note + 3000], lesson
    for path in sites["teacher"]["html"].rglob("*.html"):
        assert "widget-view+json" not in path.read_text(encoding="utf-8"), path
    # the animation player (notebook 04) keeps its nine buttons without Font Awesome, each
    # an inline SVG icon (no font needed: several of the characters have no glyph in
    # Debian's fonts)
    player = _html(sites, "teacher", f"lessons/{LESSONS[3]}.html")
    assert "_anim_img" in player and "fa fa-" not in player
    # the 3-D replay, inline in the same lesson: viser's viewer with its scene, in an iframe
    replay = re.search(r'<iframe class="zh-replay3d"[^>]*srcdoc="([^"]*)"', player)
    assert replay and "__VISER_EMBED_DATA__" in replay.group(1)
    group = re.search(r'<div class="anim-buttons">(.*?)</div>', player, flags=re.S).group(1)
    buttons = re.findall(r"<button[^>]*>(.*?)</button>", group, flags=re.S)
    assert len(buttons) >= 9 and all('<svg class="zh-icon"' in b for b in buttons), buttons


def test_markdown_outputs_render_as_tables_and_the_footer_says_nothing_false(sites):
    """Lesson 06's comparison table, a Markdown output, is an HTML table on the site (not a
    paragraph of pipes); no page carries an empty copyright line."""
    page = _html(sites, "teacher", "lessons/06_beyond_the_paper.html")
    assert re.search(r"<table.*?</table>", page, flags=re.S)
    assert "| law |" not in page
    for version in ("teacher", "student"):
        assert "Copyright" not in _html(sites, version, "index.html")


def test_the_student_site_shows_no_solution(sites):
    def text(version):
        return "\n".join(p.read_text(encoding="utf-8")
                         for p in (sites[version]["html"] / "lessons").glob("*.html"))
    teacher, student = text("teacher"), text("student")
    assert teacher.count("Solution to exercise") >= 15
    assert "Solution to exercise" not in student
    assert "PASS · Exercise" in teacher and "PASS · Exercise" not in student
    assert student.count("NO ANSWER · Exercise") >= 15
    # and nothing on the student's pages points to where the solutions are
    index = {v: (sites[v]["html"] / "index.html").read_text(encoding="utf-8")
             for v in ("teacher", "student")}
    assert "solutions included" in index["teacher"]
    for page in (student, index["student"]):
        assert "solutions included" not in page and "course/teacher" not in page


def test_no_page_of_the_student_site_gives_an_exercises_answer(sites):
    """Each exercise's reference value, to three and four significant digits, is on no page
    of the student site (lessons, guide, report, API), its text read without the markup.
    Two digits are allowed: the guide and the report state the project's results to two
    digits (the damped Q-held run ends 0.0029 m from the target), and no check takes an
    answer that coarse (the loosest numeric tolerance is 0.5 % relative). The same search
    finds a value planted on a page."""
    import html as html_lib
    from notebooks import checks
    from notebooks import handout

    def shown(value):
        out = set()
        for v in np.atleast_1d(np.asarray(value, dtype=float)).ravel():
            if np.isfinite(v):
                for d in (3, 4):
                    s = f"{v:.{d}g}".lstrip("-")
                    if len(s) >= 5 and "e" not in s:
                        out.add(s)
        return out
    values = {id: ex.expected(**ex.reference_inputs()) for id, ex in checks.EXERCISES.items()
              if id not in handout.VERIFIERS}
    pages = {p.relative_to(sites["student"]["html"]).as_posix():
             html_lib.unescape(re.sub(r"<[^>]+>", " ", p.read_text(encoding="utf-8")))
             for p in sites["student"]["html"].rglob("*.html")}
    assert len(pages) > 10

    def leaks(texts):
        return {(id, page, s) for id, v in values.items() for s in shown(v)
                for page, text in texts.items() if s in text}
    assert not leaks(pages)
    planted = {"x.html": f"ψ = {values['04.1']:.4g}°"}
    assert leaks(planted) == {("04.1", "x.html", f"{values['04.1']:.4g}")}


def test_the_sites_build_without_a_warning(sites):
    """Sphinx's log is empty: every docstring parses, every cross-reference and image of the
    lessons and of the guide resolves."""
    for version, info in sites.items():
        log = (info["html"].parent / "sphinx-warnings.txt").read_text(encoding="utf-8")
        assert info["warnings"] == 0 and not log.strip(), (version, log[:2000])


def test_the_site_needs_no_network(sites):
    html = sites["teacher"]["html"]
    assert (html / "_static" / "mathjax" / "MathJax.js").exists()
    for path in html.rglob("*.html"):
        page = path.read_text(encoding="utf-8")
        for src in re.findall(r'<(?:script|link|img)\b[^>]*(?:src|href)="([^"]+)"', page):
            assert not src.startswith(("http:", "https:", "//")), (path.name, src)


#: what escapes the page's body: an element (not one inside a scrolling or clipping box, nor
#: MathJax's hidden MathML) that reaches over the sidebar or past the body's right edge
_ESCAPES_JS = """(() => {
 const sb = document.querySelector('div.sphinxsidebar');
 const s = sb ? sb.getBoundingClientRect() : null;
 const body = document.querySelector('div.body'); const b = body.getBoundingClientRect();
 const out = [];
 body.querySelectorAll('*').forEach(e => {
   const r = e.getBoundingClientRect();
   if (r.width === 0 || e.closest('.MJX_Assistive_MathML')) return;
   let clip = null;
   for (let a = e.parentElement; a && a !== body.parentElement; a = a.parentElement) {
     if (getComputedStyle(a).overflowX !== 'visible') { clip = a.getBoundingClientRect(); break; } }
   const right = clip ? Math.min(r.right, clip.right) : r.right;
   const left = clip ? Math.max(r.left, clip.left) : r.left;
   if (right <= left) return;
   const overSidebar = s && right > s.left + 1 && left < s.right - 1 && r.top < s.bottom &&
                       r.bottom > s.top;
   if (overSidebar || right > b.right + 1) out.push(e.tagName + '.' + e.className); });
 return out.slice(0, 5); })()"""


_SCROLLED_OUTPUTS_JS = """[...document.querySelectorAll(
 'div.cell_output pre, div.output pre')].filter(p => p.scrollWidth > p.clientWidth + 1).length"""


def test_nothing_runs_under_the_sidebar_or_off_the_page(sites):
    """Lesson 01's long formulas, lesson 04 and the API pages' long signatures, in a narrow
    window (800 px) and a wide one: every element stays within the body, or scrolls in a
    box of its own."""
    pages = [f"lessons/{LESSONS[0]}.html", f"lessons/{LESSONS[3]}.html", "api_theory.html",
             "api_robot.html", "api_robot_studies.html", "api_paper_figures.html"]
    for width in (800, 1200):
        with devtools.Browser(width=width, height=900) as b:
            for page in pages:
                b.load((sites["teacher"]["html"] / page).as_uri())
                # MathJax has typeset the page (site_checks.js)
                b.wait_for("document.body.getAttribute('data-math-rendered')", timeout=60.0)
                assert b.evaluate(_ESCAPES_JS) == [], (width, page)
                # a cell's printed output wraps its long lines: no box to scroll sideways
                assert b.evaluate(_SCROLLED_OUTPUTS_JS) == 0, (width, page)


def test_the_chinese_terms_and_greek_in_output_draw_from_the_sites_fonts(sites):
    """The subset fonts hold every Chinese character of the project's texts, and a page
    that shows one (the paper's terms in the API) and a lesson whose output prints θ̈
    load them: the browser draws the glyphs from the site, not from whatever the machine
    has (on one without a CJK font, "渐趋于" would be three boxes)."""
    from fontTools.ttLib import TTFont
    root = Path(__file__).parent.parent
    han = set()
    for name in subprocess.run(["git", "ls-files", "*.md", "*.py", "*.ipynb"], cwd=root,
                               capture_output=True, text=True, check=True).stdout.split():
        han |= set(re.findall(r"[\u3000-\u303f\u4e00-\u9fff\uff00-\uffef]",
                              (root / name).read_text(encoding="utf-8")))
    cmap = TTFont(build_site.FONTS / "zh-han.ttf").getBestCmap()
    assert han and not {c for c in han if ord(c) not in cmap}, han
    mono = TTFont(build_site.FONTS / "zh-mono.ttf").getBestCmap()
    assert {ord("θ"), 0x0308} <= set(mono)
    html = sites["teacher"]["html"]
    with_han = [p for p in html.rglob("*.html") if re.search(
        r"[\u4e00-\u9fff]", p.read_text(encoding="utf-8"))]
    assert with_han
    with_theta = html / "lessons" / f"{LESSONS[4]}.html"
    assert "θ̈ held" in re.sub(r"<[^>]+>", "", with_theta.read_text(encoding="utf-8"))
    loaded = "[...document.fonts].filter(f => f.status === 'loaded').map(f => f.family)"
    with devtools.Browser(width=1200, height=900) as b:
        for page, family in ((with_han[0], "ZH Han"), (with_theta, "ZH Mono")):
            b.load(page.as_uri())
            b.evaluate("document.fonts.ready.then(() => true)")
            assert family in [f.strip('"') for f in b.evaluate(loaded)], (page.name, family)


def test_the_version_marker_shows_in_the_browser(sites):
    """Above every page's navigation, a coloured band that says which version it is: read
    from the rendered page (its text, its size, its colour), both sites."""
    colours = {}
    with devtools.Browser(width=1000, height=700) as b:
        for version in ("teacher", "student"):
            for page in ("index.html", f"lessons/{LESSONS[0]}.html", "api_robot.html"):
                b.load((sites[version]["html"] / page).as_uri())
                band = b.evaluate("""(() => { const p = document.querySelector('p.course-version');
                  if (!p) return null; const r = p.getBoundingClientRect();
                  return [p.innerText, r.top, r.height, r.width,
                          getComputedStyle(p).backgroundColor]; })()""")
                assert band, (version, page)
                text, top, height, width, colour = band
                assert text.startswith(f"{version} version"), (version, page, text)
                assert top < 50 and height > 10 and width > 500, (version, page, band)
                colours.setdefault(version, set()).add(colour)
    assert all(len(c) == 1 for c in colours.values()), colours
    assert colours["teacher"] != colours["student"], colours
