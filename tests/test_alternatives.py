"""The paper's law against its alternatives (robot.studies.alternatives,
robot.studies.comparison): each law is what its formula says, tuned to the poles of (4.5),
and measured the same way."""
import dataclasses

import numpy as np
import pytest

from robot import kinematics, paper_robot
from robot.studies.alternatives import (ALTERNATIVES, BlendedTarget, JointSpace, ResolvedRate,
                                        _blend, ik_reference, make_alternative)
from robot.studies.comparison import compare, comparison_run, measure
from robot.controller import VelocityAccelerationController
from robot.paper import THETA0
from robot.simulate import simulate
from robot.targets import PAPER_CIRCLE

pytestmark = pytest.mark.xdist_group("alternatives")

MODEL = paper_robot()
CTRL = VelocityAccelerationController(MODEL)
RNG = np.random.default_rng(7)


@dataclasses.dataclass(frozen=True)
class Fixed:
    """A target at rest."""
    point: tuple

    def jet(self, t):
        return np.vstack([self.point, np.zeros(3), np.zeros(3)])


def _state():
    return THETA0 + 0.2 * RNG.standard_normal(6), RNG.standard_normal(6)


def test_without_feedforward_and_at_mid_period_differ_from_the_paper_by_J_pinv_p_ddot():
    th, dth = _state()
    t, T = 1.3, 0.05
    dd_a, J, _, _ = CTRL.commanded_acceleration(t, th, dth, period=T)
    b = make_alternative("no_feedforward", CTRL, THETA0, 10.0)
    e = make_alternative("mid_feedforward", CTRL, THETA0, 10.0)
    Jp = np.linalg.pinv(J)
    acc = PAPER_CIRCLE.jet(t)[2]
    assert np.allclose(dd_a - b.commanded_acceleration(t, th, dth, period=T)[0], Jp @ acc,
                       atol=1e-9)
    acc_mid = PAPER_CIRCLE.jet(t + T / 2)[2]
    assert np.allclose(e.commanded_acceleration(t, th, dth, period=T)[0] - dd_a,
                       Jp @ (acc_mid - acc), atol=1e-9)


def test_resolved_rate_is_its_formula_and_tuned_to_the_poles_of_4_5():
    c = make_alternative("resolved_rate", CTRL, THETA0, 10.0)
    K, Kv = c.changes[-1].gains(c)
    assert (K, Kv) == (pytest.approx(2 / 3), pytest.approx(3.0))
    assert np.allclose(np.sort(np.roots([1, Kv, Kv * K])), [-2, -1])
    th, dth = _state()
    f = kinematics.forward(MODEL, th)
    J = kinematics.jacobian(MODEL, th)
    ps, dps, _ = PAPER_CIRCLE.jet(0.7)
    want = Kv * (np.linalg.pinv(J) @ (dps + K * (ps - f.p)) - dth)
    assert np.allclose(c.commanded_acceleration(0.7, th, dth)[0], want, atol=1e-9)
    with pytest.raises(ValueError, match="rate_gain must be None or a positive"):
        ResolvedRate(rate_gain=-1.0)
    # the defaults follow the gains of the controller that holds it
    faster = dataclasses.replace(c, lam1=5.0, mu1=6.0)
    assert faster.changes[-1].gains(faster) == (pytest.approx(6 / 5), pytest.approx(5.0))


def test_resolved_rate_error_follows_the_linear_error_equation_near_rest():
    """On a target at rest 1 cm away, e obeys ë + 3ė + 2e = 0 with ė(0) = 0 (closed form
    e0(2e^−t − e^−2t)) to within the nonlinearity of 1 cm of motion."""
    p0 = kinematics.gripper_root(MODEL, THETA0)
    e0 = np.array([0.01, -0.005, 0.003])
    c = dataclasses.replace(make_alternative("resolved_rate", CTRL, THETA0, 10.0),
                            target=Fixed(tuple(p0 + e0)))
    r = simulate(c, 3.0, period=0.001, hold="acceleration")
    assert r.status == "ok"
    predicted = np.outer(2 * np.exp(-r.t) - np.exp(-2 * r.t), e0)
    assert np.abs((r.p_star - r.p) - predicted).max() < 0.01 * np.linalg.norm(e0)


def test_blended_path_starts_at_p0_joins_the_circle_and_its_jet_is_consistent():
    p0 = np.array([5.0, 0.1, 4.0])
    path = BlendedTarget(PAPER_CIRCLE, tuple(p0), 1.0)
    assert np.allclose(path.jet(0.0)[0], p0)
    assert np.allclose(path.jet(0.0)[1], PAPER_CIRCLE.jet(0.0)[1])      # shifted: same ṗ
    for t in (1.0, 1.5, 7.0):
        assert np.allclose(path.jet(t), PAPER_CIRCLE.jet(t), atol=1e-12)
    h = 1e-5
    for t in (0.2, 0.5, 0.999):
        fd = (path.jet(t + h) - path.jet(t - h)) / (2 * h)
        assert np.allclose(fd[:2], path.jet(t)[1:], rtol=1e-6, atol=1e-6)
    b, db, ddb = _blend(0.0)
    assert (b, db, ddb) == (1.0, 0.0, 0.0) and _blend(1.0) == (0.0, 0.0, 0.0)
    with pytest.raises(ValueError, match="blend_time must be a positive"):
        BlendedTarget(PAPER_CIRCLE, tuple(p0), 0.0)


def test_ik_reference_is_least_norm_on_the_path_with_an_exact_acceleration():
    ref = ik_reference(MODEL, PAPER_CIRCLE, THETA0, 3.0, blend_time=1.0)
    # not at t_b = 1 s itself, where the third derivative of the path jumps
    for t in (0.0, 0.25, 0.5, 0.75, 1.5, 2.25, 2.75):
        th, dth, ddth = ref.jet(t)
        path = ref.path.jet(t)
        J = kinematics.jacobian(MODEL, th)
        assert np.linalg.norm(kinematics.gripper_root(MODEL, th) - path[0]) < 1e-7
        assert np.allclose(J @ dth, path[1], atol=1e-9)
        assert np.allclose(dth, np.linalg.pinv(J) @ path[1], atol=1e-9)      # least norm
        h = 1e-4
        if t > 0:
            fd = (ref.jet(t + h)[1] - ref.jet(t - h)[1]) / (2 * h)
            assert np.allclose(ddth, fd, rtol=1e-6, atol=1e-6), t
    assert np.allclose(ref.jet(0.0)[0], THETA0)
    with pytest.raises(ValueError, match="covers"):
        ref.jet(3.5)


def test_a_longer_blend_leaves_the_reach_and_is_refused_with_the_time():
    """The stated choice t_b = 1 s: the target starts outwards at 2π m/s, so the shifted
    path of a longer blend leaves the arm's reach (measured: 1.5 s stops at 0.40 s)."""
    with pytest.raises(ValueError, match=r"stopped \(singular\) at t = 0\.4"):
        ik_reference(MODEL, PAPER_CIRCLE, THETA0, 10.0, blend_time=1.5)


def test_joint_space_error_obeys_the_error_equation_exactly():
    """θ_r − θ obeys the error equation of (4.5) in joint space: with θ(0) = θ_r(0) and the
    arm at rest, θ_r − θ = θ̇_r(0)(e^−t − e^−2t) (θ̈ held at T = 1 ms: first order in T)."""
    c = make_alternative("joint_space", CTRL, THETA0, 2.0)
    assert isinstance(c.changes[-1], JointSpace)
    r = simulate(c, 2.0, period=0.001, hold="acceleration")
    dth0 = c.joint_reference.jet(0.0)[1]
    for k in range(0, len(r.t), 250):
        t = r.t[k]
        err = c.joint_reference.jet(t)[0] - r.theta[k]
        assert np.allclose(err, dth0 * (np.exp(-t) - np.exp(-2 * t)),
                           atol=2e-3 * np.abs(dth0).max()), t
    with pytest.raises(ValueError, match="joint_reference must be an IKReference"):
        JointSpace()


def test_without_feedforward_the_error_tends_to_the_linear_steady_lag_not_zero():
    """Theorem 3.1 in practice: (4.5) without p̈* gives ë + λ1ė + μ1e = p̈*, whose steady
    error on the circle has the amplitude Rω²/|μ1 − ω² + jλ1ω| (θ̈ held, T small)."""
    b = make_alternative("no_feedforward", CTRL, THETA0, 10.0)
    r = simulate(b, 10.0, period=0.005, hold="acceleration")
    R, w = PAPER_CIRCLE.radius, PAPER_CIRCLE.omega
    amp = R * w * w / abs(CTRL.mu1 - w * w + 1j * CTRL.lam1 * w)
    assert r.status == "ok"
    assert r.err[-200:] == pytest.approx(np.full(200, amp), rel=0.01)


def test_measures_are_what_they_say():
    r = simulate(CTRL, 3.0)
    m = measure("paper", r, window=1.0)
    assert m.peak_torque == np.abs(r.Q).max()
    assert m.rms_torque == pytest.approx(np.sqrt(np.mean(r.Q**2)))
    assert m.peak_speed == np.abs(r.dtheta).max()
    assert m.steady_error == r.err[r.t >= 2.0].max() and m.end_error == r.err[-1]
    sm = [np.linalg.norm((np.eye(6) - np.linalg.pinv(J) @ J) @ dth)
          for J, dth in ((kinematics.jacobian(MODEL, th), dth)
                         for th, dth in zip(r.theta, r.dtheta))]
    assert m.peak_self_motion == pytest.approx(max(sm), rel=1e-9)
    assert m.late_d_a == r.d_a[r.t > 2.5].max()
    assert m.finished and m.label.startswith("(a)")


def test_compare_runs_every_law_and_a_stopped_run_keeps_its_status():
    rows = compare(CTRL, 2.0, names=("paper", "no_feedforward"))
    assert [r.name for r in rows] == ["paper", "no_feedforward"]
    again = comparison_run("no_feedforward", CTRL, 2.0)
    assert (again.status, again.t_end) == (rows[1].status, rows[1].t_end)
    stopped = rows[1]
    assert stopped.status == "diverged" and stopped.steady_error == float("inf")
    assert "joint speed" in stopped.message and stopped.t_end < 2.0
    with pytest.raises(ValueError, match="names must be among"):
        compare(CTRL, 1.0, names=("paper", "lqr"))
    with pytest.raises(ValueError, match="name must be one of"):
        make_alternative("lqr", CTRL, THETA0, 1.0)
    assert len(ALTERNATIVES) == 5


def test_the_table_and_the_figure_show_a_stopped_run_as_an_outcome(tmp_path):
    import matplotlib
    matplotlib.use("Agg")
    from paper_figures import comparison
    rows = compare(CTRL, 3.0, names=("paper", "no_feedforward"))
    data = comparison.as_data(rows)
    assert data["paper"]["err"] == rows[0].err.tolist()
    lines = comparison.table(data)
    assert len(lines) == 4 and all(ln.count("|") == lines[0].count("|") for ln in lines)
    stopped = lines[3]
    cells = [c.strip() for c in stopped.strip("|").split("|")]
    assert cells[0].startswith("(b)") and cells[1] == "diverged at 1.1 s"
    assert set(cells[2:]) == {"–"}                # an outcome, no measures of a stopped run
    assert f"{data['paper']['steady_error']:.4g}" in lines[2]
    fig = comparison.plot(data)
    legend = [t.get_text() for t in fig.axes[0].get_legend().get_texts()]
    assert legend[1].endswith("(diverged at 1.1 s)") and "diverged" not in legend[0]
    assert comparison.write_table(data, tmp_path / "c.md").read_text().count("\n| (") == 2
