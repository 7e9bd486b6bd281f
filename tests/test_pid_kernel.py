"""The compiled PID sample (``ffstwin.controllers.pid_kernel``) against hand-computed
sequences, on the compiled kernel and on its Python source (conftest.kernel_mode;
``PidController`` imports the sample at each call, so it runs the swapped one)."""

import math

import numpy as np
import pytest

from ffstwin.controllers.pid import PID_STATE, PidController, PidGains


@pytest.fixture
def pid_kernel(kernel_mode):
    """Each test once on the compiled sample and once on its Python source."""
    return kernel_mode


def test_pid_with_filtered_derivative_follows_the_hand_sequence(pid_kernel):
    """kp 10, ki 100, kd 0.5, derivative filter 1 ms at T = 1 ms (a = T / (Tf + T) = 0.5),
    reference 1 and the measurements 0, 0.1, 0.3 (open loop), by hand:

    k0: e 1, I 1e-3, no derivative yet (no last measurement): 10 + 0.1 = 10.1;
    k1: e 0.9, I 1.9e-3, D = 0.5 (-0.1 / 1e-3) = -50: 9 + 0.19 - 25 = -15.81;
    k2: e 0.7, I 2.6e-3, D = -50 + 0.5 (-200 + 50) = -125: 7 + 0.26 - 62.5 = -55.24.
    """
    pid = PidController(
        PidGains(kp=10.0, ki=100.0, kd=0.5, output_limit=100.0, derivative_filter_time=1e-3),
        period=1e-3,
    )
    got = [pid.update(1.0, y) for y in (0.0, 0.1, 0.3)]
    # the hand values are exact decimals; 1e-12 leaves the rounding of the float sums
    np.testing.assert_allclose(got, [10.1, -15.81, -55.24], rtol=1e-12)
    assert pid.integral == pytest.approx(2.6e-3, rel=1e-12)  # rounding of three sums only
    assert pid.state[PID_STATE["derivative"]] == pytest.approx(-125.0, rel=1e-12)  # as above
    assert not pid.saturated
    pid.reset()
    assert np.all(pid.state == 0.0) and not pid.saturated


def test_pi_step_response_ramps_by_ki_e_t_per_sample(pid_kernel):
    """A PI on a constant error e = 2 mm (measurement held): u_k = kp e + ki e T (k + 1),
    a straight line of slope ki e per second from kp e + ki e T (no derivative term)."""
    kp, ki, period, e = 20.0, 500.0, 1e-3, 2e-3
    pid = PidController(PidGains(kp=kp, ki=ki, output_limit=10.0), period=period)
    got = np.array([pid.update(e, 0.0) for _ in range(20)])
    expected = kp * e + ki * e * period * np.arange(1, 21)
    np.testing.assert_allclose(got, expected, rtol=1e-12)  # rounding of the running sum only
    assert pid.state[PID_STATE["valve_command"]] == got[-1]  # the output, held for the record


def test_conditional_integration_holds_and_releases_the_integrator(pid_kernel):
    """Anti-windup by hand: with kp e alone beyond the limit the integrator holds at 0 and the
    output is the limit; an error that drives it back out of saturation integrates at once,
    on either side."""
    pid = PidController(PidGains(kp=100.0, ki=1000.0, output_limit=1.0), period=1e-3)
    for _ in range(50):
        assert pid.update(0.05, 0.0) == 1.0  # kp e = 5 A against a 1 A limit
    assert pid.integral == 0.0 and pid.saturated
    assert pid.update(-0.05, 0.0) == -1.0 and pid.integral == 0.0  # the other side
    # a wound state (I = 0.01 m s: ki I = 10 A) with a small error back toward zero:
    # unsat_next = 100 (-1e-3) + 1000 (0.01 - 1e-6) = 9.899 > 1 and e < 0: it integrates
    pid.state[PID_STATE["integral"]] = 0.01
    assert pid.update(0.0, 1e-3) == 1.0
    assert pid.integral == pytest.approx(0.01 - 1e-6, rel=1e-12)  # one exact-decimal sum
    pid.state[PID_STATE["integral"]] = -0.01  # mirrored: e > 0 below -limit integrates
    assert pid.update(1e-3, 0.0) == -1.0
    assert pid.integral == pytest.approx(-0.01 + 1e-6, rel=1e-12)  # as above


def test_nan_measurement_propagates(pid_kernel):
    """The docstring's contract: a NaN measurement gives a NaN output (no silent clamp)."""
    pid = PidController(PidGains(kp=1.0), period=1e-3)
    assert math.isnan(pid.update(0.0, math.nan))
