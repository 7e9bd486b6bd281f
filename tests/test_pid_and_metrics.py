"""PID saturation/anti-windup, response metrics on analytic signals, closed-loop Part A."""

import math

import numpy as np
import pytest

from ffstwin.controllers.pid import SIMPLE_FEEDBACK, TUNED_PID, PidController, PidGains
from ffstwin.qtg.response_metrics import sine_fit, step_metrics, time_to_peak


def test_output_saturates_at_isat_and_integrator_does_not_wind_up():
    pid = PidController(PidGains(kp=100.0, ki=1000.0), period=1e-4)
    for _ in range(10000):  # 1 s of a 10 mm error that the output cannot follow
        out = pid.update(0.01, 0.0)
    assert out == pytest.approx(0.1332) and pid.saturated
    assert pid.integral < 1e-3  # held while saturated: kp*e alone saturates
    # error reverses: the output leaves saturation at once (no wound-up integral to unwind)
    assert pid.update(0.0, 0.001) < 0.0


def test_pid_is_linear_inside_limits():
    pid = PidController(PidGains(kp=10.0, ki=100.0), period=1e-3)
    assert pid.update(1e-3, 0.0) == pytest.approx(10.0 * 1e-3 + 100.0 * 1e-6)


def test_step_metrics_of_first_order_lag():
    tau = 0.01
    t = np.arange(0, 0.2, 1e-5)
    y = 1 - np.exp(-t / tau)
    m = step_metrics(t, y, 1.0)
    # read off 1e-5 s samples: one sample is 4.5e-4 of the 22 ms
    assert m["rise_time"] == pytest.approx(tau * math.log(9), rel=1e-3)
    # one 1e-5 s sample of the 39 ms: 2.6e-4
    assert m["settling_time"] == pytest.approx(tau * math.log(50), rel=1e-3)
    assert m["overshoot_percent"] == 0.0


def test_step_metrics_overshoot_of_second_order():
    z, wn = 0.5, 100.0
    wd = wn * math.sqrt(1 - z * z)
    t = np.arange(0, 0.3, 1e-5)
    y = 1 - np.exp(-z * wn * t) * (np.cos(wd * t) + z / math.sqrt(1 - z * z) * np.sin(wd * t))
    m = step_metrics(t, y, 1.0)
    # the sampled peak sits within half a 1e-5 s sample of the true one, at zero slope
    assert m["overshoot_percent"] == pytest.approx(
        100 * math.exp(-z * math.pi / math.sqrt(1 - z * z)), rel=1e-3
    )
    # half a 1e-5 s sample of the 36 ms: 1.4e-4
    assert m["peak_time"] == pytest.approx(math.pi / wd, rel=1e-3)


def test_sine_fit_and_time_to_peak():
    t = np.arange(0, 1, 1e-4)
    amp, ph = sine_fit(t, 0.3 * np.sin(2 * np.pi * 5 * t - 0.4) + 0.1, 5.0, 0.2)
    # an exact sine over whole periods, least squares: rounding only
    assert amp == pytest.approx(0.3, rel=1e-9) and ph == pytest.approx(-0.4, abs=1e-9)
    # first time within 0.1 % of the peak: 0.25 - acos(0.999) / (2 pi), read off 1e-4 s
    # samples: up to two of them
    assert time_to_peak(t, np.sin(2 * np.pi * t)) == pytest.approx(
        0.25 - math.acos(0.999) / (2 * math.pi), abs=2e-4
    )


def test_the_pid_presets_have_their_documented_loop_gains_and_margins():
    """The Part A loop by hand: the no-load valve flow gain K_q = C_d w sqrt(P_S / rho) per
    metre of spool, X_lim / I_sat metres of spool per ampere, over the piston area A: the loop
    gain K_P K_x K_q / A is 43.2 1/s for SIMPLE_FEEDBACK (a 23 ms first-order lag) and 259 1/s
    for TUNED_PID (0.5 %: the parameters' rounding). With the spool's second order (534 rad/s,
    zeta 0.48), python-control's margins of the linear loop: TUNED_PID crosses over below the
    spool's frequency with 49 deg of phase margin (+/-1 deg), the P loop with 86 deg."""
    import control as ct

    from ffstwin.sim.actuators.hydraulic import EhvActuatorParams

    p = EhvActuatorParams()
    v, sup, cyl = p.valve, p.supply, p.cylinder
    kx = v.spool_travel_limit / v.saturation_current
    kq = v.discharge_coefficient * v.port_width * math.sqrt(sup.supply_pressure / sup.density)
    plant = kx * kq / cyl.piston_area
    assert SIMPLE_FEEDBACK.kp * plant == pytest.approx(43.2, rel=5e-3)
    # 23 ms is 1/43.2 = 23.15 ms to the thesis' 2 figures
    assert 1.0 / (SIMPLE_FEEDBACK.kp * plant) == pytest.approx(0.023, rel=0.01)
    assert TUNED_PID.kp * plant == pytest.approx(259.0, rel=5e-3)
    s = ct.tf("s")
    wn, zeta = v.spool_natural_frequency, v.spool_damping_ratio
    spool = wn**2 / (s**2 + 2 * zeta * wn * s + wn**2)
    margins = {}
    for name, g in (("simple", SIMPLE_FEEDBACK), ("tuned", TUNED_PID)):
        loop = (g.kp + g.ki / s + g.kd * s) * plant / s * spool
        _, pm, _, crossover = ct.margin(loop)
        margins[name] = (pm, crossover)
    assert margins["tuned"][0] == pytest.approx(49.0, abs=1.0)
    assert margins["tuned"][1] < wn
    assert margins["simple"][0] == pytest.approx(86.0, abs=1.0)  # the thesis quotes whole degrees
