"""Grading helpers of the course notebooks: exercise checks and asserted claims.

Three functions are used in the notebooks:

``check(exercise_id, answer, **context)``
    compares a student's answer with a value computed here independently (a closed form
    where one exists: a = 2 l2 sin(Δ/2), T_c = min(2/λ1, 2λ1/μ1), the constant error
    −c/μ1, …) and returns a :class:`Result` that displays as one line: ``PASS``,
    ``TRY AGAIN`` with a hint (a wrong sign, a factor of 2, degrees for radians, … are
    recognised and named) or ``NO ANSWER`` while the answer is still the placeholder
    ``None``. A check never raises on a wrong answer.

``registry(claim_id)``
    the value of a claim in the committed registry (``paper_figures/gallery/claims.json``);
    to check a notebook's run against the number the report prints, pass ``claim_id`` to
    ``claim``, which compares within the claim's measured reproducibility.

``claim(statement, value, expected=None, rtol=..., atol=...)``
    asserts a number or comparison that the notebook's prose states (default tolerance
    rtol = 1e-2; an ``atol`` alone is the whole tolerance), so that an edit that changes
    the outputs fails the notebook (the tests run every notebook). Every
    number in a notebook's prose appears in the statement of one of its claims
    (``tests/test_notebooks.py`` checks this).

Each exercise is an :class:`Exercise` in :data:`EXERCISES`: ``expected(**context)`` gives
the right answer, ``grade(answer, **context)`` the :class:`Result`. The notebooks import
this module from their own folder (``python notebooks/build.py`` copies it next to the
student and teacher versions).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Callable

import numpy as np

__all__ = ["check", "claim", "registry", "Result", "Exercise", "EXERCISES", "compare_number",
           "plain_reader", "from_plain", "read", "parse_srepr", "Unreadable"]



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


def compare_number(exercise, answer, expected, rtol=1e-3, atol=0.0, unit="", hints=(),
                   explain="", digits=None):
    """Grade a number (or an array) against ``expected``; returns a :class:`Result`.

    ``hints``: exercise-specific wrong answers, pairs (value, hint), tried before the
    generic :data:`SLIPS`. ``explain``: a sentence added to a PASS. ``digits``: a value
    computed by hand passes with this many significant digits (the prompt says so), and
    one within 2 % but with fewer digits is told to give more.
    """
    if digits is not None:
        rtol = max(rtol, 0.6 * 10.0 ** (1 - digits))
    if answer is None:
        return Result(exercise, "NO ANSWER", "replace `answer = None` by your result")
    exp = np.asarray(expected, dtype=float)
    a, problem = _as_array(answer, exp.shape)
    if problem:
        return Result(exercise, "TRY AGAIN", problem)

    def close(x, y):
        return bool(np.allclose(x, y, rtol=rtol, atol=atol))

    shown = (f"{float(a):.6g}" if a.ndim == 0 else np.array2string(a, precision=6)) + \
        (f" {unit}" if unit else "")
    if close(a, exp):
        return Result(exercise, "PASS", f"{shown}. {explain}".strip())
    # the exercise's own wrong answers, then the generic slips; where several are within
    # the tolerance (a small angle in radians is nearly d_a itself), the nearest one
    candidates = [(np.asarray(value, dtype=float), hint) for value, hint in hints]
    candidates += [(factor * exp, hint) for factor, hint in SLIPS
                   if not close(factor * exp, exp)]
    near = [(float(np.max(np.abs(a - v) / np.maximum(np.abs(v), 1e-300))), k, hint)
            for k, (v, hint) in enumerate(candidates) if v.shape == a.shape and close(a, v)]
    if near:
        return Result(exercise, "TRY AGAIN", f"{shown}: {min(near)[2]}")
    if digits is not None and np.allclose(a, exp, rtol=2e-2, atol=atol):
        words = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six"}.get(digits, digits)
        return Result(exercise, "TRY AGAIN", f"{shown} is close: give {words} significant "
                      f"digits")
    if np.allclose(a, exp, rtol=NEAR * rtol, atol=NEAR * atol):
        room = f"{rtol:.2g} relative" if rtol else f"{atol:.2g}"
        return Result(exercise, "TRY AGAIN", f"{shown} is close, but outside the tolerance "
                      f"({room}): check your rounding and the digits you keep, or compute "
                      f"the value instead of reading it off a plot")
    return Result(exercise, "TRY AGAIN", f"{shown} is not it; re-read the exercise's hint")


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


def _exercise(id, title, context=(), placeholder=Exercise.placeholder, reference=dict):
    """Register the pair (``expected(**context)``, ``grade(answer, **context)``) as
    exercise ``id``; ``placeholder`` is what NO ANSWER says; ``reference()`` gives the
    context as the lesson builds it."""
    def wrap(pair):
        expected, grade = pair
        EXERCISES[id] = Exercise(id, title, expected, grade, tuple(context), placeholder,
                                 reference)
        return pair
    return wrap


# --- the inputs each lesson passes to its checks (what the grader uses) ---------------------

def _paper_controller():
    from robot.controller import VelocityAccelerationController
    from robot.model import paper_robot
    return VelocityAccelerationController(paper_robot())


def _pendulum_context():
    from theory.examples import pendulum
    ex = pendulum()
    return dict(system=ex.system, x0=ex.x0, y0=ex.y0, parameter_values=ex.parameter_values)


def _two_link_context():
    from theory.examples import two_link_arm
    return dict(l2=two_link_arm().workspace_bound / 2)        # a = 2 l2 for Δ = (0, π)


def _gravity_context():
    from robot.model import paper_robot
    th, _ = np.random.default_rng(0).normal(size=(2, 6))    # lesson 03's random state
    return dict(model=paper_robot(), theta=th)


def _free_fall_context():
    """Lesson 03's state: the arm falling freely from θ0 at rest, at 0.3 × 2 s."""
    from scipy.integrate import solve_ivp

    from robot import dynamics
    from robot.model import paper_robot
    from robot.paper import THETA0
    model = paper_robot()

    def free_motion(t, s):
        return np.concatenate([s[6:], dynamics.forward_dynamics(model, s[:6], s[6:],
                                                                np.zeros(6))])
    t_end = 2.0
    sol = solve_ivp(free_motion, (0, t_end), np.concatenate([THETA0, np.zeros(6)]),
                    method="DOP853", rtol=1e-10, atol=1e-10, dense_output=True)
    state = sol.sol(0.3 * t_end)
    return dict(model=model, theta=state[:6], dtheta=state[6:])


def _scenario_context(**extra):
    """The paper's controller, and ``extra`` (the horizon, …)."""
    def context():
        return dict(controller=_paper_controller(), **extra)
    return context


def _model_and_controller():
    ctrl = _paper_controller()
    return dict(model=ctrl.model, controller=ctrl)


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
    """The committed measurement of ``claim_id`` (``paper_figures/gallery/claims.json``)."""
    # the registry the main command writes (python -m paper_figures --all --out
    # paper_figures/gallery), found through the package, wherever this file was copied to
    from paper_figures.readme import GALLERY_JSON
    from theory.claims import from_json
    if not GALLERY_JSON.exists():
        raise FileNotFoundError(f"the claims registry {GALLERY_JSON} is missing: run "
                                f"python -m paper_figures --all --out paper_figures/gallery")
    measurements = from_json(GALLERY_JSON)
    if claim_id not in measurements:
        raise KeyError(f"claim_id {claim_id!r} is not in the registry "
                       f"({len(measurements)} claims)")
    return measurements[claim_id]


def registry(claim_id: str) -> float:
    """The value of ``claim_id`` in the committed claims registry (to compare a lesson's
    own run with it, pass ``claim_id`` to :func:`claim`: it uses the claim's tolerance)."""
    return float(_registry_measurement(claim_id).value)


# --- notebook 01 ----------------------------------------------------------------------------

def _ex_01_1():
    def expected(c=0.6, mu1=2.0):
        return -c / mu1                          # ë + λ1 ė + μ1 e = −c at rest: e = −c/μ1

    def grade(answer, c=0.6, mu1=2.0, lam1=5.0):
        e = expected(c, mu1)
        return compare_number("01.1", answer, e, rtol=5e-3, unit="",
                              hints=[(c, "that is c itself: divide by the stiffness μ1"),
                                     (-c / (2 * mu1), "at rest ė = ë = 0, so μ1 e = −c"),
                                     (-c / lam1, "that is −c/λ1: at rest ė = 0, so λ1 "
                                      "drops out and μ1 e = −c")],
                              explain="The PD law's acceleration error constant is μ1.")
    return expected, grade


_exercise("01.1", "the constant error of a PD law on a parabola",
          reference=lambda: dict(c=1.5, mu1=4.0))(_ex_01_1())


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


_exercise("01.2", "your own law, and its untrackable target",
          context=("system", "x0", "y0", "parameter_values"), reference=_pendulum_context,
          placeholder="replace `answer = None` by your law, a sympy Matrix of one "
                      "expression in x, ẋ, y*, ẏ*")(_ex_01_2())


def _ex_01_3():
    def expected(l2, angle=math.pi / 2):
        return 2 * l2 * math.sin(angle / 2)      # a chord of the circle of radius l2

    def grade(answer, l2, angle=math.pi / 2):
        # a hand computation: four significant digits pass (the prompt says so)
        exp = expected(l2, angle)
        return compare_number("01.3", answer, exp, rtol=1e-6, digits=4, unit="m",
                                hints=[(2 * l2, "that is the bound for Δ = (0, π); here the "
                                        "elbow turns by π/2"),
                                       (l2, "the tip moves along a chord of the circle of "
                                        "radius l2, not its radius"),
                                       (2 * l2 * math.sin(45.0), "sin takes radians: the "
                                        "half-angle is π/4, not 45"),
                                       (2 * l2 * math.sin(90.0 / 2), "sin takes radians: the "
                                        "half-angle is π/4, not 45")],
                                explain="a = 2 l2 sin(π/4) = √2 l2, whatever q.")
    return expected, grade


_exercise("01.3", "the bound a for Δ = (0, π/2)", context=("l2",),
          reference=_two_link_context)(_ex_01_3())


# --- notebook 02 ----------------------------------------------------------------------------

def _ex_02_1():
    def expected(gains=(1.0, 1.0, 2.0)):
        import sympy as sp
        z = sp.Symbol("z")
        roots = sp.Poly(z**3 + sum(g * z**(2 - i) for i, g in enumerate(gains)), z).nroots(n=30)
        return float(max(sp.re(r) for r in roots))

    def grade(answer, gains=(1.0, 1.0, 2.0)):
        r = expected(gains)
        return compare_number("02.1", answer, r, rtol=1e-6,
                              hints=[(-r, "the sign is wrong: that is minus the largest real "
                                      "part; which root is the problem, the one furthest "
                                      "right?"),
                                     (float(np.roots([1, *gains]).real.min()),
                                      "that is the real root, the stable one; the largest "
                                      "real part belongs to the complex pair"),
                                     (float(np.abs(np.roots([1, *gains]).imag).max()),
                                      "that is the imaginary part of the complex pair; the "
                                      "answer is its real part")],
                              explain="a complex pair in the right half-plane: not Hurwitz "
                              "(the Hurwitz determinant λ1λ2 − λ3 = −1 < 0 says so too).")
    return expected, grade


_exercise("02.1", "the unstable root of z³ + z² + z + 2")(_ex_02_1())


def _tc(lam1, mu1):
    return min(2 / lam1, 2 * lam1 / mu1)         # the Jury conditions of the sampled loop


def _ex_02_2():
    def expected():
        return np.array([_tc(4, 3), _tc(2, 5)])

    def grade(answer):
        e = expected()
        return compare_number("02.2", answer, e, rtol=1e-3, unit="s",
                              hints=[(e[::-1], "the two values are swapped: (4, 3) first"),
                                     ([1 / 4, 1 / 2], "that is 1/λ1; the condition is "
                                      "T < 2/λ1 (and T < 2λ1/μ1)"),
                                     ([2 / 3, 2 / 5], "that is 2/μ1; look at both Jury "
                                      "conditions: T < 2/λ1 and T < 2λ1/μ1")],
                              explain="T_c = min(2/λ1, 2λ1/μ1): 0.5 s and 0.8 s.")
    return expected, grade


_exercise("02.2", "two critical sampling periods")(_ex_02_2())


def _ex_02_3():
    def expected():
        return 1.0          # the held p̈* is late by ≈ T/2: an error first order in T

    def grade(answer):
        return compare_number("02.3", answer, 1.0, rtol=0.0, atol=0.05,
                              hints=[(2.0, "second order would mean the lag came from a "
                                      "truncation error; the held feedforward is late by "
                                      "about T/2, a first-order effect"),
                                     (0.5, "fit log(lag) against log(T), not lag against T²")],
                              explain="first order: the feedforward is late by about T/2.")
    return expected, grade


_exercise("02.3", "the exponent of the steady lag in T")(_ex_02_3())


# --- notebook 03 ----------------------------------------------------------------------------

def _ex_03_1():
    def expected(last_link=0.8):
        return 2 * last_link        # Δ = π about the last axis mirrors p across it

    def grade(answer, last_link=0.8):
        return compare_number("03.1", answer, expected(last_link), rtol=1e-6, unit="m",
                              hints=[(1.0, "that is the paper arm's 2l; build the arm with "
                                      "l6 = 0.8"),
                                     (last_link, "that is the last link's length l; the "
                                      "turn by π mirrors p across the axis: 2l")],
                              explain="2l, at every configuration.")
    return expected, grade


_exercise("03.1", "the 2l property of another arm",
          reference=lambda: dict(last_link=0.8))(_ex_03_1())


def _ex_03_2():
    def expected(model, theta):
        from robot import dynamics
        return dynamics.bias_forces(model, np.asarray(theta, float), np.zeros(model.dof))

    def grade(answer, model, theta):
        e = expected(model, theta)
        return compare_number("03.2", answer, e, rtol=1e-5, atol=1e-6, unit="N·m",
                              hints=[(np.zeros_like(e), "zeros are B(θ, 0) of a weightless "
                                      "arm; with gravity, B(θ, 0) is gravity's torque"),
                                     (e[::-1], "the six numbers are in reverse order: joint 1 "
                                      "first")],
                              explain="B(θ, 0) = ∂V/∂θ: at rest only gravity is left.")
    return expected, grade


_exercise("03.2", "B(θ, 0) as the gradient of V", context=("model", "theta"),
          reference=_gravity_context)(_ex_03_2())


def _ex_03_3():
    def expected(model, theta, dtheta):
        from robot import dynamics
        # dT/dt = −dV/dt = −(∂V/∂θ)·θ̇ = −B(θ, 0)·θ̇ when Q = 0
        return -float(dynamics.bias_forces(model, np.asarray(theta, float),
                                           np.zeros(model.dof)) @ np.asarray(dtheta, float))

    def grade(answer, model, theta, dtheta):
        from robot import dynamics
        kinetic = dynamics.kinetic_energy(model, np.asarray(theta, float),
                                          np.asarray(dtheta, float))
        return compare_number("03.3", answer, expected(model, theta, dtheta), rtol=1e-4,
                              unit="W", hints=[(kinetic, "that is T itself, in joules; the "
                                                "exercise asks its rate dT/dt")],
                              explain="dT/dt = −B(θ, 0)·θ̇ = −dV/dt.")
    return expected, grade


_exercise("03.3", "the power balance dT/dt = −dV/dt",
          context=("model", "theta", "dtheta"), reference=_free_fall_context)(_ex_03_3())


# --- runs the checks share --------------------------------------------------------------

#: the runs of the simulation checks, for the objects they were made for, so that a check's
#: expected answer and its grading, and a second try, need one set of runs
_RUNS: list = []


def _remembered(fn):
    """``fn(*args)`` computed once for the same arguments (objects compared by identity,
    the arguments kept alive with the result; the last 8 calls are kept)."""
    def wrapped(*args):
        for f, a, value in _RUNS:
            if f is fn and len(a) == len(args) and all(x is y or (
                    isinstance(x, (int, float, str, tuple)) and type(x) is type(y) and x == y)
                    for x, y in zip(a, args)):
                return value
        value = fn(*args)
        _RUNS[:] = [*_RUNS[-7:], (fn, args, value)]
        return value
    return wrapped


# --- notebook 04 ----------------------------------------------------------------------------

def _ex_04_1():
    def expected(d_a=0.1):
        return math.degrees(2 * math.asin(d_a / 2))   # chord 2 sin(ψ/2) = d_a

    def grade(answer, d_a=0.1):
        e = expected(d_a)
        return compare_number("04.1", answer, e, rtol=1e-6, digits=4, unit="°",
                              hints=[(math.degrees(math.asin(d_a)), "sin ψ = d_a is the "
                                      "perpendicular distance; ‖n* − n‖ is the chord, "
                                      "2 sin(ψ/2)"),
                                     (math.degrees(d_a), "d_a is not the angle itself: "
                                      "d_a = 2 sin(ψ/2)"),
                                     (d_a, "that is d_a; the angle is ψ = 2 asin(d_a/2), in "
                                      "degrees")],
                              explain="ψ = 2 asin(d_a/2): below 6° as the paper says.")
    return expected, grade


_exercise("04.1", "the angle of d_a = 0.1")(_ex_04_1())


def _ex_04_2():
    def expected(model, controller, lam2=4.0):
        from robot import kinematics
        from robot.paper import PHI0, THETA0
        n, _, _ = kinematics.pointing(model, THETA0, PHI0)
        d = controller.target.jet(0.0)[0] - kinematics.gripper_root(model, THETA0)
        D0 = 0.5 * float(np.sum((d / np.linalg.norm(d) - n) ** 2))
        return math.log(D0 / controller.D_s) / lam2   # D = D0 exp(−λ2 t) while active

    def grade(answer, model, controller, lam2=4.0):
        e = expected(model, controller, lam2)
        return compare_number("04.2", answer, e, rtol=1e-3, unit="s",
                              hints=[(2 * e, "a factor of 2 too late: that is the time for "
                                      "λ2 = 2, the paper's gain; use λ2 = 4"),
                                     (lam2 * e, "that is ln(D(0)/D_s); divide by λ2")],
                              explain="D(t) = D(0) e^{−λ2 t} until D = D_s.")
    return expected, grade


_exercise("04.2", "the first switch for λ2 = 4",
          context=("model", "controller"), reference=_model_and_controller)(_ex_04_2())



def _ex_04_3():
    @_remembered
    def _ends(controller, t_final):
        from robot.simulate import simulate
        from robot.studies.variants import NullSpaceDamping, variant_of
        damped = simulate(variant_of(controller, NullSpaceDamping, null_damping=2.0), t_final,
                          hold="torque")
        paper = simulate(controller, t_final, hold="torque")
        return float(damped.err[-1]), float(paper.err[-1]), float(damped.err.max())

    def expected(controller, t_final):
        return _ends(controller, t_final)[0]

    def grade(answer, controller, t_final):
        e, undamped, worst = _ends(controller, t_final)
        return compare_number("04.3", answer, e, rtol=1e-6, unit="m",
                              hints=[(undamped, "that is the paper's run, without damping; "
                                      "use variant_of(ctrl, NullSpaceDamping, "
                                      "null_damping=2.0)"),
                                     (worst, "that is the largest error of the damped run; "
                                      "the exercise asks the one at the end, err[-1]")],
                              explain="the damping removes the self-motion that made the "
                              "Coriolis torques turn inside each period.")
    return expected, grade


_exercise("04.3", "the Q-held error with null-space damping k = 2",
          context=("controller", "t_final"),
          reference=_scenario_context(t_final=10.0))(_ex_04_3())


# --- notebook 05 ----------------------------------------------------------------------------

STRICT = dict(radius=0.01, direction=0.08, dwell=1.0)


def _ex_05_1():
    @_remembered
    def _times(controller, t_final, period):
        from robot.studies.metrics import GraspCriterion, time_to_grasp
        from robot.preflight import whole_periods
        from robot.simulate import simulate
        run = simulate(controller, whole_periods(t_final, period), period=period,
                       hold="acceleration")
        paper_period = simulate(controller, t_final, hold="acceleration")
        return [math.inf if t is None else t for t in
                (time_to_grasp(run, GraspCriterion(**STRICT)), time_to_grasp(run),
                 time_to_grasp(paper_period, GraspCriterion(**STRICT)))]

    def expected(controller, t_final, period=0.01):
        return _times(controller, t_final, period)[0]

    def grade(answer, controller, t_final, period=0.01):
        strict, default, at_paper_period = _times(controller, t_final, period)
        if answer is None:
            return Result("05.1", "NO ANSWER", "replace `answer = None` by your result (a "
                          "time_to_grasp of None means no grasp: answer math.inf then)")
        if strict != math.inf and isinstance(answer, (int, float)) and math.isinf(answer):
            return Result("05.1", "TRY AGAIN", "under the strict criterion the run does grasp:"
                          " apply GraspCriterion(radius=0.01, direction=0.08, dwell=1.0) to "
                          "the run at T = 0.01 s")
        if strict == math.inf:
            ok = isinstance(answer, float) and answer == math.inf
            return Result("05.1", "PASS" if ok else "TRY AGAIN",
                          "no grasp under the strict criterion" if ok else
                          "under the strict criterion there is no grasp: answer math.inf")
        hints = [(default, "that is the time-to-grasp under the default criterion; use "
                  "r = 0.01 m, d = 0.08 and a dwell of 1 s")]
        if at_paper_period != math.inf:
            hints.append((at_paper_period, "that is the run at the paper's T = 0.05 s; the "
                          "exercise asks T = 0.01 s"))
        # sample times: a float32 or a rounded print of one passes, the next sample does not
        return compare_number("05.1", answer, strict, rtol=1e-6, unit="s",
                              hints=hints + [(strict + period, "one period late: the grasp "
                                              "time is the first sample of the dwell")])
    return expected, grade


_exercise("05.1", "time-to-grasp under a stricter criterion",
          context=("controller", "t_final"), reference=_scenario_context(t_final=10.0),
          placeholder="replace `answer = None` by the time-to-grasp in seconds (math.inf if "
                      "there is none)")(_ex_05_1())


def _ex_05_2():
    @_remembered
    def _grasps(controller, t_final, values):
        import dataclasses

        from robot.studies.metrics import time_to_grasp
        from robot.simulate import simulate
        best = {}
        for lam2 in values:
            r = simulate(dataclasses.replace(controller, lam2=lam2), t_final,
                         hold="acceleration")
            ttg = time_to_grasp(r)
            best[lam2] = math.inf if ttg is None else ttg
        return best

    def expected(controller, t_final, values=(1.0, 2.0, 4.0, 8.0)):
        best = _grasps(controller, t_final, tuple(values))
        return min(best, key=best.get)

    def grade(answer, controller, t_final, values=(1.0, 2.0, 4.0, 8.0)):
        best = _grasps(controller, t_final, tuple(values))
        e = min(best, key=best.get)
        wrong = [(max(values), "the largest λ2 makes d_a fall fastest, but time-to-grasp waits "
                  "for the sampled saw-tooth of d_a to stay below d for a whole dwell"),
                 (2.0, "2 is the paper's λ2; did you time the runs, or assume the paper's "
                  "choice is the best?"),
                 (max(best, key=best.get), "that λ2 grasps last, not first"),
                 (best[e], "that is the earliest time-to-grasp; the answer is the λ2 that "
                  "gives it")]
        return compare_number("05.2", answer, e, rtol=1e-9,
                              hints=[w for w in wrong if w[0] != e],
                              explain="the fastest decay is not the earliest grasp.")
    return expected, grade


_exercise("05.2", "the λ2 with the earliest grasp", context=("controller", "t_final"),
          reference=_scenario_context(t_final=10.0))(_ex_05_2())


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
        if not 0 < T < _tc(lam1, mu1):
            return Result("05.3", "TRY AGAIN", f"T = {T:g} s is not below T_c = "
                          f"min(2/λ1, 2λ1/μ1) = {_tc(lam1, mu1):.4g} s: the sampled loop "
                          f"is unstable")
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
                      f"T = {T:g} s < T_c = {_tc(lam1, mu1):.3g} s")
    return expected, grade


_exercise("05.3", "design: grasp within the deadline", context=("controller",),
          reference=_scenario_context(),
          placeholder="set `answer = dict(lam1=…, mu1=…, lam2=…, T=…)`")(_ex_05_3())


# --- notebook 06 ----------------------------------------------------------------------------

def _ex_06_1():
    def expected(poles, x0, y0):
        import control
        K = control.place(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]),
                          list(poles))
        return float(K[0, 0] * (y0 - x0))

    def grade(answer, poles, x0, y0):
        import control
        e = expected(poles, x0, y0)
        K = control.place(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]),
                          list(poles))
        return compare_number("06.1", answer, e, rtol=1e-9, unit="m/s²",
                              hints=[(float(K[0, 1] * (y0 - x0)), "that uses K₂, the "
                                      "velocity gain; on the target ė = 0, so only the "
                                      "position gain K₁ acts"),
                                     (float(K[0, 0]), "K₁ alone: multiply by the constant "
                                      "error the target keeps, y0 − x0")],
                              explain="the law commands ẍ = −K₁(x − y*) with the error "
                                      "frozen: the target must accelerate at that rate.")
    return expected, grade


_exercise("06.1", "the acceleration of python-control's untrackable target",
          context=("poles", "x0", "y0"),
          reference=lambda: dict(poles=(-2.0, -3.0), x0=0.5, y0=0.0))(_ex_06_1())


def _ex_06_2():
    def _amp(lam1, mu1, radius, omega, sign=-1.0, power=2):
        return radius * omega**power / abs(mu1 + sign * omega**2 + 1j * lam1 * omega)

    def expected(lam1, mu1, radius, omega):
        return float(_amp(lam1, mu1, radius, omega))

    def grade(answer, lam1, mu1, radius, omega):
        e = expected(lam1, mu1, radius, omega)
        return compare_number("06.2", answer, e, rtol=1e-6, digits=4, unit="m",
                              hints=[(_amp(lam1, mu1, 1.0, omega), "that is the lag per metre "
                                      "of radius: multiply by R"),
                                     (_amp(lam1, mu1, radius, omega, sign=+1.0),
                                      "(jω)² = −ω²: the real part is μ1 − ω²"),
                                     (_amp(lam1, mu1, radius, omega, power=1),
                                      "the forcing is p̈*, of amplitude Rω², not Rω")],
                              explain="without p̈* the error equation is forced by p̈*, "
                                      "and the lag never decays (Theorem 3.1).")
    return expected, grade


_exercise("06.2", "the steady lag of (4.4) without p̈*",
          context=("lam1", "mu1", "radius", "omega"),
          reference=lambda: dict(lam1=4.0, mu1=4.0, radius=4.0, omega=math.pi / 2))(_ex_06_2())


def _ex_06_3():
    def _lost(controller, fractions, t_final):
        return _lost_runs(controller, tuple(fractions), t_final)

    @_remembered
    def _lost_runs(controller, fractions, t_final):
        from robot.simulate import simulate
        from robot.studies.degradation import LOSS_FACTOR
        from robot.studies.imperfect import TorqueLimited
        nominal = simulate(controller, t_final)
        peak = np.abs(nominal.Q).max(axis=0)
        ref = nominal.err[nominal.t >= t_final - 2.0].max()
        lost = {}
        for f in fractions:
            r = simulate(TorqueLimited(controller, f * peak), t_final)
            late = r.err[r.t >= r.t[-1] - 2.0].max()
            lost[f] = r.status != "ok" or late > LOSS_FACTOR * ref
        return lost

    def expected(controller, fractions, t_final=10.0):
        lost = [f for f, gone in _lost(controller, fractions, t_final).items() if gone]
        return max(lost) if lost else math.inf

    def grade(answer, controller, fractions, t_final=10.0):
        lost = _lost(controller, fractions, t_final)
        gone = [f for f, g in lost.items() if g]
        e = max(gone) if gone else math.inf
        kept = [f for f, g in lost.items() if not g]
        hints = ([(min(gone), "that is the smallest fraction at which tracking is lost; the "
                   "question asks for the largest")] if gone and min(gone) != e else [])
        hints += [(f, "tracking is kept there (late error within ten times the nominal "
                   "run's)") for f in kept]
        if e != math.inf:
            hints.append((1 - e, "that is the share cut off the peak; the answer is the "
                          "fraction f that is kept"))
        # fractions 1 % apart: a float32 of the right one passes, a neighbour does not
        return compare_number("06.3", answer, e, rtol=1e-6, hints=hints,
                              explain="on this reconstruction the held-Q loop has almost "
                                      "no torque to spare.")
    return expected, grade


_exercise("06.3", "the largest torque limit at which tracking is lost",
          context=("controller", "fractions"),
          reference=_scenario_context(fractions=(0.99, 0.98, 0.97, 0.95)))(_ex_06_3())
