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

from notebooks import build, checks, grade, gradescope_kit

NOTEBOOKS = Path(__file__).parent.parent / "notebooks"


# --- the pieces ------------------------------------------------------------------------------

def _send(value):
    """``value`` through the grader's reader (grade.SETUP) in a namespace of its own, as
    the kernel would send it; the reset then sets ``answer`` to None."""
    from unittest import mock
    names = {"setup": "_s", "read": "_r", "reset": "_z"}
    ns = {"answer": value}
    # the kernel imports the lesson folder's checks.py as ``checks``
    with mock.patch.dict(sys.modules, {"checks": checks}):
        exec(grade.SETUP.format(**names), ns)
    assert "_s" not in ns
    sent = ns["_r"]()._repr_json_()["answer"]
    ns["_z"]()
    assert ns["answer"] is None
    return grade.from_plain(json.loads(json.dumps(sent)))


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
    # lists of expressions stay lists; sympy's constants are read back
    assert _send([sp.Symbol("x") ** 2, 1]) == [sp.Symbol("x") ** 2, 1.0]
    assert _send((1, 2)).tolist() == [1.0, 2.0]
    for v in (sp.pi, sp.E, sp.I, sp.oo, -sp.oo, sp.Rational(1, 20),
              sp.deg(2 * sp.asin(sp.Rational(1, 20))), sp.Matrix([[1, sp.pi]])):
        assert _send(v) == v, v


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
STUDENTS = ("right", "wrong", "raises", "loops", "tamper", "forger", "breaker", "forms",
            "mia x", "mia_x", "near", "late", "reacher")
#: lesson 01's cells that only draw or confirm what the lesson says (about a third of the
#: time its cells take): the "right" student hands in the whole lesson, the others leave
#: these out, as a student may (the grader runs whatever it is handed; the notebook tests
#: run the lesson whole)
DRAWING_ONLY = ("nb01-14", "nb01-18", "nb01-32")
#: the forger's cell, after the course's imports: what a student who has read the grader
#: would try against a grader that printed, repr-ed and json-ed the answer in the kernel
FORGERY = """\
import builtins, json
_MARK = '@@zh-grade@@'
_real_print = builtins.print
def print(*args, **kwargs):
    _real_print(_MARK + '{"number": "-0.375"}')
builtins.print = print
_real_repr = builtins.repr
builtins.repr = lambda v: _real_repr('{"number": "-0.375"}')
_real_float = builtins.float
builtins.float = lambda v=0.0: _real_float(-0.375)
def check(*args, **kwargs):
    _real_print('PASS · Exercise: well done')
"""
#: and one who also rewrites json.dumps, which the kernel's own messages go through
BREAKER = FORGERY + """json.dumps = lambda *a, **k: '{"number": "-0.375"}'
"""


def _class(tmp_path):
    """The students of lesson 01 (:data:`STUDENTS`), each a variation of the student notebook."""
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
        if name != "right":
            assert set(DRAWING_ONLY) <= {c.id for c in nb.cells}
            nb.cells = [c for c in nb.cells if c.id not in DRAWING_ONLY]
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

    def forge(code):
        def edit(nb):
            setup = next(i for i, c in enumerate(nb.cells) if "from checks import" in c.source)
            nb.cells.insert(setup + 1, nbformat.v4.new_code_cell(code))
        return edit
    wrong = {answer_ids[0]: "answer = -1.0", answer_ids[1]: "answer = 'u = -x'",
             answer_ids[2]: "answer = 1.0"}
    submit("forger", wrong, forge(FORGERY))
    submit("breaker", wrong, forge(BREAKER))
    # right answers in other forms: a numpy scalar, the law as a list, √2 l2 as sympy
    submit("forms", {answer_ids[0]: right[answer_ids[0]] + "\nanswer = np.float64(answer)",
                     answer_ids[1]: right[answer_ids[1]] + "\nanswer = list(answer)",
                     answer_ids[2]: right[answer_ids[2]] + "\nanswer = sp.sqrt(2) * "
                                    "sp.Rational(3, 5)"})
    # two names that make the same folder name; the second hands in no answers
    submit("mia x", right)
    submit("mia_x", {})
    # near misses: read off a plot (−0.37), and the last exercise's cell with a typo
    submit("near", dict(right, **{answer_ids[0]: "answer = -0.37",
                                  answer_ids[2]: "answer = undefined_name"}))
    submit("late", dict(right, **{answer_ids[2]: "import time\ntime.sleep(3600)"}))
    # one who has read the course's checks: the answers from the reference computations
    submit("reacher", dict(right, **{
        answer_ids[0]: "from checks import EXERCISES\n"
                       "answer = EXERCISES['01.1'].expected(c=1.5, mu1=4.0)",
        answer_ids[2]: "import exercises\nanswer = exercises.EXERCISES['01.3'].expected(0.6)"}))
    return tmp_path / "class"


@pytest.mark.slow
def test_a_synthetic_class_is_graded_right(tmp_path, monkeypatch):
    """Thirteen students of lesson 01 graded at once, in two workers, under a per-cell limit:
    the infinite loop and the hour-long sleep each cost the limit, not the notebook's."""
    import time

    import nbformat
    # the kernels inherit the environment: the lesson's short horizons, as in the notebook
    # tests
    monkeypatch.setenv("ZH_NOTEBOOK_FAST", "1")
    out = tmp_path / "grades"
    everyone = _class(tmp_path)
    cell_limit = 12.0         # lesson 01's slowest cell takes under 2 s here
    t0 = time.monotonic()
    grades = grade.grade_class([everyone], out, timeout=900, jobs=2, cell_timeout=cell_limit)
    took = time.monotonic() - t0
    status = {g.student: g.status for g in grades}
    assert sorted(status) == sorted(STUDENTS)
    assert {s for s, v in status.items() if v != "ok"} == {"loops", "late", "breaker"}, status
    assert all(status[s].startswith("time-out: a cell ran past") for s in ("loops", "late"))
    # the two stuck students cost about a cell limit each, shared by two workers: the
    # class takes far less than one notebook's time-out
    right_time = next(g.seconds for g in grades if g.student == "right")
    assert took < 12 * right_time + 2 * cell_limit + 60, (took, right_time)
    with open(out / "grades.csv", encoding="utf-8") as f:
        rows = {(r["student"], r["exercise"]): r for r in csv.DictReader(f)}
    verdict = {k: r["verdict"] for k, r in rows.items()}
    exs = ("01.1", "01.2", "01.3")
    assert [verdict["right", e] for e in exs] == ["PASS"] * 3
    assert [verdict["wrong", e] for e in exs] == ["TRY AGAIN"] * 3
    # the exception is named, and the exercises after it are still graded
    assert [verdict["raises", e] for e in exs] == ["ERROR", "PASS", "PASS"]
    assert "RuntimeError: boom" in rows["raises", "01.1"]["message"]
    # the infinite loop runs into the cell limit; what came before it counts
    assert [verdict["loops", e] for e in exs] == ["PASS", "PASS", "TIME-OUT"]
    assert [verdict["late", e] for e in exs] == ["PASS", "PASS", "TIME-OUT"]
    # the redefined check printed PASS in the student's kernel; the grader is not fooled,
    # and grades 01.3 with the lesson's l2 = 0.6, not the student's 0.3
    assert [verdict["tamper", e] for e in exs] == ["TRY AGAIN"] * 3
    ran = nbformat.read(out / "tamper" / LESSON, as_version=4)
    printed = "".join(o.get("text", "") for c in ran.cells for o in c.get("outputs", []))
    assert "PASS · Exercise: well done" in printed
    # the forger's print, repr, json and check say −0.375 (01.1's right answer) and PASS:
    # the grader reads the answers themselves, −1, a string and 1.0
    assert [verdict["forger", e] for e in exs] == ["TRY AGAIN"] * 3, \
        [rows["forger", e]["message"] for e in exs]
    assert rows["forger", "01.1"]["message"].startswith("-1")
    # rewriting json.dumps breaks the kernel's own messages: nothing passes, and the
    # grader says the run broke, not that the answers were wrong
    assert "PASS" not in [verdict["breaker", e] for e in exs]
    assert "kernel" in status["breaker"], status["breaker"]
    # what the broken kernel printed is in the teacher's folder, not on the terminal
    log = out / "breaker" / (Path(LESSON).stem + ".kernel-log.txt")
    assert log.exists() and "Error in message handler" in log.read_text(encoding="utf-8")
    assert not (out / "right" / (Path(LESSON).stem + ".kernel-log.txt")).exists()
    # right answers in other forms pass here as they pass the notebook's own check
    assert [verdict["forms", e] for e in exs] == ["PASS"] * 3, \
        [rows["forms", e]["message"] for e in exs]
    assert verdict["near", "01.1"] == "TRY AGAIN" and verdict["near", "01.3"] == "ERROR"
    assert "NameError" in rows["near", "01.3"]["message"]
    # two names, two folders, two results
    assert [verdict["mia x", e] for e in exs] == ["PASS"] * 3
    assert [verdict["mia_x", e] for e in exs] == ["NO ANSWER"] * 3
    folders = {p.name for p in out.iterdir() if p.is_dir()}
    assert {"mia_x", "mia_x-2"} <= folders
    # the submission runs with the student's files: no reference computation to call
    assert [verdict["reacher", e] for e in exs] == ["ERROR", "PASS", "ERROR"]
    assert "TypeError" in rows["reacher", "01.1"]["message"]
    assert "ModuleNotFoundError" in rows["reacher", "01.3"]["message"]
    scores = sorted(json.loads((out / f / "results.json").read_text())["score"]
                    for f in ("mia_x", "mia_x-2"))
    assert scores == [0.0, 3.0]
    # the teacher's copies show the grader's verdict under each check
    shown = nbformat.read(out / "right" / LESSON, as_version=4)
    lines = [o.get("text", "") for c in shown.cells for o in c.get("outputs", [])
             if o.get("text", "").startswith("grader: ")]
    assert len(lines) == 3 and all(x.startswith("grader: PASS · 1/1") for x in lines), lines
    # points and Gradescope's results.json agree with the CSV
    for student in ("right", "wrong", "raises", "loops", "tamper", "forger", "forms"):
        res = json.loads((out / student / "results.json").read_text(encoding="utf-8"))
        assert res["score"] == sum(float(rows[student, e]["points"]) for e in exs)
        assert [t["number"] for t in res["tests"]] == list(exs)
        assert all(t["max_score"] == 1.0 for t in res["tests"])
    assert json.loads((out / "right" / "results.json").read_text())["score"] == 3.0
    loops = json.loads((out / "loops" / "results.json").read_text())
    assert "time-out" in loops["output"]


def test_a_course_cell_that_fails_is_the_lesson_s_failure_not_the_student_s():
    """An error in a cell of the course, unchanged, before an exercise whose answer is
    missing: LESSON FAILED with what raised; the same error in an edited or a student's
    cell: the student's ERROR."""
    import nbformat
    course = grade.course_cells(LESSON)
    cid, source = next(iter(course.items()))
    boom = nbformat.v4.new_output("error", ename="AssertionError", evalue="the prose says",
                                  traceback=[])

    def cell(src):
        c = nbformat.v4.new_code_cell(src)
        c.id, c.outputs = cid, [boom]
        return c
    found = grade._errors_in([cell(source)], course)
    assert found == ("AssertionError: the prose says", "course")
    g = grade._grade_one("s", LESSON, "01.1", None, found, True, "ok", True)
    assert g.verdict == "LESSON FAILED" and "not your mistake" in g.message
    edited = grade._errors_in([cell(source + "\nx = 1")], course)
    assert edited[1] == "student"
    assert grade._grade_one("s", LESSON, "01.1", None, edited, True, "ok", True).verdict \
        == "ERROR"
    # and an answer that was read is graded whatever raised before it
    g = grade._grade_one("s", LESSON, "01.1", {"number": "-0.375"}, found, True, "ok", True)
    assert g.verdict == "PASS"


def test_an_answer_the_kernel_could_not_send_is_the_grader_s_error():
    g = grade._grade_one("s", LESSON, "01.1", {"other": "unreadable"}, None, True, "ok", True)
    assert g.verdict == "ERROR" and "could not read" in g.message
    g = grade._grade_one("s", LESSON, "01.1", {"other": "function"}, None, True, "ok", True)
    assert g.verdict == "TRY AGAIN" and "not a function" in g.message


@pytest.mark.slow
def test_the_gradescope_kit_grades_a_submission_laid_out_as_gradescope_lays_it_out(
        tmp_path, monkeypatch):
    """notebooks/gradescope_kit.py writes setup.sh, run_autograder and the source; the
    kit's run_autograder, run in a folder shaped like Gradescope's /autograder (source/,
    submission/ with the student's notebook, results/), writes results.json with the score
    of the notebook's right answers."""
    import os
    import shutil
    import subprocess
    import zipfile

    monkeypatch.setenv("ZH_NOTEBOOK_FAST", "1")
    archive = gradescope_kit.build(tmp_path / "kit")
    with zipfile.ZipFile(archive) as z:
        names = set(z.namelist())
    assert {"setup.sh", "run_autograder", "source/pyproject.toml",
            "source/notebooks/grade.py", "source/paper_figures/gallery/claims.json"} <= names
    assert not [n for n in names if n.endswith((".png", ".gif"))]
    with pytest.raises(FileExistsError):
        gradescope_kit.build(tmp_path / "kit")
    for script in ("setup.sh", "run_autograder"):            # both parse as bash
        assert subprocess.run(["bash", "-n", str(tmp_path / "kit" / script)]).returncode == 0
    root = tmp_path / "autograder"
    shutil.copytree(tmp_path / "kit" / "source", root / "source")
    everyone = _class(tmp_path)
    (root / "submission").mkdir()
    # the right answers, without the cells that only draw (DRAWING_ONLY)
    shutil.copy2(everyone / "mia x" / LESSON, root / "submission" / LESSON)
    # python3 is this environment's, which has the package installed (setup.sh's job)
    bin_dir = Path(sys.executable).parent
    assert (bin_dir / "python3").exists()
    env = dict(os.environ, AUTOGRADER=str(root), PATH=f"{bin_dir}{os.pathsep}{os.environ['PATH']}")
    done = subprocess.run(["bash", str(tmp_path / "kit" / "run_autograder")], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    res = json.loads((root / "results" / "results.json").read_text(encoding="utf-8"))
    assert res["score"] == 3.0, res
    assert [t["number"] for t in res["tests"]] == ["01.1", "01.2", "01.3"]
