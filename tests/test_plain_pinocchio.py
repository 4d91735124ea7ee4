"""The benchmark's reference (benchmarks/plain_pinocchio.py), the loop a Pinocchio user
would write, runs the same scenario as the package: the same errors at every sample and
the same number of plant evaluations, so a speed ratio compares like with like."""
import numpy as np
import pytest

pytest.importorskip("pinocchio")
from plain_pinocchio import plain_loop  # noqa: E402

from robot.controller import VelocityAccelerationController  # noqa: E402
from robot.model import paper_robot  # noqa: E402
from robot.simulate import simulate  # noqa: E402


@pytest.mark.parametrize("method", ["DOP853", "DOP853-Fortran"])
def test_the_plain_loop_is_the_packages_scenario(method):
    """On each integrator (the package's run on the same one)."""
    from robot.simulate import period_settings
    model = paper_robot()
    err, nfev = plain_loop(model, t_final=3.0, method=method)
    run = simulate(VelocityAccelerationController(model), 3.0,
                   settings=period_settings(0.05, method))
    assert nfev == run.nfev and err.shape == run.err.shape
    np.testing.assert_allclose(err, run.err, rtol=0, atol=1e-9)
    # and it is not vacuous: another gain gives another run
    other = simulate(VelocityAccelerationController(model, lam1=3.5), 3.0)
    assert np.abs(other.err - err).max() > 1e-3
