"""Sympy helpers shared by the symbolic modules: opaque symbols for fast exact
elimination, and the target order a sympy law uses.

They live here, not in :mod:`theory.system`, so that the modules that use them
(:mod:`theory.laws`, :mod:`theory.proofs`, :mod:`theory.numeric`) do not import the
system class that delegates to them.
"""

from __future__ import annotations

import sympy as sp



def opaque_atoms(exprs, all_functions: bool = False, powers: bool = False):
    """Map every undefined function application and derivative to a fresh symbol.

    The proof of Theorem 3.3 uses no identity between f̃, P, g and their derivatives:
    they are independent quantities, so treating each as a symbol is exact, and
    rational-function cancellation in plain symbols is much faster than in
    ``Function`` objects. With ``all_functions`` every function application
    (sin, cos, …) becomes a symbol too: an expression that cancels to zero then is
    zero, while a non-zero result may still vanish by a trigonometric identity. With
    ``powers`` every power with a non-integer exponent (√x) becomes a symbol too, so what
    remains is a rational expression.
    """
    kind = sp.Function if all_functions else sp.core.function.AppliedUndef
    atoms = set()
    for e in exprs:
        atoms |= e.atoms(sp.Derivative) | e.atoms(kind)
        if powers:
            atoms |= {p for p in e.atoms(sp.Pow) if not p.exp.is_Integer}
    forward = {a: sp.Dummy(f"a{i}") for i, a in enumerate(sorted(atoms, key=sp.default_sort_key))}
    return forward, {v: k for k, v in forward.items()}


def _generic(M: sp.Matrix):
    """M with its functions, then its non-constant entries, as plain symbols, and the map
    that puts both back."""
    forward, backward = opaque_atoms([M])
    Ms = M.xreplace(forward)
    generic = {e: sp.Dummy(f"m{i}") for i, e in enumerate(Ms) if not e.is_number}
    back = {v: k for k, v in generic.items()}
    return Ms.xreplace(generic), lambda X: X.xreplace(back).xreplace(backward)


def adjugate_inverse(M: sp.Matrix) -> sp.Matrix:
    """M⁻¹ = adj(M)/det M by cofactors of a matrix of plain symbols, substituted back:
    exact and unexpanded, with no elimination and no ``cancel``."""
    G, back = _generic(M)
    return back(G.adjugate(method="berkowitz") / G.det(method="berkowitz"))


def solve_opaque(M: sp.Matrix, rhs: sp.Matrix) -> sp.Matrix:
    """M⁻¹ rhs for a symbolic square M, with M⁻¹ computed in opaque symbols.

    Inverting a matrix of functions directly makes sympy drag the function objects
    through every elimination step; inverting a matrix of plain symbols (then
    substituting back) is fast and gives the same exact result. The right-hand
    side is multiplied afterwards, unsimplified, so its size does not enter the
    elimination.
    """
    G, back = _generic(M)
    return back(G.inv(method="LU").applyfunc(sp.cancel)) * rhs


def target_order_of(system, law) -> int:
    """The highest target derivative a sympy law uses (-1 if it uses none)."""
    free = sp.Matrix(law).free_symbols
    used = [k for k, row in enumerate(system.y_star) if free & set(row)]
    return max(used, default=-1)
