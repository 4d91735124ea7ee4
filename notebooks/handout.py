"""Write what a student gets, and nothing of the answers.

    python notebooks/handout.py --out handout          # the folder handout/
    python notebooks/handout.py --out handout --zip    # and handout.zip beside it

The folder holds the six lessons as the student version (no solution, no teacher's note),
``checks.py`` as the course has it (the forms it reads, its messages, and the verifiers of
the two exercises whose answer is the student's own law or design), ``answer_key.json``
(each other exercise's decision sealed by :meth:`checks.NumberSpec.sealed`: digests of the
tolerance cells of the right and the named wrong answers, the messages encrypted),
``registry.json`` (the registry's claims that the lessons read, and only those) and a
README. The teacher's ``exercises.py``, which computes the right answers, is not in it.
The student's version of ``python notebooks/build.py`` and of the site is this folder.

The sealing keeps the answers out of the text, not out of reach: a student who runs the
check on every cell of the number line finds the right one, as one who tries answers
until one passes does. The grade comes from ``notebooks/grade.py`` on the teacher's side.
"""
from __future__ import annotations

import argparse
import json
import re
import secrets
import shutil
import sys
from pathlib import Path

from notebooks import build

HERE = Path(__file__).resolve().parent

README = """# The course: the student's hand-out

Six lessons on Zhang & Huang (1985), "A Feedback Tracking System for Robot". Each runs
from this folder, after the package is installed (`pip install -e ".[notebooks]"` in the
project's folder, or the wheel your teacher gives you with `[notebooks]`):

    jupyter lab .

An exercise is a prompt, a cell where you set `answer`, and a check that says PASS,
TRY AGAIN with a hint, or NO ANSWER. The check here is for you: it tells you where you
stand, as often as you like. Your grade comes from your teacher, who runs your notebook.
"""


def answer_key(salt: str | None = None) -> dict:
    """The sealed decisions of every exercise that is not a verifier, graded with the
    exercise's own inputs: ``{"exercises": {id: {title, context, placeholder, points,
    sealed}}}``.

    Parameters
    ----------
    salt : str, optional
        The digests' salt (random by default).

    Returns
    -------
    dict
    """
    from notebooks import checks
    salt = salt or secrets.token_hex(16)
    out = {}
    for id, ex in checks.EXERCISES.items():
        if id in VERIFIERS:
            continue                            # checks.py grades it as it is
        try:
            ex.grade(checks.Probe(), **ex.reference_inputs())
        except checks.Probed as probed:
            spec = probed.spec
        else:
            raise ValueError(f"exercise {id} does not grade by a NumberSpec: it "
                             f"cannot be sealed")
        out[id] = {"title": ex.title, "context": list(ex.context),
                   "placeholder": ex.placeholder, "points": ex.points,
                   "sealed": spec.sealed(salt)}
    return {"exercises": out}


#: the exercises whose answer is the student's own law or design: checks.py verifies them
VERIFIERS = ("01.2", "05.3")

#: a claim id in a lesson's code: claim_id="…", claim_id=f"…{…}…" or registry("…")
_CLAIM_ID = re.compile(r"""(?:claim_id\s*=\s*|registry\(\s*)(f?)(["'])(.+?)\2""")


def claim_ids(cells) -> set[str]:
    """The registry's claims that code ``cells`` read (an f-string's fields match any id
    part without an underscore).

    Parameters
    ----------
    cells : iterable of nbformat cells

    Returns
    -------
    set of str
    """
    from paper_figures.readme import GALLERY_JSON
    from paper_figures.claims.registry import from_json
    known = list(from_json(GALLERY_JSON))
    out = set()
    for cell in cells:
        if cell.cell_type != "code":
            continue
        for is_f, _, text in _CLAIM_ID.findall(cell.source):
            if not is_f:
                if text not in known:
                    raise KeyError(f"a lesson reads claim {text!r}, which the registry has not")
                out.add(text)
                continue
            parts = re.split(r"\{[^}]*\}", text)
            pattern = re.compile("[A-Za-z0-9.]+".join(map(re.escape, parts)) + "$")
            hits = {k for k in known if pattern.match(k)}
            if not hits:
                raise KeyError(f"a lesson reads claims {text!r}; none is in the registry")
            out |= hits
    return out


def registry_subset(ids) -> dict:
    """claims.json's entries for ``ids``, in its format
    (:func:`paper_figures.claims.registry.from_json` reads it)."""
    from paper_figures.readme import GALLERY_JSON
    raw = json.loads(GALLERY_JSON.read_text(encoding="utf-8"))
    return {k: v for k, v in raw.items() if k in ids}


def support_files(folder: Path, version: str) -> list[Path]:
    """Write next to a version's lessons the files they import or read: for the teacher,
    ``checks.py`` and ``exercises.py``; for the student, ``checks.py``,
    ``answer_key.json``, ``registry.json`` and a README (and no ``exercises.py``).

    Parameters
    ----------
    folder : path
    version : {"teacher", "student"}

    Returns
    -------
    list of Path
    """
    import nbformat
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    shutil.copy2(HERE / "checks.py", folder / "checks.py")
    if version == "teacher":
        shutil.copy2(HERE / "exercises.py", folder / "exercises.py")
        return [folder / "checks.py", folder / "exercises.py"]
    if version != "student":
        raise ValueError(f"version must be one of {build.VERSIONS}, got {version!r}")
    (folder / "exercises.py").unlink(missing_ok=True)
    cells = [c for p in build.notebooks()
             for c in build.version_of(nbformat.read(p, as_version=4), "student").cells]
    (folder / "answer_key.json").write_text(json.dumps(answer_key(), ensure_ascii=False),
                                            encoding="utf-8")
    (folder / "registry.json").write_text(
        json.dumps(registry_subset(claim_ids(cells)), indent=1, ensure_ascii=False) + "\n",
        encoding="utf-8")
    (folder / "README.md").write_text(README, encoding="utf-8")
    return [folder / n for n in ("checks.py", "answer_key.json", "registry.json", "README.md")]


def write(out: Path, archive: bool = False) -> list[Path]:
    """Write the hand-out into the folder ``out`` (emptied first), and ``out``.zip beside
    it with ``archive``; returns the files written.

    Parameters
    ----------
    out : path
    archive : bool

    Returns
    -------
    list of Path
    """
    import nbformat
    out = Path(out)
    if out.resolve() in (HERE, HERE.parent) or HERE.is_relative_to(out.resolve()):
        raise ValueError(f"out must be a folder of its own, not {out}")
    if out.exists():
        shutil.rmtree(out)
    out.mkdir(parents=True)
    for path in build.notebooks():
        nbformat.write(build.version_of(nbformat.read(path, as_version=4), "student"),
                       out / path.name)
    support_files(out, "student")
    written = sorted(out.iterdir())
    if archive:
        written.append(Path(shutil.make_archive(str(out), "zip", out.parent, out.name)))
    return written


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python notebooks/handout.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--out", type=Path, required=True, help="the hand-out's folder")
    parser.add_argument("--zip", action="store_true", help="also write <out>.zip")
    args = parser.parse_args(argv)
    for path in write(args.out, args.zip):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
