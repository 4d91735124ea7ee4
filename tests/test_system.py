"""theory.system: the jet, g_i, J and φ, and the input checks."""
import pytest
import sympy as sp

from theory import SymbolicSystemError, TrackingSystem, jet_symbols


def test_jet_symbols_names_and_identity():
    jet = jet_symbols(["q", "r"], 2)
    assert [s.name for s in jet[1]] == ["q^(1)", "r^(1)"]
    assert jet_symbols(["q", "r"], 2) == jet      # same names, same symbols
    assert jet[0][0] == sp.Symbol("q")


def test_jet_symbols_accepts_functions_of_t():
    t = sp.Symbol("t")
    q = sp.Function("q")(t)
    assert jet_symbols([q], 1)[1][0].name == "q^(1)"


def test_function_of_t_drift_is_normalised():
    t = sp.Symbol("t")
    q = sp.Function("q")(t)
    sys = TrackingSystem([q], [-sp.sin(q) - q.diff(t)], [[1]], [q], order=2)
    x, dx = sys.x[0][0], sys.x[1][0]
    assert sp.simplify(sys.drift[0] - (-sp.sin(x) - dx)) == 0


def test_output_derivatives_by_hand():
    # y = x1 * x2, l = 2: g1 = x1' x2 + x1 x2', g2 = x1'' x2 + 2 x1' x2' + x1 x2''
    sys = TrackingSystem(["x1", "x2"], [0, 0], sp.eye(2), [sp.Symbol("x1") * sp.Symbol("x2")], 2)
    (x1, x2), (d1, d2), (dd1, dd2) = sys.x
    assert sp.expand(sys.g[1][0] - (d1 * x2 + x1 * d2)) == 0
    assert sp.expand(sys.g[2][0] - (dd1 * x2 + 2 * d1 * d2 + x1 * dd2)) == 0
    assert sys.J == sp.Matrix([[x2, x1]])
    assert sp.expand(sys.phi[0] - 2 * d1 * d2) == 0          # y'' = J x'' + φ


@pytest.mark.parametrize("kwargs, word", [
    (dict(order=0), "order"),
    (dict(input_matrix=[[1, 0]]), "input_matrix"),
    (dict(input_matrix=[[1, 1], [1, 1]]), "singular"),
    (dict(drift=[0]), "drift"),
    (dict(drift=[sp.Symbol("k"), 0]), "parameters"),
    (dict(output=[sp.Symbol("x1^(1)")]), "output"),
    (dict(output=[0]), "rank"),
    (dict(output=[sp.Symbol("x1"), sp.Symbol("x2"), sp.Symbol("x1")]), "m <= n"),
])
def test_bad_input_names_the_argument(kwargs, word):
    x1, x2 = sp.symbols("x1 x2")
    args = dict(states=["x1", "x2"], drift=[0, 0], input_matrix=sp.eye(2), output=[x1 + x2],
                order=2)
    args.update(kwargs)
    with pytest.raises(SymbolicSystemError, match=word):
        TrackingSystem(**args)


def test_drift_may_not_use_x_l():
    with pytest.raises(SymbolicSystemError, match="drift"):
        TrackingSystem(["x"], [sp.Symbol("x^(2)")], [[1]], [sp.Symbol("x")], order=2)


def test_singular_condition_of_two_link_arm():
    from theory.examples import two_link_arm
    sys = two_link_arm().system
    cond = sys.singular_condition()
    q2 = sp.Symbol("q2")
    l1, l2 = sp.symbols("l1 l2", positive=True)
    assert sp.simplify(cond - (l1 * l2 * sp.sin(q2)) ** 2) == 0


def test_singular_p_is_refused_also_when_its_determinant_is_not_plainly_zero():
    """The constructor's random-point certificate falls back to the symbolic determinant."""
    import sympy as sp
    from theory import TrackingSystem
    from theory.errors import SymbolicSystemError
    from theory.system import _generically_nonzero
    x, y = sp.symbols("x y")
    P = [[sp.sin(x) * y, sp.cos(x)], [2 * sp.sin(x) * y, 2 * sp.cos(x)]]
    assert not _generically_nonzero(sp.Matrix(P), "det")
    with pytest.raises(SymbolicSystemError, match="singular for every x"):
        TrackingSystem(["x", "y"], [0, 0], P, ["x", "y"], 1)
    assert _generically_nonzero(sp.Matrix([[sp.sin(x), 1], [1, sp.cos(y)]]), "det")
    assert _generically_nonzero(sp.Matrix([[x, 2 * x]]), "gram")          # J of full rank
    assert not _generically_nonzero(sp.Matrix([[x, y], [2 * x, 2 * y]]), "gram")
    s = TrackingSystem(["x", "y"], [0, 0], [[2 + sp.cos(x), 0], [0, 1]], ["x"], 1)
    assert sp.simplify(s.det_P - (2 + sp.cos(x))) == 0
