"""The generated articulated-body algorithm (benchmarks/generated_aba.py, built from
robot.codegen's blocks; (θ̈ without forming A) against two
oracles: the package's numpy reference (energy form of A, Newton–Euler for B, a dense
solve) and Pinocchio's ABA on the URDF the package exports; on the paper's arm, UR5,
Panda and random chains of 1 to 12 joints."""
import numpy as np
import pytest
import sympy as sp

from robot.arms import panda, ur5
from robot.backends import NumpyDynamics
from robot.model import paper_robot, random_arm
from robot.urdf import to_urdf

from generated_aba import compiled_forward, derive_forward_dynamics, generate_forward_source

pin = pytest.importorskip("pinocchio")


def _pin_model(model):
    m = pin.buildModelFromXML(to_urdf(model, gripper=False))
    m.gravity.linear = np.asarray(model.gravity, dtype=float)
    return m, m.createData()


def _states(N, seed, k=6):
    rng = np.random.default_rng(seed)
    return [(rng.uniform(-np.pi, np.pi, N), rng.normal(0, 2, N), rng.normal(0, 50, N))
            for _ in range(k)]


def _worst(model, f, seed=0):
    """max over random states of |θ̈ − oracle| / max|oracle| for both oracles."""
    pm, pd = _pin_model(model)
    ref = NumpyDynamics(model)
    worst = [0.0, 0.0]
    for th, dth, Q in _states(model.dof, seed):
        got = np.asarray(f(th, dth, Q), dtype=float)
        for j, want in enumerate((ref.forward_dynamics(th, dth, Q),
                                  pin.aba(pm, pd, th, dth, Q))):
            worst[j] = max(worst[j], np.max(np.abs(got - want)) / np.max(np.abs(want)))
    return worst


def _generated(model):
    return compiled_forward(model).forward_dynamics_unchecked


@pytest.mark.parametrize("make", [paper_robot, ur5, panda], ids=["paper", "ur5", "panda"])
def test_generated_aba_on_three_arms(make):
    model = make()
    numpy_err, pin_err = _worst(model, _generated(model))
    assert numpy_err < 1e-12 and pin_err < 1e-12, (numpy_err, pin_err)


# the twelve-link chain takes seconds to generate: in the full run, not the quick set
@pytest.mark.parametrize("n", [1, 2, 3, 5, 8, pytest.param(12, marks=pytest.mark.slow)])
def test_generated_aba_on_random_chains(n):
    model = random_arm(n, seed=100 + n)
    numpy_err, pin_err = _worst(model, _generated(model), seed=n)
    assert numpy_err < 1e-9 and pin_err < 1e-9, (numpy_err, pin_err)


def test_the_check_can_fail():
    """The oracles see a wrong ABA: a 1 % heavier last link, or gravity left out."""
    import dataclasses
    model = paper_robot()
    links = list(model.links)
    links[-1] = dataclasses.replace(links[-1], mass=links[-1].mass * 1.01)
    heavier = dataclasses.replace(model, links=tuple(links))
    assert min(_worst(model, _generated(heavier))) > 1e-6
    no_g = dataclasses.replace(model, gravity=(0.0, 0.0, 0.0))
    assert min(_worst(model, _generated(no_g))) > 1e-3


def test_the_program_has_no_mass_matrix_and_no_solve():
    """θ̈ comes from the three passes: one division per joint (1/D_i), no N×N array."""
    model = paper_robot()
    prog, *_, ddq = derive_forward_dynamics(model)
    src = generate_forward_source(model)
    assert "solve" not in src and "linalg" not in src
    divisions = [e for _, e in prog.lines
                 if any(a.is_Pow and a.exp.is_negative for a in sp.preorder_traversal(e))]
    assert len(ddq) == model.dof
    assert len(divisions) == model.dof


def test_both_compilers_give_the_same_recursion():
    model = paper_robot()
    for backend in ("python", "llvm"):
        if backend == "llvm":
            pytest.importorskip("symengine")
        code = compiled_forward(model, backend)
        assert code.dof == 6 and "arm_forward" in code.source
        numpy_err, pin_err = _worst(model, code.forward_dynamics_unchecked, seed=3)
        assert numpy_err < 1e-12 and pin_err < 1e-12, (backend, numpy_err, pin_err)
    with pytest.raises(ValueError, match="compiler must be"):
        compiled_forward(model, "fortran")
