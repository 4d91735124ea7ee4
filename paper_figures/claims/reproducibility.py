"""How far each claim's value reproduces, measured: the registry recomputed under changes at
the level of rounding, the spread kept as the claim's tolerance, the value classified by kind.

A value computed on another machine differs from the committed one by rounding: another
CPU's BLAS kernel sums in another order, the other backend of the dynamics evaluates the
same expressions in another order. How much that moves a value depends on the value: Fig. 2's
worst error moves by 1e-12 relative, some maxima of d_a in the Fig. 3 sweep by up to 5e-7, a
run that loses tracking by tens of per cent. So each claim carries its own measured
reproducibility, and everything that compares with ``claims.json`` (the snapshot test, the
lessons' asserted prose) or prints its values (the report, the README's blocks, the tables)
uses it.

The changes (:data:`VARIANTS`), each a full ``python -m paper_figures --all --no-cache`` run:

``coretype_prescott``, ``coretype_sandybridge``
    OpenBLAS's kernels of two other CPUs (``OPENBLAS_CORETYPE``): another machine's rounding
    on this one.
``generated``
    the pure-Python backend of the dynamics (``ZH_BACKEND=generated``) instead of LLVM.
``python_stepped``
    the held-Q periods integrated by SciPy's DOP853 stepped from Python
    (``ZH_INTEGRATOR=DOP853``) instead of Hairer's DOP853 in Fortran: the same method and
    tolerances, another implementation of its step control.
``reference_law``
    the paper's law computed through numpy (:mod:`robot.law`, ``ZH_LAW=reference``)
    instead of the one compiled call per sample of :mod:`robot.compiled_law`: the same
    equations, another order of operations and another solve of J⁺.
``theta0_shift``
    θ0 moved by 1e-12 rad in every joint (a change below any physical meaning).

Kinds, decided from the measured values (:func:`classify`), never from a claim's name:

``smooth``
    the relative spread is at most :data:`SMOOTH_SPREAD`; compared within
    max(:data:`SAFETY` × spread, :data:`FLOOR`) relative.
``rounding-level``
    in every run the value is within :data:`ROUNDING_LEVEL` (relative) of the same integer
    (0 for a residual, 1 for a ratio) without being it: what lies past the integer is
    rounding and the solver's error. Printed as a bound ("< 1e-10", "1 (to 1e-10)"); only
    its verdict is compared.
``amplified``
    a spread between :data:`SMOOTH_SPREAD` and :data:`CHAOTIC_SPREAD`: the run amplified
    rounding far more than a smooth function of the inputs would, yet not without bound.
    Compared within :data:`SAFETY` × spread; printed with the digits the spread leaves. (Not
    the dead zone's switching, as measured on the Fig. 3 sweep's runs at T = 0.04 s with θ̈
    held and 0.03 s with Q held: the LLVM and pure-Python runs take the same dead-zone
    decision at every sample; their difference grows in bursts, the largest, ×790 in one
    period, where d_a jumps from 0.145 to 0.223 with (4.9) active, at 7.32 s in the first
    run; tests/test_reproducibility.py checks both.)
``chaotic``
    a relative spread of at least :data:`CHAOTIC_SPREAD` (a run that loses tracking): no
    digit past the first one or two means anything. Printed with those; only the verdict is
    compared.

Integers (a count of examples, of runs) that are the same in every run are ``smooth`` with
spread 0.

``python -m paper_figures.claims.reproducibility`` runs the variants and writes
``paper_figures/gallery/reproducibility.json``; the main command then copies each claim's
kind and tolerance into ``claims.json`` and rounds the numbers of its detail to the digits
their own spread supports (:func:`round_numbers`).
"""
from __future__ import annotations

import argparse
import json
import math
import os
import platform
import re
import subprocess
import sys
import time
from pathlib import Path

from .registry import shorten, supported_digits

__all__ = ["VARIANTS", "KINDS", "SAFETY", "FLOOR", "SMOOTH_SPREAD", "CHAOTIC_SPREAD",
           "ROUNDING_LEVEL", "ROUNDING_ROOM", "MEANING", "DOCUMENTS", "RECORD", "classify",
           "disagreement", "compare", "annotate", "study", "environment", "load_record",
           "apply_record", "skeleton", "number_digits", "round_numbers", "document_digits",
           "round_document", "first_differing_digit", "main"]

ROOT = Path(__file__).resolve().parents[2]
#: the committed record of the study
RECORD = ROOT / "paper_figures" / "gallery" / "reproducibility.json"

KINDS = ("smooth", "rounding-level", "amplified", "chaotic")
#: a tolerance is this many times the measured spread (a handful of runs is a small sample)
SAFETY = 10.0
#: the smallest relative tolerance of a smooth value
FLOOR = 1e-9
#: the largest relative spread of a smooth value
SMOOTH_SPREAD = 1e-8
#: the smallest relative spread of a chaotic value
CHAOTIC_SPREAD = 1e-2
#: a value this close (relative) to an integer it is not is that integer plus rounding
ROUNDING_LEVEL = 1e-6

#: name → (environment overrides, θ0 shift in rad)
VARIANTS = {
    "coretype_prescott": ({"OPENBLAS_CORETYPE": "Prescott"}, 0.0),
    "coretype_sandybridge": ({"OPENBLAS_CORETYPE": "Sandybridge"}, 0.0),
    "generated": ({"ZH_BACKEND": "generated"}, 0.0),
    "python_stepped": ({"ZH_INTEGRATOR": "DOP853"}, 0.0),
    "reference_law": ({"ZH_LAW": "reference"}, 0.0),
    "theta0_shift": ({}, 1e-12),
}

_NUMBER = re.compile(r"(?<![\w.])[−-]?\d+(?:\.\d+)?(?:e[+−-]?\d+)?(?![\w.])")


def _float(s: str) -> float:
    return float(s.replace("−", "-"))


def _finite(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _integer_near(v: float):
    """The integer ``v`` is within :data:`ROUNDING_LEVEL` of (relative to max(1, |v|)), if
    it is not that integer itself; else None."""
    r = round(v)
    if v != r and abs(v - r) <= ROUNDING_LEVEL * max(1.0, abs(v)):
        return float(r)
    return None


def classify(reference, others, threshold=None) -> dict:
    """The kind and tolerance of a value computed as ``reference`` here and as ``others``
    under the variants.

    Parameters
    ----------
    reference : float or None
        The value of the reference run.
    others : sequence of float or None
        The same value under each variant.
    threshold : float, optional
        The claim's threshold (unused by the rule; recorded beside it).

    Returns
    -------
    dict
        ``kind`` (one of :data:`KINDS`), ``spread`` (the largest relative difference to
        ``reference``; absolute where ``reference`` is 0), ``tolerance`` (relative, what a
        comparison allows; for a rounding-level value the bound it is printed with) and
        ``integer`` (the integer a rounding-level value sits at).

    Examples
    --------
    >>> classify(0.0278, [0.0278 * (1 + 3e-13), 0.0278])["kind"]
    'smooth'
    >>> classify(2.25e-11, [2.26e-11])["kind"], classify(2.25e-11, [2.26e-11])["tolerance"]
    ('rounding-level', 1e-10)
    >>> classify(0.2230194, [0.2230193])["kind"]
    'amplified'
    >>> classify(11.33, [9.26, 12.09])["kind"]
    'chaotic'
    """
    values = [reference] + list(others)
    finite = [v for v in values if _finite(v)]
    if len(finite) != len(values):
        # a missing or infinite value (a run whose stop is the result): it reproduces if
        # every run gives the same
        same = all(v == reference or (v is None and reference is None) for v in values)
        return dict(kind="smooth" if same else "chaotic", spread=0.0 if same else math.inf,
                    tolerance=FLOOR if same else math.inf, integer=None)
    nearest = {_integer_near(v) if _integer_near(v) is not None else
               (float(v) if abs(v) <= ROUNDING_LEVEL else None) for v in finite}
    if None not in nearest and len(nearest) == 1 and any(v != round(v) for v in finite):
        (integer,) = nearest
        dev = max(abs(v - integer) for v in finite)
        bound = 10.0 ** math.ceil(math.log10(dev)) if dev > 0 else 0.0
        if bound == dev:
            bound *= 10.0
        return dict(kind="rounding-level", spread=dev, tolerance=bound,
                    integer=integer if integer != 0 else 0.0)
    scale = abs(reference)
    spread = max(abs(v - reference) for v in finite) / (scale if scale > 0 else 1.0)
    if spread <= SMOOTH_SPREAD:
        kind = "smooth"
    elif spread < CHAOTIC_SPREAD:
        kind = "amplified"
    else:
        kind = "chaotic"
    return dict(kind=kind, spread=spread, tolerance=max(SAFETY * spread, FLOOR), integer=None)


def skeleton(text: str) -> str:
    """``text`` with every number replaced by "#": what must be the same in every run.

    Parameters
    ----------
    text : str
        A detail or a table line.

    Returns
    -------
    str
    """
    return _NUMBER.sub("#", text)


def _numbers(text: str) -> list:
    return [_float(m.group()) for m in _NUMBER.finditer(text)]


def number_digits(reference: str, others) -> list | None:
    """For each number in ``reference`` (a detail text), the significant digits its spread
    over ``others`` (the same text from the variants) supports, or None where a number does
    not move; None if the texts differ other than in their numbers.

    Parameters
    ----------
    reference : str
        The text of the reference run.
    others : sequence of str
        The same text from each variant.

    Returns
    -------
    list of (int or None), or None
    """
    skel = skeleton(reference)
    if any(skeleton(o) != skel for o in others):
        return None
    ref = _numbers(reference)
    rows = [_numbers(o) for o in others]
    out = []
    for i, v in enumerate(ref):
        dev = max((abs(r[i] - v) for r in rows), default=0.0)
        if dev == 0:
            out.append(None)
        else:
            out.append(supported_digits(dev / abs(v)) if v != 0 else 1)
    return out


def round_numbers(text: str, digits) -> str:
    """``text`` with its i-th number shortened to ``digits[i]`` significant digits (None:
    left as it is); ``digits`` None leaves the text unchanged.

    Parameters
    ----------
    text : str
        A detail or a table line.
    digits : list of (int or None), or None
        From :func:`number_digits`; of another length than the text's numbers: unchanged.

    Returns
    -------
    str

    Examples
    --------
    >>> round_numbers("late error 11.33 m, self-motion 161–868 rad/s", [2, None, 1])
    'late error 11 m, self-motion 161–900 rad/s'
    """
    if digits is None:
        return text
    matches = list(_NUMBER.finditer(text))
    if len(matches) != len(digits):
        return text
    out, last = [], 0
    for m, d in zip(matches, digits):
        out.append(text[last:m.start()])
        out.append(m.group() if d is None else shorten(m.group(), d))
        last = m.end()
    out.append(text[last:])
    return "".join(out)


def annotate(measurements: dict, record: dict) -> dict:
    """``measurements`` (``{id: Measurement}``) with each one's kind, spread and tolerance
    from ``record`` (:func:`load_record`) and its detail's numbers cut to the digits their
    spread supports; a claim the record does not hold is left as it is (kind None).

    A rounding-level value is printed below a bound: the recorded one, or the next power of
    ten above this run's value where that is larger (a bound is never printed that the value
    exceeds).

    Parameters
    ----------
    measurements : dict
        ``{claim id: paper_figures.claims.registry.Measurement}``.
    record : dict
        :func:`load_record`.

    Returns
    -------
    dict
    """
    from dataclasses import replace
    out = {}
    for cid, m in measurements.items():
        r = record.get(cid)
        if r is None or m is None:
            out[cid] = m
            continue
        tolerance = _value(r["tolerance"])
        if r["kind"] == "rounding-level" and m.value is not None and math.isfinite(m.value):
            dev = abs(m.value - (r["integer"] or 0.0))
            while dev >= tolerance:
                tolerance *= 10.0
        out[cid] = replace(m, kind=r["kind"], spread=_value(r["spread"]), tolerance=tolerance,
                           integer=r["integer"],
                           detail=round_numbers(m.detail, r["detail_digits"]))
    return out


#: how far past its printed bound a rounding-level value may come before it is no longer
#: taken for rounding (a residual of 1e-13 recorded below 1e-12 may reach 1e-10)
ROUNDING_ROOM = 100.0


def first_differing_digit(a: float, b: float) -> int:
    """The first significant digit (1-based) in which ``a`` and ``b`` differ, 17 if none.

    Parameters
    ----------
    a, b : float
        Two values.

    Returns
    -------
    int

    Examples
    --------
    >>> first_differing_digit(0.2669290175435141, 0.26692901936), first_differing_digit(2.0, 2.0)
    (9, 17)
    """
    # the digits themselves, not the numbers rounded to each length (0.25 and 0.25000005
    # round to "2e-01" and "3e-01" at one digit)
    (ma, ea), (mb, eb) = (f"{abs(x):.16e}".split("e") for x in (a, b))
    if ea != eb or (a < 0) != (b < 0):
        return 1 if a != b else 17
    for i, (x, y) in enumerate(zip(ma.replace(".", ""), mb.replace(".", "")), 1):
        if x != y:
            return i
    return 17


def disagreement(recorded, value, verdict=None) -> str | None:
    """Why ``value`` (and ``verdict``, if given) does not reproduce the ``recorded``
    measurement within its own reproducibility, or None if it does.

    The verdict must be the same (computed from ``value`` by the claim's rule when not
    given). Then, by the recorded kind: a smooth or amplified value within its
    relative tolerance; a rounding-level one within :data:`ROUNDING_ROOM` × its bound of its
    integer; a chaotic one nothing more. A claim whose reproducibility is not measured yet
    (kind None) is compared within :data:`FLOOR`.

    Parameters
    ----------
    recorded : paper_figures.claims.registry.Measurement
        The committed measurement (``claims.json``).
    value : float or None
        The value computed now.
    verdict : str, optional
        The verdict computed now.

    Returns
    -------
    str or None
        A sentence for the failure message, naming both values to the digit they differ
        in and the tolerance.
    """
    from .registry import verdict as rule_verdict
    v = None if value is None else float(value)
    now = verdict if verdict is not None else rule_verdict(recorded.rule, v, recorded.threshold)
    was = recorded.value
    if now != recorded.verdict:
        return (f"the verdict is now {now!r} (value {v!r}), the registry's "
                f"{recorded.verdict!r} (value {was!r})")
    if v is None or was is None or not (math.isfinite(v) and math.isfinite(was)):
        return None if v == was else f"the value is now {v!r}, the registry's {was!r}"
    kind = recorded.kind
    if kind == "chaotic":
        return None
    if kind == "rounding-level":
        room = ROUNDING_ROOM * recorded.tolerance
        if abs(v - (recorded.integer or 0.0)) <= room:
            return None
        return (f"the value {v!r} is no longer within {room:.0e} of {recorded.integer or 0:g} "
                f"(the registry: {was!r}, a rounding-level value below {recorded.tolerance:.0e})")
    tol = recorded.tolerance if kind is not None and recorded.tolerance else FLOOR
    if abs(v - was) <= tol * max(abs(was), 1e-300) or v == was:
        return None
    digit = first_differing_digit(v, was)
    what = f"a {kind} value" if kind else "a value whose reproducibility is not measured yet"
    by = f"{abs(v - was) / abs(was):.1e} relative" if was else f"{abs(v):.1e}"
    return (f"the value is now {v:.{digit + 1}g}, the registry's {was:.{digit + 1}g}: they "
            f"differ from significant digit {digit} on, by {by}, and the registry's "
            f"tolerance is {tol:.0e} ({what})")


#: what a failed comparison means, for the messages of the tests and the lessons
MEANING = ("Either the code changed this result, or this machine's rounding moves it more "
           "than the spread measured in paper_figures/gallery/reproducibility.json (rerun "
           "python -m paper_figures.claims.reproducibility to measure it here).")


def compare(recorded: dict, fresh: dict) -> list:
    """Every way the ``fresh`` measurements fail to reproduce the ``recorded`` ones, as
    sentences (empty if they reproduce): the same claims, each with the same verdict,
    reading, unit, rule, threshold and group, its detail the same but for its numbers
    (:func:`skeleton`), its value as :func:`disagreement` allows.

    Parameters
    ----------
    recorded : dict
        ``{claim id: Measurement}``, the committed ones.
    fresh : dict
        The same, computed now.

    Returns
    -------
    list of str
    """
    problems = []
    if list(recorded) != list(fresh):
        problems.append(f"the claims differ: missing {sorted(set(recorded) - set(fresh))}, "
                        f"new {sorted(set(fresh) - set(recorded))}")
    for cid in recorded.keys() & fresh.keys():
        old, new = recorded[cid], fresh[cid]
        for name in ("reading", "unit", "rule", "threshold", "group"):
            if getattr(old, name) != getattr(new, name):
                problems.append(f"{cid}: {name} {getattr(old, name)!r} → {getattr(new, name)!r}")
        if skeleton(old.detail) != skeleton(new.detail):
            problems.append(f"{cid}: detail {old.detail!r} → {new.detail!r}")
        why = disagreement(old, new.value, new.verdict)
        if why:
            problems.append(f"{cid}: {why}")
    return problems


def environment() -> dict:
    """What computed the values: Python, the numerical packages, the BLAS and its kernel,
    the CPU.

    Returns
    -------
    dict
        What ``claims.json`` stores as ``_environment``.
    """
    from importlib import metadata

    def version(name):
        try:
            return metadata.version(name)
        except metadata.PackageNotFoundError:
            return None
    blas = {}
    try:
        from threadpoolctl import threadpool_info
        # numpy and scipy each load a BLAS of their own; which one threadpoolctl lists
        # first depends on what was imported first: all of them, in a fixed order
        keys = ("internal_api", "version", "architecture")
        found = sorted({tuple(str(i.get(k)) for k in keys) for i in threadpool_info()
                        if i.get("user_api") == "blas"})
        if found:
            blas = [dict(zip(keys, f)) for f in found]
    except ImportError:
        pass
    cpu = platform.processor() or platform.machine()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    from robot.backends import default_backend
    from robot.controller import law_choice
    from robot.paper import PERIOD
    from robot.simulate import period_settings
    return {"python": platform.python_version(),
            **{name: version(name) for name in ("numpy", "scipy", "sympy", "symengine",
                                                  "pin", "control")},
            "blas": blas, "OPENBLAS_CORETYPE": os.environ.get("OPENBLAS_CORETYPE"),
            "backend": default_backend(), "integrator": period_settings(PERIOD).method,
            "law": law_choice(), "cpu": cpu, "platform": platform.platform()}


def study(reference: dict, variants: dict) -> dict:
    """The record: for each claim of ``reference`` (``{id: claim dict}`` as in claims.json),
    its kind and tolerance from ``variants`` (``{variant name: {id: claim dict}}``), the
    values and the digits of its detail's numbers.

    A verdict that differs between the runs is recorded (``verdicts_agree``) and makes the
    claim chaotic whatever its spread: such a claim is not a result (none is, today).

    Parameters
    ----------
    reference : dict
        The reference run's claims.json, parsed.
    variants : dict
        ``{variant name: claims.json parsed}``.

    Returns
    -------
    dict
        ``{claim id: {kind, spread, tolerance, integer, values, verdict, verdicts_agree,
        detail_digits}}``.
    """
    out = {}
    for cid, m in reference.items():
        if cid.startswith("_"):
            continue
        others = {name: runs[cid] for name, runs in variants.items() if cid in runs}
        values = [_value(o["value"]) for o in others.values()]
        rec = classify(_value(m["value"]), values, m.get("threshold"))
        verdicts = {name: o["verdict"] for name, o in others.items()}
        if any(v != m["verdict"] for v in verdicts.values()):
            rec.update(kind="chaotic")
        rec.update(values={"reference": _value(m["value"]),
                           **{n: _value(o["value"]) for n, o in others.items()}},
                   verdict=m["verdict"], verdicts_agree=all(v == m["verdict"]
                                                            for v in verdicts.values()),
                   detail_digits=number_digits(m["detail"],
                                               [o["detail"] for o in others.values()]))
        out[cid] = rec
    return out


#: the tables the main command writes with --all, rounded line by line like a detail
DOCUMENTS = ("imperfections.md", "robustness.md", "comparison.md")


def document_digits(reference: str, others) -> list:
    """For each line of ``reference`` (a table), :func:`number_digits` over the same line of
    each of ``others``; None for a line whose words differ in some run (or a text of
    another length).

    Parameters
    ----------
    reference : str
        The table of the reference run.
    others : sequence of str
        The same table from each variant.

    Returns
    -------
    list
        One entry per line.
    """
    lines = reference.splitlines()
    rows = [o.splitlines() for o in others]
    if any(len(r) != len(lines) for r in rows):
        return [None] * len(lines)
    return [number_digits(line, [r[i] for r in rows]) for i, line in enumerate(lines)]


def round_document(text: str, digits) -> str:
    """``text`` with each line's numbers cut as :func:`document_digits` recorded (``digits``
    None, or of another length than the text: unchanged).

    Parameters
    ----------
    text : str
        A table as the main command wrote it.
    digits : list or None
        Its record.

    Returns
    -------
    str
    """
    lines = text.splitlines()
    if digits is None or len(digits) != len(lines):
        return text
    end = "\n" if text.endswith("\n") else ""
    return "\n".join(round_numbers(line, d) for line, d in zip(lines, digits)) + end


def _value(v):
    return float(v) if v in ("inf", "-inf") else v


def load_record(path=RECORD, part="claims") -> dict:
    """``{claim id: record}`` from the committed study ({} if there is none, or while the
    study itself runs: ``ZH_NO_RECORD=1``, so that a variant's details and tables come
    unrounded and their spread shows); with ``part="documents"``, ``{table file: digits
    per line}``.

    Parameters
    ----------
    path : path-like
        The record (default :data:`RECORD`).
    part : {"claims", "documents"}
        Which part.

    Returns
    -------
    dict
    """
    path = Path(path)
    if not path.exists() or os.environ.get("ZH_NO_RECORD") == "1":
        return {}
    return json.loads(path.read_text(encoding="utf-8")).get(part, {})


def _run(name: str, out: Path, env_extra: dict, shift: float) -> Path:
    # the record this study replaces must not round what the variants write
    env = {**os.environ, **env_extra, "MPLBACKEND": "Agg", "ZH_NO_RECORD": "1"}
    if shift:
        # θ0 is one array object, read wherever a run starts: moved in place before any
        # run, in one process (a pool's workers would import it afresh)
        code = ("import sys, robot.paper as p; p.THETA0 += %r; "
                "from paper_figures.__main__ import main; "
                "sys.exit(main(['--all', '--no-cache', '--jobs', '1', '--out', %r]))"
                % (shift, str(out)))
        cmd = [sys.executable, "-c", code]
    else:
        cmd = [sys.executable, "-m", "paper_figures", "--all", "--no-cache", "--out", str(out)]
    t0 = time.perf_counter()
    done = subprocess.run(cmd, env=env, capture_output=True, text=True)
    if done.returncode != 0:
        raise RuntimeError(f"variant {name!r} failed ({' '.join(cmd[:3])} …):\n"
                           f"{done.stderr[-2000:]}")
    print(f"{name}: {time.perf_counter() - t0:.0f} s", flush=True)
    return out / "claims.json"


def _strict(obj):
    """±∞ as the strings "inf"/"-inf" (strict JSON), everywhere in ``obj``."""
    if isinstance(obj, float) and math.isinf(obj):
        return "inf" if obj > 0 else "-inf"
    if isinstance(obj, dict):
        return {k: _strict(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_strict(v) for v in obj]
    return obj


def _claims(path: Path) -> dict:
    return json.loads(Path(path).read_text(encoding="utf-8"))


def apply_record(gallery: Path = RECORD.parent) -> int:
    """Carry the record into the committed gallery: each claim's kind, spread and tolerance
    into claims.json (keeping the environment that computed the values), the report, the
    tables' digits, the README's and docs' marked blocks.

    Parameters
    ----------
    gallery : pathlib.Path
        The gallery folder.

    Returns
    -------
    int
        0.
    """
    from .registry import environment_of, from_json, to_json

    from ..readme import update_documents
    from ..report import write_report
    path = gallery / "claims.json"
    measurements = annotate(from_json(path), load_record())
    to_json(measurements, path, environment=environment_of(path))
    write_report(gallery / "report.md", measurements)
    tables = load_record(part="documents")
    for name in DOCUMENTS:
        if (gallery / name).exists():
            text = (gallery / name).read_text(encoding="utf-8")
            (gallery / name).write_text(round_document(text, tables.get(name)),
                                        encoding="utf-8")
    update_documents()
    print(f"{path}, report.md, the tables and the marked blocks carry {RECORD.name}")
    return 0


def main(argv=None) -> int:
    """``python -m paper_figures.claims.reproducibility`` (see the module docstring).

    Parameters
    ----------
    argv : list of str, optional
        The arguments (default ``sys.argv[1:]``).

    Returns
    -------
    int
        The exit code.
    """
    parser = argparse.ArgumentParser(prog="python -m paper_figures.claims.reproducibility",
                                     description=__doc__.split("\n\n")[0])
    parser.add_argument("--runs", type=Path, default=Path("reproducibility_runs"),
                        help="folder of the variants' runs, one subfolder each (default "
                             "./reproducibility_runs)")
    parser.add_argument("--reference", type=Path, default=None,
                        help="the reference claims.json (default: a fresh run, "
                             "RUNS/reference)")
    parser.add_argument("--reuse", action="store_true",
                        help="read RUNS/NAME/claims.json where it exists instead of rerunning")
    parser.add_argument("--also", action="append", default=[], metavar="NAME=PATH",
                        help="one more variant: a claims.json computed elsewhere (another "
                             "machine, the previously committed gallery); repeatable")
    parser.add_argument("--out", type=Path, default=RECORD, help=f"default {RECORD}")
    parser.add_argument("--apply", action="store_true",
                        help="only carry the committed record into the gallery (its "
                             "claims.json, report.md, tables and the documents' marked "
                             "blocks) without recomputing anything, and exit")
    args = parser.parse_args(argv)
    if args.apply:
        return apply_record()
    args.runs.mkdir(parents=True, exist_ok=True)
    todo = {"reference": ({}, 0.0)} if args.reference is None else {}
    todo.update(VARIANTS)
    paths = {}
    for name, (env_extra, shift) in todo.items():
        path = args.runs / name / "claims.json"
        paths[name] = path if (args.reuse and path.exists()) else \
            _run(name, args.runs / name, env_extra, shift)
    reference = _claims(args.reference or paths.pop("reference"))
    extra = {}
    for item in args.also:
        name, sep, path = item.partition("=")
        if not sep or not Path(path).is_file():
            parser.error(f"--also takes NAME=PATH with PATH a claims.json, got {item!r}")
        extra[name] = Path(path)
    runs = {n: _claims(p) for n, p in {**paths, **extra}.items() if n != "reference"}
    record = study(reference, runs)
    ref_dir = Path(args.reference).parent if args.reference else args.runs / "reference"
    documents = {}
    for name in DOCUMENTS:
        texts = [p.parent / name for p in paths.values()] + \
            [p.parent / name for p in extra.values()]
        if (ref_dir / name).exists():
            documents[name] = document_digits(
                (ref_dir / name).read_text(encoding="utf-8"),
                [t.read_text(encoding="utf-8") for t in texts if t.exists()])
    doc = {"about": "python -m paper_figures.claims.reproducibility: each claim's value under "
                    "the variants, its kind and tolerance (paper_figures/claims/"
                    "reproducibility.py)",
           "variants": {**{n: {"environment": e, "theta0_shift": s}
                           for n, (e, s) in VARIANTS.items()},
                        **{n: {"claims": str(p), "made by": runs[n].get("_environment")}
                           for n, p in extra.items()}},
           "safety": SAFETY, "floor": FLOOR, "environment": environment(),
           "claims": record, "documents": documents}
    args.out.write_text(json.dumps(_strict(doc), indent=1, ensure_ascii=False,
                                   allow_nan=False) + "\n", encoding="utf-8")
    counts = {k: sum(r["kind"] == k for r in record.values()) for k in KINDS}
    print(f"{args.out}: {len(record)} claims; " + ", ".join(f"{k} {n}" for k, n in
                                                            counts.items()))
    split = [k for k, r in record.items() if not r["verdicts_agree"]]
    if split:
        print("verdicts that differ between the runs: " + ", ".join(split))
    return 0


if __name__ == "__main__":
    sys.exit(main())
