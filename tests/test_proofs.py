"""Theorem 3.3 checked symbolically on generic systems (undefined functions)."""
import pytest
import sympy as sp

from theory.examples import ALL_EXAMPLES, generic_system

GAINS = {1: (2,), 2: (3, 5), 3: (6, 11, 6)}


CASES = [(1, 1, 1), (1, 1, 2), (1, 1, 3), (2, 1, 3), (2, 2, 2), (2, 2, 3)]


@pytest.mark.parametrize("n, m, l", CASES)
def test_tracking_law_holds_generically(n, m, l):
    sys = generic_system(n, m, l)
    result = sys.verify_tracking_law(GAINS[l])
    assert result.holds
    assert all(r == 0 for r in result.residual)


@pytest.mark.parametrize("n, m, l", CASES)
def test_printed_law_leaves_J_times_drift(n, m, l):
    """Erratum 2: the printed (3.8) lacks −f̃ and leaves exactly J f̃."""
    sys = generic_system(n, m, l)
    result = sys.verify_tracking_law(GAINS[l], sys.printed_tracking_law(GAINS[l]))
    assert not result.holds
    diff = (result.residual - sys.J * sys.drift).applyfunc(lambda e: sp.cancel(sp.expand(e)))
    assert diff == sp.zeros(m, 1)


@pytest.mark.parametrize("n, m, l", [(1, 1, 2), (2, 1, 2), (2, 2, 2)])
def test_printed_law_is_exact_under_reading_b(n, m, l):
    """Erratum 2, reading B: with f = J f̃ + φ the printed (3.8) is exact, and it differs
    from the corrected law only by P⁻¹(I − J₁J) f̃, which vanishes when J is square."""
    sys = generic_system(n, m, l)
    law_b = sys.printed_tracking_law(GAINS[l], reading="B")
    assert sys.verify_tracking_law(GAINS[l], law_b).holds
    gap = sys.P * (law_b - sys.tracking_law(GAINS[l]))
    null = (sp.eye(n) - sys.J1 * sys.J) * sys.drift
    simp = lambda e: sp.cancel(sp.together(e))
    assert (gap - null).applyfunc(simp) == sp.zeros(n, 1)
    assert (gap.applyfunc(simp) == sp.zeros(n, 1)) == (n == m)


def test_printed_law_reading_must_be_named():
    with pytest.raises(ValueError, match="reading must be 'A'"):
        generic_system(1, 1, 2).printed_tracking_law(GAINS[2], reading="C")


@pytest.mark.parametrize("n, m, l", [(1, 1, 2), (2, 2, 2), (1, 1, 3)])
def test_one_changed_gain_leaves_a_residual(n, m, l):
    sys = generic_system(n, m, l)
    gains = GAINS[l]
    for i in range(l):
        changed = list(gains)
        changed[i] += 1
        result = sys.verify_tracking_law(changed, sys.tracking_law(gains))
        assert not result.holds
        # the residual is exactly (changed gain − true gain) · e^(l-i-1), e = y − y*
        k = l - 1 - i
        expected = sp.Matrix(sys.g[k]) - sp.Matrix(sys.y_star[k])
        assert (result.residual - expected).applyfunc(sp.expand) == sp.zeros(m, 1)


def test_symbolic_gains():
    a, b = sp.symbols("lambda1 lambda2", positive=True)
    sys = generic_system(2, 1, 2)
    assert sys.verify_tracking_law((a, b)).holds


@pytest.mark.parametrize("name", sorted(ALL_EXAMPLES))
def test_worked_examples(name):
    ex = ALL_EXAMPLES[name]()
    assert ex.system.verify_tracking_law(ex.gains).holds


def test_feedforward_dropped_breaks_the_identity():
    from theory import drop_feedforward
    sys = generic_system(1, 1, 2)
    law = drop_feedforward(sys, sys.tracking_law((3, 5)))
    result = sys.verify_tracking_law((3, 5), law)
    assert sp.simplify(result.residual[0] + sys.y_star[2][0]) == 0


# --- the fraction-free path ----------------------------------------------------------------

@pytest.mark.parametrize("case", [(1, 1, 1), (2, 2, 2), (2, 1, 3), (3, 2, 2)])
def test_fraction_free_agrees_with_substitution_on_generic_systems(case):
    from theory.examples import generic_system
    sys_ = generic_system(*case)
    gains = GAINS[case[2]]
    ff = sys_.verify_tracking_law(gains, method="fraction_free")
    sub = sys_.verify_tracking_law(gains, method="substitution")
    assert ff.holds and sub.holds and ff.method == "fraction-free (ring)"
    assert sub.method == "substitution" and ff.law is None


def test_fraction_free_on_the_worked_examples_uses_the_field_where_needed():
    from theory.examples import ALL_EXAMPLES
    for name, make in ALL_EXAMPLES.items():
        ex = make()
        ff = ex.system.verify_tracking_law(ex.gains)
        assert ff.holds, name
        assert ff.method.startswith("fraction-free"), name
    assert ALL_EXAMPLES["two_link_arm"]().system.verify_tracking_law(
        (4, 3)).method == "fraction-free (field)"        # 1/(m l²) terms


def test_fraction_free_algebra_matches_sympy():
    import random
    from sympy.polys.domains import QQ
    from sympy.polys.rings import ring
    from theory.fraction_free import _adj, _det, _mul
    R, a, b = ring("a, b", QQ)
    rnd = random.Random(4)
    for n in (1, 2, 3, 4):
        A = [[R(rnd.randint(-3, 3)) + rnd.randint(-2, 2) * a + rnd.randint(-1, 1) * a * b
              for _ in range(n)] for _ in range(n)]
        S = sp.Matrix([[e.as_expr() for e in row] for row in A])
        assert sp.expand(_det(A).as_expr() - S.det()) == 0
        assert sp.expand(sp.Matrix([[e.as_expr() for e in row] for row in _adj(A)])
                         - S.adjugate()) == sp.zeros(n, n)
        prod = _mul(A, _adj(A))          # A adj(A) = det(A) I
        assert all(prod[i][j] == (_det(A) if i == j else 0) for i in range(n) for j in range(n))


def test_method_argument_is_checked():
    ex = generic_system(1, 1, 2)
    with pytest.raises(ValueError, match="method must be"):
        ex.verify_tracking_law((3, 2), method="fast")
    with pytest.raises(ValueError, match="checks the corrected law"):
        ex.verify_tracking_law((3, 2), ex.printed_tracking_law((3, 2)), method="fraction_free")
    # a given law still goes through substitution and shows its residual
    assert not ex.verify_tracking_law((3, 2), ex.printed_tracking_law((3, 2))).holds
