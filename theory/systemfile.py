"""A system (3.1) described in a small TOML file, read safely (:mod:`theory.parse`).

Format (every expression a string in the file's names: ``q``, ``q__1`` for q^(1), …;
``ystar1``, ``ystar1__1`` …; the parameters)::

    name = "pendulum"
    states = ["x"]
    order = 2
    drift = ["-g*sin(x) - c*x__1"]          # f̃, in x … x^(l-1)
    input_matrix = [["2 + cos(x)"]]          # P(x), n×n
    output = ["x + sin(x)/2"]                # g(x), m ≤ n entries

or, instead of ``drift`` and ``input_matrix``, the system in the form of the arm's
dynamics (4.1), A(x) x^(l) + B(x, …, x^(l-1)) = u (:meth:`TrackingSystem.from_dynamics`;
the Theorem 3.3 law then needs no inverse, and the fraction-free check reaches arms)::

    mass_matrix = [["m*l**2"]]               # A(x), n×n, in x only
    bias = ["m*g*l*sin(x) + c*x__1"]         # B, in x … x^(l-1)

    [parameters]                             # every constant, with its value
    g = 9.81
    c = 0.4

    [run]                                    # optional; these are the defaults
    gains = [3, 2]                           # λ1 … λl, Hurwitz (default: poles −1 … −l)
    x0 = [[0.3], [0.0]]                      # x, ẋ, … at t = 0 (l rows of n)
    y0 = [0.2]                               # y*(0) for Theorem 3.1 (≠ g(x0))
    t_final = 10.0
    shift = [3.141592653589793]              # optional Δ for Theorem 3.2

A law file (``--law``) holds ``law = ["…"]``, n expressions in x … x^(l-1) and
ystar… up to order l − 1 (a law of the form (3.2), the subject of Theorems 3.1/3.2).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import sympy as sp

from .errors import SymbolicSystemError
from .parse import jet_names, parse_expression, state_jet_names
from .system import TrackingSystem, jet_symbols

if sys.version_info >= (3, 11):
    import tomllib
else:                                    # pragma: no cover - Python 3.10
    import tomli as tomllib

__all__ = ["SystemFile", "load_system_file", "load_law_file", "SystemFileError"]

TOP_LEVEL = {"name", "states", "order", "drift", "input_matrix", "mass_matrix", "bias",
             "output", "parameters", "run"}
#: the two ways to give the dynamics: (3.1) or the arm's form (4.1)
FORMS = (("drift", "input_matrix"), ("mass_matrix", "bias"))
RUN_KEYS = {"gains", "x0", "y0", "t_final", "shift"}


class SystemFileError(SymbolicSystemError):
    """A system or law file that cannot be used, naming the field and what was expected."""


@dataclass(frozen=True)
class SystemFile:
    system: TrackingSystem
    parameter_values: dict
    gains: tuple
    x0: np.ndarray
    y0: np.ndarray
    t_final: float
    shift: np.ndarray | None
    source: str = ""
    names: dict = field(default_factory=dict, repr=False)


def _read(path) -> dict:
    p = Path(path)
    if not p.is_file():
        raise SystemFileError(f"file: {str(path)!r} is not a file")
    try:
        return tomllib.loads(p.read_text(encoding="utf-8"))
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise SystemFileError(f"file: {p.name} is not valid TOML ({exc})") from None


def _numbers(value, field_, shape=None):
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise SystemFileError(f"{field_}: expected numbers, got {value!r}") from None
    if not np.all(np.isfinite(arr)):
        raise SystemFileError(f"{field_}: expected finite numbers, got {value!r}")
    if shape is not None and arr.shape != shape:
        raise SystemFileError(f"{field_}: expected shape {shape}, got {arr.shape}")
    return arr


def _list(value, field_):
    if not isinstance(value, list):
        raise SystemFileError(f"{field_}: expected a list, got {type(value).__name__}")
    return value


def load_system_file(path) -> SystemFile:
    """Read and check a system file; every refusal is a :class:`SystemFileError` naming
    the field. Nothing in the file is executed.

    Parameters
    ----------
    path : str or pathlib.Path
        The system file (TOML).

    Returns
    -------
    SystemFile
        The system, its parameters and its ``[run]`` table.
    """
    raw = _read(path)
    unknown = set(raw) - TOP_LEVEL
    if unknown:
        raise SystemFileError(f"file: unknown fields {sorted(unknown)}; expected "
                              f"{sorted(TOP_LEVEL)}")
    for key in ("states", "order", "output"):
        if key not in raw:
            raise SystemFileError(f"{key}: missing (required)")
    given = [form for form in FORMS if set(form) & set(raw)]
    if len(given) != 1 or not set(given[0]) <= set(raw):
        found = sorted(set(raw) & {key for form in FORMS for key in form})
        raise SystemFileError(
            "dynamics: give either drift and input_matrix (the form (3.1)) or mass_matrix and "
            f"bias (the arm's form (4.1)), one pair complete; got {found}")
    order = raw["order"]
    if not isinstance(order, int) or isinstance(order, bool) or not 1 <= order <= 6:
        raise SystemFileError(f"order: expected an integer l from 1 to 6, got {order!r}")
    states = _list(raw["states"], "states")
    if not states or not all(isinstance(s, str) and s.isidentifier() and "__" not in s
                             and not s.startswith("ystar") for s in states):
        raise SystemFileError(f"states: expected names such as \"q1\" (letters, digits, _; "
                              f"no '__', not ystar…), got {states!r}")
    params = raw.get("parameters", {})
    if not isinstance(params, dict):
        raise SystemFileError("parameters: expected a table of name = number")
    values = {}
    for k, v in params.items():
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)):
            raise SystemFileError(f"parameters.{k}: expected a finite number, got {v!r}")
        if not k.isidentifier() or k in states:
            raise SystemFileError(f"parameters: {k!r} is not a valid, new name")
        values[sp.Symbol(k)] = v
    names = state_jet_names(jet_symbols(states, order)) | {str(p): p for p in values}

    def column(key, rows=None):
        items = _list(raw[key], key)
        if rows is not None and len(items) != rows:
            raise SystemFileError(f"{key}: {len(items)} entries; expected {rows} (one per "
                                  f"state)")
        return [parse_expression(e, names, f"{key}[{i}]") for i, e in enumerate(items)]

    def square(key):
        rows = _list(raw[key], key)
        if len(rows) != n or not all(isinstance(r, list) and len(r) == n for r in rows):
            raise SystemFileError(f"{key}: expected {n} rows of {n} expressions (square n×n), "
                                  f"got {[len(r) if isinstance(r, list) else r for r in rows]}")
        return [[parse_expression(e, names, f"{key}[{i}][{j}]") for j, e in enumerate(r)]
                for i, r in enumerate(rows)]

    n = len(states)
    output = column("output")
    name = str(raw.get("name", Path(path).stem))
    if given[0] == ("drift", "input_matrix"):
        system = TrackingSystem(states, column("drift", n), square("input_matrix"), output,
                                order, parameters=tuple(values), name=name)
    else:
        system = TrackingSystem.from_dynamics(states, square("mass_matrix"),
                                              column("bias", n), output, order,
                                              parameters=tuple(values), name=name)
    run = raw.get("run", {})
    if not isinstance(run, dict) or set(run) - RUN_KEYS:
        raise SystemFileError(f"run: unknown fields {sorted(set(run) - RUN_KEYS)}; expected "
                              f"{sorted(RUN_KEYS)}")
    # default: the poles −1, −2, …, −l ((3, 2) for l = 2, the paper's)
    default = np.poly(-np.arange(1.0, order + 1))[1:].tolist()
    gains = tuple(_numbers(run.get("gains", default), "run.gains", (order,)).tolist())
    x0 = _numbers(run.get("x0", [[0.1] * n] + [[0.0] * n] * (order - 1)), "run.x0",
                  (order, n))
    m = system.m
    y0 = _numbers(run.get("y0", [0.0] * m), "run.y0", (m,))
    t_final = run.get("t_final", 10.0)
    if not (isinstance(t_final, (int, float)) and not isinstance(t_final, bool)
            and 0 < t_final <= 1e4):
        raise SystemFileError(f"run.t_final: expected a number of seconds in (0, 1e4], got "
                              f"{t_final!r}")
    shift = _numbers(run["shift"], "run.shift", (n,)) if "shift" in run else None
    return SystemFile(system, values, gains, x0, y0, float(t_final), shift,
                      source=str(path), names=jet_names(system) | {str(p): p for p in values})


def load_law_file(path, sf: SystemFile) -> sp.Matrix:
    """The law of a law file, in the names of ``sf``'s system.

    Parameters
    ----------
    path : str or pathlib.Path
        The law file (TOML, ``law = ["…"]``, n expressions).
    sf : SystemFile
        The loaded system whose names the law uses.

    Returns
    -------
    sympy.Matrix (n, 1)
    """
    raw = _read(path)
    if set(raw) != {"law"}:
        raise SystemFileError(f"law file: expected exactly one field, law = [...]; got "
                              f"{sorted(raw)}")
    items = _list(raw["law"], "law")
    n = sf.system.n
    if len(items) != n:
        raise SystemFileError(f"law: {len(items)} entries; expected {n} (one per input)")
    return sp.Matrix([parse_expression(e, sf.names, f"law[{i}]") for i, e in enumerate(items)])
