"""The README is the front door: short, and every page of docs/ (the long analysis, the
concordance) is reachable from it and from the site; no link of any document is broken."""
import re
from pathlib import Path

from paper_figures.readme import DOCS, README, documents

from notebooks import build_site

ROOT = README.parent

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)\)")


def _links(path):
    text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)
    return [target for target in LINK.findall(text)
            if not target.startswith(("http:", "https:", "mailto:", "#"))]


def test_the_readme_is_short():
    lines = README.read_text(encoding="utf-8").splitlines()
    assert len(lines) <= 150, f"README.md has {len(lines)} lines; move the detail to docs/"


def test_every_page_of_docs_is_linked_from_the_readme_and_on_the_site():
    pages = sorted(p.stem for p in DOCS.glob("*.md"))
    assert len(pages) >= 5
    linked = {Path(t).stem for t in _links(README) if t.startswith("docs/")}
    assert set(pages) <= linked, set(pages) - linked
    assert sorted(build_site.GUIDE) == pages          # the site's guide has every page
    assert len(build_site.GUIDE) == len(set(build_site.GUIDE))


def test_no_relative_link_is_broken():
    checked = 0
    for path in documents():
        for target in _links(path):
            file = (path.parent / target.split("#")[0]).resolve()
            assert file.exists(), f"{path.name}: broken link {target}"
            checked += 1
    assert checked >= 15


def test_the_link_check_finds_a_broken_link(tmp_path):
    page = tmp_path / "page.md"
    page.write_text("see [there](missing.md) and ![x](../nowhere.png)\n```\n[no](x.md)\n```\n",
                    encoding="utf-8")
    assert _links(page) == ["missing.md", "../nowhere.png"]
