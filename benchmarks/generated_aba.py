"""The articulated-body algorithm, generated as straight-line code like the plant's dynamics:
θ̈ of (4.1) without forming A or solving with it.

The plant (:mod:`robot.codegen`) keeps A, B and an unrolled LDLᵀ solve, because on the
package's arms (6 and 7 joints) this O(N) recursion is not the faster program
(``benchmarks/bench_scaling.py`` prints both per call against the chain length). It lives
here, beside the scaling study that keeps it, and is tested against the numpy reference and
Pinocchio's ABA (``tests/test_forward_dynamics.py``).

It is built from :mod:`robot.codegen`'s symbolic building blocks (the straight-line program,
the forward chain on symbols, the links in world coordinates, the printer): a study of that
generator, so it reads the generator's internals on purpose.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np
import sympy as sp

from robot import codegen as cg
from robot.model import ArmModel

__all__ = ["derive_forward_dynamics", "generate_forward_source", "CompiledForward",
           "compiled_forward"]

_num, _add, _cross, _dot = cg._num, cg._add, cg._cross, cg._dot


def _spatial_inertia(m, cc, Ic):
    """The 6×6 spatial inertia of a body about the world origin, (angular; linear) order:
    [[I_O, [h]×], [[h]×ᵀ, m 1]] with h = m c and I_O = I_c + m (c·c 1 − c cᵀ)."""
    cc2 = _dot(cc, cc)
    h = [m * x for x in cc]
    hx = [[0, -h[2], h[1]], [h[2], 0, -h[0]], [-h[1], h[0], 0]]
    M = [[sp.Integer(0)] * 6 for _ in range(6)]
    for r in range(3):
        for k in range(3):
            M[r][k] = Ic[r][k] + m * ((cc2 if r == k else 0) - cc[r] * cc[k])
            M[r][k + 3] = hx[r][k]
            M[r + 3][k] = hx[k][r]
            M[r + 3][k + 3] = m if r == k else sp.Integer(0)
    return M


def _motion_cross(v, m):
    """v ×m: the spatial cross product of two motion vectors (ω, v) × (m_ω, m_v)."""
    w, vl = v[:3], v[3:]
    return _cross(w, m[:3]) + _add(_cross(w, m[3:]), _cross(vl, m[:3]))


def _force_cross(v, f):
    """v ×* f: a motion vector (ω, v) acting on a force vector (n, f)."""
    w, vl = v[:3], v[3:]
    return _add(_cross(w, f[:3]), _cross(vl, f[3:])) + _cross(w, f[3:])


def _mat6vec(M, v):
    return [sum((M[r][k] * v[k] for k in range(6)), sp.Integer(0)) for r in range(6)]


def _symmetric(prog, M):
    """A symmetric 6×6 matrix as 21 names: the upper triangle, mirrored."""
    out = [[None] * 6 for _ in range(6)]
    for r in range(6):
        for k in range(r, 6):
            out[r][k] = out[k][r] = prog.let(M[r][k])
    return out


def derive_forward_dynamics(model: ArmModel):
    """θ̈ of (4.1) by the articulated-body algorithm, on symbols, without forming A.

    Every spatial quantity is in world coordinates, about the world origin (Plücker
    (angular; linear) order): joint twists S_i = (z_i, o_i × z_i), link inertias as in
    the composite-rigid-body pass of :func:`derive_dynamics`, gravity as the base
    acceleration (0, −g). Three passes over the chain:

    1. velocities v_i = v_{i−1} + S_i θ̇_i, velocity-product accelerations
       c_i = v_{i−1} ×m S_i θ̇_i and bias forces p_i = v_i ×* 𝕀_i v_i;
    2. from the tip down, the articulated inertias: U_i = 𝕀ᴬ_i S_i, D_i = S_iᵀ U_i,
       u_i = Q_i − S_iᵀ pᴬ_i, and the parent gets 𝕀ᴬ_i − U_i U_iᵀ / D_i and
       pᴬ_i + (𝕀ᴬ_i − U_i U_iᵀ / D_i) c_i + U_i u_i / D_i;
    3. from the base up, θ̈_i = (u_i − U_iᵀ (a_{i−1} + c_i)) / D_i and
       a_i = a_{i−1} + c_i + S_i θ̈_i.

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    tuple
        ``(program, s, c, dq, Q, ddq)``: the straight-line program, the symbols of sin θ,
        cos θ, θ̇ and Q, and the N expressions of θ̈.
    """
    N = model.dof
    prog = cg._Program()
    s, c = sp.symbols(f"s0:{N}"), sp.symbols(f"c0:{N}")
    dq, Q = sp.symbols(f"dq0:{N}"), sp.symbols(f"Q0:{N}")
    origins, axes, rots = cg._forward(prog, model, c, s)
    masses, coms, inertias = cg._links_in_world(prog, model, origins, rots)
    S = [z + prog.vec(_cross(o, z)) for z, o in zip(axes, origins)]
    # pass 1: velocities, velocity products, bias forces
    v = [sp.Integer(0)] * 6
    cs, IA, pA = [], [], []
    for i in range(N):
        Sq = [dq[i] * x for x in S[i]]
        cs.append(prog.vec(_motion_cross(v, Sq)))
        v = prog.vec(_add(v, Sq))
        Ii = _spatial_inertia(masses[i], coms[i], inertias[i])
        IA.append(_symmetric(prog, Ii))
        pA.append(prog.vec(_force_cross(v, _mat6vec(IA[i], v))))
    # pass 2: articulated inertias from the tip down
    U, invD, u = [None] * N, [None] * N, [None] * N
    for i in range(N - 1, -1, -1):
        U[i] = prog.vec(_mat6vec(IA[i], S[i]))
        invD[i] = prog.let(1 / _dot(S[i], U[i]))
        u[i] = prog.let(Q[i] - _dot(S[i], pA[i]))
        if i == 0:
            break
        Ui = [x * invD[i] for x in U[i]]
        Ia = [[None] * 6 for _ in range(6)]
        for r in range(6):
            for k in range(r, 6):
                Ia[r][k] = Ia[k][r] = prog.let(IA[i][r][k] - U[i][r] * Ui[k])
        pa = _add(_add(pA[i], _mat6vec(Ia, cs[i])), [x * u[i] for x in Ui])
        IA[i - 1] = [[prog.let(IA[i - 1][r][k] + Ia[r][k]) if k >= r else None
                      for k in range(6)] for r in range(6)]
        for r in range(6):
            for k in range(r):
                IA[i - 1][r][k] = IA[i - 1][k][r]
        pA[i - 1] = prog.vec(_add(pA[i - 1], pa))
    # pass 3: accelerations from the base up
    a = [sp.Integer(0)] * 3 + [-_num(x) for x in model.gravity]
    ddq = []
    for i in range(N):
        a = prog.vec(_add(a, cs[i]))
        ddq.append(prog.let((u[i] - _dot(U[i], a)) * invD[i]))
        a = prog.vec(_add(a, [ddq[i] * x for x in S[i]]))
    return prog, s, c, dq, Q, ddq




def generate_forward_source(model: ArmModel, name="arm_forward", derived=None, cse=False) -> str:
    """Python source of ``name(theta, dtheta, Q) -> θ̈`` for this arm, by the
    articulated-body algorithm (``derived``: the output of :func:`derive_forward_dynamics`,
    if already at hand).

    Parameters
    ----------
    model : ArmModel
        The arm.
    name : str
        The generated function's name.
    derived : optional
        The output of :func:`derive_forward_dynamics`, if already at hand.
    cse : bool
        Compute the shared subexpressions once (the pure-Python backend's code; about a
        fifth fewer operations, the same values to rounding).

    Returns
    -------
    str
        Python source of one straight-line function of floats.
    """
    prog, s, c, dq, Q, ddq = derived or derive_forward_dynamics(model)
    return cg._program_source(name, f"θ̈ of {model.name!r} by the articulated-body algorithm",
                           model.dof, prog, dq, lambda pr: f"({', '.join(map(str, ddq))},)",
                           Q=Q, cse=cse)




@dataclass(frozen=True)
class CompiledForward:
    """θ̈ = A⁻¹(Q − B) by the generated articulated-body algorithm
    (:func:`derive_forward_dynamics`): no A, no solve. ``source`` is the Python code."""

    source: str
    n_lines: int
    generation_seconds: float
    _func: object
    dof: int

    def forward_dynamics_unchecked(self, theta, dtheta, Q):
        """θ̈ of (4.1) for joint angles, speeds and torques, inputs unchecked."""
        return np.asarray(self._func(theta, dtheta, Q), dtype=float)


#: per (arm's numbers, compiler): the compiled recursion, made once a process
CACHE: dict[tuple, CompiledForward] = {}


def compiled_forward(model: ArmModel, backend: str = "python") -> CompiledForward:
    """The generated articulated-body algorithm of ``model``, pure Python (``"python"``,
    the shared subexpressions computed once) or compiled by symengine's LLVM (``"llvm"``);
    made on first use and kept in :data:`CACHE`."""
    if backend not in cg.COMPILERS:
        raise ValueError(f"compiler must be one of {cg.COMPILERS}, got {backend!r}")
    key = (cg.model_fingerprint(model), backend)
    if key not in CACHE:
        t0 = time.perf_counter()
        derived = derive_forward_dynamics(model)
        source = generate_forward_source(model, derived=derived, cse=backend == "python")
        if backend == "python":
            func = cg._exec_source(source, f": {model.name} (ABA)", "arm_forward")
        else:
            f = cg._llvm_lambdify(model.dof, derived[0], derived[5], inputs=f"Q0:{model.dof}")
            func = cg._with_angles(f, model.dof)
        CACHE[key] = CompiledForward(source, source.count("\n"), time.perf_counter() - t0,
                                     func, model.dof)
    return CACHE[key]
