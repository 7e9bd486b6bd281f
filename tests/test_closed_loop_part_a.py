"""Closed-loop Part A: the tuned PID beats the simple feedback (thesis Figs 14-16)."""

import cmath
import math

import pytest

from ffstwin.controllers.pid import SIMPLE_FEEDBACK, TUNED_PID
from ffstwin.qtg.part_a_metrics import experiment_metrics
from ffstwin.sim.scenarios.part_a import EXPERIMENTS, experiment_table, run_experiment


@pytest.fixture(scope="module")
def metrics():
    return {
        n: experiment_metrics(EXPERIMENTS[n], experiment_table(run_experiment(EXPERIMENTS[n])))
        for n in ("position_step_simple", "position_step_pid", "sine_simple", "sine_pid")
    }


def _plant():
    """The Part A loop by hand: X_lim / I_sat [m/A] x C_d w sqrt(P_S / rho) [m^2/s per m of
    spool] / A [m^2] = the valve-cylinder's velocity per ampere [1/s per A/m of gain], and the
    spool's second order (534 rad/s, zeta 0.48)."""
    from ffstwin.sim.actuators.hydraulic import EhvActuatorParams

    p = EhvActuatorParams()
    v, sup = p.valve, p.supply
    kq = v.discharge_coefficient * v.port_width * math.sqrt(sup.supply_pressure / sup.density)
    return (v.spool_travel_limit / v.saturation_current * kq / p.cylinder.piston_area,
            v.spool_natural_frequency, v.spool_damping_ratio)  # fmt: skip


def _closed_loop(gains, frequency):
    """(gain [dB], phase lag [deg]) of the linear position loop with ``gains`` at ``frequency``."""
    plant, wn, zeta = _plant()
    s = 2j * math.pi * frequency
    loop = (gains.kp + gains.ki / s) * plant / s * wn**2 / (s * s + 2 * zeta * wn * s + wn**2)
    t = loop / (1 + loop)
    return 20 * math.log10(abs(t)), -math.degrees(cmath.phase(t))


def test_tuned_pid_is_faster_and_settles(metrics):
    simple, pid = metrics["position_step_simple"], metrics["position_step_pid"]
    # the simple feedback is a first-order lag of 1/(K_P plant) = 23 ms: 10-90 % rise
    # ln(9) tau = 51 ms; 5 %: the spool's second order, not in the first-order estimate
    # (measured 49.4 ms, 3 %)
    plant, _, _ = _plant()
    assert simple["rise_time"] == pytest.approx(math.log(9) / (SIMPLE_FEEDBACK.kp * plant),
                                                rel=0.05)  # fmt: skip
    assert pid["rise_time"] < 0.7 * simple["rise_time"]
    assert pid["settling_time"] < 0.5 * simple["settling_time"]
    assert pid["overshoot_percent"] < 5.0
    # the integral removes it: 1e-5 m is 0.1 % of the 10 mm step, the tail still settling
    assert abs(pid["steady_state_error"]) < 1e-5


def test_sine_gain_and_phase_are_the_linear_loops(metrics):
    """5 Hz, small signal: both loops as their linearisation predicts (the plant by hand, the
    spool's second order): simple -1.60 dB / 37.1 deg, tuned PID +0.45 dB / 5.5 deg; within
    0.1 dB and 1 deg (measured 0.03 dB, 0.34 deg: the orifice's small nonlinearity)."""
    for name, gains in (("sine_simple", SIMPLE_FEEDBACK), ("sine_pid", TUNED_PID)):
        gain, lag = _closed_loop(gains, 5.0)
        m = metrics[name]
        assert m["gain_db"] == pytest.approx(gain, abs=0.1), name
        assert m["phase_lag_deg"] == pytest.approx(lag, abs=1.0), name


def test_spool_time_to_peak_reported(metrics):
    """The saturated spool (a step to its full travel) meets its stop when its second-order
    step response first reaches 1: omega_d t = pi - acos(zeta), 4.42 ms (hand calculation);
    within one 0.5 ms physics step, which the metric samples (measured 4.50 ms)."""
    _, wn, zeta = _plant()
    expected = (math.pi - math.acos(zeta)) / (wn * math.sqrt(1 - zeta * zeta))
    t = metrics["position_step_pid"]["spool_time_to_peak"]
    assert t == pytest.approx(expected, abs=5e-4)
