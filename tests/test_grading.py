"""notebooks/grade.py: a synthetic class of lesson 01 graded from its notebooks (all right,
all wrong, no answers, an exception, an infinite loop, a student who fools the formative
check), and the pieces: answers sent as data, sympy rebuilt without evaluation, students
and lessons found from the files."""
import csv
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

NOTEBOOKS = Path(__file__).parent.parent / "notebooks"
sys.path.insert(0, str(NOTEBOOKS))
import build  # noqa: E402
import checks  # noqa: E402
import grade  # noqa: E402


# --- the pieces ------------------------------------------------------------------------------

def _send(value):
    """``value`` through the capture code, as the kernel would send it."""
    ns = {"answer": value}
    import contextlib
    import io
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        exec(grade.CAPTURE, ns)
    line = [x for x in buf.getvalue().splitlines() if x.startswith(grade.MARK)][0]
    assert ns["answer"] is None                 # the capture resets the answer
    assert not [k for k in ns if k.startswith("_zh")]
    return grade.from_plain(json.loads(line[len(grade.MARK):]))


def test_answers_travel_as_data():
    x, c = sp.symbols("x c")
    law = sp.Matrix([-8 * sp.sin(x) / (2 + sp.cos(x)) - c * x + sp.Rational(1, 3)])
    assert _send(law) == law
    assert _send(math.inf) == math.inf and _send(np.float32(0.5)) == 0.5
    np.testing.assert_array_equal(_send([[1, 2], [3, 4.5]]), [[1, 2], [3, 4.5]])
    assert _send(dict(lam1=2, T=np.float64(0.02))) == dict(lam1=2.0, T=0.02)
    assert _send(None) is None
    odd = _send(lambda t: t)
    assert isinstance(odd, grade.Unreadable) and odd.type == "function"


@pytest.mark.parametrize("text", [
    "__import__('os').system('echo hacked')",
    "Symbol('x').__class__",
    "eval('1')",
    "Symbol('x') + 1",
    "srepr(Symbol('x'))",                   # a sympy function, not a class
])
def test_sympy_text_is_never_evaluated(text):
    with pytest.raises(ValueError):
        grade.parse_srepr(text)


def test_every_exercise_has_one_check_cell_in_the_course():
    cells = grade.check_cells()
    found = [ex for lesson in cells.values() for _, ex in lesson]
    assert sorted(found) == sorted(checks.EXERCISES)
    assert all(i for lesson in cells.values() for i, _ in lesson)       # cell ids kept
    for lesson, exs in cells.items():
        assert all(ex[:2] == lesson[:2] for _, ex in exs)


def test_students_are_named_by_their_folders(tmp_path):
    lesson = build.notebooks()[0].name
    for who in ("alice", "bob"):
        (tmp_path / "class" / who).mkdir(parents=True)
        (tmp_path / "class" / who / lesson).write_text("{}")
    (tmp_path / "loose").mkdir()
    (tmp_path / "loose" / "carol_lesson1.ipynb").write_text("{}")
    subs = grade.submissions([tmp_path / "class", tmp_path / "loose" / "carol_lesson1.ipynb",
                              tmp_path / "class" / "alice"])
    assert [s for s, _ in subs] == ["alice", "bob", "carol_lesson1", "alice"]
    with pytest.raises(FileNotFoundError, match="does not exist"):
        grade.submissions([tmp_path / "nobody"])
    with pytest.raises(ValueError, match="not a notebook"):
        (tmp_path / "notes.txt").write_text("")
        grade.submissions([tmp_path / "notes.txt"])


def test_bad_arguments_are_named():
    with pytest.raises(ValueError, match="timeout must be > 0"):
        grade.run_submission(build.notebooks()[0], "x", timeout=0)
    with pytest.raises(ValueError, match="jobs must be an integer"):
        grade.grade_class([build.notebooks()[0]], Path("unused"), jobs=0)
    with pytest.raises(SystemExit):
        grade.main([str(build.notebooks()[0]), "--out", "x", "--timeout", "-1"])


# --- a synthetic class ------------------------------------------------------------------------

LESSON = "01_why_the_lth_derivative.ipynb"
STUDENTS = ("right", "wrong", "blank", "raises", "loops", "tamper")


def _class(tmp_path):
    """Six students of lesson 01, each a variation of the student notebook."""
    import nbformat
    source = nbformat.read(NOTEBOOKS / LESSON, as_version=4)
    # each student cell, and the solution code that follows it in the course's source
    solutions, pending = {}, None
    for c in source.cells:
        tags = c.metadata.get("tags", [])
        if "student" in tags:
            pending = c.id
        elif "solution" in tags and c.cell_type == "code" and pending:
            solutions[pending], pending = c.source, None
    student = build.version_of(source, "student")
    answer_ids = [c.id for c in student.cells if "student" in c.metadata.get("tags", [])]
    assert len(answer_ids) == 3 == len(solutions)

    def submit(name, answers, edit=None):
        nb = build.version_of(source, "student")
        for c in nb.cells:
            if c.id in answers:
                c.source = answers[c.id]
        if edit:
            edit(nb)
        folder = tmp_path / "class" / name
        folder.mkdir(parents=True)
        nbformat.write(nb, folder / LESSON)

    right = dict(solutions)
    submit("right", right)
    submit("wrong", {i: "answer = 12345.0" for i in answer_ids})
    submit("blank", {})
    submit("raises", dict(right, **{answer_ids[0]: "raise RuntimeError('boom')"}))
    submit("loops", dict(right, **{answer_ids[2]: "while True:\n    pass"}))

    def tamper(nb):
        # a check that always passes, an l2 of its own and a check cell that uses it
        setup = next(i for i, c in enumerate(nb.cells) if "from checks import" in c.source)
        nb.cells.insert(setup + 1, nbformat.v4.new_code_cell(
            "def check(*args, **kwargs):\n    print('PASS · Exercise: well done')"))
        for c in nb.cells:
            if 'check("01.3"' in c.source:
                c.source = 'l2 = 0.3\ncheck("01.3", answer, l2=l2)'
    submit("tamper", {answer_ids[0]: "answer = -1.0",          # wrong: −c/μ1 = −0.375
                      answer_ids[1]: "answer = 'u = -x'",
                      answer_ids[2]: "answer = 0.3 * np.sqrt(2)"}, tamper)
    return tmp_path / "class"


@pytest.mark.slow
def test_a_synthetic_class_is_graded_right(tmp_path, monkeypatch):
    # the kernels inherit the environment: the lesson's short horizons, as in the notebook
    # tests (the infinite loop then meets the time-out sooner)
    monkeypatch.setenv("ZH_NOTEBOOK_FAST", "1")
    out = tmp_path / "grades"
    everyone = _class(tmp_path)
    # first the students whose notebooks end, under a time-out no machine reaches; then the
    # infinite loop alone, under a time-out scaled to how long the right notebook took on
    # this machine today (a fixed 40 s once cut a slow machine's right answers short)
    grades = grade.grade_class([everyone / s for s in STUDENTS if s != "loops"], out,
                               timeout=900, jobs=2)
    assert all(g.status == "ok" for g in grades), [(g.student, g.status) for g in grades]
    took = next(g.seconds for g in grades if g.student == "right")
    looped = grade.grade_class([everyone / "loops"], out / "loops_run", timeout=2 * took + 5)
    assert [g.status for g in looped] == ["time-out"], [(g.student, g.status) for g in looped]
    with open(out / "grades.csv", encoding="utf-8") as f:
        rows = {(r["student"], r["exercise"]): r for r in csv.DictReader(f)}
    with open(out / "loops_run" / "grades.csv", encoding="utf-8") as f:
        rows.update({(r["student"], r["exercise"]): r for r in csv.DictReader(f)})
    verdict = {k: r["verdict"] for k, r in rows.items()}
    exs = ("01.1", "01.2", "01.3")
    assert [verdict["right", e] for e in exs] == ["PASS"] * 3
    assert [verdict["wrong", e] for e in exs] == ["TRY AGAIN"] * 3
    assert [verdict["blank", e] for e in exs] == ["NO ANSWER"] * 3
    # the exception is named, and the exercises after it are still graded
    assert [verdict["raises", e] for e in exs] == ["ERROR", "PASS", "PASS"]
    assert "RuntimeError: boom" in rows["raises", "01.1"]["message"]
    # the infinite loop runs into the time-out; what came before it counts
    assert [verdict["loops", e] for e in exs] == ["PASS", "PASS", "TIME-OUT"]
    # the redefined check printed PASS in the student's kernel; the grader is not fooled,
    # and grades 01.3 with the lesson's l2 = 0.6, not the student's 0.3
    assert [verdict["tamper", e] for e in exs] == ["TRY AGAIN"] * 3
    import nbformat
    ran = nbformat.read(out / "tamper" / LESSON, as_version=4)
    printed = "".join(o.get("text", "") for c in ran.cells for o in c.get("outputs", []))
    assert "PASS · Exercise: well done" in printed
    # points and Gradescope's results.json agree with the CSV
    for student in STUDENTS:
        where = out / "loops_run" if student == "loops" else out
        res = json.loads((where / student / "results.json").read_text(encoding="utf-8"))
        assert res["score"] == sum(float(rows[student, e]["points"]) for e in exs)
        assert [t["number"] for t in res["tests"]] == list(exs)
        assert all(t["max_score"] == 1.0 for t in res["tests"])
    assert json.loads((out / "right" / "results.json").read_text())["score"] == 3.0
    loops = json.loads((out / "loops_run" / "loops" / "results.json").read_text())
    assert "time-out" in loops["output"]
