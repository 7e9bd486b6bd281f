"""Closed-loop Part A: the tuned PID beats the simple feedback (thesis Figs 14-16)."""

import pytest

from ffstwin.qtg.part_a_metrics import experiment_metrics
from ffstwin.sim.scenarios.part_a import EXPERIMENTS, experiment_table, run_experiment


@pytest.fixture(scope="module")
def metrics():
    return {
        n: experiment_metrics(EXPERIMENTS[n], experiment_table(run_experiment(EXPERIMENTS[n])))
        for n in ("position_step_simple", "position_step_pid", "sine_simple", "sine_pid")
    }


def test_tuned_pid_is_faster_and_settles(metrics):
    simple, pid = metrics["position_step_simple"], metrics["position_step_pid"]
    # simple feedback is a first-order lag of 1/(K_v kp) ~ 23 ms: rise ~ 2.2 tau ~ 51 ms
    assert simple["rise_time"] == pytest.approx(2.2 / (2.15 * 20.0), rel=0.1)
    assert pid["rise_time"] < 0.7 * simple["rise_time"]
    assert pid["settling_time"] < 0.5 * simple["settling_time"]
    assert pid["overshoot_percent"] < 5.0
    assert abs(pid["steady_state_error"]) < 1e-5


def test_sine_phase_lag_smaller_with_pid(metrics):
    s, p = metrics["sine_simple"], metrics["sine_pid"]
    # first-order lag at 5 Hz with 1/tau = 43 1/s: atan(2 pi 5 / 43) = 36 deg
    assert s["phase_lag_deg"] == pytest.approx(36.0, abs=4.0)
    assert 0.0 < p["phase_lag_deg"] < 10.0
    assert p["gain_db"] == pytest.approx(0.0, abs=0.5)


def test_spool_time_to_peak_reported(metrics):
    t = metrics["position_step_pid"]["spool_time_to_peak"]
    assert 0.002 < t < 0.012  # thesis: "about 10 ms"; the saturated spool reaches X_lim in ~4.5 ms
