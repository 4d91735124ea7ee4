"""An independent symbolic Lagrangian derivation of (4.1) for 2- and 3-link spatial chains.

No recursion and no Jacobians from the package: the chain's transforms are composed
as sympy matrices of θ, ω comes from Rᵀ Ṙ (Ṙ by the chain rule), the COM velocity
from differentiating its position, L = T − V, and the Euler–Lagrange equations give A = ∂²T/∂θ̇² and
B = Q at θ̈ = 0. Both the numpy algorithms (robot.dynamics) and the generated code
(robot.codegen) must agree with it.
"""
import numpy as np
import pytest
import sympy as sp

from robot import dynamics as d
from robot.codegen import compiled_dynamics
from robot.model import ArmModel, Joint, Link, paper_robot, rotation_rpy


def _random_chain(n, seed, oblique=True):
    """A random spatial chain: offset COMs, full inertias, random gravity; with
    ``oblique`` also oblique axes and tilted frames, otherwise axes along ±x, ±y, ±z
    with no two neighbours parallel (the symbolic derivation is much cheaper)."""
    rng = np.random.default_rng(seed)
    joints, links = [], []
    prev = None
    for i in range(n):
        if oblique:
            axis = rng.normal(size=3)
            axis, rpy = axis / np.linalg.norm(axis), rng.uniform(-1, 1, 3)
        else:
            k = rng.choice([j for j in range(3) if j != prev])
            axis, rpy, prev = np.eye(3)[k] * rng.choice([-1.0, 1.0]), np.zeros(3), k
        joints.append(Joint(f"theta{i + 1}", tuple(rng.uniform(-0.5, 0.5, 3)), tuple(rpy),
                            tuple(axis)))
        M = rng.normal(size=(3, 3))
        links.append(Link(f"link{i + 1}", float(rng.uniform(1, 5)),
                          tuple(rng.uniform(-0.4, 0.4, 3)), M @ M.T + 0.1 * np.eye(3)))
    return ArmModel(tuple(joints), tuple(links), (0.3, 0.0, 0.0), (), (1.0, 0.0, 0.0),
                    tuple(rng.normal(size=3)))


def _truncated_paper_robot(n):
    m = paper_robot()
    return ArmModel(m.joints[:n], m.links[:n], m.joints[n].xyz, (), m.pointing_axis, m.gravity)


def _rot_axis(axis, q):
    K = sp.Matrix([[0, -axis[2], axis[1]], [axis[2], 0, -axis[0]], [-axis[1], axis[0], 0]])
    return sp.eye(3) + sp.sin(q) * K + (1 - sp.cos(q)) * K * K


def lagrangian_dynamics(model):
    """Numeric functions A(θ), B(θ, θ̇) from the Euler–Lagrange equations of ``model``.

    With T(θ, θ̇) = ½ θ̇ᵀ A θ̇ and V(θ): d/dt ∂L/∂θ̇ − ∂L/∂θ = A θ̈ + B with
    A = ∂²T/∂θ̇² and B_i = Σ_j ∂²T/∂θ̇_i∂θ_j θ̇_j − ∂T/∂θ_i + ∂V/∂θ_i.
    """
    n = model.dof
    q, dq = sp.symbols(f"x0:{n}"), sp.symbols(f"v0:{n}")

    def dt(expr):
        return sum((expr.diff(q[j]) * dq[j] for j in range(n)), sp.Integer(0))

    R, o = sp.eye(3), sp.zeros(3, 1)
    T = V = sp.Integer(0)
    g = sp.Matrix(model.gravity)
    for i, (jt, link) in enumerate(zip(model.joints, model.links)):
        o = o + R * sp.Matrix(jt.xyz)
        R = R * sp.Matrix(rotation_rpy(jt.rpy)) * _rot_axis(sp.Matrix(jt.axis), q[i])
        c = o + R * sp.Matrix(link.com)
        v = c.applyfunc(dt)
        W = R.T * R.applyfunc(dt)           # [ω]× in the link frame
        w = sp.Matrix([W[2, 1], W[0, 2], W[1, 0]])
        Ib = sp.Matrix(np.asarray(link.inertia))
        T += sp.Rational(1, 2) * link.mass * (v.T * v)[0] + sp.Rational(1, 2) * (w.T * Ib * w)[0]
        V += -link.mass * (g.T * c)[0]
    dT = [T.diff(dq[i]) for i in range(n)]
    Aexpr = sp.Matrix([[dT[i].diff(dq[j]) for j in range(n)] for i in range(n)])
    Bexpr = sp.Matrix([dt(dT[i]) - T.diff(q[i]) + V.diff(q[i]) for i in range(n)])
    fA = sp.lambdify([q], Aexpr, "numpy", cse=True)
    fB = sp.lambdify([q, dq], Bexpr, "numpy", cse=True)
    return (lambda th: np.array(fA(th), dtype=float),
            lambda th, dth: np.array(fB(th, dth), dtype=float).ravel())


CHAINS = [("paper robot, joints 1-2", lambda: _truncated_paper_robot(2)),
          ("paper robot, joints 1-3", lambda: _truncated_paper_robot(3)),
          ("random oblique 2-link chain", lambda: _random_chain(2, 1)),
          ("random 3-link chain", lambda: _random_chain(3, 2, oblique=False))]
#: the random chains' symbolic Euler–Lagrange derivations take seconds: marked slow (they
#: still run in the default suite; ``-m "not slow"`` keeps the paper robot's two)
SLOW_CHAINS = {"random oblique 2-link chain", "random 3-link chain"}


@pytest.mark.parametrize("name,build", [
    pytest.param(*c, marks=pytest.mark.slow) if c[0] in SLOW_CHAINS else c for c in CHAINS],
    ids=[c[0] for c in CHAINS])
def test_dynamics_match_euler_lagrange(name, build):
    model = build()
    A_el, B_el = lagrangian_dynamics(model)
    gen = compiled_dynamics(model)
    rng = np.random.default_rng(3)
    for _ in range(4):
        th, dth = rng.normal(scale=1.5, size=(2, model.dof))
        A_ref, B_ref = A_el(th), B_el(th, dth)
        scale_A, scale_B = np.max(np.abs(A_ref)), max(1.0, np.max(np.abs(B_ref)))
        assert np.max(np.abs(d.mass_matrix(model, th) - A_ref)) < 1e-10 * scale_A
        assert np.max(np.abs(d.bias_forces(model, th, dth) - B_ref)) < 1e-10 * scale_B
        A_gen, B_gen = gen.mass_and_bias(th, dth)
        assert np.max(np.abs(A_gen - A_ref)) < 1e-10 * scale_A
        assert np.max(np.abs(B_gen - B_ref)) < 1e-10 * scale_B
