"""The course's reference computations: what each exercise's right answer is, with the
inputs its lesson builds (the teacher's side: :mod:`checks` loads this file where it finds
it next to itself, and ``python notebooks/handout.py`` seals what it computes into the
student's ``answer_key.json``; a student's hand-out does not hold this file).

Each exercise is declared as data in :data:`checks.EXERCISES`: its id, title and the
inputs its check needs; ``reference()``, the inputs as the lesson builds them; and its
reference computation, a function of those inputs that returns the
:class:`checks.NumberSpec` it is graded by (the value, the tolerance, the named wrong
answers, the explanation). The verifiers (Exercises 01.2 and 05.3, whose answer is the
student's own law or design) are in :mod:`checks` itself and get their inputs here.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np

#: the checks module that loads this file (``notebooks/checks.py``, beside it): it sets
#: ``checks`` before running the file, so that the exercises land in its registry whether
#: it was imported as a lesson's ``checks`` or as ``notebooks.checks``
checks = globals()["checks"]
EXERCISES, number = checks.EXERCISES, checks.number
register, critical_period = checks.register, checks.critical_period

# --- the inputs each lesson passes to its checks (what the grader uses) ---------------------

def _paper_controller():
    from robot.controller import VelocityAccelerationController
    from robot.model import paper_robot
    return VelocityAccelerationController(paper_robot())


def _pendulum_context():
    from theory.examples import pendulum
    ex = pendulum()
    return dict(system=ex.system, x0=ex.x0, y0=ex.y0, parameter_values=ex.parameter_values)


def _two_link_context():
    from theory.examples import two_link_arm
    return dict(l2=two_link_arm().workspace_bound / 2)        # a = 2 l2 for Δ = (0, π)


def _gravity_context():
    from robot.model import paper_robot
    th, _ = np.random.default_rng(0).normal(size=(2, 6))    # lesson 03's random state
    return dict(model=paper_robot(), theta=th)


def _free_fall_context():
    """Lesson 03's state: the arm falling freely from θ0 at rest, at 0.3 × 2 s."""
    from scipy.integrate import solve_ivp

    from robot import dynamics
    from robot.model import paper_robot
    from robot.paper import THETA0
    model = paper_robot()

    def free_motion(t, s):
        return np.concatenate([s[6:], dynamics.forward_dynamics(model, s[:6], s[6:],
                                                                np.zeros(6))])
    t_end = 2.0
    sol = solve_ivp(free_motion, (0, t_end), np.concatenate([THETA0, np.zeros(6)]),
                    method="DOP853", rtol=1e-10, atol=1e-10, dense_output=True)
    state = sol.sol(0.3 * t_end)
    return dict(model=model, theta=state[:6], dtheta=state[6:])


def _scenario_context(**extra):
    """The paper's controller, and ``extra`` (the horizon, …)."""
    def context():
        return dict(controller=_paper_controller(), **extra)
    return context


def _model_and_controller():
    ctrl = _paper_controller()
    return dict(model=ctrl.model, controller=ctrl)


# --- notebook 01 ----------------------------------------------------------------------------

def pd_constant_error(c=0.6, mu1=2.0, lam1=5.0):
    """ë + λ1 ė + μ1 e = −c at rest: e = −c/μ1."""
    e = -c / mu1
    return number("01.1", e, rtol=5e-3, unit="",
                  hints=[(c, "that is c itself: divide by the stiffness μ1"),
                         (-c / (2 * mu1), "at rest ė = ë = 0, so μ1 e = −c"),
                         (-c / lam1, "that is −c/λ1: at rest ė = 0, so λ1 drops out and "
                          "μ1 e = −c")],
                  explain="The PD law's acceleration error constant is μ1.")


register("01.1", "the constant error of a PD law on a parabola",
         reference=lambda: dict(c=1.5, mu1=4.0), spec=pd_constant_error)


def chord_bound(l2, angle=math.pi / 2):
    """a chord of the circle of radius l2; a hand computation: four significant digits
    pass (the prompt says so)."""
    return number("01.3", 2 * l2 * math.sin(angle / 2), rtol=1e-6, digits=4, unit="m",
                  hints=[(2 * l2, "that is the bound for Δ = (0, π); here the elbow turns "
                          "by π/2"),
                         (l2, "the tip moves along a chord of the circle of radius l2, not "
                          "its radius"),
                         (2 * l2 * math.sin(45.0), "sin takes radians: the half-angle is "
                          "π/4, not 45"),
                         (2 * l2 * math.sin(90.0 / 2), "sin takes radians: the half-angle is "
                          "π/4, not 45")],
                  explain="a = 2 l2 sin(π/4) = √2 l2, whatever q.")


register("01.3", "the bound a for Δ = (0, π/2)", context=("l2",),
         reference=_two_link_context, spec=chord_bound)


# --- notebook 02 ----------------------------------------------------------------------------

def unstable_root(gains=(1.0, 1.0, 2.0)):
    """The largest real part of the roots of z³ + λ1 z² + λ2 z + λ3 (sympy, 30 digits)."""
    import sympy as sp
    z = sp.Symbol("z")
    roots = sp.Poly(z**3 + sum(g * z**(2 - i) for i, g in enumerate(gains)), z).nroots(n=30)
    r = float(max(sp.re(r) for r in roots))
    return number("02.1", r, rtol=1e-6,
                  hints=[(-r, "the sign is wrong: that is minus the largest real part; which "
                          "root is the problem, the one furthest right?"),
                         (float(np.roots([1, *gains]).real.min()),
                          "that is the real root, the stable one; the largest real part "
                          "belongs to the complex pair"),
                         (float(np.abs(np.roots([1, *gains]).imag).max()),
                          "that is the imaginary part of the complex pair; the answer is its "
                          "real part")],
                  explain="a complex pair in the right half-plane: not Hurwitz (the Hurwitz "
                          "determinant λ1λ2 − λ3 = −1 < 0 says so too).")


register("02.1", "the unstable root of z³ + z² + z + 2", spec=unstable_root)


def critical_periods():
    """T_c of the gains (4, 3) and (2, 5)."""
    e = np.array([critical_period(4, 3), critical_period(2, 5)])
    return number("02.2", e, rtol=1e-3, unit="s",
                  hints=[(e[::-1], "the two values are swapped: (4, 3) first"),
                         ([1 / 4, 1 / 2], "that is 1/λ1; the condition is T < 2/λ1 (and "
                          "T < 2λ1/μ1)"),
                         ([2 / 3, 2 / 5], "that is 2/μ1; look at both Jury conditions: "
                          "T < 2/λ1 and T < 2λ1/μ1")],
                  explain="T_c = min(2/λ1, 2λ1/μ1): 0.5 s and 0.8 s.")


register("02.2", "two critical sampling periods", spec=critical_periods)


def lag_exponent():
    """The held p̈* is late by ≈ T/2: an error first order in T."""
    return number("02.3", 1.0, rtol=0.0, atol=0.05,
                  hints=[(2.0, "second order would mean the lag came from a truncation "
                          "error; the held feedforward is late by about T/2, a first-order "
                          "effect"),
                         (0.5, "fit log(lag) against log(T), not lag against T²")],
                  explain="first order: the feedforward is late by about T/2.")


register("02.3", "the exponent of the steady lag in T", spec=lag_exponent)


# --- notebook 03 ----------------------------------------------------------------------------

def mirrored_tip(last_link=0.8):
    """Δ = π about the last axis mirrors p across it: 2l."""
    return number("03.1", 2 * last_link, rtol=1e-6, unit="m",
                  hints=[(1.0, "that is the paper arm's 2l; build the arm with l6 = 0.8"),
                         (last_link, "that is the last link's length l; the turn by π "
                          "mirrors p across the axis: 2l")],
                  explain="2l, at every configuration.")


register("03.1", "the 2l property of another arm", reference=lambda: dict(last_link=0.8),
         spec=mirrored_tip)


def gravity_torque(model, theta):
    """B(θ, 0) of the arm."""
    from robot import dynamics
    e = dynamics.bias_forces(model, np.asarray(theta, float), np.zeros(model.dof))
    return number("03.2", e, rtol=1e-5, atol=1e-6, unit="N·m",
                  hints=[(np.zeros_like(e), "zeros are B(θ, 0) of a weightless arm; with "
                          "gravity, B(θ, 0) is gravity's torque"),
                         (e[::-1], "the six numbers are in reverse order: joint 1 first")],
                  explain="B(θ, 0) = ∂V/∂θ: at rest only gravity is left.")


register("03.2", "B(θ, 0) as the gradient of V", context=("model", "theta"),
         reference=_gravity_context, spec=gravity_torque)


def power_balance(model, theta, dtheta):
    """dT/dt = −dV/dt = −(∂V/∂θ)·θ̇ = −B(θ, 0)·θ̇ when Q = 0."""
    from robot import dynamics
    th, dth = np.asarray(theta, float), np.asarray(dtheta, float)
    e = -float(dynamics.bias_forces(model, th, np.zeros(model.dof)) @ dth)
    return number("03.3", e, rtol=1e-4, unit="W",
                  hints=[(dynamics.kinetic_energy(model, th, dth), "that is T itself, in "
                          "joules; the exercise asks its rate dT/dt")],
                  explain="dT/dt = −B(θ, 0)·θ̇ = −dV/dt.")


register("03.3", "the power balance dT/dt = −dV/dt", context=("model", "theta", "dtheta"),
         reference=_free_fall_context, spec=power_balance)


# --- notebook 04 ----------------------------------------------------------------------------

def dead_zone_angle(d_a=0.1):
    """The chord 2 sin(ψ/2) = d_a, in degrees."""
    return number("04.1", math.degrees(2 * math.asin(d_a / 2)), rtol=1e-6, digits=4, unit="°",
                  hints=[(math.degrees(math.asin(d_a)), "sin ψ = d_a is the perpendicular "
                          "distance; ‖n* − n‖ is the chord, 2 sin(ψ/2)"),
                         (math.degrees(d_a), "d_a is not the angle itself: d_a = "
                          "2 sin(ψ/2)"),
                         (d_a, "that is d_a; the angle is ψ = 2 asin(d_a/2), in degrees")],
                  explain="ψ = 2 asin(d_a/2): below 6° as the paper says.")


register("04.1", "the angle of d_a = 0.1", spec=dead_zone_angle)


def first_switch(model, controller, lam2=4.0):
    """D = D0 exp(−λ2 t) while active: the time it reaches D_s."""
    from robot import kinematics
    from robot.paper import PHI0, THETA0
    n, _, _ = kinematics.pointing(model, THETA0, PHI0)
    d = controller.target.jet(0.0)[0] - kinematics.gripper_root(model, THETA0)
    D0 = 0.5 * float(np.sum((d / np.linalg.norm(d) - n) ** 2))
    e = math.log(D0 / controller.D_s) / lam2
    return number("04.2", e, rtol=1e-3, unit="s",
                  hints=[(2 * e, "a factor of 2 too late: that is the time for λ2 = 2, the "
                          "paper's gain; use λ2 = 4"),
                         (lam2 * e, "that is ln(D(0)/D_s); divide by λ2")],
                  explain="D(t) = D(0) e^{−λ2 t} until D = D_s.")


register("04.2", "the first switch for λ2 = 4", context=("model", "controller"),
         reference=_model_and_controller, spec=first_switch)


def damped_end_error(controller, t_final):
    """The Q-held run with null-space damping k = 2, against the paper's run."""
    from robot.simulate import simulate
    from robot.studies.variants import NullSpaceDamping, variant_of
    damped = simulate(variant_of(controller, NullSpaceDamping, null_damping=2.0), t_final,
                      hold="torque")
    paper = simulate(controller, t_final, hold="torque")
    return number("04.3", float(damped.err[-1]), rtol=1e-6, unit="m",
                  hints=[(float(paper.err[-1]), "that is the paper's run, without damping; "
                          "use variant_of(ctrl, NullSpaceDamping, null_damping=2.0)"),
                         (float(damped.err.max()), "that is the largest error of the damped "
                          "run; the exercise asks the one at the end, err[-1]")],
                  explain="the damping removes the self-motion that made the Coriolis "
                          "torques turn inside each period.")


register("04.3", "the Q-held error with null-space damping k = 2",
         context=("controller", "t_final"), reference=_scenario_context(t_final=10.0),
         spec=damped_end_error)


# --- notebook 05 ----------------------------------------------------------------------------

STRICT = dict(radius=0.01, direction=0.08, dwell=1.0)


def strict_grasp(controller, t_final, period=0.01):
    """Time-to-grasp at T = 0.01 s under :data:`STRICT`; sample times: a float32 or a
    rounded print of one passes, the next sample does not."""
    from robot.preflight import whole_periods
    from robot.simulate import simulate
    from robot.studies.metrics import GraspCriterion, time_to_grasp
    run = simulate(controller, whole_periods(t_final, period), period=period,
                   hold="acceleration")
    paper_period = simulate(controller, t_final, hold="acceleration")
    strict, default, at_paper_period = [
        math.inf if t is None else t for t in
        (time_to_grasp(run, GraspCriterion(**STRICT)), time_to_grasp(run),
         time_to_grasp(paper_period, GraspCriterion(**STRICT)))]
    if strict == math.inf:
        return number("05.1", math.inf, explain="no grasp under the strict criterion")
    hints = [(default, "that is the time-to-grasp under the default criterion; use "
              "r = 0.01 m, d = 0.08 and a dwell of 1 s")]
    if at_paper_period != math.inf:
        hints.append((at_paper_period, "that is the run at the paper's T = 0.05 s; the "
                      "exercise asks T = 0.01 s"))
    return number("05.1", strict, rtol=1e-6, unit="s",
                  hints=hints + [(strict + period, "one period late: the grasp time is the "
                                  "first sample of the dwell")],
                  if_infinite="under the strict criterion the run does grasp: apply "
                              "GraspCriterion(radius=0.01, direction=0.08, dwell=1.0) to the "
                              "run at T = 0.01 s")


register("05.1", "time-to-grasp under a stricter criterion", context=("controller", "t_final"),
         reference=_scenario_context(t_final=10.0),
         placeholder="replace `answer = None` by the time-to-grasp in seconds (math.inf if "
                     "there is none)", spec=strict_grasp)


def earliest_grasp(controller, t_final, values=(1.0, 2.0, 4.0, 8.0)):
    """The λ2 of ``values`` whose θ̈-held run grasps first."""
    from robot.simulate import simulate
    from robot.studies.metrics import time_to_grasp
    best = {}
    for lam2 in values:
        ttg = time_to_grasp(simulate(dataclasses.replace(controller, lam2=lam2), t_final,
                                     hold="acceleration"))
        best[lam2] = math.inf if ttg is None else ttg
    e = min(best, key=best.get)
    wrong = [(max(values), "the largest λ2 makes d_a fall fastest, but time-to-grasp waits "
              "for the sampled saw-tooth of d_a to stay below d for a whole dwell"),
             (2.0, "2 is the paper's λ2; did you time the runs, or assume the paper's choice "
              "is the best?"),
             (max(best, key=best.get), "that λ2 grasps last, not first"),
             (best[e], "that is the earliest time-to-grasp; the answer is the λ2 that gives "
              "it")]
    return number("05.2", e, rtol=1e-9, hints=[w for w in wrong if w[0] != e],
                  explain="the fastest decay is not the earliest grasp.")


register("05.2", "the λ2 with the earliest grasp", context=("controller", "t_final"),
         reference=_scenario_context(t_final=10.0), spec=earliest_grasp)


# --- notebook 06 ----------------------------------------------------------------------------

def untrackable_acceleration(poles, x0, y0):
    """python-control's place() on ẍ = u: the target must accelerate at K₁(y0 − x0)."""
    import control
    K = control.place(np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([[0.0], [1.0]]),
                      list(poles))
    return number("06.1", float(K[0, 0] * (y0 - x0)), rtol=1e-9, unit="m/s²",
                  hints=[(float(K[0, 1] * (y0 - x0)), "that uses K₂, the velocity gain; on "
                          "the target ė = 0, so only the position gain K₁ acts"),
                         (float(K[0, 0]), "K₁ alone: multiply by the constant error the "
                          "target keeps, y0 − x0")],
                  explain="the law commands ẍ = −K₁(x − y*) with the error frozen: the "
                          "target must accelerate at that rate.")


register("06.1", "the acceleration of python-control's untrackable target",
         context=("poles", "x0", "y0"), reference=lambda: dict(poles=(-2.0, -3.0), x0=0.5,
                                                               y0=0.0),
         spec=untrackable_acceleration)


def _amp(lam1, mu1, radius, omega, sign=-1.0, power=2):
    return radius * omega**power / abs(mu1 + sign * omega**2 + 1j * lam1 * omega)


def lag_without_feedforward(lam1, mu1, radius, omega):
    """|Rω²/(μ1 − ω² + jλ1ω)|: the error equation forced by p̈*."""
    return number("06.2", float(_amp(lam1, mu1, radius, omega)), rtol=1e-6, digits=4,
                  unit="m",
                  hints=[(_amp(lam1, mu1, 1.0, omega), "that is the lag per metre of radius: "
                          "multiply by R"),
                         (_amp(lam1, mu1, radius, omega, sign=+1.0), "(jω)² = −ω²: the real "
                          "part is μ1 − ω²"),
                         (_amp(lam1, mu1, radius, omega, power=1), "the forcing is p̈*, of "
                          "amplitude Rω², not Rω")],
                  explain="without p̈* the error equation is forced by p̈*, and the lag never "
                          "decays (Theorem 3.1).")


register("06.2", "the steady lag of (4.4) without p̈*", context=("lam1", "mu1", "radius", "omega"),
         reference=lambda: dict(lam1=4.0, mu1=4.0, radius=4.0, omega=math.pi / 2),
         spec=lag_without_feedforward)


def torque_limit_lost(controller, fractions, t_final=10.0):
    """The largest fraction of the nominal run's peak torques at which tracking is lost
    (late error beyond LOSS_FACTOR × the nominal's, or a stop); fractions 1 % apart: a
    float32 of the right one passes, a neighbour does not."""
    from robot.simulate import simulate
    from robot.studies.degradation import LOSS_FACTOR
    from robot.studies.imperfect import TorqueLimited
    nominal = simulate(controller, t_final)
    peak = np.abs(nominal.Q).max(axis=0)
    ref = nominal.err[nominal.t >= t_final - 2.0].max()
    lost = {}
    for f in tuple(fractions):
        r = simulate(TorqueLimited(controller, f * peak), t_final)
        late = r.err[r.t >= r.t[-1] - 2.0].max()
        lost[f] = r.status != "ok" or late > LOSS_FACTOR * ref
    gone = [f for f, g in lost.items() if g]
    e = max(gone) if gone else math.inf
    hints = ([(min(gone), "that is the smallest fraction at which tracking is lost; the "
               "question asks for the largest")] if gone and min(gone) != e else [])
    hints += [(f, "tracking is kept there (late error within ten times the nominal run's)")
              for f, g in lost.items() if not g]
    if e != math.inf:
        hints.append((1 - e, "that is the share cut off the peak; the answer is the fraction "
                      "f that is kept"))
    return number("06.3", e, rtol=1e-6, hints=hints,
                  explain="on this reconstruction the held-Q loop has almost no torque to "
                          "spare.")


register("06.3", "the largest torque limit at which tracking is lost",
         context=("controller", "fractions"),
         reference=_scenario_context(fractions=(0.99, 0.98, 0.97, 0.95)),
         spec=torque_limit_lost)


# --- the verifiers' inputs --------------------------------------------------------------

for _id, _reference in (("01.2", _pendulum_context), ("05.3", _scenario_context())):
    EXERCISES[_id] = dataclasses.replace(EXERCISES[_id], reference=_reference)
