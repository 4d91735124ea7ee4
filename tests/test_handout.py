"""The student's hand-out (notebooks/handout.py): what it holds, what it does not, and that its
sealed checks decide as the teacher's do."""
import importlib.util
import json
import math
import sys
from pathlib import Path

import numpy as np
import pytest
import sympy as sp

from notebooks import build, checks, handout
from test_course_checks import BATTERY, SLOW_CHECKS, _forms

NOTEBOOKS = Path(__file__).parent.parent / "notebooks"


@pytest.fixture(scope="module")
def folder(tmp_path_factory):
    out = tmp_path_factory.mktemp("handout") / "handout"
    handout.write(out, archive=True)
    return out


@pytest.fixture(scope="module")
def sealed(folder):
    """The hand-out's checks module, loaded from the hand-out (it finds no exercises.py
    there, so its exercises are the sealed key's)."""
    spec = importlib.util.spec_from_file_location("handout_checks", folder / "checks.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module


def _texts(folder):
    """Every file of the hand-out as text (the notebooks as their JSON)."""
    return {p.name: p.read_text(encoding="utf-8") for p in folder.iterdir() if p.is_file()}


def test_it_holds_the_lessons_and_what_they_import_and_nothing_of_the_teachers(folder):
    names = {p.name for p in folder.iterdir()}
    lessons = {p.name for p in build.notebooks()}
    assert names == lessons | {"checks.py", "answer_key.json", "registry.json", "README.md"}
    assert Path(str(folder) + ".zip").exists()
    import zipfile
    with zipfile.ZipFile(str(folder) + ".zip") as z:
        assert {Path(n).name for n in z.namelist() if not n.endswith("/")} == names


def test_its_checks_are_the_sealed_ones(sealed):
    assert set(sealed.EXERCISES) == set(checks.EXERCISES)
    for id, ex in sealed.EXERCISES.items():
        if id in handout.VERIFIERS:
            assert ex.grade.__qualname__ == checks.EXERCISES[id].grade.__qualname__
        else:
            assert ex.expected is None and isinstance(ex.grade.__self__, sealed.SealedNumber)
    # and nothing of the teacher's was loaded to make them
    assert not (Path(sealed.__file__).parent / sealed.REFERENCE_FILE).exists()


def _shown(value):
    """How a value would be written in a text, to two, three and four significant digits
    (forms of five characters or more: "0.5" is everywhere, "0.0029" is not)."""
    out = set()
    for v in np.atleast_1d(np.asarray(value, dtype=float)).ravel():
        if np.isfinite(v):
            for d in (2, 3, 4):
                s = f"{v:.{d}g}".lstrip("-")
                if len(s) >= 5 and "e" not in s:
                    out.add(s)
    return out


def _reference_values():
    values = {}
    for id, ex in checks.EXERCISES.items():
        if id not in handout.VERIFIERS:
            values[id] = ex.expected(**ex.reference_inputs())
    return values


def _leaks(texts, values):
    return {(id, name, s) for id, v in values.items() for s in _shown(v)
            for name, text in texts.items() if s in text}


@pytest.mark.slow
def test_no_answer_value_is_in_any_file(folder):
    """Each exercise's reference value, to two, three and four digits, is in no file of the
    hand-out (the notebooks, the checks, the key, the registry, the README); the same
    search finds a value that is written in."""
    values = _reference_values()
    texts = _texts(folder)
    assert not _leaks(texts, values)
    planted = dict(texts, **{"notes.txt": f"the angle is {values['04.1']:.4g}°"})
    assert _leaks(planted, values) == {("04.1", "notes.txt", f"{values['04.1']:.4g}")}


def _solution_lines():
    """The distinctive lines of the solutions: each solution cell's lines of 20 characters
    or more that are neither imports nor lines of any lesson's student version too (a
    figure's layout is)."""
    import nbformat
    lessons = [nbformat.read(p, as_version=4) for p in build.notebooks()]
    student = "\n".join(c.source for nb in lessons
                        for c in build.version_of(nb, "student").cells)
    out = set()
    for nb in lessons:
        for c in nb.cells:
            if {"solution", "teacher"} & set(c.metadata.get("tags", [])):
                out |= {line.strip() for line in c.source.splitlines()
                        if len(line.strip()) >= 20 and line.strip() not in student
                        and not line.strip().startswith(("import ", "from "))}
    return out


def test_no_solution_line_no_reference_code_no_pointer(folder):
    lines = _solution_lines()
    assert len(lines) > 30
    texts = _texts(folder)
    found = {(name, line) for line in lines for name, text in texts.items()
             if json.dumps(line)[1:-1] in text or line in text}
    assert not found, sorted(found)[:5]
    reference = (NOTEBOOKS / "exercises.py").read_text(encoding="utf-8")
    # the reference computations: no line of exercises.py's expected() bodies
    bodies = {line.strip() for line in reference.splitlines()
              if line.strip().startswith("return ") and len(line.strip()) > 20
              and line.strip() != "return expected, grade"}
    assert bodies and not {b for b in bodies if b in texts["checks.py"]}
    for text in texts.values():
        for pointer in ("exercises.py\n", "course/teacher", "teacher's source",
                        "solutions included"):
            assert pointer not in text.replace("``exercises.py``", ""), pointer


def test_the_registry_holds_the_claims_the_lessons_read_and_no_other(folder):
    import nbformat
    ids = set(json.loads((folder / "registry.json").read_text(encoding="utf-8")))
    cells = [c for p in build.notebooks()
             for c in build.version_of(nbformat.read(p, as_version=4), "student").cells]
    assert ids == handout.claim_ids(cells)
    assert {"fig3_torque_T0.05", "fig3_acceleration_T0.01", "critical_period"} <= ids
    assert not any(k.startswith("remedy") for k in ids)


def test_a_lesson_that_reads_an_unknown_claim_is_refused():
    import nbformat
    cell = nbformat.v4.new_code_cell('claim("x", 1.0, claim_id="no_such_claim")')
    with pytest.raises(KeyError, match="no_such_claim"):
        handout.claim_ids([cell])
    cell = nbformat.v4.new_code_cell('claim("x", 1.0, claim_id=f"fig9_{k}")')
    with pytest.raises(KeyError, match="fig9_"):
        handout.claim_ids([cell])


def _probes(ex, e):
    """The battery's right forms and slips, the forms that once split the check and the
    grader, and answers at 0.5, 2, 5 and 20 times the tolerance from the value (away from
    its edges, where the sealed cells may differ from it by an eighth of it)."""
    rights, wrongs = BATTERY[ex]
    out = _forms(e) + [f(e) for f in rights] + [f(e) for f, _ in wrongs]
    out += [sp.pi, sp.oo, "a string", math.inf, None, [1.0, 2.0, 3.0]]
    spec = _spec(ex)
    rtol = spec.candidates()[0][1]
    for k in (0.5, 2.0, 5.0, 20.0):
        t = spec.atol + rtol * np.abs(spec.expected)
        out += [spec.expected + k * t, spec.expected - k * t]
    return out


def _spec(ex):
    exercise = checks.EXERCISES[ex]
    try:
        exercise.grade(checks.Probe(), **exercise.reference_inputs())
    except checks.Probed as probed:
        return probed.spec
    raise AssertionError(ex)


@pytest.mark.parametrize("ex", [pytest.param(e, marks=pytest.mark.slow)
                                if e in SLOW_CHECKS else e for e in sorted(BATTERY)])
def test_the_sealed_check_says_what_the_teachers_says(sealed, ex):
    """Verdict and message, word for word, on every probe."""
    exercise = checks.EXERCISES[ex]
    ctx = exercise.reference_inputs()
    e = exercise.expected(**ctx)
    for answer in _probes(ex, e):
        here = sealed.check(ex, answer, **ctx)
        there = checks.check(ex, answer, **ctx)
        assert (here.verdict, here.message) == (there.verdict, there.message), answer


def test_a_sealed_key_graded_with_another_salt_passes_nothing(sealed):
    """The digests are the key's: the right answer of 04.1 under a record whose salt is
    changed gets "not it"."""
    record = json.loads(json.dumps(sealed.EXERCISES["04.1"].grade.__self__.record))
    right = float(checks.EXERCISES["04.1"].expected())
    assert sealed.SealedNumber(record).grade(right).passed
    record["salt"] = "0" * 32
    assert "is not it" in sealed.SealedNumber(record).grade(right).message


def test_an_exercise_that_does_not_grade_through_a_spec_cannot_be_sealed(monkeypatch):
    ex = checks.EXERCISES["02.3"]
    monkeypatch.setitem(checks.EXERCISES, "02.3", checks.Exercise(
        "02.3", ex.title, ex.expected, lambda answer: checks.Result("02.3", "PASS", "")))
    with pytest.raises(ValueError, match="02.3 does not grade by a NumberSpec"):
        handout.answer_key()


def test_the_out_folder_may_not_be_the_course_itself():
    with pytest.raises(ValueError, match="folder of its own"):
        handout.write(NOTEBOOKS)
    with pytest.raises(ValueError, match="folder of its own"):
        handout.write(NOTEBOOKS.parent)
