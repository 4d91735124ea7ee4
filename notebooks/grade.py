"""Grade a class: run each submitted lesson notebook and regrade its exercises.

    python notebooks/grade.py SUBMISSION... --out DIR [--timeout 300] [--cell-timeout 120]
                                                      [--jobs 2]

A SUBMISSION is a student's notebook, or a folder of them (one student's folder, or a
folder of students' folders). The student is named by the folder the notebook sits in
(``class/alice/01_why_the_lth_derivative.ipynb`` → ``alice``), or by the notebook's own
name where it sits directly among the arguments' folders or its name is not a lesson's.
The lesson is found from the notebook's cells (the check cells keep the ids they have in
the course), or from its name.

Each notebook runs top to bottom in a fresh kernel, in a folder of its own holding the
files of the student's hand-out (``checks.py`` with the sealed answer key, not the
teacher's ``exercises.py``: the student's code cannot call the reference computations),
with a time-out for the whole notebook and one for any single cell (a cell that raises
does not stop the run; a time-out stops it, and what comes after gets ``TIME-OUT``).
Before the student's first cell, the grader binds, under names drawn at random for the
run, a reader of ``answer`` (``checks.plain_reader``: its builtins, numpy's, sympy's and
json's functions bound then). Just before each exercise's check cell
it calls that reader through the kernel's ``user_expressions``, whose value comes back in
the execution reply, not through anything the notebook prints; the value is plain data
(numbers, arrays, lists, dicts, sympy expressions as ``srepr`` text). After the check cell
has shown the student's own result, ``answer`` is set back to None, so that an exercise
whose cell failed is not graded with the previous one's answer. The grading itself
happens here, outside the student's kernel, with the reference checks of
``notebooks/exercises.py`` and the exercise's own inputs (``Exercise.reference``), on the
value the notebook's ``check`` also grades (``checks.read``): what the notebook printed, a
``check``, ``print``, ``repr`` or ``json`` it redefined, an edited check cell or an edited
input (``l2 = 0.3``) do not count. What a grader that runs in the student's kernel cannot
stop: code that reaches into the kernel's memory for the reader it was given (its closure,
the kernel's message serialiser, IPython's formatters). An error in a cell of the course
itself, unchanged by the student, is ``LESSON FAILED``, not the student's ``ERROR``.

Written to DIR:

``grades.csv``
    one row per student and exercise: verdict (``PASS``, ``TRY AGAIN``, ``NO ANSWER``,
    ``ERROR``, ``TIME-OUT``, ``LESSON FAILED``), points, maximum, and the message;
``<student>/results.json``
    the student's results in the form Gradescope's autograder reads (``score``,
    ``tests``: one per exercise with ``score``, ``max_score``, ``output``);
``<student>/<lesson>.ipynb``
    the executed notebook, for the teacher to read, with the grader's verdict under each
    check cell. Two students whose names make the same folder name get distinct folders
    (``mia_x``, ``mia_x-2``);
``<student>/<lesson>.kernel-log.txt``
    what the kernel itself printed, where it printed anything (a notebook that breaks the
    kernel's messages makes it log errors): kept here, not shown on the terminal.

Inside Gradescope's autograder, ``--gradescope`` writes the one student's
``results.json`` to the path Gradescope reads.
"""
from __future__ import annotations

import argparse
import ast
import csv
import functools
import json
import math
import secrets
import shutil
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor
from dataclasses import asdict, dataclass, field
from pathlib import Path

from notebooks import build, checks

HERE = Path(__file__).resolve().parent

#: what a verdict earns: the exercise's points for PASS, nothing otherwise. "LESSON FAILED":
#: a cell of the course itself (unchanged by the student) raised before the answer was read
VERDICTS = ("PASS", "TRY AGAIN", "NO ANSWER", "ERROR", "TIME-OUT", "LESSON FAILED")
#: the default time-out of one notebook, and of any one of its cells, seconds (the six
#: lessons take 4–14 s each here, their slowest cell 4.9 s)
TIMEOUT = 300.0
CELL_TIMEOUT = float(build.CELL_TIMEOUT)
#: run silently in the student's kernel before the student's first cell: binds, under two
#: names the grader draws at random for each run, a reader of ``answer`` (checks.py's
#: plain_reader, its builtins bound now) and a reset of it. The grader calls the reader in
#: the kernel's ``user_expressions``, which come back in the execution reply, not through
#: anything the notebook prints.
SETUP = r'''
def {setup}():
    import checks
    to_plain, ns = checks.plain_reader(), globals()
    get = ns.get

    class Sent:
        # IPython sends what _repr_json_ returns as the value's application/json
        __slots__ = ("data",)

        def __init__(self, data):
            self.data = data

        def _repr_json_(self):
            return {{"answer": self.data}}

    def read():
        try:
            return Sent(to_plain(get("answer")))
        except Exception:
            return Sent({{"other": "unreadable"}})

    def reset():
        ns["answer"] = None
    return read, reset
{read}, {reset} = {setup}()
del {setup}
'''


# --- answers as plain data ------------------------------------------------------------------

#: the one reading of an answer, shared with the notebooks' check (notebooks/checks.py)
from_plain, parse_srepr, Unreadable = checks.from_plain, checks.parse_srepr, checks.Unreadable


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


def _silently(client, code="", expression=None):
    """Run ``code`` in the kernel without output or history and return the value of
    ``expression`` as the kernel's ``user_expressions`` give it (its formats: a dict of
    MIME type → data), or None if it raised."""
    msg_id = client.kc.execute(code, silent=True, store_history=False,
                               user_expressions={"v": expression} if expression else {})
    reply = client.wait_for_reply(msg_id)
    if reply is None:
        return None
    value = reply["content"].get("user_expressions", {}).get("v", {})
    if value.get("status") != "ok":
        return None
    return value.get("data", {})


def _capture(client, read):
    """The kernel's ``answer`` as plain data, read by the function bound by :data:`SETUP`
    under the name ``read`` (sent as the value's application/json, which the notebook's
    printing, ``repr`` or ``json`` do not make)."""
    data = _silently(client, expression=f"{read}()")
    sent = (data or {}).get("application/json")
    if isinstance(sent, dict) and isinstance(sent.get("answer"), dict):
        return sent["answer"]
    return {"other": "unreadable"}


def _errors_in(cells, course=None):
    """The first error among the outputs of ``cells`` as ("Name: message", whose), whose
    "course" if the cell is one of the course's (its id and source in ``course``, a dict)
    and "student" otherwise; or None."""
    for c in cells:
        for out in c.get("outputs", []):
            if out.get("output_type") == "error":
                text = f"{out.get('ename')}: {out.get('evalue')}"[:300]
                whose = "course" if (course or {}).get(c.get("id")) == c.get("source") \
                    else "student"
                return text, whose
    return None


def course_cells(lesson: str) -> dict:
    """The course's own code cells of ``lesson`` (a file name): ``{cell id: source}`` of
    every cell a student is not asked to edit (not tagged ``student`` or ``solution``).

    Parameters
    ----------
    lesson : str
        A course notebook's file name.

    Returns
    -------
    dict
    """
    import nbformat
    nb = nbformat.read(HERE / lesson, as_version=4)
    return {c.get("id"): c.source for c in nb.cells if c.cell_type == "code"
            and not {"student", "solution"} & set(c.metadata.get("tags", []))}


@functools.lru_cache(maxsize=1)
def student_files() -> Path:
    """A folder (one per process, removed at exit) with the files a student's notebook
    imports, as the student has them (:func:`handout.support_files`): a submission runs
    with the sealed answer key, not with the teacher's ``exercises.py``, so that it cannot
    call the reference computations."""
    import atexit

    from notebooks import handout
    folder = Path(tempfile.mkdtemp(prefix="zh-grade-files-"))
    atexit.register(shutil.rmtree, folder, ignore_errors=True)
    handout.support_files(folder, "student")
    return folder


def run_submission(path: Path, student: str, timeout: float = TIMEOUT,
                   keep: Path | None = None, cell_timeout: float = CELL_TIMEOUT
                   ) -> NotebookGrade:
    """Run one submitted notebook and grade its exercises (see the module's docstring):
    ``timeout`` seconds for the whole notebook, ``cell_timeout`` for any one cell."""
    import nbformat
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    for name, value in (("timeout", timeout), ("cell_timeout", cell_timeout)):
        if not (isinstance(value, (int, float)) and value > 0):
            raise ValueError(f"{name} must be > 0 seconds, got {value!r}")
    cells = check_cells()
    nb = nbformat.read(path, as_version=4)
    lesson = lesson_of(nb, Path(path).name, cells)
    ids = dict(cells[lesson])
    course = course_cells(lesson)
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
    names = {k: "_" + secrets.token_hex(8) for k in ("setup", "read", "reset")}
    with tempfile.TemporaryDirectory(prefix="zh-grade-") as work, \
            build.kernel() as (km, env):
        for f in student_files().iterdir():
            shutil.copy2(f, Path(work) / f.name)
        # nbclient takes whole seconds (a float, as --timeout gives, is refused)
        client = build.client(nb, km, timeout=math.ceil(min(timeout, cell_timeout)),
                              allow_errors=True, resources={"metadata": {"path": work}})
        last = 0
        # the kernel's own log (what a notebook that breaks the kernel makes it print) goes
        # beside the teacher's copy, not to the teacher's terminal
        kernel_log = open(Path(work) / "kernel-stderr.txt", "w+", encoding="utf-8")
        try:
            with client.setup_kernel(env=env, stderr=kernel_log):
                _silently(client, SETUP.format(**names))
                for i, cell in enumerate(nb.cells):
                    if i in before:
                        answers[before[i]] = _capture(client, names["read"])
                        errors[before[i]] = _errors_in(nb.cells[last:i], course)
                        last = i
                    if cell.cell_type != "code":
                        continue
                    left = timeout - (time.monotonic() - start)
                    if left <= 0:
                        raise CellTimeoutError("the notebook's time is up")
                    client.timeout = max(1, math.ceil(min(left, cell_timeout)))
                    client.execute_cell(cell, i)
                    if i in before:         # the check has shown the student's answer
                        _silently(client, f"{names['reset']}()")
        except CellTimeoutError:
            spent = time.monotonic() - start
            status = (f"time-out: the notebook's {timeout:g} s are up" if spent >= timeout
                      else f"time-out: a cell ran past the limit of {cell_timeout:g} s")
        except DeadKernelError:
            status = "kernel died"
        except Exception as exc:    # e.g. a notebook that broke the kernel's own messages
            status = f"the kernel stopped answering properly ({type(exc).__name__}: {exc})"[:200]
        finally:
            kernel_log.seek(0)
            logged = kernel_log.read()
            kernel_log.close()
    seconds = time.monotonic() - start
    grade = NotebookGrade(student, lesson, seconds=seconds, status=status)
    for _, ex in cells[lesson]:
        grade.exercises.append(_grade_one(student, lesson, ex, answers.get(ex),
                                          errors.get(ex), ex in answers, status, ex in at))
    if keep is not None:
        # the teacher's copy: under each check cell, the grader's verdict (what counts)
        for g in grade.exercises:
            if g.exercise in at:
                nb.cells[at[g.exercise]].setdefault("outputs", []).append(
                    nbformat.v4.new_output("stream", name="stdout", text=(
                        f"grader: {g.verdict} · {g.points:g}/{g.max_points:g} · "
                        f"{g.message}\n")))
        keep.mkdir(parents=True, exist_ok=True)
        nbformat.write(nb, keep / lesson)
        if logged.strip():
            (keep / (Path(lesson).stem + ".kernel-log.txt")).write_text(logged,
                                                                       encoding="utf-8")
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
        verdict = "TIME-OUT" if status.startswith("time-out") else "ERROR"
        return ExerciseGrade(**row, verdict=verdict, points=0.0,
                             message=f"the run stopped before this exercise ({status})")
    try:
        answer = None if data is None else from_plain(data)
    except ValueError as exc:
        return ExerciseGrade(**row, verdict="ERROR", points=0.0,
                             message=f"the answer could not be read: {exc}")
    if answer is None and error:
        text, whose = error
        if whose == "course":
            return ExerciseGrade(**row, verdict="LESSON FAILED", points=0.0,
                                 message=f"the lesson failed before your answer was read: "
                                         f"a cell of the course raised {text} (not your "
                                         f"mistake: tell your teacher)")
        return ExerciseGrade(**row, verdict="ERROR", points=0.0,
                             message=f"a cell raised {text}")
    if isinstance(answer, Unreadable) and answer.type == "unreadable":
        return ExerciseGrade(**row, verdict="ERROR", points=0.0,
                             message="the grader could not read the answer from the kernel")
    if isinstance(answer, Unreadable):
        return ExerciseGrade(**row, verdict="TRY AGAIN", points=0.0,
                             message=f"the answer should be data (a number, an array, a "
                                     f"sympy expression, …), not a {answer.type}")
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
    student, path, timeout, keep, cell_timeout = args
    try:
        return run_submission(path, student, timeout, keep, cell_timeout)
    except Exception as exc:          # a broken file is one student's problem, not the class's
        g = NotebookGrade(student, Path(path).name, status=f"unreadable: {exc}"[:200])
        return g


def grade_class(paths, out: Path, timeout: float = TIMEOUT, jobs: int = 1,
                cell_timeout: float = CELL_TIMEOUT) -> list:
    """Grade every submission under ``paths``; write ``grades.csv`` and each student's
    ``results.json`` under ``out``; return the :class:`NotebookGrade` list."""
    if not (isinstance(jobs, int) and jobs >= 1):
        raise ValueError(f"jobs must be an integer >= 1, got {jobs!r}")
    subs = submissions(paths)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    folders = _folders([s for s, _ in subs])
    work = [(s, p, timeout, out / folders[s], cell_timeout) for s, p in subs]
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
        write_results_json(gs, out / folders[student] / "results.json")
    return grades


def _folders(students) -> dict:
    """A folder name for each distinct student, distinct for distinct names (``mia x`` and
    ``mia_x`` both read ``mia_x``: the second seen gets ``mia_x-2``)."""
    out, taken = {}, set()
    for name in students:
        if name in out:
            continue
        base = folder = _safe(name)
        n = 2
        while folder in taken:
            folder, n = f"{base}-{n}", n + 1
        out[name] = folder
        taken.add(folder)
    return out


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
    parser.add_argument("--cell-timeout", type=float, default=CELL_TIMEOUT,
                        help=f"seconds for any one cell (default {CELL_TIMEOUT:g})")
    parser.add_argument("--jobs", type=int, default=1, help="notebooks run at once")
    args = parser.parse_args(argv)
    for flag, value in (("--timeout", args.timeout), ("--cell-timeout", args.cell_timeout)):
        if not value > 0 or not math.isfinite(value):
            parser.error(f"{flag} must be a positive number of seconds, got {value}")
    if args.jobs < 1:
        parser.error(f"--jobs must be >= 1, got {args.jobs}")
    if args.gradescope:
        with tempfile.TemporaryDirectory() as tmp:
            grades = grade_class(args.submissions, Path(tmp), args.timeout, args.jobs,
                                 args.cell_timeout)
            write_results_json(grades, args.gradescope)
    else:
        grades = grade_class(args.submissions, args.out, args.timeout, args.jobs,
                             args.cell_timeout)
    for g in grades:
        marks = " ".join(f"{e.exercise} {e.verdict}" for e in g.exercises)
        print(f"{g.student:20s} {g.lesson:40s} {g.score:g}/"
              f"{sum(e.max_points for e in g.exercises):g}  {g.status}  {marks}")
    if args.out:
        print(f"wrote {args.out / 'grades.csv'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
