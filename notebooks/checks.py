"""Grading helpers of the course notebooks: exercise checks and asserted claims.

Three functions are used in the notebooks:

``check(exercise_id, answer, **context)``
    grades a student's answer and returns a :class:`Result` that displays as one line:
    ``PASS``, ``TRY AGAIN`` with a hint (a wrong sign, a factor of 2, degrees for radians,
    … are recognised and named) or ``NO ANSWER`` while the answer is still the placeholder
    ``None``. A check never raises on a wrong answer.

``registry(claim_id)``
    the value of a claim in the registry (``paper_figures/gallery/claims.json``, or a
    hand-out's ``registry.json``); to check a notebook's run against the number the
    report prints, pass ``claim_id`` to ``claim``, which compares within the claim's
    measured reproducibility.

``claim(statement, value, expected=None, rtol=..., atol=...)``
    asserts a number or comparison that the notebook's prose states (default tolerance
    rtol = 1e-2; an ``atol`` alone is the whole tolerance), so that an edit that changes
    the outputs fails the notebook (the tests run every notebook). Every
    number in a notebook's prose appears in the statement of one of its claims
    (``tests/test_notebooks.py`` checks this).

Each exercise is an :class:`Exercise` in :data:`EXERCISES`. Where the answer is the
student's own law or design (Exercises 01.2 and 05.3), this file verifies it. The other
exercises come from the teacher's ``exercises.py`` next to this file, which computes each
right answer; a student's hand-out (``python notebooks/handout.py``) has instead
``answer_key.json``, the same decisions sealed (:class:`SealedNumber`): no value in it as
text. ``python notebooks/build.py`` copies the files a version needs next to its lessons.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable

import numpy as np

__all__ = ["check", "claim", "registry", "Result", "Exercise", "EXERCISES",
           "NumberSpec", "SealedNumber", "Probe", "Probed", "plain_reader", "from_plain",
           "read", "parse_srepr", "Unreadable", "register", "critical_period", "number"]



# --- answers as plain data: the one reading of the notebook's check and of the grader ----------

def plain_reader():
    """A function ``to_plain(value)`` → JSON-able dict, with every name it calls (the
    builtins, numpy's, sympy's, json's) bound now, in its closure: made before a student's
    first cell runs (notebooks/grade.py does), it reads the answer the same way whatever
    the student redefines afterwards (``float``, ``repr``, ``isinstance``, ``json``, …).

    The forms: None; a real number (Python's, numpy's, not a bool); an array, list or tuple
    of real numbers (as an array); another list or tuple (item by item); a dict (keys as
    text); a sympy expression or matrix (its ``srepr`` text); anything else is sent as its
    type's name and is not graded.

    Returns
    -------
    callable
    """
    import numbers

    import sympy
    _float, _repr, _isinstance, _type, _str, _len = float, repr, isinstance, type, str, len
    _list, _tuple, _dict, _bool, _any, _all = list, tuple, dict, bool, any, all
    _asarray, _ndarray, _srepr = np.asarray, np.ndarray, sympy.srepr
    _basic, _matrix, _real = sympy.Basic, sympy.MatrixBase, numbers.Real

    def other(v):
        return {"other": _type(v).__name__}

    def numeric(v):
        return (_isinstance(v, _real) and not _isinstance(v, _bool)) or (
            _isinstance(v, _ndarray) and v.dtype.kind in "iuf")

    def to_plain(v, depth=0):
        if depth > 4:
            return {"other": "nested too deep"}
        if v is None:
            return {"none": True}
        if _isinstance(v, (_basic, _matrix)):
            return {"sympy": _srepr(v)}
        if _isinstance(v, _dict):
            return {"dict": [[_str(k), to_plain(x, depth + 1)] for k, x in v.items()]}
        if numeric(v) and not _isinstance(v, _ndarray):
            return {"number": _repr(_float(v))}
        if numeric(v) or (_isinstance(v, (_list, _tuple)) and _len(v) and
                          _all(numeric(x) or _isinstance(x, (_list, _tuple)) for x in v)):
            try:
                a = _asarray(v, dtype=_float)
            except (TypeError, ValueError):
                a = None
            if a is not None:
                return {"array": [_repr(_float(x)) for x in a.ravel()],
                        "shape": _list(a.shape)}
        if _isinstance(v, (_list, _tuple)):
            return {"seq": [to_plain(x, depth + 1) for x in v],
                    "tuple": _isinstance(v, _tuple)}
        if _type(v) is _str:
            return {"text": v[:1000]}
        return other(v)
    return to_plain


def from_plain(data):
    """The value that :func:`plain_reader`'s ``to_plain`` sent, rebuilt here. Sympy text is
    rebuilt by :func:`parse_srepr`, which calls nothing but sympy's classes: the text is
    never evaluated.

    Parameters
    ----------
    data : dict
        What ``to_plain`` returned (after a trip through JSON).

    Returns
    -------
    object
        None, a float, an array, a list or tuple, a dict, a sympy object, a string, or
        :class:`Unreadable`.
    """
    if not isinstance(data, dict):
        raise ValueError(f"data must be a dict from to_plain, got {type(data).__name__}")
    if data.get("none"):
        return None
    if "number" in data:
        return float(data["number"])
    if "array" in data:
        return np.array([float(x) for x in data["array"]]).reshape(data["shape"])
    if "dict" in data:
        return {k: from_plain(v) for k, v in data["dict"]}
    if "seq" in data:
        items = [from_plain(v) for v in data["seq"]]
        return tuple(items) if data.get("tuple") else items
    if "sympy" in data:
        return parse_srepr(data["sympy"])
    if "text" in data:
        return str(data["text"])
    return Unreadable(data.get("other", "?"))


def read(answer):
    """``answer`` as the grader receives it: ``from_plain(to_plain(answer))`` (a list of
    numbers becomes an array, an int a float, a lambda :class:`Unreadable`). The notebook's
    :func:`check` grades this, so that it and the grader decide on the same value.

    Parameters
    ----------
    answer : object
        What the student assigned.

    Returns
    -------
    object
    """
    import json
    return from_plain(json.loads(json.dumps(_TO_PLAIN(answer))))


@dataclass(frozen=True)
class Unreadable:
    """An answer that cannot be sent as data (a function, an object, a string, …)."""

    type: str

    def __repr__(self):
        return f"<{self.type}>"


def parse_srepr(text: str):
    """Rebuild a sympy object from its ``srepr`` text without evaluating it.

    Only calls of sympy's own classes (subclasses of ``Basic`` or matrices) on numbers,
    strings, lists, tuples and such calls, and sympy's named constants (``pi``, ``E``,
    ``I``, ``oo``, ``zoo``, ``nan``, …: instances of ``Basic`` in sympy's namespace) are
    accepted; anything else (an attribute, a name that is not sympy's, ``__import__``)
    raises ValueError.

    Parameters
    ----------
    text : str
        ``sympy.srepr`` of an expression or matrix.

    Returns
    -------
    sympy object
    """
    import ast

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
        if isinstance(node, ast.Name):
            value = getattr(sympy, node.id, None)
            if isinstance(value, sympy.Basic) and not isinstance(value, type):
                return value
            raise ValueError(f"{node.id!r} is not one of sympy's constants")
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


_TO_PLAIN = plain_reader()


@dataclass(frozen=True)
class Result:
    """The outcome of one check; displays as its one-line message."""

    exercise: str
    verdict: str            # "PASS", "TRY AGAIN" or "NO ANSWER"
    message: str

    @property
    def passed(self) -> bool:
        return self.verdict == "PASS"

    def __repr__(self):
        return f"{self.verdict} · Exercise {self.exercise}: {self.message}"

    __str__ = __repr__


# --- numbers --------------------------------------------------------------------------------

#: common slips, tried in this order when an answer is wrong: (factor, what it means)
SLIPS = (
    (-1.0, "the sign is wrong (check the convention e = y − y*, or which way is positive)"),
    (2.0, "off by a factor of 2 (is there a ½ or a 2 that went missing or got added?)"),
    (0.5, "off by a factor of 2 (is there a ½ or a 2 that went missing or got added?)"),
    (1e3, "a factor of 1000: the unit looks wrong (metres and seconds, not mm or ms)"),
    (1e-3, "a factor of 1/1000: the unit looks wrong (metres and seconds, not km)"),
    (180 / math.pi, "this looks like degrees where radians were asked for"),
    (math.pi / 180, "this looks like radians where degrees were asked for"),
)


def _as_array(answer, shape):
    """The answer as a float array of ``shape``, or an error message."""
    if isinstance(answer, (str, bytes, dict, set)) or answer is ...:
        return None, f"expected a number{'' if shape == () else 's'}, got {type(answer).__name__}"
    try:
        a = np.asarray(answer, dtype=float)
    except (TypeError, ValueError):
        return None, f"expected a number{'' if shape == () else 's'}, got {answer!r:.60}"
    if a.shape != shape and a.size == int(np.prod(shape)):
        a = a.reshape(shape)
    if a.shape != shape:
        return None, f"expected shape {shape or 'a single number'}, got shape {a.shape}"
    if not np.all(np.isfinite(a)):
        return None, "the answer has a NaN or an infinity in it: something upstream failed"
    return a, None


#: a wrong answer within this many times the tolerance is told it is close
NEAR = 10.0


def number(exercise, expected, rtol=1e-3, atol=0.0, unit="", hints=(), explain="",
           digits=None, if_infinite="") -> "NumberSpec":
    """A numeric exercise's decision as data: the :class:`NumberSpec` it is graded by.

    ``hints``: exercise-specific wrong answers, pairs (value, hint), tried before the
    generic :data:`SLIPS`. ``explain``: a sentence added to a PASS. ``digits``: a value
    computed by hand passes with this many significant digits (the prompt says so), and
    one within 2 % but with fewer digits is told to give more. ``if_infinite``: what an
    infinite answer is told (by default, that something upstream failed).

    Returns
    -------
    NumberSpec
    """
    return NumberSpec(exercise, np.asarray(expected, dtype=float), rtol, atol, unit,
                      tuple(hints), explain, digits, if_infinite)


def _graded(spec, answer):
    """``spec``'s :class:`Result` of ``answer``; a :class:`Probe` gets the spec itself."""
    if isinstance(answer, Probe):
        raise Probed(spec)
    return spec.grade(answer)


class Probe:
    """An answer that asks an exercise's grading for its :class:`NumberSpec`."""


class Probed(Exception):
    """Raised by an exercise's check on a :class:`Probe` (how the hand-out seals an
    exercise); ``.spec`` is the :class:`NumberSpec` it grades by."""

    def __init__(self, spec):
        super().__init__(spec.exercise)
        self.spec = spec


def _shown(a, unit):
    return (f"{float(a):.6g}" if a.ndim == 0 else np.array2string(a, precision=6)) + \
        (f" {unit}" if unit else "")


@dataclass(frozen=True)
class NumberSpec:
    """A numeric exercise as data: the value, its tolerance (``numpy.isclose``'s: |a − v|
    ≤ atol + rtol |v|, element by element), and the wrong answers it names."""

    exercise: str
    expected: np.ndarray
    rtol: float = 1e-3
    atol: float = 0.0
    unit: str = ""
    hints: tuple = ()
    explain: str = ""
    digits: int | None = None
    if_infinite: str = ""

    def candidates(self):
        """The answers this spec names, in the order they are tried: ``(value, rtol, atol,
        message, nearest)``, the message a template with ``{shown}`` for the answer as
        written; the first is the right answer; among the named wrong answers
        (``nearest``) that an answer is close to, the nearest one is told."""
        exp, atol = self.expected, self.atol
        rtol = self.rtol if self.digits is None else max(self.rtol,
                                                         0.6 * 10.0 ** (1 - self.digits))

        def close(x, y):
            return bool(np.allclose(x, y, rtol=rtol, atol=atol))
        out = [(exp, rtol, atol, f"{{shown}}. {self.explain}".strip(), False)]
        out += [(np.asarray(v, dtype=float), rtol, atol, f"{{shown}}: {hint}", True)
                for v, hint in self.hints]
        out += [(factor * exp, rtol, atol, f"{{shown}}: {hint}", True)
                for factor, hint in SLIPS if not close(factor * exp, exp)]
        if self.digits is not None:
            words = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}.get(
                self.digits, self.digits)
            out.append((exp, 2e-2, atol, f"{{shown}} is close: give {words} significant "
                        f"digits", False))
        room = f"{rtol:.2g} relative" if rtol else f"{atol:.2g}"
        out.append((exp, NEAR * rtol, NEAR * atol, f"{{shown}} is close, but outside the "
                    f"tolerance ({room}): check your rounding and the digits you keep, or "
                    f"compute the value instead of reading it off a plot", False))
        return out

    def grade(self, answer) -> Result:
        """The :class:`Result` of ``answer`` (the one decision, made on the value itself)."""
        a, early = _number_answer(self.exercise, answer, self.expected.shape,
                                  self.if_infinite)
        if early:
            return early
        shown = _shown(a, self.unit)
        (exp, rtol, atol, passed, _), *wrong = self.candidates()
        if np.allclose(a, exp, rtol=rtol, atol=atol):
            return Result(self.exercise, "PASS", passed.replace("{shown}", shown))
        # the named wrong answers: where several are within the tolerance (a small angle in
        # radians is nearly d_a itself), the nearest one, in tolerances (the first named of
        # equally near ones); then the near misses, in order
        near = [(float(np.max(np.abs(a - v) / (t + r * np.abs(v)))), k, msg)
                for k, (v, r, t, msg, nearest) in enumerate(wrong)
                if nearest and v.shape == a.shape and np.allclose(a, v, rtol=r, atol=t)]
        if near:
            return Result(self.exercise, "TRY AGAIN", min(near)[2].replace("{shown}", shown))
        for v, r, t, msg, nearest in wrong:
            if not nearest and np.allclose(a, v, rtol=r, atol=t):
                return Result(self.exercise, "TRY AGAIN", msg.replace("{shown}", shown))
        return Result(self.exercise, "TRY AGAIN", f"{shown} is not it; re-read the "
                      f"exercise's hint")

    def sealed(self, salt: str) -> dict:
        """This spec as a student's copy may hold it: the shape, the infinite answer's
        message, and each candidate as the digests of the tolerance cells it covers, with
        what an answer in a cell is told (the message, and the cell's distance from the
        candidate, to pick the nearest named one) encrypted under a key that only an answer
        in that cell gives. No value and no message is in it as text (see
        :class:`SealedNumber`)."""
        out = {"exercise": self.exercise, "shape": list(self.expected.shape),
               "unit": self.unit, "if_infinite": self.if_infinite, "salt": salt,
               "candidates": []}
        for k, (v, rtol, atol, msg, nearest) in enumerate(self.candidates()):
            elements = []
            for i, x in enumerate(np.broadcast_to(v, self.expected.shape).ravel()):
                x, kind = float(x), _kind(float(x), rtol, atol)
                cells = {}
                for cell in _cells_around(x, rtol, atol, kind):
                    far = abs(_centre(cell, rtol, atol, kind) - x) / (atol + rtol * abs(x))
                    told = json.dumps([msg if i == 0 else "", far])
                    cells[_digest(salt, self.exercise, k, i, cell)] = _encrypt(
                        _key(salt, self.exercise, k, i, cell), told)
                elements.append({"kind": kind, "rtol": rtol, "atol": atol, "cells": cells})
            out["candidates"].append({"nearest": nearest, "elements": elements})
        return out


def _number_answer(exercise, answer, shape, if_infinite):
    """``answer`` as a float array of ``shape``, or the early :class:`Result` it gets."""
    if answer is None:
        return None, Result(exercise, "NO ANSWER", "replace `answer = None` by your result")
    if if_infinite and isinstance(answer, float) and math.isinf(answer):
        return None, Result(exercise, "TRY AGAIN", if_infinite)
    a, problem = _as_array(answer, shape)
    return a, (Result(exercise, "TRY AGAIN", problem) if problem else None)


# --- a numeric exercise sealed: the student's copy holds no value ------------------------------
# The real line is cut into cells a quarter of the tolerance wide (on a log scale where the
# relative tolerance rules, a linear one where the absolute does); a candidate answer is
# the set of cells whose centre lies within its tolerance, each stored as a salted digest.
# An answer is graded by the digests of its own cells, so the decision is the spec's to an
# eighth of the tolerance at its edges. The messages are encrypted under a key made from
# the cell, not from the digest. This keeps the values out of the text; it is no lock: a
# student can try every cell, as they can try answers until one passes.

#: cells per tolerance
CELLS = 4


def _kind(x, rtol, atol):
    t = atol + rtol * abs(x)
    if t == 0.0:
        return "exact"
    return "linear" if atol >= rtol * abs(x) else "log"


def _cell(x, rtol, atol, kind):
    if kind == "exact":
        return repr(float(x))
    if kind == "linear":
        return str(math.floor(x / (atol / CELLS)))
    if x == 0.0 or not math.isfinite(x):
        return repr(float(x))
    return f"{'-' if x < 0 else '+'}{math.floor(math.log(abs(x)) / math.log1p(rtol / CELLS))}"


def _centre(cell, rtol, atol, kind):
    """The middle of ``cell`` (its value, for an exact one)."""
    if kind == "exact" or not cell.lstrip("+-").isdigit():
        return float(cell)
    if kind == "linear":
        return (int(cell) + 0.5) * atol / CELLS
    return (-1.0 if cell[0] == "-" else 1.0) * math.exp((int(cell[1:]) + 0.5) *
                                                        math.log1p(rtol / CELLS))


def _cells_around(x, rtol, atol, kind):
    """The cells whose centre lies within x's tolerance, and the cell of x itself."""
    t = atol + rtol * abs(x)
    out = {_cell(x, rtol, atol, kind)}
    if kind == "linear":
        w = atol / CELLS
        out |= {str(k) for k in range(math.floor((x - t) / w), math.floor((x + t) / w) + 1)
                if abs((k + 0.5) * w - x) <= t}
    elif kind == "log" and x != 0.0:
        step = math.log1p(rtol / CELLS)
        lo, hi = max(abs(x) - t, abs(x) * 1e-3), abs(x) + t
        sign = "-" if x < 0 else "+"
        out |= {f"{sign}{k}" for k in range(math.floor(math.log(lo) / step),
                                            math.floor(math.log(hi) / step) + 1)
                if abs(math.exp((k + 0.5) * step) - abs(x)) <= t}
    return out


def _digest(salt, exercise, k, i, cell):
    import hashlib
    return hashlib.sha256(f"{salt}|{exercise}|{k}|{i}|{cell}".encode()).hexdigest()[:20]


def _key(salt, exercise, k, i, cell):
    import hashlib
    return hashlib.sha256(f"message|{salt}|{exercise}|{k}|{i}|{cell}".encode()).digest()


def _stream(key, n):
    import hashlib
    blocks = (hashlib.sha256(key + i.to_bytes(4, "big")).digest() for i in range(n // 32 + 1))
    return b"".join(blocks)[:n]


def _encrypt(key, text):
    import base64
    data = text.encode()
    return base64.b64encode(bytes(a ^ b for a, b in zip(data, _stream(key, len(data))))).decode()


def _decrypt(key, token):
    import base64
    data = base64.b64decode(token)
    return bytes(a ^ b for a, b in zip(data, _stream(key, len(data)))).decode()


@dataclass(frozen=True)
class SealedNumber:
    """A :meth:`NumberSpec.sealed` record, graded: the same verdicts and messages as the
    spec's, to an eighth of the tolerance (at the tolerances' edges, and in which of two
    named wrong answers an answer near both is nearest to)."""

    record: dict

    def grade(self, answer, **context) -> Result:
        """The :class:`Result` of ``answer``; ``context`` is ignored (the record was made
        with the exercise's own inputs)."""
        r = self.record
        a, early = _number_answer(r["exercise"], answer, tuple(r["shape"]), r["if_infinite"])
        if early:
            return early
        shown = _shown(a, r["unit"])
        told = []                   # (nearest?, distance, order, message) of each match
        for k, candidate in enumerate(r["candidates"]):
            elements = candidate["elements"]
            cells = [_cell(float(x), e["rtol"], e["atol"], e["kind"])
                     for x, e in zip(a.ravel(), elements)]
            digests = [_digest(r["salt"], r["exercise"], k, i, c) for i, c in enumerate(cells)]
            if not all(d in e["cells"] for d, e in zip(digests, elements)):
                continue
            said = [json.loads(_decrypt(_key(r["salt"], r["exercise"], k, i, c),
                                        e["cells"][d]))
                    for i, (c, d, e) in enumerate(zip(cells, digests, elements))]
            msg = said[0][0].replace("{shown}", shown)
            if k == 0:
                return Result(r["exercise"], "PASS", msg)
            told.append((not candidate["nearest"], max(f for _, f in said)
                         if candidate["nearest"] else 0.0, k, msg))
        if told:
            return Result(r["exercise"], "TRY AGAIN", min(told)[3])
        return Result(r["exercise"], "TRY AGAIN", f"{shown} is not it; re-read the "
                      f"exercise's hint")


# --- the registry ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Exercise:
    """An exercise's id ("NN.k": notebook and number), title, and its grading."""

    id: str
    title: str
    expected: Callable[..., Any]
    grade: Callable[..., Result]
    context: tuple = field(default=())      # names of the keyword arguments it needs
    placeholder: str = "replace `answer = None` by your result"
    #: the inputs as the lesson builds them (lengths, the model, the controller, …): what
    #: ``notebooks/grade.py`` grades with, whatever the student's kernel holds
    reference: Callable[[], dict] = dict
    points: float = 1.0

    def reference_inputs(self) -> dict:
        """:attr:`reference`'s inputs, built once per process (some run a simulation; a
        class grades the same exercise for every student). A fresh dict each call; the
        values are shared and not to be changed."""
        if self.id not in _REFERENCE_INPUTS:
            _REFERENCE_INPUTS[self.id] = self.reference()
        return dict(_REFERENCE_INPUTS[self.id])

    def grade_reference(self, answer) -> Result:
        """Grade ``answer`` with the exercise's own inputs (:attr:`reference`)."""
        if answer is None:
            return Result(self.id, "NO ANSWER", self.placeholder)
        return self.grade(answer, **self.reference_inputs())


#: the reference inputs built so far, by exercise (:meth:`Exercise.reference_inputs`)
_REFERENCE_INPUTS: dict = {}


EXERCISES: dict[str, Exercise] = {}


def register(id, title, context=(), placeholder=Exercise.placeholder, reference=dict,
             spec=None):
    """Register exercise ``id``: ``placeholder`` is what NO ANSWER says, ``reference()``
    gives the inputs as the lesson builds them, ``context`` names those the check needs.

    A numeric exercise is declared as data: ``spec(*inputs)`` is its reference
    computation, returning the :class:`NumberSpec` (the value, the tolerance, the named
    wrong answers) that grades it, made once for the same inputs (:func:`_remembered`).
    Without ``spec`` this returns a decorator that registers the pair (``expected(**inputs)``,
    ``grade(answer, **inputs)``) of a verifier (an exercise whose answer is the student's
    own law or design)."""
    if spec is not None:
        made = _remembered(spec)

        def expected(*args, **kwargs):
            value = made(*args, **kwargs).expected
            return value.item() if value.ndim == 0 else value

        def grade(answer, *args, **kwargs):
            return _graded(made(*args, **kwargs), answer)
        EXERCISES[id] = Exercise(id, title, expected, grade, tuple(context), placeholder,
                                 reference)
        return spec

    def wrap(pair):
        expected, grade = pair
        EXERCISES[id] = Exercise(id, title, expected, grade, tuple(context), placeholder,
                                 reference)
        return pair
    return wrap


def _remembered(fn, keep=8):
    """``fn(*args, **kwargs)`` computed once for the same arguments (objects compared by
    identity, plain numbers, strings and tuples by value; the arguments kept alive with the
    result; the last ``keep`` calls kept): a lesson's retries and the grader's class need
    one set of a check's runs."""
    seen = []

    def same(x, y):
        return x is y or (isinstance(x, (int, float, str, tuple)) and type(x) is type(y)
                          and x == y)

    def made(*args, **kwargs):
        for a, k, value in seen:
            if len(a) == len(args) and all(same(x, y) for x, y in zip(a, args)) and \
                    k.keys() == kwargs.keys() and all(same(k[n], kwargs[n]) for n in k):
                return value
        value = fn(*args, **kwargs)
        seen[:] = [*seen[-(keep - 1):], (args, kwargs, value)]
        return value
    return made


def check(exercise_id: str, answer, **context) -> Result:
    """Grade ``answer`` to exercise ``exercise_id`` (see :data:`EXERCISES`)."""
    if exercise_id not in EXERCISES:
        raise KeyError(f"exercise_id must be one of {sorted(EXERCISES)}, got {exercise_id!r}")
    ex = EXERCISES[exercise_id]
    missing = [k for k in ex.context if k not in context]
    if missing:
        raise TypeError(f"check({exercise_id!r}, answer, ...) needs the keyword argument(s) "
                        f"{missing}")
    # the value the grader receives (read), so that both decide on the same answer
    answer = read(answer)
    if answer is None:
        return Result(exercise_id, "NO ANSWER", ex.placeholder)
    if isinstance(answer, Unreadable):
        return Result(exercise_id, "TRY AGAIN", f"the answer should be data (a number, an "
                      f"array, a sympy expression, …), not a {answer.type}")
    return ex.grade(answer, **context)


def claim(statement: str, value, expected=None, rtol=None, atol=None, claim_id=None):
    """Assert what the prose says: ``value ≈ expected`` (within ``rtol``/``atol``), or,
    with ``expected`` None, that ``value`` is true. Prints the statement with the
    computed value; raises AssertionError naming the statement when it does not hold.

    With ``claim_id``, ``value`` is compared with that claim of the committed registry
    within the claim's own measured reproducibility (its verdict the same; a smooth value
    within its tolerance; a chaotic one by its verdict alone: see
    :func:`paper_figures.claims.reproducibility.disagreement`), so that the lesson runs on
    any machine whose rounding the recorded spread covers."""
    if claim_id is not None:
        from paper_figures.claims.reproducibility import MEANING, disagreement
        recorded = _registry_measurement(claim_id)
        why = disagreement(recorded, float(np.asarray(value, dtype=float)))
        if why:
            raise AssertionError(f"the notebook's prose says {statement!r}, and the registry's "
                                 f"claim {claim_id!r} does not reproduce: {why}. {MEANING}")
        print(f"✓ {statement}  (computed {float(value):.10g}; registry {recorded.text}, "
              f"{recorded.kind or 'reproducibility not measured'})")
        return
    if expected is None:
        if not bool(value):
            raise AssertionError(f"the notebook's prose says {statement!r}, and it does not "
                                 f"hold any more")
        print(f"✓ {statement}")
        return
    v = np.asarray(value, dtype=float)
    if rtol is None:
        rtol = 1e-2 if atol is None else 0.0     # an atol alone is the whole tolerance
    atol = 0.0 if atol is None else atol
    if not np.allclose(v, expected, rtol=rtol, atol=atol):
        raise AssertionError(f"the notebook's prose says {statement!r}; the code now gives "
                             f"{np.array2string(v, precision=6)}, expected {expected} "
                             f"(rtol {rtol}, atol {atol})")
    print(f"✓ {statement}  (computed {np.array2string(v, precision=6)})")


def _registry_measurement(claim_id: str):
    """The committed measurement of ``claim_id``: from :data:`REGISTRY_FILE` next to this
    file (a hand-out's: the claims its lessons read) or else the repository's
    ``paper_figures/gallery/claims.json``."""
    from paper_figures.claims.registry import from_json
    path = HERE / REGISTRY_FILE
    if not path.exists():
        # the registry the main command writes (python -m paper_figures --all --out
        # paper_figures/gallery), found through the package, wherever this file was copied to
        from paper_figures.readme import GALLERY_JSON as path
    if not path.exists():
        raise FileNotFoundError(f"the claims registry {path} is missing: run "
                                f"python -m paper_figures --all --out paper_figures/gallery")
    measurements = from_json(path)
    if claim_id not in measurements:
        raise KeyError(f"claim_id {claim_id!r} is not in the registry "
                       f"({len(measurements)} claims)")
    return measurements[claim_id]


def registry(claim_id: str) -> float:
    """The value of ``claim_id`` in the committed claims registry (to compare a lesson's
    own run with it, pass ``claim_id`` to :func:`claim`: it uses the claim's tolerance)."""
    return float(_registry_measurement(claim_id).value)



# --- the verifiers: exercises whose answer is the student's own design -------------------

def _ex_01_2():
    def expected(system, x0, y0, parameter_values=None):
        import sympy as sp
        g0 = system.output.subs({system.x[0][i]: x0[0][i] for i in range(system.n)})
        g0 = g0.subs(parameter_values or {})
        return np.asarray(sp.Matrix(g0), dtype=float).ravel() - np.asarray(y0, dtype=float)

    def grade(answer, system, x0, y0, parameter_values=None):
        import sympy as sp

        from theory import LawOrderError, untrackable_target
        if not isinstance(answer, (sp.MatrixBase, list, tuple)):
            return Result("01.2", "TRY AGAIN", f"the law should be a sympy Matrix (or a list) "
                          f"of {system.n} expression(s), got {type(answer).__name__}")
        law = sp.Matrix(answer)
        # the student's own symbols count by name (sp.Symbol('c') for the system's c, whose
        # assumptions may differ)
        known = {s.name: s for s in set().union(*map(set, system.x), *map(set, system.y_star),
                                                 system.parameters)}
        law = law.subs({s: known[s.name] for s in law.free_symbols
                        if s.name in known and s is not known[s.name]})
        if law.shape != (system.n, 1):
            return Result("01.2", "TRY AGAIN", f"the law should have {system.n} row(s), "
                          f"got shape {law.shape}")
        from theory.integrate import SolverSettings
        # a step budget: a law that makes the closed loop stiff or run away stops in a few
        # seconds with a message instead of grinding through the default 500 000 steps
        budget = SolverSettings(method="DOP853", rtol=1e-12, atol=1e-12, max_steps=10_000)
        try:
            cx = untrackable_target(system, law, x0, y0, 5.0, parameter_values, budget)
        except LawOrderError:
            return Result("01.2", "TRY AGAIN", "your law uses ÿ*: Theorem 3.1 is about laws "
                          "that use the target only up to ẏ* (that law tracks, notebook 02)")
        except (ValueError, TypeError) as exc:
            return Result("01.2", "TRY AGAIN", f"the library refused the law: {exc}")
        if cx.status != "ok":
            return Result("01.2", "TRY AGAIN", f"the augmented run stopped ({cx.status}): "
                          f"{cx.integration.message}; try a law that keeps x bounded")
        e0 = expected(system, x0, y0, parameter_values)
        if not np.allclose(cx.expected_error, e0, atol=1e-12) or cx.max_deviation > 1e-7:
            return Result("01.2", "TRY AGAIN", "the error moved: is the law of the form "
                          "(3.2)?")
        return Result("01.2", "PASS", f"your law never catches its target: e ≡ "
                      f"g(x0) − y0 = {e0[0]:.6g} to {cx.max_deviation:.1e} over 5 s")
    return expected, grade


register("01.2", "your own law, and its untrackable target",
          context=("system", "x0", "y0", "parameter_values"),
          placeholder="replace `answer = None` by your law, a sympy Matrix of one "
                      "expression in x, ẋ, y*, ẏ*")(_ex_01_2())


def critical_period(lam1, mu1):
    """T_c = min(2/λ1, 2λ1/μ1): below it the sampled loop of (4.4) with θ̈ held is stable
    (the Jury conditions of its characteristic polynomial)."""
    return min(2 / lam1, 2 * lam1 / mu1)



#: the design task of notebook 05: grasp within this time on the paper's scenario
DESIGN_DEADLINE = 4.0


def _ex_05_3():
    def expected(controller):
        return DESIGN_DEADLINE

    def grade(answer, controller):
        import dataclasses

        from robot.studies.metrics import time_to_grasp
        from robot.simulate import simulate
        from theory import NotHurwitzError, check_hurwitz
        keys = {"lam1", "mu1", "lam2", "T"}
        if not isinstance(answer, dict) or set(answer) != keys:
            return Result("05.3", "TRY AGAIN", f"the answer is a dict with the keys "
                          f"{sorted(keys)}, got {answer!r:.80}")
        try:
            lam1, mu1, lam2, T = (float(answer[k]) for k in ("lam1", "mu1", "lam2", "T"))
        except (TypeError, ValueError):
            return Result("05.3", "TRY AGAIN", "every value must be a number")
        try:
            check_hurwitz((lam1, mu1))
        except NotHurwitzError:
            return Result("05.3", "TRY AGAIN", "s² + λ1 s + μ1 is not Hurwitz: take λ1, μ1 > 0")
        if not lam2 > 0:
            return Result("05.3", "TRY AGAIN", "λ2 must be > 0 for D to decay, (4.7)")
        if not 0 < T < critical_period(lam1, mu1):
            return Result("05.3", "TRY AGAIN", f"T = {T:g} s is not below T_c = "
                          f"min(2/λ1, 2λ1/μ1) = {critical_period(lam1, mu1):.4g} s: the "
                          f"sampled loop is unstable")
        from robot.preflight import whole_periods
        ctrl = dataclasses.replace(controller, lam1=lam1, mu1=mu1, lam2=lam2)
        # the deadline plus the dwell and a margin, in whole periods
        run = simulate(ctrl, whole_periods(DESIGN_DEADLINE + 1.0, T), period=T,
                       hold="acceleration")
        if run.status != "ok":
            return Result("05.3", "TRY AGAIN", f"the run stopped: {run.status} at "
                          f"{run.t[-1]:.2f} s ({run.message})")
        ttg = time_to_grasp(run)
        if ttg is None or ttg > DESIGN_DEADLINE:
            got = "never grasps" if ttg is None else f"grasps at {ttg:.2f} s"
            return Result("05.3", "TRY AGAIN", f"the arm {got}; the deadline is "
                          f"{DESIGN_DEADLINE:g} s (faster poles? a smaller T? what limits "
                          f"d_a?)")
        return Result("05.3", "PASS", f"grasped at {ttg:.2f} s ≤ {DESIGN_DEADLINE:g} s with "
                      f"T = {T:g} s < T_c = {critical_period(lam1, mu1):.3g} s")
    return expected, grade


register("05.3", "design: grasp within the deadline", context=("controller",),
          placeholder="set `answer = dict(lam1=…, mu1=…, lam2=…, T=…)`")(_ex_05_3())


# --- the exercises: the teacher's reference computations, or a hand-out's sealed key -------

def _load_exercises():
    """Register the exercises that are not verifiers: from :data:`REFERENCE_FILE` next to
    this file where it is (the teacher's side), else from :data:`KEY_FILE` (a student's
    hand-out, ``python notebooks/handout.py``)."""
    if (HERE / REFERENCE_FILE).exists():
        import importlib.util
        import sys
        spec = importlib.util.spec_from_file_location("course_exercises",
                                                      HERE / REFERENCE_FILE)
        module = importlib.util.module_from_spec(spec)
        # the reference computations register into this module, under whichever name it
        # was imported (a lesson's ``checks`` beside it, or ``notebooks.checks``)
        module.checks = sys.modules[__name__]
        sys.modules[spec.name] = module
        spec.loader.exec_module(module)
    elif (HERE / KEY_FILE).exists():
        import json
        with open(HERE / KEY_FILE, encoding="utf-8") as fh:
            key = json.load(fh)
        for id, rec in key["exercises"].items():
            EXERCISES[id] = Exercise(id, rec["title"], None, SealedNumber(rec["sealed"]).grade,
                                     tuple(rec["context"]), rec["placeholder"],
                                     points=rec["points"])
    else:
        raise ImportError(f"neither {REFERENCE_FILE} nor {KEY_FILE} is next to {__file__}: "
                          f"copy the course's files with python notebooks/build.py")
    EXERCISES.update(sorted(EXERCISES.copy().items()))


#: the teacher's reference computations, next to this file (not in a student's hand-out)
REFERENCE_FILE = "exercises.py"
#: a hand-out's sealed answer key, next to this file (written by notebooks/handout.py)
KEY_FILE = "answer_key.json"
#: a hand-out's registry: the claims its lessons read (written by notebooks/handout.py)
REGISTRY_FILE = "registry.json"
HERE = Path(__file__).resolve().parent
_load_exercises()
