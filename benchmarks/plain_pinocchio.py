"""The paper's scenario as a Pinocchio user would write it: the reference of the speed
benchmark (benchmarks/bench_robot.py), written without the package's loop.

The law (4.4) from ``pin.crba``, ``pin.nonLinearEffects``, the frame Jacobian at p and its
classical acceleration; (4.9) with its dead zone from the gripper frame's rotation and
angular Jacobian; per period the plant ``pin.aba`` integrated by DOP853 at rtol = atol =
1e-10, first step T: SciPy's, stepped from Python (``method="DOP853"``, what a Pinocchio
user writes with ``solve_ivp``) or Hairer's Fortran one that the package uses by default
(``method="DOP853-Fortran"``, through ``theory.integrate.stepper``). Only the robot's
URDF (exported by the package), its gravity, the target and the paper's numbers come from
the package.
"""
import numpy as np
import pinocchio as pin

from robot.paper import D_S, LAM1, LAM2, MU1, PERIOD, PHI0, T_FINAL, THETA0
from robot.targets import PAPER_CIRCLE
from robot.urdf import to_urdf
from theory.integrate import SolverSettings, stepper


def _skew(v):
    return np.array([[0.0, -v[2], v[1]], [v[2], 0.0, -v[0]], [-v[1], v[0], 0.0]])


def plain_loop(model, t_final=T_FINAL, T=PERIOD, target=PAPER_CIRCLE, method="DOP853"):
    """Run the sampled loop, Q held; returns (‖p* − p‖ at each sample, plant evaluations).

    Parameters
    ----------
    model : robot.ArmModel
        The arm (exported to URDF once).
    t_final, T : float
        The horizon and the sampling period (s).
    target : object with ``jet(t)``
        p*, ṗ*, p̈*.
    method : {"DOP853", "DOP853-Fortran"}
        The integrator of a period.

    Returns
    -------
    (ndarray, int)
    """
    arm = pin.buildModelFromXML(to_urdf(model, gripper=False))
    full = pin.buildModelFromXML(to_urdf(model))
    for m in (arm, full):
        m.gravity.linear = np.asarray(model.gravity, dtype=float)
    ad, fd = arm.createData(), full.createData()
    tip, grip = arm.getFrameId("gripper_root"), full.getFrameId("gripper")
    world = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    N, zero = arm.nv, np.zeros(arm.nv)
    th, dth, phi = np.array(THETA0, float), np.zeros(N), np.array(PHI0, float)
    step = stepper(SolverSettings(method=method, rtol=1e-10, atol=1e-10, first_step=T))
    steps = int(round(t_final / T))
    errors, nfev = [], 0
    for k in range(steps + 1):
        t = k * T
        ps, dps, ddps = target.jet(t)
        pin.forwardKinematics(arm, ad, th, dth, zero)
        pin.updateFramePlacement(arm, ad, tip)
        p = ad.oMf[tip].translation.copy()
        errors.append(np.linalg.norm(ps - p))
        if k == steps:
            break
        J = pin.computeFrameJacobian(arm, ad, th, tip, world)[:3]
        h1 = pin.getFrameClassicalAcceleration(arm, ad, tip, world).linear
        # (4.4)
        r = ddps + LAM1 * (dps - J @ dth) + MU1 * (ps - p) - h1
        dd = J.T @ np.linalg.solve(J @ J.T, r)
        A = pin.crba(arm, ad, th)
        A = np.triu(A) + np.triu(A, 1).T
        Q = A @ dd + pin.nonLinearEffects(arm, ad, th, dth)
        # (4.9) with the dead zone: n is the gripper frame's x axis, ∂n/∂q = −[n]× J_ω
        q = np.concatenate([th, phi])
        pin.computeJointJacobians(full, fd, q)
        pin.updateFramePlacements(full, fd)
        n = fd.oMf[grip].rotation[:, 0]
        dn = -_skew(n) @ pin.getFrameJacobian(full, fd, grip, world)[3:]
        d = ps - p
        dist = np.linalg.norm(d)
        ns, rel = d / dist, dps - J @ dth
        dns = rel / dist - (d @ rel) / dist**3 * d
        D = 0.5 * float((ns - n) @ (ns - n))
        b = dn[:, N:].T @ ns
        drift = -float(n @ dns) - float(ns @ (dn[:, :N] @ dth))
        dphi = np.zeros(3) if D < D_S else b * ((LAM2 * D + drift) / float(b @ b))
        # the plant over one period, Q held

        def rhs(_t, s, Q=Q):
            return np.concatenate([s[N:], pin.aba(arm, ad, s[:N], s[N:], Q)])
        run = step(rhs, (t, t + T), np.concatenate([th, dth]))
        nfev += run.nfev
        th, dth = run.y[-1, :N], run.y[-1, N:]
        phi = phi + dphi * T
    return np.array(errors), nfev
