"""The course notebooks: one source, a student and a teacher version, each run top to bottom.

The teacher version must pass every exercise check; the student version must run with every
answer still the placeholder (so no exercise leans on another's solution) and show no
solution. Every number in the prose is asserted by a ``claim(...)`` in the same notebook,
each notebook has objectives and a 90-minute route, and notebook 05's fast mode still shows
each kind of outcome a sweep can have (diverged, singular, never grasped) as such.
"""
import ast
import re
from pathlib import Path

import importlib.util

import numpy as np
import pytest

# the notebooks' extra, looked up without importing it (nbformat's schema validator alone
# takes seconds to import, and only the worker that runs these tests needs it)
if importlib.util.find_spec("nbclient") is None:
    pytest.skip("nbclient is not installed (the notebooks extra)", allow_module_level=True)

from notebooks import build, checks  # noqa: E402

FOLDER = Path(__file__).parent.parent / "notebooks"

NOTEBOOKS = build.notebooks(FOLDER)
IDS = [p.stem[:2] for p in NOTEBOOKS]


def _read(path):
    import nbformat
    return nbformat.read(path, as_version=4)


def _tags(cell):
    return cell.metadata.get("tags", [])


def test_there_are_six_lessons():
    assert IDS == ["01", "02", "03", "04", "05", "06"]


# --- structure of the source ----------------------------------------------------------------

@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_stored_without_outputs(path):
    import nbformat
    nb = _read(path)
    nbformat.validate(nb)
    code = [c for c in nb.cells if c.cell_type == "code"]
    assert all(c.outputs == [] and c.execution_count is None for c in code), \
        "strip the outputs before committing (see README, Notebooks)"


CHECK_CALL = re.compile(r'^check\("(\d\d\.\d)", answer\b', re.M)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_every_exercise_is_prompt_student_solution_check(path):
    """### Exercise → `answer = None` (student) → #### Solution (md) + code (solution) → check."""
    cells = _read(path).cells
    starts = [i for i, c in enumerate(cells) if c.cell_type == "markdown"
              and c.source.startswith("### Exercise")]
    assert 2 <= len(starts) <= 4
    used = []
    for k, i in enumerate(starts, start=1):
        prompt, student, sol_md, sol, chk = cells[i:i + 5]
        assert prompt.source.startswith(f"### Exercise {k}")
        assert student.cell_type == "code" and _tags(student) == ["student"]
        assert re.fullmatch(r"answer = None  # .+", student.source.strip()), student.source
        assert sol_md.cell_type == "markdown" and _tags(sol_md) == ["solution"]
        assert sol_md.source.startswith(f"#### Solution to exercise {k}")
        assert sol.cell_type == "code" and _tags(sol) == ["solution"]
        assert re.search(r"^answer = ", sol.source, re.M), "the solution sets `answer`"
        assert chk.cell_type == "code" and not _tags(chk)
        ids = CHECK_CALL.findall(chk.source)
        assert ids == [f"{path.stem[:2]}.{k}"], chk.source
        used += ids
    tagged = [c for c in cells if {"student", "solution"} & set(_tags(c))]
    assert len(tagged) == 3 * len(starts), "student/solution tags only on exercise cells"
    assert sorted(used) == sorted(e for e in checks.EXERCISES if e[:2] == path.stem[:2])


def _defined(tree):
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, ast.Store):
            names.add(node.id)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
        elif isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, ast.arg):
            names.add(node.arg)
    return names


def _used(tree):
    return {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_cell_leans_on_another_exercises_solution(path):
    """A name a cell reads must be defined outside the solutions (or in the cell itself):
    otherwise removing one solution would break a later cell, as an import made only in an
    earlier solution once did."""
    cells = [c for c in _read(path).cells if c.cell_type == "code"]
    common, only_in_solutions = set(dir(__builtins__)) | {"display"}, set()
    for c in cells:
        tree = ast.parse(c.source)
        own = _defined(tree)
        leaning = (_used(tree) - own - common) & only_in_solutions
        assert not leaning, f"uses {sorted(leaning)} from another solution:\n{c.source}"
        if {"solution", "teacher"} & set(_tags(c)):     # not in the student's version
            only_in_solutions |= own - common
        else:
            common |= own
            only_in_solutions -= own


# --- the two versions -----------------------------------------------------------------------

def test_versions_drop_the_right_cells():
    nb = _read(NOTEBOOKS[0])
    student, teacher = build.version_of(nb, "student"), build.version_of(nb, "teacher")
    assert not any("solution" in _tags(c) for c in student.cells)
    assert not any("student" in _tags(c) for c in teacher.cells)
    assert len(student.cells) + len(teacher.cells) == 2 * len(nb.cells) - sum(
        1 for c in nb.cells if {"student", "solution"} & set(_tags(c)))
    with pytest.raises(ValueError, match="version must be one of"):
        build.version_of(nb, "answers")


def test_build_command_writes_both_versions_with_the_checks(tmp_path):
    assert build.main(["--out", str(tmp_path)]) == 0
    for version in build.VERSIONS:
        folder = tmp_path / version
        assert (folder / "checks.py").read_text() == (FOLDER / "checks.py").read_text()
        assert sorted(p.name for p in folder.glob("*.ipynb")) == [p.name for p in NOTEBOOKS]
        for p in folder.glob("*.ipynb"):
            assert _read(p).metadata["course_version"] == version


@pytest.mark.slow
def test_a_built_version_runs_from_its_own_folder(tmp_path, monkeypatch):
    """The build's folder is self-contained: its copy of checks.py imports, and the claims
    against the registry find it through the package (not next to the notebooks)."""
    monkeypatch.setenv("ZH_NOTEBOOK_FAST", "1")
    build.build(tmp_path, versions=("teacher",))
    folder = tmp_path / "teacher"
    nb = build.execute(_read(folder / NOTEBOOKS[1].name), folder)   # 02 claims the registry
    text = _text(nb)
    assert "registry: critical_period" in text and "PASS · Exercise 02.1" in text


def test_figures_show_whatever_backend_the_shell_exports(tmp_path, monkeypatch):
    """With MPLBACKEND=Agg exported the kernel still plots inline; the build's check finds
    a plotting cell whose figure went nowhere (here: a kernel forced to Agg)."""
    import nbformat
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import matplotlib.pyplot as plt\nfig, ax = plt.subplots()\nax.plot([0, 1])")])
    monkeypatch.setenv("MPLBACKEND", "Agg")
    done = build.execute(nb, tmp_path)
    assert build.cells_without_figures(done) == []
    assert any("image/png" in o.get("data", {}) for o in done.cells[0].outputs)
    forced = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(
        "import matplotlib\nmatplotlib.use('Agg')\nimport matplotlib.pyplot as plt\n"
        "fig, ax = plt.subplots()\nax.plot([0, 1])")])
    with pytest.raises(RuntimeError, match=r"plotting cells \[0\] produced no figure"):
        build.execute(forced, tmp_path)


def _solution_lines():
    """Every distinctive line of the solution cells, i.e. one that no other cell has (plot
    boilerplate is shared): the student version must not hold any."""
    solution, other = set(), set()
    for path in NOTEBOOKS:
        for c in _read(path).cells:
            if c.cell_type == "code":
                lines = {ln.strip() for ln in c.source.splitlines()
                         if len(ln.strip()) > 25 and not ln.strip().startswith("#")}
                (solution if "solution" in _tags(c) else other).update(lines)
    return solution - other


def _text(nb):
    out = []
    for c in nb.cells:
        for o in c.get("outputs", []):
            out.append(o.get("text", "") or o.get("data", {}).get("text/plain", ""))
    return "\n".join(out)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_no_cell_writes_a_warning_or_an_error(path, executed):
    """Nothing on stderr in either version (the site shows stderr: a warning is a fault)."""
    for version in ("teacher", "student"):
        for i, cell in enumerate(executed(path, version).cells):
            for out in cell.get("outputs", []):
                assert out.get("name") != "stderr", (version, i, out.get("text", "")[:300])


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_teacher_version_runs_and_passes_every_check(path, executed):
    text = _text(executed(path, "teacher"))
    for ex in (e for e in checks.EXERCISES if e[:2] == path.stem[:2]):
        assert f"PASS · Exercise {ex}:" in text, f"exercise {ex} did not pass:\n{text[-3000:]}"
    assert "TRY AGAIN" not in text and "NO ANSWER" not in text


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_student_version_runs_with_placeholders_and_leaks_no_solution(path, executed):
    nb = executed(path, "student")
    text = _text(nb)
    for ex in (e for e in checks.EXERCISES if e[:2] == path.stem[:2]):
        assert f"NO ANSWER · Exercise {ex}:" in text
    assert "PASS · Exercise" not in text
    source = "\n".join(c.source for c in nb.cells)
    distinctive = _solution_lines()
    assert len(distinctive) > 20
    leaked = [ln for ln in distinctive if ln in source]
    assert not leaked, f"solution code in the student version: {leaked[:3]}"
    assert "Solution to exercise" not in source


def test_fast_mode_still_shows_every_kind_of_outcome(executed):
    """Notebook 05 in fast mode keeps a diverged, a singular and a never-grasped run, and
    shows them as outcomes in its tables (not as accuracy numbers)."""
    text = _text(executed(NOTEBOOKS[4], "teacher"))
    row = re.compile(r"^\s*(\S+)\s+(diverged at [\d.]+ s|singular at [\d.]+ s|never grasped)"
                     r"\s+(\S+)\s+(\S+)\s+(\S+)\s*$", re.M)
    found = {m.group(2).split(" at")[0]: m.groups() for m in row.finditer(text)}
    assert set(found) == {"diverged", "singular", "never grasped"}
    for kind in ("diverged", "singular"):
        assert found[kind][2:] == ("—", "—", "—"), found[kind]     # no accuracy numbers


# --- prose held to the outputs --------------------------------------------------------------

#: inputs the prose may state without a claim: the paper's parameters and the exercises' data
INPUTS = {"0.05", "0.0018", "0.1", "2.5", "0.6", "1.5", "0.5", "0.8", "0.01", "0.08", "0.005",
          "0.0002", "0.0005", "0.001", "0.02", "0.075", "1.0", "3.0", "3.5", "0.3", "1e-12",
          "9.81",
          "0.99", "0.98", "0.97", "0.95"}     # the torque-limit fractions of exercise 06.3
STRUCTURAL = re.compile(
    r"\((\d\.\d+[a-z]?)(, \d\.\d+)?\)|(Theorems?|Figs?\.|Figures?|Sections?|erratum|errata|"
    r"notebooks?|Exercises?|exercise|[Ss]weeps?|question)(?:[\d.,– ]|\band\b)+"
    r"|\d+-(minute|joint|DOF)|\(\d+, \d+(, \d+)*\)|(?<![\d.])\d{4}(?![\d.])|\|\s*\d+\s*\|")
NUMBER = re.compile(r"(?<![\w.^_])\d+(?:\.\d+)?(?:e-?\d+)?(?![\w])")
CLAIM = re.compile(r'claim\(\s*f?"([^"]*)"', re.S)


def _prose(md):
    md = re.sub(r"\$\$.*?\$\$", " ", md, flags=re.S)            # display maths: equations
    md = re.sub(r"`[^`]*`", " ", md)
    md = re.sub(r"[_^]\{[^}]*\}|[_^]\w", " ", md)               # sub- and superscripts
    md = re.sub(r"\\[a-zA-Z]+(\{[^}]*\})*", " ", md)            # TeX commands (\tfrac12 …)
    return STRUCTURAL.sub(" ", md)


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_every_number_in_the_prose_is_claimed(path):
    cells = _read(path).cells
    claimed = set(INPUTS) | {str(i) for i in range(13)}      # small counts
    for c in cells:
        if c.cell_type == "code":
            for statement in CLAIM.findall(c.source):
                claimed |= set(NUMBER.findall(statement))
    unclaimed = {}
    for c in cells:
        if c.cell_type == "markdown" and "solution" not in _tags(c):
            for n in NUMBER.findall(_prose(c.source)):
                if n not in claimed:
                    unclaimed.setdefault(n, c.source[:60])
    assert not unclaimed, f"numbers in the prose of {path.name} that no claim() asserts: " \
                          f"{unclaimed}"


def test_the_prose_test_sees_a_number_nobody_claimed():
    """The rule bites: a changed number in the prose is caught."""
    assert "0.0814" in NUMBER.findall(_prose("the lag is 0.0814 m at $T = 0.05$ s"))
    assert NUMBER.findall(_prose("Theorem 3.1, (4.4), Fig. 2 and notebook 4")) == []


# --- the lab path ---------------------------------------------------------------------------

@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_objectives_route_and_take_away(path):
    cells = _read(path).cells
    head = "\n".join(c.source for c in cells[:1])
    assert "### Learning objectives" in head
    assert len(re.findall(r"^- \[ \] ", head, re.M)) >= 3
    route = re.search(r"### Route for a 90-minute lab\n\n\| part \| cells \| minutes \|\n"
                      r"\|---\|---\|---\|\n((?:\|.*\|\n?)+)", head)
    assert route, "a route table: part | cells | minutes"
    rows = [r.split("|")[1:-1] for r in route.group(1).strip().splitlines()]
    assert sum(int(r[2]) for r in rows) == 90
    # the sections after the route, in order (the teacher's solution headings aside)
    headings = [m.group(1).strip() for c in cells if c.cell_type == "markdown"
                for m in re.finditer(r"^#+ (.+)$", c.source, re.M)
                if not m.group(1).startswith("Solution")]
    headings = headings[headings.index("Route for a 90-minute lab") + 1:]

    def section(name):
        hits = [i for i, h in enumerate(headings) if h.startswith(name)]
        assert len(hits) == 1, f"{name!r} names {len(hits)} sections, not one"
        return hits[0]
    # every section lies in a row: the rows run from the first section to the end, each
    # starting where the one before it stops
    spans = [re.fullmatch(r' *from "([^"]+)" to (?:"([^"]+)"|(the end)) *', where)
             for _, where, _ in rows]
    assert all(spans), f"each row reads 'from \"A\" to \"B\"' or '… to the end': {rows}"
    starts = [section(m.group(1)) for m in spans]
    assert starts[0] == 0 and starts == sorted(set(starts)), (starts, headings)
    for m, following in zip(spans, spans[1:]):
        assert m.group(2) == following.group(1), (m.group(0), following.group(0))
    assert spans[-1].group(3) == "the end"
    last = cells[-1]
    assert last.cell_type == "markdown" and last.source.startswith("**Take-away.**")


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_the_fast_flag_is_used_where_it_is_defined(path):
    """A notebook that reads ZH_NOTEBOOK_FAST must shorten something with it."""
    source = "\n".join(c.source for c in _read(path).cells if c.cell_type == "code")
    if "ZH_NOTEBOOK_FAST" in source:
        assert len(re.findall(r"\bFAST\b", source)) >= 2, "FAST is defined but never used"


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_each_notebook_starts_with_an_install_cell(path):
    """The first code cell says how to install and stops with that message when the package
    is missing; both versions keep it."""
    nb = _read(path)
    first = next(c for c in nb.cells if c.cell_type == "code")
    assert "install" in _tags(first)
    assert 'pip install -e ".[notebooks]"' in first.source
    for version in build.VERSIONS:
        kept = next(c for c in build.version_of(nb, version).cells if c.cell_type == "code")
        assert kept.source == first.source


def _shown(value):
    """How a reference value would be written in a text, to two, three and four significant
    digits (only forms of five characters or more: "0.5" is everywhere, "0.0029" is not)."""
    vals = np.atleast_1d(np.asarray(value, dtype=float)).ravel()
    out = set()
    for v in vals:
        if not np.isfinite(v):
            continue
        for d in (2, 3, 4):
            s = f"{v:.{d}g}"
            if len(s.lstrip("-")) >= 5 and "e" not in s:
                out.add(s.lstrip("-"))
    return out


@pytest.mark.slow
def test_no_reference_value_is_in_the_student_version():
    """Each exercise's reference value (computed by its check with the exercise's own
    inputs), to two, three and four digits, appears nowhere in the student version of any
    lesson, in its prose or its code."""
    import nbformat
    student = "\n".join(c.source for p in NOTEBOOKS for c in build.version_of(
        nbformat.read(p, as_version=4), "student").cells)
    found = {}
    for ex_id, ex in checks.EXERCISES.items():
        try:
            value = ex.expected(**ex.reference())
        except TypeError:
            continue                    # a law or a design: no single value to look for
        hits = sorted(s for s in _shown(value) if s in student)
        if hits:
            found[ex_id] = hits
    assert not found, f"reference values in the student version: {found}"


def test_lesson_01_names_the_symbols_as_they_print():
    """The prose says how the jet symbols print; they print so."""
    from theory.examples import pendulum
    s = pendulum().system
    text = "".join(c.source for c in _read(NOTEBOOKS[0]).cells if c.cell_type == "markdown")
    for sym in (s.x[1][0], s.y_star[1][0]):
        assert f"`{sym}`" in text, sym


@pytest.mark.parametrize("path", NOTEBOOKS, ids=IDS)
def test_the_student_version_points_to_no_teacher_file(path):
    """Nothing in a student's notebook sends them to the solutions: not the teacher's
    folder, nor the repository's notebooks/ as "the teacher's source"."""
    text = "\n".join(c.source for c in build.version_of(_read(path), "student").cells)
    for pointer in ("course/teacher", "teacher's source", "solutions included"):
        assert pointer not in text, pointer
