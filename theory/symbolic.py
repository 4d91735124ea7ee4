"""Sympy helpers shared by the symbolic modules: opaque symbols for fast exact
elimination, and the target order a sympy law uses.

They live here, not in :mod:`theory.system`, so that the modules that use them
(:mod:`theory.laws`, :mod:`theory.proofs`, :mod:`theory.numeric`) do not import the
system class that delegates to them.
"""

from __future__ import annotations

import sympy as sp

__all__ = ["opaque_atoms", "solve_opaque", "target_order_of"]


def opaque_atoms(exprs, all_functions: bool = False):
    """Map every undefined function application and derivative to a fresh symbol.

    The proof of Theorem 3.3 uses no identity between f̃, P, g and their derivatives:
    they are independent quantities, so treating each as a symbol is exact, and
    rational-function cancellation in plain symbols is much faster than in
    ``Function`` objects. With ``all_functions`` every function application
    (sin, cos, …) becomes a symbol too: an expression that cancels to zero then is
    zero, while a non-zero result may still vanish by a trigonometric identity.
    """
    kind = sp.Function if all_functions else sp.core.function.AppliedUndef
    atoms = set()
    for e in exprs:
        atoms |= e.atoms(sp.Derivative) | e.atoms(kind)
    forward = {a: sp.Dummy(f"a{i}") for i, a in enumerate(sorted(atoms, key=sp.default_sort_key))}
    return forward, {v: k for k, v in forward.items()}


def solve_opaque(M: sp.Matrix, rhs: sp.Matrix) -> sp.Matrix:
    """M⁻¹ rhs for a symbolic square M, with M⁻¹ computed in opaque symbols.

    Inverting a matrix of functions directly makes sympy drag the function objects
    through every elimination step; inverting a matrix of plain symbols (then
    substituting back) is fast and gives the same exact result. The right-hand
    side is multiplied afterwards, unsimplified, so its size does not enter the
    elimination.
    """
    forward, backward = opaque_atoms([M])
    Ms = M.xreplace(forward)
    generic = {e: sp.Dummy(f"m{i}") for i, e in enumerate(Ms) if not e.is_number}
    inv = Ms.xreplace(generic).inv(method="LU").applyfunc(sp.cancel)
    inv = inv.xreplace({v: k for k, v in generic.items()}).xreplace(backward)
    return inv * rhs


def target_order_of(system, law) -> int:
    """The highest target derivative a sympy law uses (-1 if it uses none)."""
    free = sp.Matrix(law).free_symbols
    used = [k for k, row in enumerate(system.y_star) if free & set(row)]
    return max(used, default=-1)
