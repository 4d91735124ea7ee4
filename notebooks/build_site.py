"""Build the course as a static site, offline: the notebooks executed, the pages of
``docs/`` (the guide: the long analysis the README links to, the concordance among them)
and an API reference, with Sphinx and myst-nb.

    python notebooks/build_site.py --out site                     # site/teacher/html
    python notebooks/build_site.py --out site --version student   # site/student/html

Each version goes to a folder of its own, ``OUT/VERSION`` (a marker file says which), so
one build never replaces the other's pages: open ``OUT/VERSION/html/index.html``; the
generated Sphinx sources are kept in ``OUT/VERSION/src``. The notebooks come from
:mod:`build` (the same student or teacher version as ``python notebooks/build.py``), run
top to bottom once here, and are then rendered without running again. Four things make the
pages work with no network:

* MathJax comes from the ``jupyter-server-mathjax`` package and is copied into the site;
* a slider (an ipywidgets output, whose JavaScript would come from a CDN) is replaced by
  the figure it drew at its starting values, marked "live in Jupyter";
* matplotlib's animation player loses its Font Awesome stylesheet (a CDN link) and draws its
  buttons as characters;
* the theme is Sphinx's own ``classic``, with a previous | contents | next bar on every page.

A small script on every page records in the page's ``<body>`` what the browser did:
``data-math-rendered`` / ``data-math-errors`` once MathJax has typeset the page, and
``data-images-ok`` / ``data-images-broken`` once every image has loaded. The site test
(``tests/test_site.py``) reads them back from headless Chromium's DOM.
"""
from __future__ import annotations

import argparse
import inspect
import json
import re
import shutil
import sys
import time
from pathlib import Path

from notebooks import build, handout

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent

WIDGET_VIEW = "application/vnd.jupyter.widget-view+json"
WIDGET_STATE = "application/vnd.jupyter.widget-state+json"
LIVE_NOTE = ('<p class="live-in-jupyter"><strong>Live in Jupyter:</strong> the sliders of '
             'this cell work only in a running notebook. Below, the figure they draw at '
             'their starting values.</p>')

#: the guide: the pages of docs/, in reading order (a test checks that none is left out)
GUIDE = ["theory", "errata", "open_world", "reproduction", "beyond_the_paper", "course",
         "performance", "concordance", "status_and_layout", "testing"]
DOCS = ROOT / "docs"
GALLERY = ROOT / "paper_figures" / "gallery"

#: the packages of the API reference, one page each (a subpackage listed here has its own)
API_PACKAGES = ("theory", "robot", "robot.studies", "paper_figures")


def api_modules(package: str) -> list[str]:
    """The modules the API page of ``package`` documents: those of its modules (and of its
    subpackages', but for another of :data:`API_PACKAGES`) that define ``__all__``. A
    module without ``__all__`` (a figure's script, the pipeline's helpers) is the package's
    inside, not its API. The modules that define the names of the package's own
    ``__all__`` come first, in that order, then the others by name. The page itself starts
    with the package's docstring and a list of those names, each linked to where it is
    documented.

    Parameters
    ----------
    package : str
        One of :data:`API_PACKAGES`.

    Returns
    -------
    list of str
        Module names, each importable.
    """
    import importlib
    import pkgutil
    if package not in API_PACKAGES:
        raise ValueError(f"package must be one of {API_PACKAGES}, got {package!r}")
    root = importlib.import_module(package)
    others = [p for p in API_PACKAGES if p != package and p.startswith(package + ".")]
    found = []
    for info in pkgutil.walk_packages(root.__path__, package + "."):
        name = info.name
        if any(part.startswith("_") for part in name.split(".")) or \
                any(name == o or name.startswith(o + ".") for o in others):
            continue
        if "__all__" in vars(importlib.import_module(name)):
            found.append(name)
    order = [_home(root, n) for n in getattr(root, "__all__", ())]
    first = list(dict.fromkeys(m for m in order if m in found))
    return first + sorted(m for m in found if m not in first)


def _home(package, name: str) -> str | None:
    """The module that defines ``package.name`` (a function's, a class's or a module's own
    name; None for a constant, whose value does not say where it was written)."""
    obj = getattr(package, name)
    return getattr(obj, "__name__", None) if inspect.ismodule(obj) else \
        getattr(obj, "__module__", None)


#: the fonts the site ships (notebooks/site_fonts/README.md): the paper's Chinese terms, and
#: Greek with its combining marks in code and output (θ̈ from one font, not θ from one and
#: the dots from another); each named only for its characters (unicode-range)
FONTS = HERE / "site_fonts"
#: the site's Sphinx configuration (conf.py, reading site.json), its page layout, style
#: sheet and the script that writes onto <body> what the browser did (tests/test_site.py)
ASSETS = HERE / "site_assets"


def _mathjax_dir() -> Path:
    try:
        import jupyter_server_mathjax
    except ImportError as exc:                     # pragma: no cover - the docs extra has it
        raise SystemExit("the site needs MathJax from PyPI: pip install jupyter-server-mathjax "
                         "(in a checkout: pip install -e '.[docs]')") from exc
    return Path(jupyter_server_mathjax.__file__).parent / "static"


def _widget_outputs(state: dict, model_id: str) -> list:
    """The outputs captured by the Output widgets inside the widget ``model_id``."""
    found, todo, seen = [], [model_id], set()
    while todo:
        mid = todo.pop(0)
        if mid in seen or mid not in state:
            continue
        seen.add(mid)
        model = state[mid]
        if model.get("model_name") == "OutputModel":
            found.extend(model["state"].get("outputs", []))
        for child in model.get("state", {}).get("children", []):
            if isinstance(child, str) and child.startswith("IPY_MODEL_"):
                todo.append(child[len("IPY_MODEL_"):])
    return found


def static_widgets(nb) -> int:
    """Replace each widget output of ``nb`` by the "live in Jupyter" note and the figures
    the widget drew (from the widget state nbclient stored); returns how many."""
    import nbformat
    state = nb.metadata.get("widgets", {}).get(WIDGET_STATE, {}).get("state", {})
    count = 0
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outputs = []
        for out in cell.get("outputs", []):
            view = out.get("data", {}).get(WIDGET_VIEW)
            if view is None:
                outputs.append(out)
                continue
            count += 1
            outputs.append(nbformat.v4.new_output("display_data", data={"text/html": LIVE_NOTE}))
            for inner in _widget_outputs(state, view["model_id"]):
                data = {k: v for k, v in inner.get("data", {}).items() if k.startswith("image/")}
                if data:
                    outputs.append(nbformat.v4.new_output("display_data", data=data))
        cell.outputs = outputs
    nb.metadata.pop("widgets", None)
    return count


def _icon(shapes: str) -> str:
    """An inline SVG icon (drawn in the button's text colour, needing no font)."""
    return (f'<svg class="zh-icon" width="14" height="14" viewBox="0 0 16 16" '
            f'fill="currentColor" aria-hidden="true" focusable="false">{shapes}</svg>')


_BAR_L, _BAR_R = '<rect x="1" y="2" width="2" height="12"/>', \
    '<rect x="13" y="2" width="2" height="12"/>'
#: matplotlib's animation player draws its buttons with Font Awesome from a CDN: the site
#: drops that stylesheet and draws the buttons as inline SVG (characters such as ⏮ ⏸ ⏭ have
#: no glyph in the fonts of many Linux machines, Debian's among them)
PLAYER_BUTTONS = {
    "fa fa-minus": _icon('<rect x="3" y="7" width="10" height="2"/>'),
    "fa fa-fast-backward": _icon(_BAR_L + '<path d="M9 2 L3 8 L9 14 Z M15 2 L9 8 L15 14 Z"/>'),
    "fa fa-step-backward": _icon(_BAR_L + '<path d="M13 2 L4 8 L13 14 Z"/>'),
    "fa fa-play fa-flip-horizontal": _icon('<path d="M12 2 L3 8 L12 14 Z"/>'),
    "fa fa-pause": _icon('<rect x="3" y="2" width="3.5" height="12"/>'
                         '<rect x="9.5" y="2" width="3.5" height="12"/>'),
    "fa fa-play": _icon('<path d="M4 2 L13 8 L4 14 Z"/>'),
    "fa fa-step-forward": _icon(_BAR_R + '<path d="M3 2 L12 8 L3 14 Z"/>'),
    "fa fa-fast-forward": _icon(_BAR_R + '<path d="M1 2 L7 8 L1 14 Z M7 2 L13 8 L7 14 Z"/>'),
    "fa fa-plus": _icon('<rect x="3" y="7" width="10" height="2"/>'
                        '<rect x="7" y="3" width="2" height="10"/>'),
}


def offline_html(html: str) -> str:
    """An HTML output with no stylesheet from the network (the animation player's icons
    become inline SVG)."""
    html = re.sub(r'<link[^>]*href="(?:https?:)?//[^"]*"[^>]*>', "", html)
    for cls, icon in PLAYER_BUTTONS.items():
        html = html.replace(f'<i class="{cls}"></i>', icon)
    return html


def _alt_texts(nb) -> None:
    """Give every output image an alt text: the section it belongs to (an animation's
    frames, drawn by matplotlib's JavaScript player, get the same)."""
    heading = nb.cells[0].source.splitlines()[0].lstrip("# ") if nb.cells else "figure"
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            for line in cell.source.splitlines():
                if line.startswith("#"):
                    heading = line.lstrip("# ").strip()
            continue
        section = re.sub(r"[$`*\"<>]", "", heading)
        alt = f"Figure drawn by this cell (section: {section})"
        outputs = cell.get("outputs", [])
        if any(k.startswith("image/") for o in outputs for k in o.get("data", {})):
            cell.metadata.setdefault("mystnb", {})["image"] = {"alt": alt}
        for out in outputs:
            from markdown_it import MarkdownIt      # myst-nb's own Markdown parser
            markdown = out.get("data", {}).get("text/markdown")
            if markdown and "text/html" not in out["data"]:     # a table renders as one
                out["data"]["text/html"] = MarkdownIt("commonmark").enable("table").render(
                    "".join(markdown))
            html = out.get("data", {}).get("text/html")
            if html:
                html = offline_html("".join(html))
                out["data"]["text/html"] = re.sub(r"<img(?![^>]*\balt=)", f'<img alt="{alt}"',
                                                  html)


def _guide(src: Path) -> None:
    """Copy the pages of docs/ to ``src/guide`` and the gallery's images beside them, at the
    same relative place as in the repository (``../paper_figures/gallery/``)."""
    (src / "guide").mkdir()
    for name in GUIDE:
        shutil.copy2(DOCS / f"{name}.md", src / "guide" / f"{name}.md")
    gallery = src / "paper_figures" / "gallery"
    gallery.mkdir(parents=True)
    for image in sorted(GALLERY.glob("*.png")) + sorted(GALLERY.glob("*.gif")):
        shutil.copy2(image, gallery / image.name)
    # the reproduction report, where lesson 04 links it (../paper_figures/gallery/report.md
    # from a lesson, in the repository and on the site alike)
    shutil.copy2(GALLERY / "report.md", gallery / "report.md")


def api_page(package: str) -> str:
    """The API page of ``package``: its docstring, the names of its ``__all__`` linked to
    the modules that document them, then each of :func:`api_modules` with its members."""
    import importlib
    root = importlib.import_module(package)
    modules = api_modules(package)
    rst = [f".. automodule:: {package}", ""]
    names = list(getattr(root, "__all__", ()))
    if names:
        rst += [f"``import {package}`` gives these names (``{package}.__all__``):", ""]
    for name in names:
        obj, home = getattr(root, name), _home(root, name)
        if inspect.ismodule(obj):
            rst.append(f"* :py:mod:`{home}`")
            continue
        home = home or next((m for m in modules if name in
                             getattr(importlib.import_module(m), "__all__", ())), None)
        rst.append(f"* :py:obj:`{name} <{home}.{name}>`" if home else f"* ``{name}``")
    rst.append("")
    for mod in modules:
        rst += [f".. automodule:: {mod}", "   :members:", ""]
    return "\n".join([f"# API reference: `{package}`", "", "```{eval-rst}", *rst, "```", ""])


def _index(version: str, lessons: list[str]) -> str:
    toc = "\n".join(f"lessons/{name}" for name in lessons)
    guide = "\n".join([f"guide/{name}" for name in GUIDE] + ["paper_figures/gallery/report"])
    label = "teacher version, with the worked solutions" if version == "teacher" else \
        "student version: the exercises have answer cells and checks, no solutions"
    # only the teacher's site says where the solutions live
    teacher_note = (" The repository's `notebooks/` folder is the source of both versions, "
                    "solutions included." if version == "teacher" else "")
    return f"""# Zhang & Huang (1985): the course

The six lessons of the course on *A Feedback Tracking System for Robot* (Zhang Hongtao and
Huang Lin, 1985), executed, in the {label}. To run them live:
`pip install -e ".[notebooks]"`, `python notebooks/build.py --out course`, then
`jupyter lab course/{version}/`.{teacher_note}

```{{toctree}}
:maxdepth: 1
:caption: Lessons

{toc}
```

```{{toctree}}
:maxdepth: 1
:caption: Guide

{guide}
```

```{{toctree}}
:maxdepth: 1
:caption: API reference

api_theory
api_robot
api_robot_studies
api_paper_figures
```
"""


def write_sources(src: Path, version: str = "teacher", execute: bool = True,
                  runner=None) -> dict:
    """Write the Sphinx sources of one version under ``src``.

    Parameters
    ----------
    src : Path
        The folder to write (emptied first).
    version : {"teacher", "student"}
        Which version of the notebooks (see :func:`build.version_of`).
    execute : bool
        Run each notebook top to bottom (in a folder with the version's files,
        :func:`handout.support_files`: the student's is the hand-out) before rendering.
    runner : callable, optional
        ``runner(path) -> executed notebook`` of this version, used instead of running here
        (the tests pass the notebooks they have already run).

    Returns
    -------
    dict
        ``lessons`` (file names), ``widgets`` (sliders made static), ``execute_s``.
    """
    import copy
    import tempfile

    import nbformat
    if version not in build.VERSIONS:
        raise ValueError(f"version must be one of {build.VERSIONS}, got {version!r}")
    if src.exists():
        shutil.rmtree(src)
    lessons_dir = src / "lessons"
    lessons_dir.mkdir(parents=True)
    paths = build.notebooks()
    widgets, t0 = 0, time.perf_counter()
    with tempfile.TemporaryDirectory(prefix="zh-site-") as work:
        handout.support_files(Path(work), version)
        for path in paths:
            if runner is not None:
                nb = copy.deepcopy(runner(path))
            else:
                nb = build.version_of(nbformat.read(path, as_version=4), version)
                if execute:
                    build.execute(nb, Path(work))
            widgets += static_widgets(nb)
            _alt_texts(nb)
            nbformat.write(nb, lessons_dir / path.name)
    t_exec = time.perf_counter() - t0
    static = src / "_static"
    shutil.copytree(_mathjax_dir(), static / "mathjax")
    for asset in (ASSETS / "site_checks.js", ASSETS / "course.css", *FONTS.glob("*.ttf")):
        shutil.copy2(asset, static)
    (src / "_templates").mkdir()
    shutil.copy2(ASSETS / "layout.html", src / "_templates")
    shutil.copy2(ASSETS / "conf.py", src)
    (src / "site.json").write_text(json.dumps(
        {"title": f"Zhang & Huang (1985), the course ({version})", "version": version}),
        encoding="utf-8")
    (src / "index.md").write_text(_index(version, [p.stem for p in paths]), encoding="utf-8")
    _guide(src)
    for package in API_PACKAGES:
        page = f"api_{package.replace('.', '_')}.md"
        (src / page).write_text(api_page(package), encoding="utf-8")
    return {"lessons": [p.name for p in paths], "widgets": widgets, "execute_s": t_exec}


def site_folder(out: Path, version: str) -> Path:
    """Where the site of ``version`` is built inside ``out``: ``out/VERSION``, so the teacher
    and the student sites never share a folder. Refuses an ``out`` that is itself the
    folder of a built version, and a folder marked as the other version's.

    Parameters
    ----------
    out : Path
        The output folder the user named.
    version : {"teacher", "student"}

    Returns
    -------
    Path
    """
    if version not in build.VERSIONS:
        raise ValueError(f"version must be one of {build.VERSIONS}, got {version!r}")
    out = Path(out)
    if (out / MARKER).exists():
        raise SystemExit(f"{out} holds the {(out / MARKER).read_text().strip()} site; pass the "
                         f"folder above it (the site goes to OUT/{version}/)")
    root = out / version
    marker = root / MARKER
    if marker.exists() and marker.read_text().strip() != version:
        raise SystemExit(f"{root} holds the {marker.read_text().strip()} site: not replacing it "
                         f"with the {version} one")
    return root


#: the file that says which version a site folder holds
MARKER = "SITE_VERSION"


def build_site(out: Path, version: str = "teacher", execute: bool = True,
               runner=None) -> dict:
    """Build the site of one version: sources under ``out/VERSION/src``, pages under
    ``out/VERSION/html`` (:func:`site_folder`).

    Parameters
    ----------
    out : Path
        The output folder.
    version : {"teacher", "student"}
    execute : bool
        Run the notebooks before rendering them.
    runner : callable, optional
        See :func:`write_sources`.

    Returns
    -------
    dict
        What :func:`write_sources` returns, with ``sphinx_s``, ``warnings`` (the number of
        Sphinx warnings and errors, listed in ``out/VERSION/sphinx-warnings.txt``) and
        ``html`` (the folder).
    """
    from sphinx.cmd.build import build_main
    out = site_folder(out, version)
    out.mkdir(parents=True, exist_ok=True)
    (out / MARKER).write_text(version + "\n", encoding="utf-8")
    info = write_sources(out / "src", version, execute, runner)
    html = out / "html"
    if html.exists():
        shutil.rmtree(html)
    t0 = time.perf_counter()
    log = out / "sphinx-warnings.txt"
    status = build_main(["-b", "html", "-q", "-w", str(log), "-d", str(out / "doctrees"),
                         str(out / "src"), str(html)])
    info["sphinx_s"] = time.perf_counter() - t0
    if status != 0:
        raise SystemExit(f"sphinx-build failed with status {status}; see {log}")
    info["warnings"] = sum(1 for line in log.read_text(encoding="utf-8").splitlines()
                           if "WARNING" in line or "ERROR" in line)
    info["html"] = html
    return info


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python notebooks/build_site.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True,
                        help="output folder (the site goes to OUT/VERSION/html)")
    parser.add_argument("--version", choices=build.VERSIONS, default="teacher")
    parser.add_argument("--no-execute", action="store_true",
                        help="render the notebooks without running them (no outputs)")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    info = build_site(args.out, args.version, not args.no_execute)
    print(f"{len(info['lessons'])} lessons ({args.version}), {info['widgets']} sliders made "
          f"static; notebooks run in {info['execute_s']:.1f} s, sphinx in "
          f"{info['sphinx_s']:.1f} s, {time.perf_counter() - t0:.1f} s in all; "
          f"{info['warnings']} Sphinx warnings or errors "
          f"({info['html'].parent / 'sphinx-warnings.txt'})")
    print(f"open {info['html'] / 'index.html'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
