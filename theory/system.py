"""System (3.1) in symbolic form: the jet of x and y*, the output derivatives g_i, J and φ.

.. math::

    x^{(l)} = \\tilde f(x, \\dot x, \\dots, x^{(l-1)}) + P(x)\\,u, \\qquad y = g(x)

(the print's :math:`\\dot x^{(l)}` is :math:`x^{(l)}`; docs/errata.md, erratum 1).
"""

from __future__ import annotations

import sympy as sp

from .errors import SymbolicSystemError

from .symbolic import adjugate_inverse, solve_opaque

__all__ = ["jet_symbols", "TrackingSystem"]


def _generically_nonzero(M, what, tries=3, digits=50) -> bool:
    """True when det M (``what="det"``) or det(M Mᵀ) (``"gram"``) is clearly non-zero at a
    random point: every symbol and every undefined function value set to a random number
    in [0.3, 1.7], evaluated with ``digits`` digits. A non-zero value there proves the
    determinant is not identically zero; False means "decide symbolically"."""
    import random
    from .symbolic import opaque_atoms
    forward, _ = opaque_atoms([M])
    Mo = M.xreplace(forward)
    symbols = sorted(Mo.free_symbols, key=sp.default_sort_key)
    rng = random.Random(20261213)
    for _ in range(tries):
        point = {s: sp.Rational(rng.randint(300, 1700), 1000) for s in symbols}
        N = Mo.xreplace(point).evalf(digits)
        if what == "gram":
            N = N * N.T
        try:
            value = abs(complex(N.det(method="berkowitz").evalf(digits)))
        except (TypeError, ValueError):
            return False
        scale = max(1.0, max(abs(complex(e)) for e in N) ** N.rows)
        if value > 1e-30 * scale:
            return True
    return False


def _state_symbol(state) -> sp.Symbol:
    """A sympy Symbol for one state given as a name, a Symbol or a Function of t."""
    if isinstance(state, str):
        if not state.isidentifier():
            raise SymbolicSystemError(f"states: {state!r} is not a valid state name")
        return sp.Symbol(state)
    if isinstance(state, sp.Symbol):
        return state
    if isinstance(state, sp.core.function.AppliedUndef) and len(state.args) == 1 \
            and isinstance(state.args[0], sp.Symbol):
        return sp.Symbol(state.func.__name__)
    raise SymbolicSystemError(
        f"states: expected names, Symbols or functions of one variable such as q(t), "
        f"got {state!r} ({type(state).__name__})"
    )


def _derivative_symbol(base: sp.Symbol, k: int) -> sp.Symbol:
    if k == 0:
        return base
    return sp.Symbol(f"{base.name}^({k})", **base.assumptions0)


def jet_symbols(states, order: int) -> list[tuple[sp.Symbol, ...]]:
    """The symbols of x, ẋ, …, x^(order) for the given states.

    Parameters
    ----------
    states : sequence of str, Symbol or Function of t
        The state variables x_1 … x_n. ``q(t)`` becomes the symbol ``q``.
    order : int
        The highest derivative wanted (≥ 0).

    Returns
    -------
    list of tuples
        ``jet[k][i]`` is the k-th derivative of the i-th state, named ``q^(k)``.
        The same names always give the same symbols, so a drift written with
        ``jet_symbols(states, l - 1)`` fits ``TrackingSystem(states, …, order=l)``.
    """
    if not isinstance(order, int) or isinstance(order, bool) or order < 0:
        raise SymbolicSystemError(f"order must be a non-negative integer, got {order!r}")
    if isinstance(states, (str, sp.Basic)):
        states = [states]
    base = [_state_symbol(s) for s in states]
    if not base:
        raise SymbolicSystemError("states: at least one state is needed")
    if len(set(base)) != len(base):
        raise SymbolicSystemError(f"states: names repeat in {base}")
    return [tuple(_derivative_symbol(b, k) for b in base) for k in range(order + 1)]


def _normalise_time_functions(expr, states, jet):
    """Replace q(t), q'(t), … by the jet symbols (so drifts may be written with Function states)."""
    repl = {}
    for i, s in enumerate(states):
        if isinstance(s, sp.core.function.AppliedUndef):
            var = s.args[0]
            for k in range(len(jet) - 1, 0, -1):
                repl[sp.Derivative(s, (var, k))] = jet[k][i]
            repl[s] = jet[0][i]
    if not repl:
        return expr
    # derivatives first, so q(t) inside Derivative(q(t), t) is not replaced early
    ordered = sorted(repl.items(), key=lambda kv: -sp.count_ops(kv[0]) - (
        kv[0].derivative_count if isinstance(kv[0], sp.Derivative) else 0))
    return expr.subs(ordered, simultaneous=False)


def _as_column(value, name: str, rows: int | None) -> sp.Matrix:
    try:
        mat = sp.Matrix(value) if not isinstance(value, sp.Basic) or isinstance(
            value, sp.MatrixBase) else sp.Matrix([value])
    except (TypeError, ValueError, sp.SympifyError) as exc:
        raise SymbolicSystemError(f"{name}: cannot make a sympy column from {value!r}: {exc}")
    if mat.shape[1] != 1 and mat.shape[0] == 1:
        mat = mat.T
    if mat.shape[1] != 1:
        raise SymbolicSystemError(f"{name} must be a column of expressions, got shape {mat.shape}")
    if rows is not None and mat.shape[0] != rows:
        raise SymbolicSystemError(
            f"{name} has {mat.shape[0]} entries; expected {rows} (one per state)")
    return mat


def _check_symbols(mat, allowed, label, what):
    foreign = set().union(*(e.free_symbols for e in mat)) - allowed
    if foreign:
        names = ", ".join(sorted(str(s) for s in foreign))
        raise SymbolicSystemError(
            f"{label} uses symbols {names} that are neither jet symbols ({what}) nor "
            f"parameters; declare constants with parameters=(...)")


class TrackingSystem:
    """System (3.1) from sympy expressions.

    Parameters
    ----------
    states : sequence
        The n states x (names, Symbols or functions of t).
    drift : sequence of n expressions
        f̃, in the jet of x up to order l-1 (symbols from :func:`jet_symbols`).
    input_matrix : n×n matrix
        P(x), a function of x only, invertible (checked generically).
    output : sequence of m ≤ n expressions
        g(x), a function of x only.
    order : int
        l ≥ 1.
    parameters : sequence of Symbols
        Constants (lengths, masses, gains of a given law) allowed in the expressions.
    name : str

    Attributes
    ----------
    x : list of tuples
        ``x[k]`` the symbols of x^(k), k = 0 … l.
    y_star : list of tuples
        ``y_star[k]`` the symbols of y*^(k), k = 0 … l.
    g : list of Matrix
        ``g[i]`` = g_i, the i-th output derivative as a function of the jet
        (``g[l]`` contains x^(l) linearly).
    J : Matrix
        ∂g/∂x (m×n).
    det_P : expression
        det P(x), expanded (computed on first use; the constructor proves det P ≢ 0 by
        evaluation at a random point where it can).
    phi : Matrix
        The drift term of y^(l) = J x^(l) + φ (the print names it f, which clashes
        with f of (3.3); docs/errata.md, erratum 2).
    input_inverse, bias : Matrix or None
        A = P⁻¹ and B = −P⁻¹f̃ when the system was built by :meth:`from_dynamics`
        (the arm's form (4.1)); None otherwise.
    """

    input_inverse = None
    bias = None

    def __init__(self, states, drift, input_matrix, output, order, parameters=(), name="system"):
        if not isinstance(order, int) or isinstance(order, bool) or order < 1:
            raise SymbolicSystemError(f"order must be an integer l >= 1, got {order!r}")
        if isinstance(states, (str, sp.Basic)):
            states = [states]
        states = list(states)
        self.order = l = order
        self.name = name
        self.x = jet_symbols(states, l)
        self.n = n = len(states)
        self.parameters = tuple(parameters)
        for p in self.parameters:
            if not isinstance(p, sp.Symbol):
                raise SymbolicSystemError(f"parameters must be sympy Symbols, got {p!r}")

        def prepare(value, label, rows):
            col = _as_column(value, label, rows)
            return col.applyfunc(lambda e: _normalise_time_functions(sp.sympify(e), states, self.x))

        self.drift = prepare(drift, "drift", n)
        try:
            P = sp.Matrix(input_matrix)
        except (TypeError, ValueError, sp.SympifyError) as exc:
            raise SymbolicSystemError(f"input_matrix: cannot make a sympy matrix: {exc}")
        if P.shape != (n, n):
            raise SymbolicSystemError(
                f"input_matrix must be square n×n = {n}×{n}, got shape {P.shape}")
        self.P = P.applyfunc(lambda e: _normalise_time_functions(sp.sympify(e), states, self.x))
        self.output = prepare(output, "output", None)
        self.m = m = self.output.shape[0]
        if m > n:
            raise SymbolicSystemError(f"output has m = {m} entries; expected m <= n = {n}")

        allowed_state = set(self.x[0]) | set(self.parameters)
        allowed_drift = set().union(*self.x[:l]) | set(self.parameters)
        _check_symbols(self.drift, allowed_drift, "drift", f"x … x^({l - 1})")
        _check_symbols(self.P, allowed_state, "input_matrix", "x")
        _check_symbols(self.output, allowed_state, "output", "x")

        # one exact-enough evaluation away from zero proves det P ≢ 0; only when every
        # random point gives ~0 is the determinant expanded symbolically (slow for P = A⁻¹)
        if self.input_inverse is None and not _generically_nonzero(self.P, "det") and \
                sp.expand(self.P.det(method="berkowitz")) == 0:
            raise SymbolicSystemError("input_matrix P(x) is singular for every x (det P ≡ 0)")

        self.y_star = [
            tuple(sp.Symbol(f"y*_{i + 1}" + (f"^({k})" if k else "")) for i in range(m))
            for k in range(l + 1)
        ]
        self.J = self.output.jacobian(self.x[0])
        if not _generically_nonzero(self.J, "gram") and self.J.rank(simplify=True) < m:
            raise SymbolicSystemError(
                "output: J = ∂g/∂x is rank-deficient for every x; Theorem 3.3 needs full row "
                f"rank m = {m} (rank {self.J.rank(simplify=True)} found)")
        self.g = [self.output]
        for _ in range(l):
            self.g.append(self.time_derivative(self.g[-1]))
        self.phi = self.g[l].subs({s: 0 for s in self.x[l]})

    @classmethod
    def from_dynamics(cls, states, mass_matrix, bias, output, order=2, parameters=(),
                      name="system"):
        """System (3.1) given in the form of the arm's dynamics (4.1):
        A(x) x^(l) + B(x, …, x^(l-1)) = u, y = g(x).

        Then P = A⁻¹ and f̃ = −A⁻¹B. Both are formed (unexpanded, as cofactors over
        det A) for the numeric side, but A and B are also kept (``input_inverse`` and
        ``bias``): the Theorem 3.3 law is u = A J₁(r − φ) + B with no inverse, and the
        fraction-free check (:mod:`theory.fraction_free`) stays polynomial in the entries
        of A and B, which is what lets it reach real arm dynamics.

        Parameters
        ----------
        states : sequence
            The n states x (names, Symbols or functions of t).
        mass_matrix : n×n matrix
            A(x), a function of x only, invertible (checked generically).
        bias : sequence of n expressions
            B, in the jet of x up to order l-1 (Coriolis, centrifugal and gravity terms
            for an arm).
        output : sequence of m ≤ n expressions
            g(x).
        order : int
            l ≥ 1 (2 for a mechanical system).
        parameters : sequence of Symbols
            Constants allowed in the expressions.
        name : str

        Returns
        -------
        TrackingSystem
            With ``input_inverse = A`` and ``bias = B`` set.
        """
        if not isinstance(order, int) or isinstance(order, bool) or order < 1:
            raise SymbolicSystemError(f"order must be an integer l >= 1, got {order!r}")
        states = [states] if isinstance(states, (str, sp.Basic)) else list(states)
        jet = jet_symbols(states, order)
        n = len(states)
        try:
            A = sp.Matrix(mass_matrix)
        except (TypeError, ValueError, sp.SympifyError) as exc:
            raise SymbolicSystemError(f"mass_matrix: cannot make a sympy matrix: {exc}")
        if A.shape != (n, n):
            raise SymbolicSystemError(
                f"mass_matrix must be square n×n = {n}×{n}, got shape {A.shape}")

        def normalise(e):
            return _normalise_time_functions(sp.sympify(e), states, jet)

        A = A.applyfunc(normalise)
        B = _as_column(bias, "bias", n).applyfunc(normalise)
        params = set(parameters)
        _check_symbols(A, set(jet[0]) | params, "mass_matrix", "x")
        _check_symbols(B, set().union(*jet[:order]) | params, "bias", f"x … x^({order - 1})")
        if not _generically_nonzero(A, "det") and sp.expand(A.det(method="berkowitz")) == 0:
            raise SymbolicSystemError("mass_matrix A(x) is singular for every x (det A ≡ 0)")
        P = adjugate_inverse(A)
        system = cls.__new__(cls)
        # set before __init__: det P ≢ 0 then follows from det A ≢ 0, checked above
        system.input_inverse, system.bias = A, B
        system.__init__(states, -P * B, P, output, order, parameters, name)
        return system

    # -- the jet -----------------------------------------------------------------
    def time_derivative(self, expr):
        """Total time derivative over the jet: d/dt = Σ_k Σ_i x^(k+1)_i ∂/∂x^(k)_i (2.1).

        Also differentiates target symbols y*^(k) → y*^(k+1) where they appear.

        Parameters
        ----------
        expr : sympy expression or Matrix
            In the jet symbols.

        Returns
        -------
        sympy expression or Matrix
            d expr / dt.
        """
        expr = sp.Matrix(expr) if isinstance(expr, sp.MatrixBase) else sp.sympify(expr)
        present = expr.free_symbols
        total = 0 * expr
        for jet in (self.x, self.y_star):
            for k in range(len(jet) - 1):
                for s, ds in zip(jet[k], jet[k + 1]):
                    if s in present:
                        total += sp.diff(expr, s) * ds
        return total

    @property
    def det_P(self):
        if not hasattr(self, "_det_P"):
            self._det_P = sp.expand(self.P.det(method="berkowitz"))
        return self._det_P

    def singular_condition(self):
        """det(J Jᵀ), factored: J loses rank exactly where it vanishes (e.g. q2 = 0, π
        for the two-link arm). Numeric runs stop where cond(J Jᵀ) exceeds a bound.

        Returns
        -------
        sympy.Expr
        """
        return sp.factor(sp.simplify((self.J * self.J.T).det()))

    @property
    def J1(self) -> sp.Matrix:
        """J₁ = Jᵀ(JJᵀ)⁻¹, the right inverse of J used by Theorem 3.3."""
        return solve_opaque(self.J * self.J.T, self.J).T

    def __repr__(self):
        return (f"TrackingSystem({self.name!r}, n={self.n}, m={self.m}, l={self.order}, "
                f"parameters={list(self.parameters)})")

    # -- laws, proofs, counter-examples (delegated to their modules) ----------------
    def tracking_law(self, gains):
        """The Theorem 3.3 law (3.8), corrected; see :func:`theory.laws.tracking_law`.

        Parameters
        ----------
        gains : sequence of float
            λ1, …, λl, a Hurwitz polynomial's coefficients.

        Returns
        -------
        sympy.Matrix (n, 1)
            u, in the jet symbols of x and y*.
        """
        from .laws import tracking_law
        return tracking_law(self, gains)

    def printed_tracking_law(self, gains, reading="A"):
        """(3.8) as printed, under reading "A" (f = φ: lacks −f̃) or "B" (f = J f̃ + φ:
        exact); see :func:`theory.laws.printed_tracking_law`.

        Parameters
        ----------
        gains : sequence of float
            λ1, …, λl, a Hurwitz polynomial's coefficients.
        reading : {"A", "B"}
            How the print's f is read.

        Returns
        -------
        sympy.Matrix (n, 1)
            u.
        """
        from .laws import printed_tracking_law
        return printed_tracking_law(self, gains, reading)

    def verify_tracking_law(self, gains, law=None, method="auto"):
        """Symbolic check of Theorem 3.3; see :func:`theory.proofs.verify_tracking_law`.

        Parameters
        ----------
        gains : sequence of float
            λ1, …, λl, a Hurwitz polynomial's coefficients.
        law : sympy Matrix, optional
            The law to check (default the corrected (3.8)).
        method : {"auto", "fraction_free", "substitution"}
            See :func:`theory.proofs.verify_tracking_law`.

        Returns
        -------
        VerificationResult
            ``holds`` and the ``residual``.

        Examples
        --------
        Theorem 3.3: with (3.8) the error obeys ë + 3ė + 2e = 0 exactly; (3.8) as printed
        leaves a residual (docs/errata.md, erratum 2):

        >>> import sympy as sp
        >>> from theory import TrackingSystem, jet_symbols
        >>> (x,), (dx,) = jet_symbols(["x"], 1)
        >>> s = TrackingSystem(["x"], drift=[-sp.sin(x) - 0.4 * dx], input_matrix=[[2 + sp.cos(x)]],
        ...                    output=[x + sp.sin(x) / 2], order=2)
        >>> s.verify_tracking_law((3, 2)).holds
        True
        >>> s.verify_tracking_law((3, 2), s.printed_tracking_law((3, 2))).holds
        False
        """
        from .proofs import verify_tracking_law
        return verify_tracking_law(self, gains, law, method)
