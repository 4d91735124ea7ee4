"""Grade a class: run each submitted lesson notebook and regrade its exercises.

    python notebooks/grade.py SUBMISSION... --out DIR [--timeout 900] [--jobs 2]

A SUBMISSION is a student's notebook, or a folder of them (one student's folder, or a
folder of students' folders). The student is named by the folder the notebook sits in
(``class/alice/01_why_the_lth_derivative.ipynb`` → ``alice``), or by the notebook's own
name where it sits directly among the arguments' folders or its name is not a lesson's.
The lesson is found from the notebook's cells (the check cells keep the ids they have in
the course), or from its name.

Each notebook runs top to bottom in a fresh kernel, in a folder of its own holding this
course's ``checks.py``, with a time-out for the whole notebook (a cell that raises does
not stop the run; a time-out stops it, and what comes after gets ``TIME-OUT``). Just
before each exercise's check cell runs, the grader reads the value of ``answer`` from the
kernel, as plain data (numbers, arrays, dicts, sympy expressions as ``srepr`` text), and
sets ``answer`` back to None, so that an exercise whose cell failed is not graded with the
previous one's answer. The grading itself happens here, outside the student's kernel,
with the reference checks of ``notebooks/checks.py`` and the exercise's own inputs
(``Exercise.reference``): what the notebook printed, a ``check`` it redefined, an edited
check cell or an edited input (``l2 = 0.3``) do not count.

Written to DIR:

``grades.csv``
    one row per student and exercise: verdict (``PASS``, ``TRY AGAIN``, ``NO ANSWER``,
    ``ERROR``, ``TIME-OUT``), points, maximum, and the message;
``<student>/results.json``
    the student's results in the form Gradescope's autograder reads (``score``,
    ``tests``: one per exercise with ``score``, ``max_score``, ``output``);
``<student>/<lesson>.ipynb``
    the executed notebook, for the teacher to read.

Inside Gradescope's autograder, ``--gradescope`` writes the one student's
``results.json`` to the path Gradescope reads.
"""
from __future__ import annotations

import argparse
import ast
import csv
import json
import math
import shutil
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import build  # noqa: E402
import checks  # noqa: E402

#: what a verdict earns: the exercise's points for PASS, nothing otherwise
VERDICTS = ("PASS", "TRY AGAIN", "NO ANSWER", "ERROR", "TIME-OUT")
#: the default time-out of one notebook, seconds
TIMEOUT = 900.0
#: marks the grader's line among the kernel's output
MARK = "@@zh-grade@@"

#: run in the student's kernel before an exercise's check cell: prints ``answer`` as plain
#: data and sets it back to None. Names start with _zh_ and are deleted afterwards.
CAPTURE = r'''
def _zh_plain(v, depth=0):
    import numbers
    if depth > 4:
        return {"other": "nested too deep"}
    if v is None:
        return {"none": True}
    try:
        import sympy
        if isinstance(v, (sympy.Basic, sympy.MatrixBase)):
            return {"sympy": sympy.srepr(v)}
    except ImportError:
        pass
    if isinstance(v, dict):
        return {"dict": [[str(k), _zh_plain(x, depth + 1)] for k, x in v.items()]}
    if isinstance(v, numbers.Real) and not isinstance(v, bool):
        return {"number": repr(float(v))}
    try:
        import numpy
        a = numpy.asarray(v, dtype=float)
        return {"array": [repr(float(x)) for x in a.ravel()], "shape": list(a.shape)}
    except Exception:
        return {"other": type(v).__name__, "repr": repr(v)[:200]}
try:
    _zh_value = globals().get("answer")
    print("@@zh-grade@@" + __import__("json").dumps(_zh_plain(_zh_value)))
except Exception as _zh_exc:
    print("@@zh-grade@@" + __import__("json").dumps(
        {"other": "unreadable", "repr": repr(_zh_exc)[:200]}))
answer = None
for _zh_name in ("_zh_plain", "_zh_value", "_zh_exc"):
    globals().pop(_zh_name, None)
del _zh_name
'''


# --- answers as plain data ------------------------------------------------------------------

def from_plain(data):
    """The answer a student's kernel sent (see :data:`CAPTURE`) as a Python value.

    Sympy text is rebuilt by :func:`parse_srepr`, which calls nothing but sympy's classes:
    the student's text is never evaluated.
    """
    import numpy as np
    if not isinstance(data, dict):
        raise ValueError(f"data must be a dict from the capture, got {type(data).__name__}")
    if data.get("none"):
        return None
    if "number" in data:
        return float(data["number"])
    if "array" in data:
        return np.array([float(x) for x in data["array"]]).reshape(data["shape"])
    if "dict" in data:
        return {k: from_plain(v) for k, v in data["dict"]}
    if "sympy" in data:
        return parse_srepr(data["sympy"])
    return Unreadable(data.get("other", "?"), data.get("repr", ""))


@dataclass(frozen=True)
class Unreadable:
    """An answer the capture could not send as data (a function, an object, …)."""

    type: str
    text: str

    def __repr__(self):
        return f"<{self.type}: {self.text}>"


def parse_srepr(text: str):
    """Rebuild a sympy object from its ``srepr`` text without evaluating it.

    Only calls of sympy's own classes (subclasses of ``Basic`` or matrices) on numbers,
    strings, lists, tuples and such calls are accepted; anything else (an attribute, a
    name that is not a sympy class, ``__import__``) raises ValueError.
    """
    import sympy

    def build_node(node):
        if isinstance(node, ast.Constant) and isinstance(node.value, (int, float, str, bool,
                                                                       type(None))):
            return node.value
        if isinstance(node, (ast.List, ast.Tuple)):
            items = [build_node(x) for x in node.elts]
            return items if isinstance(node, ast.List) else tuple(items)
        if isinstance(node, ast.UnaryOp) and isinstance(node.op, ast.USub):
            return -build_node(node.operand)
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name):
            cls = getattr(sympy, node.func.id, None)
            if not (isinstance(cls, type) and issubclass(cls, (sympy.Basic,
                                                                sympy.MatrixBase))):
                raise ValueError(f"{node.func.id!r} is not a sympy class")
            return cls(*[build_node(a) for a in node.args],
                       **{k.arg: build_node(k.value) for k in node.keywords})
        raise ValueError(f"not a sympy srepr: {ast.dump(node)[:80]}")

    try:
        tree = ast.parse(text, mode="eval")
    except SyntaxError as exc:
        raise ValueError(f"not a sympy srepr: {exc}") from None
    return build_node(tree.body)


# --- which lesson, which cells -------------------------------------------------------------

def check_cells(source: Path = HERE) -> dict:
    """The check cell of every exercise in the course's notebooks: ``{lesson file name:
    [(cell id, exercise id), ...]}`` in order."""
    import nbformat
    out = {}
    for path in build.notebooks(source):
        nb = nbformat.read(path, as_version=4)
        out[path.name] = [(c.get("id"), ex) for c in nb.cells
                          if c.cell_type == "code" and (ex := _checked_exercise(c.source))]
    return out


def _checked_exercise(src: str):
    """The exercise id a cell's ``check("NN.k", …)`` call names, or None."""
    try:
        tree = ast.parse(src)
    except SyntaxError:
        return None
    for node in ast.walk(tree):
        if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and \
                node.func.id == "check" and node.args and \
                isinstance(node.args[0], ast.Constant) and node.args[0].value in checks.EXERCISES:
            return node.args[0].value
    return None


def lesson_of(nb, name: str, cells: dict) -> str:
    """The lesson (a course notebook's file name) the submission ``nb`` is a copy of."""
    ids = {c.get("id") for c in nb.cells}
    best = max(cells, key=lambda lesson: sum(i in ids for i, _ in cells[lesson]))
    if any(i in ids for i, _ in cells[best]):
        return best
    for lesson in cells:
        if name.startswith(lesson[:3]):
            return lesson
    raise ValueError(f"{name}: not a lesson of this course (no check cell of the course's "
                     f"notebooks, and the name does not start with a lesson's number)")


# --- grading one notebook ------------------------------------------------------------------

@dataclass
class ExerciseGrade:
    """One exercise of one student."""

    student: str
    lesson: str
    exercise: str
    title: str
    verdict: str
    points: float
    max_points: float
    message: str


@dataclass
class NotebookGrade:
    student: str
    lesson: str
    exercises: list = field(default_factory=list)
    seconds: float = 0.0
    status: str = "ok"            # "ok", "time-out", "kernel died"

    @property
    def score(self) -> float:
        return sum(e.points for e in self.exercises)


def _capture(client, index):
    """Read (and reset) the kernel's ``answer``; returns the plain data, or None."""
    import nbformat
    cell = nbformat.v4.new_code_cell(CAPTURE)
    client.execute_cell(cell, index, store_history=False)
    for out in cell.outputs:
        if out.get("output_type") == "stream":
            for line in out.get("text", "").splitlines():
                if line.startswith(MARK):
                    return json.loads(line[len(MARK):])
    return None


def _errors_in(cells):
    """The first error among the outputs of ``cells`` as "Name: message", or None."""
    for c in cells:
        for out in c.get("outputs", []):
            if out.get("output_type") == "error":
                return f"{out.get('ename')}: {out.get('evalue')}"[:300]
    return None


def run_submission(path: Path, student: str, timeout: float = TIMEOUT,
                   keep: Path | None = None) -> NotebookGrade:
    """Run one submitted notebook and grade its exercises (see the module's docstring)."""
    import nbformat
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    if not timeout > 0:
        raise ValueError(f"timeout must be > 0 seconds, got {timeout!r}")
    cells = check_cells()
    nb = nbformat.read(path, as_version=4)
    lesson = lesson_of(nb, Path(path).name, cells)
    ids = dict(cells[lesson])
    # where each exercise is checked: the cell with the course's id, else the first cell
    # whose check("NN.k", …) call names it
    code = [(i, c) for i, c in enumerate(nb.cells) if c.cell_type == "code"]
    at = {ids[c.get("id")]: i for i, c in code if c.get("id") in ids}
    for i, c in code:
        ex = _checked_exercise(c.source)
        if ex in ids.values() and ex not in at:
            at[ex] = i
    start = time.monotonic()
    answers, errors, status = {}, {}, "ok"
    before = {i: ex for ex, i in at.items()}
    with tempfile.TemporaryDirectory(prefix="zh-grade-") as work, \
            build.kernel() as (km, env):
        shutil.copy2(HERE / "checks.py", Path(work) / "checks.py")
        # nbclient takes whole seconds (a float, as --timeout gives, is refused)
        client = build.client(nb, km, timeout=math.ceil(timeout), allow_errors=True,
                              resources={"metadata": {"path": work}})
        last = 0
        try:
            with client.setup_kernel(env=env):
                for i, cell in enumerate(nb.cells):
                    if i in before:
                        answers[before[i]] = _capture(client, i)
                        errors[before[i]] = _errors_in(nb.cells[last:i])
                        last = i
                    if cell.cell_type != "code":
                        continue
                    left = timeout - (time.monotonic() - start)
                    if left <= 0:
                        raise CellTimeoutError("the notebook's time is up")
                    client.timeout = max(1, math.ceil(left))
                    client.execute_cell(cell, i)
        except CellTimeoutError:
            status = "time-out"
        except DeadKernelError:
            status = "kernel died"
    seconds = time.monotonic() - start
    if keep is not None:
        keep.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, keep / lesson)
    grade = NotebookGrade(student, lesson, seconds=seconds, status=status)
    for _, ex in cells[lesson]:
        grade.exercises.append(_grade_one(student, lesson, ex, answers.get(ex),
                                          errors.get(ex), ex in answers, status, ex in at))
    return grade


def _grade_one(student, lesson, ex, data, error, reached, status, present):
    """The grade of exercise ``ex`` from the data its capture sent."""
    exercise = checks.EXERCISES[ex]
    row = dict(student=student, lesson=lesson, exercise=ex, title=exercise.title,
               max_points=exercise.points)
    if not present:
        return ExerciseGrade(**row, verdict="NO ANSWER", points=0.0,
                             message="the exercise's check cell is not in the notebook")
    if not reached:
        verdict = "TIME-OUT" if status == "time-out" else "ERROR"
        return ExerciseGrade(**row, verdict=verdict, points=0.0,
                             message=f"the run stopped before this exercise ({status})")
    try:
        answer = None if data is None else from_plain(data)
    except ValueError as exc:
        return ExerciseGrade(**row, verdict="ERROR", points=0.0,
                             message=f"the answer could not be read: {exc}")
    if answer is None and error:
        return ExerciseGrade(**row, verdict="ERROR", points=0.0,
                             message=f"a cell raised {error}")
    if isinstance(answer, Unreadable):
        return ExerciseGrade(**row, verdict="TRY AGAIN", points=0.0,
                             message=f"the answer is a {answer.type}, not a value: "
                                     f"{answer.text}")
    try:
        result = exercise.grade_reference(answer)
    except Exception as exc:       # a reference check must not stop the class's grading
        return ExerciseGrade(**row, verdict="ERROR", points=0.0,
                             message=f"the check raised {type(exc).__name__}: {exc}"[:300])
    return ExerciseGrade(**row, verdict=result.verdict,
                         points=exercise.points if result.passed else 0.0,
                         message=result.message)


# --- a class -------------------------------------------------------------------------------

def submissions(paths) -> list[tuple[str, Path]]:
    """``(student, notebook)`` for every notebook under ``paths`` (see the docstring)."""
    lessons = {p.name[:3] for p in build.notebooks()}
    out = []
    for p in map(Path, paths):
        if p.is_file():
            if p.suffix != ".ipynb":
                raise ValueError(f"SUBMISSION {p} is not a notebook (.ipynb)")
            student = p.parent.name if p.name[:3] in lessons and p.parent.name else p.stem
            out.append((student, p))
        elif p.is_dir():
            direct = sorted(p.glob("*.ipynb"))
            nested = sorted(q for q in p.glob("*/*.ipynb") if ".ipynb_checkpoints" not in
                            q.parts)
            if direct and all(q.name[:3] in lessons for q in direct):
                out += [(p.name, q) for q in direct]       # one student's folder
            else:
                out += [(q.stem, q) for q in direct]
            out += [(q.parent.name, q) for q in nested]
        else:
            raise FileNotFoundError(f"SUBMISSION {p} does not exist")
    if not out:
        raise ValueError(f"no notebook found in {list(map(str, paths))}")
    return out


def _run(args):
    student, path, timeout, keep = args
    try:
        return run_submission(path, student, timeout, keep)
    except Exception as exc:          # a broken file is one student's problem, not the class's
        g = NotebookGrade(student, Path(path).name, status=f"unreadable: {exc}"[:200])
        return g


def grade_class(paths, out: Path, timeout: float = TIMEOUT, jobs: int = 1) -> list:
    """Grade every submission under ``paths``; write ``grades.csv`` and each student's
    ``results.json`` under ``out``; return the :class:`NotebookGrade` list."""
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    subs = submissions(paths)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    work = [(s, p, timeout, out / _safe(s)) for s, p in subs]
    if jobs == 1:
        grades = [_run(w) for w in work]
    else:
        with ProcessPoolExecutor(jobs) as pool:
            grades = list(pool.map(_run, work))
    write_csv(grades, out / "grades.csv")
    by_student = {}
    for g in grades:
        by_student.setdefault(g.student, []).append(g)
    for student, gs in by_student.items():
        write_results_json(gs, out / _safe(student) / "results.json")
    return grades


def _safe(name: str) -> str:
    """A folder name for a student's name."""
    return "".join(ch if ch.isalnum() or ch in "-_." else "_" for ch in name) or "_"


def write_csv(grades, path: Path):
    rows = [asdict(e) for g in grades for e in g.exercises]
    for g in grades:
        if not g.exercises:
            rows.append(dict(student=g.student, lesson=g.lesson, exercise="", title="",
                             verdict="ERROR", points=0.0, max_points=0.0, message=g.status))
    with open(path, "w", newline="", encoding="utf-8") as f:
        w = csv.DictWriter(f, fieldnames=list(ExerciseGrade.__dataclass_fields__))
        w.writeheader()
        w.writerows(rows)


def write_results_json(grades, path: Path):
    """One student's results in Gradescope's ``results.json`` form."""
    tests = [dict(name=f"Exercise {e.exercise}: {e.title}", number=e.exercise,
                  score=e.points, max_score=e.max_points,
                  status="passed" if e.verdict == "PASS" else "failed",
                  output=f"{e.verdict} · {e.message}", visibility="visible")
             for g in grades for e in g.exercises]
    notes = [f"{g.lesson}: {g.status}" for g in grades if g.status != "ok"]
    results = dict(score=sum(t["score"] for t in tests),
                   execution_time=round(sum(g.seconds for g in grades), 1),
                   output="; ".join(notes) or "every notebook ran to its end",
                   tests=tests)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(results, indent=1, ensure_ascii=False), encoding="utf-8")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python notebooks/grade.py", description=__doc__,
                                     formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("submissions", nargs="+", type=Path, metavar="SUBMISSION")
    dest = parser.add_mutually_exclusive_group(required=True)
    dest.add_argument("--out", type=Path, help="folder for grades.csv and the results")
    dest.add_argument("--gradescope", type=Path, metavar="RESULTS_JSON",
                      help="write one student's results.json there (Gradescope's "
                           "/autograder/results/results.json)")
    parser.add_argument("--timeout", type=float, default=TIMEOUT,
                        help=f"seconds for one notebook (default {TIMEOUT:g})")
    parser.add_argument("--jobs", type=int, default=1, help="notebooks run at once")
    args = parser.parse_args(argv)
    if not args.timeout > 0 or not math.isfinite(args.timeout):
        parser.error(f"--timeout must be a positive number of seconds, got {args.timeout}")
    if args.jobs < 1:
        parser.error(f"--jobs must be >= 1, got {args.jobs}")
    if args.gradescope:
        with tempfile.TemporaryDirectory() as tmp:
            grades = grade_class(args.submissions, Path(tmp), args.timeout, args.jobs)
            write_results_json(grades, args.gradescope)
    else:
        grades = grade_class(args.submissions, args.out, args.timeout, args.jobs)
    for g in grades:
        marks = " ".join(f"{e.exercise} {e.verdict}" for e in g.exercises)
        print(f"{g.student:20s} {g.lesson:40s} {g.score:g}/"
              f"{sum(e.max_points for e in g.exercises):g}  {g.status}  {marks}")
    if args.out:
        print(f"wrote {args.out / 'grades.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
