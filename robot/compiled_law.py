"""One sample of the paper's law as one compiled call: (4.4) and (4.9) generated with the
kinematics and the dynamics they read, and compiled by symengine's LLVM backend.

The reference is :class:`robot.controller.VelocityAccelerationController`, which computes
the arrays of :mod:`robot.law` with the backend's kinematics and dynamics and solves with
numpy; here the same equations are written out on symbols, after the generated kinematics
(p, J, h1, n, ∂n/∂θ, ∂n/∂φ: :func:`robot.codegen.derive_kinematics`) and the generated
dynamics (A, B: :func:`robot.codegen.derive_dynamics`), the 3 × 3 system of J⁺ solved by an
unrolled LDLᵀ (JJᵀ is symmetric positive definite where J has full rank), and compiled as
one function of (θ, φ, θ̇, the jet (4.4) tracks, p* and ṗ* of n*, λ1, μ1, λ2, k), with
the null-space damping θ̈ −= k (I − J⁺J)θ̇ of the studies (k = 0: the paper's law). What
stays in Python is what decides: the singularity tests, cond J (from JJᵀ's eigenvalues, as
:func:`robot.controller.conditioning`), the dead zone's rule and the rate φ̇ asks,
φ̇ = b (Ḋ₀ − Ḋ_wanted)/‖b‖² from the compiled b = (∂n/∂φ)ᵀn*, Ḋ₀ and ‖b‖², as
:func:`robot.law.gripper_law` writes it.
``tests/test_compiled_law.py`` holds it to the reference to 1e-12 on the paper's arm, UR5
and Panda, in and out of the dead zone.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from .codegen import (derive_dynamics, derive_kinematics, disk_cached, kinematics_layout,
                      ldlt_solve, model_fingerprint, symengine_outputs)
from .model import ArmModel

__all__ = ["CompiledLaw", "compiled_law", "LAW_OUTPUTS"]

#: what one call returns, in order, with the sizes for N joints and m gripper angles
LAW_OUTPUTS = ("Q: N", "ddtheta: N", "J: 3N (row-major)", "p: 3", "JJt: 9",
               "b: m, (∂n/∂φ)ᵀ n*", "drift: Ḋ with φ̇ = 0", "D", "gain2: ‖b‖²",
               "dist2: ‖p* − p‖²")


def derive_law(model: ArmModel):
    """The law's sample on symengine symbols.

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    (inputs, outputs)
        The symbols, in the order the compiled function takes them (θ, φ, θ̇; p*, ṗ*, p̈*
        of (4.4); p* and ṗ* of n*; λ1, μ1, λ2, k), and the expressions of
        :data:`LAW_OUTPUTS`.
    """
    N, m = model.dof, model.gripper_dof
    kprog, _, _, _, kouts = derive_kinematics(model)
    se, q, dq, kin = symengine_outputs(N, kprog, kouts, N + m)
    dprog, *_, A, B = derive_dynamics(model)
    _, _, _, dyn = symengine_outputs(N, dprog, [A[i][j] for i in range(N) for j in range(N)]
                                     + list(B))
    ps, dps, ddps, pn, dpn = (list(se.symbols(f"{x}0:3"))
                              for x in ("ps", "dps", "ddps", "pn", "dpn"))
    lam1, mu1, lam2, k_null = se.symbols("lam1 mu1 lam2 k_null")
    at = {name: kin[where] for name, where in kinematics_layout(N, m).items()}
    p, h1, n = at["p"], at["h1"], at["n"]
    J, dn_dth = ([x[r * N:(r + 1) * N] for r in range(3)] for x in (at["J"], at["dn_dtheta"]))
    dn_dphi = [at["dn_dphi"][r * m:(r + 1) * m] for r in range(3)]
    Am = [[dyn[i * N + j] for j in range(N)] for i in range(N)]
    Bv = dyn[N * N:]

    def dot(a, b):
        return sum((x * y for x, y in zip(a, b)), se.Integer(0))
    Jdq = [dot(row, dq) for row in J]
    # (4.4): θ̈ = Jᵀ y with (JJᵀ) y = p̈* + λ1(ṗ* − Jθ̇) + μ1(p* − p) − h1
    r = [ddps[i] + lam1 * (dps[i] - Jdq[i]) + mu1 * (ps[i] - p[i]) - h1[i] for i in range(3)]
    M = [[dot(J[a], J[b]) for b in range(3)] for a in range(3)]
    y = ldlt_solve(se, M, r)
    # and θ̈ −= k (θ̇ − J⁺Jθ̇), the null-space damping (k = 0: the paper's law)
    y_null = ldlt_solve(se, M, Jdq)
    dd = [sum((J[a][i] * y[a] for a in range(3)), se.Integer(0))
          - k_null * (dq[i] - sum((J[a][i] * y_null[a] for a in range(3)), se.Integer(0)))
          for i in range(N)]
    Q = [dot(Am[i], dd) + Bv[i] for i in range(N)]
    # (4.6)–(4.9): n* = (p* − p)/‖p* − p‖ and its rate, D, the drift and b
    d = [pn[i] - p[i] for i in range(3)]
    dist2 = dot(d, d)
    dist = se.sqrt(dist2)
    dpd = [dpn[i] - Jdq[i] for i in range(3)]
    ns = [x / dist for x in d]
    dns = [dpd[i] / dist - dot(d, dpd) / dist**3 * d[i] for i in range(3)]
    D = dot([ns[i] - n[i] for i in range(3)], [ns[i] - n[i] for i in range(3)]) / 2
    drift = -dot(n, dns) - dot(ns, [dot(row, dq) for row in dn_dth])
    b = [sum((dn_dphi[r][j] * ns[r] for r in range(3)), se.Integer(0)) for j in range(m)]
    gain2 = dot(b, b)
    inputs = list(q) + list(dq) + ps + dps + ddps + pn + dpn + [lam1, mu1, lam2, k_null]
    outputs = (Q + dd + [x for row in J for x in row] + list(p)
               + [x for row in M for x in row] + b + [drift, D, gain2, dist2])
    return inputs, outputs


@dataclass(frozen=True)
class CompiledLaw:
    """The compiled sample of the law for one arm: :meth:`__call__` gives the arrays of
    :data:`LAW_OUTPUTS`."""

    dof: int
    gripper_dof: int
    generation_seconds: float
    _func: object

    def __call__(self, theta, phi, dtheta, jet, direction, gains):
        """One sample.

        Parameters
        ----------
        theta, phi, dtheta : arrays (N,), (m,), (N,)
            The state.
        jet : (p*, ṗ*, p̈*)
            What (4.4) tracks at the sample.
        direction : (p*, ṗ*)
            The target's position and velocity, for n* and ṅ*.
        gains : (λ1, μ1, λ2, k)
            The law's gains and the null-space damping (0: none).

        Returns
        -------
        tuple
            Q, θ̈_cmd, J (3, N), p, JJᵀ (3, 3), b = (∂n/∂φ)ᵀn* (m,), Ḋ₀, D, ‖b‖² and
            ‖p* − p‖².
        """
        N, m = self.dof, self.gripper_dof
        a = self._func(np.concatenate([theta, phi, dtheta, *jet, *direction, gains]))
        k = 2 * N
        i = k + 3 * N + 12
        return (a[:N], a[N:k], a[k:k + 3 * N].reshape(3, N), a[k + 3 * N:k + 3 * N + 3],
                a[k + 3 * N + 3:i].reshape(3, 3), a[i:i + m], *a[i + m:])


_CACHE: dict = {}


def compiled_law(model: ArmModel) -> CompiledLaw:
    """The compiled law of ``model`` (generated and compiled on first use, then cached per
    process by the numbers the code folds in, and on disk for the next process:
    :func:`robot.codegen.disk_cached`).

    Parameters
    ----------
    model : ArmModel
        The arm.

    Returns
    -------
    CompiledLaw
    """
    key = model_fingerprint(model)
    if key not in _CACHE:
        t0 = time.perf_counter()

        def make():
            import symengine as se
            inputs, outputs = derive_law(model)
            return (se.Lambdify(inputs, outputs, backend="llvm", cse=True, opt_level=2),)
        func, = disk_cached("law", model, make)
        _CACHE[key] = CompiledLaw(model.dof, model.gripper_dof, time.perf_counter() - t0,
                                  func)
    return _CACHE[key]
