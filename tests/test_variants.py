"""The studies' changes of the law as parts of the controller (robot.controller.Change,
robot.studies.variants): what each replaces, in which order they act, what is refused."""
import dataclasses
import pickle

import numpy as np
import pytest

from robot.controller import Change, VelocityAccelerationController, papers_rules
from robot.model import paper_robot
from robot.paper import D_S
from robot.studies.variants import (DriftDeadZone, GraspRadius, Hysteresis, MidFeedforward,
                                    MidGripper, NoFeedforward, NullSpaceDamping,
                                    PrintedStart, variant_of)

CTRL = VelocityAccelerationController(paper_robot(), backend="numpy")


@dataclasses.dataclass(frozen=True)
class Shift(Change):
    """Moves p̈* by a constant: a change whose effect is known by hand."""

    by: float = 1.0

    def reference(self, law, t, period, jet):
        ps, dps, ddps = jet
        return ps, dps, ddps + self.by


def test_each_change_replaces_its_rule_and_only_it():
    jet = CTRL.target.jet(0.7)
    assert papers_rules(CTRL) == ()
    c = variant_of(CTRL, NoFeedforward)
    assert papers_rules(c) == ("reference",)
    assert np.array_equal(c.reference(0.7)[2], np.zeros(3))
    assert all(np.array_equal(a, b) for a, b in zip(c.reference(0.7)[:2], jet[:2]))
    mid = variant_of(CTRL, MidFeedforward).reference(0.7, period=0.05)[2]
    assert np.array_equal(mid, CTRL.target.jet(0.725)[2])
    both = variant_of(CTRL, Hysteresis, DriftDeadZone, D_on=0.01)
    assert papers_rules(both) == ("dead_zone_level", "dead_zone_rate")
    assert (both.dead_zone_level(True), both.dead_zone_level(False)) == (D_S, 0.01)
    assert both.dead_zone_rate == 0.0 and CTRL.dead_zone_rate is None
    assert papers_rules(variant_of(CTRL, MidGripper, PrintedStart)) == ("__call__", "sampled")
    # null-space damping is a gain of the controller, not a change of its rules
    damped = variant_of(CTRL, NullSpaceDamping)
    assert damped.null_damping == NullSpaceDamping.DEFAULT and papers_rules(damped) == ()


def test_another_law_is_a_change_of_theta_ddot_and_a_subclass_counts_as_another_law():
    """A change's θ̈ replaces (4.4)'s, after the null-space damping; a subclass of the
    controller is refused by the runs that need the paper's own rule, and not compiled."""
    import dataclasses

    from robot.continuous import simulate_continuous
    from robot.controller import compiles_its_law

    @dataclasses.dataclass(frozen=True)
    class Still(Change):
        def acceleration(self, law, t, theta, dtheta, frames, J, dd):
            return -dtheta

    from robot.paper import THETA0
    th, dth = THETA0 + 0.1, np.linspace(1.0, 2.0, 6)
    still = dataclasses.replace(CTRL, changes=(Still(),), null_damping=3.0)
    assert papers_rules(still) == ("commanded_acceleration",)
    assert np.array_equal(still.commanded_acceleration(0.2, th, dth)[0], -dth)

    @dataclasses.dataclass(frozen=True)
    class Short(Change):
        def acceleration(self, law, t, theta, dtheta, frames, J, dd):
            return dd[:3]

    with pytest.raises(ValueError, match=r"Short.acceleration returned an array of shape "
                                         r"\(3,\); θ̈ has shape \(6,\)"):
        dataclasses.replace(CTRL, changes=(Short(),)).commanded_acceleration(0.2, th, dth)

    @dataclasses.dataclass(frozen=True)
    class Mine(VelocityAccelerationController):
        pass

    mine = Mine(CTRL.model, backend="llvm")
    assert papers_rules(mine) == ("sampled",) and not compiles_its_law(mine)
    assert compiles_its_law(VelocityAccelerationController(CTRL.model, backend="llvm"))
    with pytest.raises(ValueError, match=r"runs the paper's law only.*\['sampled'\]"):
        simulate_continuous(mine, 0.1, period=0.05)


def test_changes_act_in_the_order_they_are_given():
    first_drop = variant_of(CTRL, NoFeedforward, Shift)      # p̈* = 0, then + 1
    first_shift = variant_of(CTRL, Shift, NoFeedforward)     # p̈* + 1, then 0
    assert np.array_equal(first_drop.reference(0.3)[2], np.ones(3))
    assert np.array_equal(first_shift.reference(0.3)[2], np.zeros(3))


def test_a_changes_parameters_read_as_the_controllers():
    c = variant_of(CTRL, Hysteresis, GraspRadius, grasp_radius=0.5, lam2=3.0)
    assert (c.D_on, c.grasp_radius, c.lam2) == (2 * D_S, 0.5, 3.0)
    with pytest.raises(AttributeError, match="no attribute 'D_off'"):
        c.D_off
    assert pickle.loads(pickle.dumps(c)) == c
    # a copy with other gains keeps the changes, bound to the copy
    assert dataclasses.replace(c, lam1=6.0).changes == c.changes


def test_what_cannot_be_combined_is_refused():
    with pytest.raises(TypeError, match="changes must be robot.controller.Change"):
        VelocityAccelerationController(paper_robot(), changes=("hysteresis",))
    with pytest.raises(ValueError, match="one kind appears twice"):
        dataclasses.replace(CTRL, changes=(Hysteresis(), Hysteresis(0.01)))
    with pytest.raises(ValueError, match="each replace the sampled law"):
        variant_of(CTRL, PrintedStart, GraspRadius)
    with pytest.raises(ValueError, match="D_on must be None or > D_s"):
        variant_of(CTRL, Hysteresis, D_on=D_S / 2)
    with pytest.raises(ValueError, match="null_damping must be >= 0"):
        variant_of(CTRL, NullSpaceDamping, null_damping=-1.0)
    with pytest.raises(TypeError, match="parts must be changes"):
        variant_of(CTRL, dict)
