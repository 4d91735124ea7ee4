"""The claims registry, declared once, in this folder: what the paper (or a study beyond it)
says, how this package measures it, and the rule that turns the value into a verdict.

The report, claims.json and the README's marked blocks are built from :data:`CLAIMS`
evaluated on :class:`Results` (:mod:`.registry` holds the rules). Each measure is a
module-level function of the results (with :func:`functools.partial` for its parameters),
so it pickles. :mod:`.paper` holds the paper's claims, :mod:`.beyond` those of the studies
(group ``"all"``), which need ``python -m paper_figures --all``; a default run keeps their
last values from the committed ``paper_figures/gallery/claims.json``.
"""
from __future__ import annotations

from . import beyond, paper
from .paper import BOUND_RTOL, CONSTANT_TOL, REACH_TOL, Results

__all__ = ["Results", "CLAIMS", "claim_ids", "CONSTANT_TOL", "REACH_TOL", "BOUND_RTOL"]

#: every claim, in registry order
CLAIMS = tuple(paper.claims() + beyond.claims())


def claim_ids():
    """The identifiers of :data:`CLAIMS`, in registry order.

    Returns
    -------
    list of str
        One id per claim (unique; tested).
    """
    return [c.id for c in CLAIMS]
