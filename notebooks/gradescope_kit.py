"""Build the Gradescope autograder kit of the course: a folder (and its zip) that Gradescope
takes as a "programming assignment" autograder.

    python notebooks/gradescope_kit.py --out kit        # kit/ and kit.zip

The kit holds ``setup.sh`` (run once when Gradescope builds the image: installs this
package with the course's extras from ``/autograder/source``), ``run_autograder`` (run for
each submission: grades every notebook under ``/autograder/submission`` with
``notebooks/grade.py --gradescope /autograder/results/results.json``) and ``source/``, the
package as Gradescope unpacks it (``pyproject.toml``, ``theory/``, ``robot/``,
``paper_figures/`` with the registry the lessons read, ``notebooks/``). ``AUTOGRADER`` in
the environment moves the root (default ``/autograder``), so that the kit can be run in a
folder laid out as Gradescope lays it out (``tests/test_grading.py`` does).
"""
from __future__ import annotations

import argparse
import shutil
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
#: what the kit's source holds, relative to the repository
SOURCE = ("pyproject.toml", "README.md", "theory", "robot", "paper_figures", "notebooks")
#: left out of the source: caches, and the gallery's pictures (the lessons read only its
#: claims.json)
IGNORE = shutil.ignore_patterns("__pycache__", "*.pyc", "*.png", "*.gif", "*.pdf", "*.html",
                                "*.egg-info", ".ipynb_checkpoints")

SETUP = """#!/usr/bin/env bash
# Gradescope runs this once, when it builds the autograder's image
set -euo pipefail
AUTOGRADER="${AUTOGRADER:-/autograder}"
cd "$AUTOGRADER/source"
python3 -m pip install --upgrade pip
python3 -m pip install -e ".[notebooks]"
"""

RUN = """#!/usr/bin/env bash
# Gradescope runs this for each submission: the student's notebooks are in submission/,
# the grade goes to results/results.json
set -euo pipefail
AUTOGRADER="${AUTOGRADER:-/autograder}"
mkdir -p "$AUTOGRADER/results"
cd "$AUTOGRADER/source"
python3 notebooks/grade.py "$AUTOGRADER/submission" \\
    --gradescope "$AUTOGRADER/results/results.json" --jobs 1
"""


def build(out: Path) -> Path:
    """Write the kit to ``out`` (a new or empty folder) and ``out``.zip beside it.

    Parameters
    ----------
    out : pathlib.Path
        The kit's folder.

    Returns
    -------
    pathlib.Path
        The zip file, with ``setup.sh``, ``run_autograder`` and ``source/`` at its top
        level, as Gradescope expects.
    """
    out = Path(out)
    if out.exists() and any(out.iterdir()):
        raise FileExistsError(f"out: {out} exists and is not empty")
    (out / "source").mkdir(parents=True)
    for name in SOURCE:
        src = ROOT / name
        if src.is_dir():
            shutil.copytree(src, out / "source" / name, ignore=IGNORE)
        else:
            shutil.copy2(src, out / "source" / name)
    for name, text in (("setup.sh", SETUP), ("run_autograder", RUN)):
        path = out / name
        path.write_text(text, encoding="utf-8")
        path.chmod(0o755)
    return Path(shutil.make_archive(str(out), "zip", root_dir=out))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python notebooks/gradescope_kit.py",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="the kit's folder")
    args = parser.parse_args(argv)
    try:
        archive = build(args.out)
    except FileExistsError as exc:
        parser.error(str(exc))
    print(f"wrote {args.out}/ and {archive}: upload the zip as the autograder")
    return 0


if __name__ == "__main__":
    sys.exit(main())
