"""A registry of claims: what the paper says, what the package measures, and the verdict.

Every number and verdict that a reader sees (the reproduction report, the README's
result tables, the notebooks' statements) comes from a :class:`Claim` evaluated into a
:class:`Measurement`. No verdict is written by hand: it follows from the measured value,
the threshold and the claim's rule.

The rules:

``"below"``
    holds when value < threshold (e.g. max d_a after 2.5 s < 0.1)
``"at_most"``
    holds when value ≤ threshold (e.g. a deviation within a tolerance)
``"at_least"``
    holds when value ≥ threshold (e.g. inf ‖y − y*‖ ≥ a)
``"erratum"``
    the value measures how far the statement *as printed* is off; above the threshold the
    verdict is "print corrected", otherwise "holds as printed"
``"new"``
    a result the paper does not state: "new result" (threshold optional, for the margin
    only)

A value that could not be measured (None or NaN: a run too short, a study not run) gets
"not measured", whatever the rule. The margin is value − threshold; for "below" and
"at_most" a negative margin is the room left.

This module knows nothing of the robot or the figures: the registry's claims are declared
beside it (:mod:`paper_figures.claims.paper`, :mod:`paper_figures.claims.beyond`), and the
notebooks' checks (``notebooks/checks.py``) read the same records.
"""
from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from typing import Callable, Mapping

__all__ = ["Claim", "Measurement", "RULES", "VERDICTS", "verdict", "evaluate", "to_json",
           "from_json"]

RULES = ("below", "at_most", "at_least", "erratum", "new")
VERDICTS = ("holds", "does not hold", "print corrected", "holds as printed", "new result",
            "not measured")


def verdict(rule: str, value, threshold=None) -> str:
    """The verdict of ``rule`` for a measured ``value`` (see the module docstring).

    Parameters
    ----------
    rule : str
        One of :data:`RULES`.
    value : float or None
        The measured value (None or NaN: not measured).
    threshold : float, optional
        The bound the rule compares with (every rule but "new" needs one).

    Returns
    -------
    str
        One of :data:`VERDICTS`.

    Examples
    --------
    >>> verdict("below", 0.01, 0.02), verdict("at_least", 0.01, 0.02), verdict("new", 3.0)
    ('holds', 'does not hold', 'new result')
    """
    if rule not in RULES:
        raise ValueError(f"rule must be one of {RULES}, got {rule!r}")
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "not measured"
    if rule == "new":
        return "new result"
    if threshold is None:
        raise ValueError(f"rule {rule!r} needs a threshold")
    if rule == "below":
        return "holds" if value < threshold else "does not hold"
    if rule == "at_most":
        return "holds" if value <= threshold else "does not hold"
    if rule == "at_least":
        return "holds" if value >= threshold else "does not hold"
    return "print corrected" if value > threshold else "holds as printed"


def format_value(value, fmt: str) -> str:
    """``value`` formatted with ``fmt`` (a format spec such as ".3f"), or "—" if missing."""
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "—"
    if fmt.endswith("d"):
        return format(int(round(value)), fmt)
    return format(value, fmt)


def format_against(value, fmt: str, threshold=None) -> str:
    """``value`` formatted with ``fmt``, with as many more digits as it takes for the printed
    number to sit on the same side of ``threshold`` as the value itself (so 0.100213 with
    ".3g" against 0.1 prints 0.1002, not a "0.1" that reads as equal to the bound).

    Parameters
    ----------
    value : float or None
        The value.
    fmt : str
        Its format spec (".3g", ".4f", ".1e", "d", …).
    threshold : float, optional
        The bound the value is judged against.

    Returns
    -------
    str
    """
    text = format_value(value, fmt)
    if (threshold is None or value is None or fmt.endswith("d") or not math.isfinite(value)
            or value == threshold or not fmt[:1] == "." or not fmt[1:-1].isdigit()):
        return text
    side = math.copysign(1.0, value - threshold)
    digits, kind = int(fmt[1:-1]), fmt[-1]
    while digits < 17:
        shown = float(text)
        if shown != threshold and math.copysign(1.0, shown - threshold) == side:
            return text
        digits += 1
        text = format(value, f".{digits}{kind}")
    return text


def supported_digits(spread: float, cap: int = 17) -> int:
    """The significant digits a value of relative ``spread`` supports: the last one shown is
    the first that the spread can change (at least 1, at most ``cap``).

    Examples
    --------
    >>> supported_digits(0.068), supported_digits(0.27), supported_digits(3e-7)
    (2, 1, 7)
    """
    if not spread > 0:
        return cap
    if math.isinf(spread):
        return 1
    return max(1, min(cap, math.ceil(-math.log10(spread))))


def significant_digits(text: str) -> int:
    """The significant digits of a printed number ("0.0278" → 3, "1.0e-08" → 2, "380" → 2)."""
    mantissa = text.strip().lstrip("−-+").split("e")[0]
    # the trailing zeros of an integer are placeholders ("380" has two digits)
    digits = (mantissa.replace(".", "") if "." in mantissa else mantissa.rstrip("0")).lstrip("0")
    return max(1, len(digits))


def shorten(text: str, digits: int) -> str:
    """The printed number ``text`` cut to ``digits`` significant digits in its own style
    (fixed or exponent); never lengthened.

    Examples
    --------
    >>> shorten("11.33", 2), shorten("868", 1), shorten("2.2537860e-11", 3), shorten("0.06", 5)
    ('11', '900', '2.25e-11', '0.06')
    """
    if significant_digits(text) <= digits:
        return text
    sign = text[0] if text[0] in "−-" else ""
    v = abs(float(text.replace("−", "-")))
    if "e" in text:
        return sign + format(v, f".{digits - 1}e")
    r = float(f"{v:.{digits}g}")
    places = max(0, digits - 1 - math.floor(math.log10(r))) if r else 0
    return sign + format(r, f".{places}f")


def shorten_against(text: str, digits: int, threshold=None) -> str:
    """:func:`shorten`, unless the shortened number would sit on the threshold or across it
    (then the shortest that does not)."""
    if threshold is None:
        return shorten(text, digits)
    value = float(text.replace("−", "-"))
    for d in range(digits, significant_digits(text) + 1):
        short = shorten(text, d)
        shown = float(short.replace("−", "-"))
        if shown != threshold and (shown > threshold) == (value > threshold):
            return short
    return text


@dataclass(frozen=True)
class Claim:
    """One statement of the paper (or a result of this package) and how it is measured.

    Parameters
    ----------
    id : str
        Stable identifier (used in claims.json and the README's marked blocks).
    paper : str
        What the paper says, in a few words.
    source : str
        Where: section, equation or figure ("Fig. 3", "Theorem 3.1", "not in the paper").
    quantity : str
        What is measured ("max d_a for t > 2.5 s").
    measure : callable
        A module-level function ``measure(results)`` returning the value (float) or
        ``(value, detail)`` with a short text computed from the results.
    unit : str
        Unit of the value ("" for dimensionless).
    rule : str
        One of :data:`RULES`.
    threshold : float or None
        The bar the rule compares with.
    reading : mapping
        The conditions the value applies to (hold mode, period, reconstruction,
        integrator tolerance ...).
    fmt : str
        Format spec of the value in tables and the README.
    group : str
        Which results the measure needs ("main", or a study computed only with ``--all``).
    """

    id: str
    paper: str
    source: str
    quantity: str
    measure: Callable
    unit: str = ""
    rule: str = "new"
    threshold: float | None = None
    reading: Mapping = field(default_factory=dict)
    fmt: str = ".3g"
    group: str = "main"

    def __post_init__(self):
        if self.rule not in RULES:
            raise ValueError(f"claim {self.id}: rule must be one of {RULES}, got {self.rule!r}")
        if self.rule not in ("new",) and self.threshold is None:
            raise ValueError(f"claim {self.id}: rule {self.rule!r} needs a threshold")
        if not callable(self.measure):
            raise TypeError(f"claim {self.id}: measure must be callable")

    def evaluate(self, results) -> "Measurement":
        """Measure on ``results`` and apply the rule.

        Parameters
        ----------
        results : paper_figures.claims.Results
            The runs the measure reads.

        Returns
        -------
        Measurement
        """
        out = self.measure(results)
        value, detail = out if isinstance(out, tuple) else (out, "")
        value = None if value is None else float(value)
        return Measurement.of(self, value, detail)


@dataclass(frozen=True)
class Measurement:
    """A claim's measured value, margin and verdict (what claims.json stores)."""

    id: str
    paper: str
    source: str
    quantity: str
    value: float | None
    unit: str
    rule: str
    threshold: float | None
    margin: float | None
    verdict: str
    reading: dict
    detail: str
    fmt: str
    group: str
    #: how far the value reproduces (measured by
    #: :mod:`paper_figures.claims.reproducibility`; None until measured): the kind
    #: ("smooth", "rounding-level", "amplified", "chaotic"), the relative spread
    #: over the variants (absolute, for a rounding-level value), the relative tolerance a
    #: comparison allows (for a rounding-level value: the bound it is printed with) and the
    #: integer a rounding-level value sits at
    kind: str | None = None
    spread: float | None = None
    tolerance: float | None = None
    integer: float | None = None

    @classmethod
    def of(cls, claim: Claim, value, detail=""):
        margin = (None if value is None or claim.threshold is None or math.isnan(value)
                  else value - claim.threshold)
        return cls(claim.id, claim.paper, claim.source, claim.quantity, value, claim.unit,
                   claim.rule, claim.threshold, margin,
                   verdict(claim.rule, value, claim.threshold), dict(claim.reading),
                   str(detail), claim.fmt, claim.group)

    @property
    def text(self) -> str:
        """The value as printed, with its unit: with the digits its side of the threshold
        needs (:func:`format_against`) and no more than its reproducibility supports; a
        rounding-level value as the bound it is below ("< 1e-10", "1 (to 1e-10)"), a
        chaotic one after "≈"."""
        v = self.value_text
        return f"{v} {self.unit}".strip() if self.value is not None else v

    @property
    def value_text(self) -> str:
        """:attr:`text` without the unit."""
        if self.value is None or not math.isfinite(self.value):
            return format_value(self.value, self.fmt)
        if self.kind == "rounding-level" and self.tolerance:
            bound = format(self.tolerance, ".0e")
            return f"< {bound}" if not self.integer else f"{self.integer:g} (to {bound})"
        text = format_against(self.value, self.fmt, self.threshold)
        if self.spread is not None and not self.fmt.endswith("d"):
            text = shorten_against(text, supported_digits(self.spread), self.threshold)
        return ("≈" + text) if self.kind == "chaotic" else text

    @property
    def margin_text(self) -> str:
        """The margin as printed: for a rounding-level value one digit (the margin is the
        threshold's distance from the integer the value sits at), otherwise the format's
        digits, no more than the value's spread supports."""
        if self.margin is None:
            return ""
        if self.kind == "rounding-level":
            return format(self.margin, ".0e")
        text = format_value(self.margin, self.fmt)
        if self.spread is not None and self.value and self.margin and \
                not self.fmt.endswith("d"):
            # the margin moves as much as the value does: relative to it, more
            text = shorten(text, supported_digits(self.spread * abs(self.value)
                                                  / abs(self.margin)))
        return ("≈" + text) if self.kind == "chaotic" else text

    def as_dict(self) -> dict:
        """The fields, as claims.json stores them.

        Returns
        -------
        dict
        """
        return {k: getattr(self, k) for k in self.__dataclass_fields__}


def evaluate(claims, results, groups=None) -> dict:
    """``{id: Measurement}`` for the claims whose group is in ``groups`` (default all);
    ids must be unique.

    Parameters
    ----------
    claims : iterable of Claim
    results : paper_figures.claims.Results
    groups : collection of str, optional

    Returns
    -------
    dict
        ``{id: Measurement}``, in the order of ``claims``.
    """
    out = {}
    for c in claims:
        if c.id in out:
            raise ValueError(f"duplicate claim id {c.id!r}")
        if groups is None or c.group in groups:
            out[c.id] = c.evaluate(results)
    return out


def _encode(d: dict) -> dict:
    """±∞ (a run whose stop is its result) as the strings "inf"/"-inf": strict JSON."""
    return {k: (("inf" if v > 0 else "-inf") if isinstance(v, float) and math.isinf(v) else v)
            for k, v in d.items()}


def _decode(d: dict) -> dict:
    return {k: (float(v) if v in ("inf", "-inf") else v) for k, v in d.items()}


def to_json(measurements: Mapping, path=None, environment: Mapping | None = None) -> str:
    """claims.json: ``{id: {…}}`` in registry order, full precision (float repr); an
    infinite value is written as the string "inf"; ``environment`` (what computed the
    values) first, as ``_environment``.

    Parameters
    ----------
    measurements : mapping
        ``{id: Measurement}``.
    path : path, optional
        Where to write it (default: only return the text).
    environment : mapping, optional
        The versions and the machine that computed the values.

    Returns
    -------
    str
        The text of claims.json.
    """
    doc = {"_environment": dict(environment)} if environment else {}
    doc.update({k: _encode(m.as_dict()) for k, m in measurements.items()})
    text = json.dumps(doc, indent=1, ensure_ascii=False, allow_nan=False) + "\n"
    if path is not None:
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(text)
    return text


def _raw(text_or_path) -> dict:
    text = str(text_or_path)
    if not text.lstrip().startswith("{"):
        with open(text_or_path, encoding="utf-8") as fh:
            text = fh.read()
    return json.loads(text)


def from_json(text_or_path) -> dict:
    """``{id: Measurement}`` from the text of claims.json or a path to it (the keys that
    start with "_", such as ``_environment``, are not claims).

    Parameters
    ----------
    text_or_path : str or path
        The JSON text, or a path to the file.

    Returns
    -------
    dict
        ``{id: Measurement}``.
    """
    return {k: Measurement(**_decode(v)) for k, v in _raw(text_or_path).items()
            if not k.startswith("_")}


def environment_of(text_or_path) -> dict:
    """What made a claims.json: its ``_environment`` entry ({} if it has none)."""
    return _raw(text_or_path).get("_environment", {})
