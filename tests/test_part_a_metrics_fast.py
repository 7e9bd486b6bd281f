"""Fast unit tests of the Part A figures of merit (:func:`experiment_metrics`) on analytic
tables: a first-order step (10-90 % rise tau ln 9, 2 % settling tau ln 50), an underdamped
second-order step (overshoot exp(-zeta pi / sqrt(1 - zeta^2)), peak at pi / wd), a
first-order pulse, a sine at a set gain and lag, and open-loop signals with known extremes.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from ffstwin.qtg.part_a_metrics import experiment_metrics
from ffstwin.sim.scenarios.part_a import Experiment

DT = 1e-5
T = np.arange(0.0, 0.5 + DT / 2, DT)


def _table(x, t=T, **extra):
    base = {
        "t": t,
        "piston_position": x,
        # a spool that peaks at -2e-4 m at 0.1 s (negative: argmax of |.|), then returns
        "spool_position": -2e-4 * np.exp(-(((T - 0.1) / 0.02) ** 2)),
        "pressure_a": 1e7 + 3e6 * np.sin(2 * np.pi * 4 * T),  # extremes 1.3e7 and 0.7e7
        "pressure_b": 5e6 - 1e6 * np.cos(2 * np.pi * 4 * T),  # extremes 6e6 and 4e6
        "piston_velocity": np.gradient(x, DT),
        "flow_a": 1e-4 * np.sin(2 * np.pi * 3 * T) - 3e-4 * np.exp(-(((T - 0.3) / 0.01) ** 2)),
    }
    base.update(extra)
    return base


def _common(m, figure):
    # the spool's peak and when it reaches 99.9 % of it: a Gaussian at 0.1 s, width 0.02 s
    t999 = 0.1 - 0.02 * math.sqrt(-math.log(0.999))
    assert m["figure"] == figure
    assert m["spool_peak"] == pytest.approx(-2e-4, rel=1e-9)  # sampled at its peak
    assert m["spool_time_to_peak"] == pytest.approx(t999, abs=2 * DT)  # one sample either way
    assert m["peak_pressure_a"] == pytest.approx(1.3e7, rel=1e-6)  # sampled within 1e-5 s
    assert m["min_pressure_a"] == pytest.approx(0.7e7, rel=1e-6)
    assert m["peak_pressure_b"] == pytest.approx(6e6, rel=1e-6)
    assert m["min_pressure_b"] == pytest.approx(4e6, rel=1e-6)


def test_open_loop_reports_the_final_state_and_the_signed_flow_peak():
    exp = Experiment("ol", 0.5, current=0.02, kind="open_loop", figure="Fig 4.2")
    x = 0.01 * T**2  # accelerating at 0.02 m/s^2
    m = experiment_metrics(exp, _table(x, piston_velocity=0.02 * T))
    _common(m, "Fig 4.2")
    assert m["current"] == 0.02
    # at the end of the run, t = 0.5 s (the last sample, not the first or the one before)
    assert m["final_piston_position"] == pytest.approx(0.0025, rel=1e-9)
    assert m["final_piston_velocity"] == pytest.approx(0.01, rel=1e-9)
    # the flow's largest |.| is the -3e-4 pulse at 0.3 s (plus the sine's 1e-4 sin(1.8 pi))
    assert m["peak_flow_a"] == pytest.approx(-3e-4 + 1e-4 * math.sin(2 * np.pi * 0.9), rel=1e-3)
    assert "rise_time" not in m and "frequency" not in m


def test_a_first_order_step_rises_in_tau_ln9_and_settles_in_tau_ln50():
    tau, a = 0.02, 0.01
    exp = Experiment("step", 0.5, kind="step", amplitude=a, figure="Fig 5.1")
    m = experiment_metrics(exp, _table(a * (1 - np.exp(-T / tau))))
    _common(m, "Fig 5.1")
    assert m["rise_time"] == pytest.approx(tau * math.log(9), abs=2 * DT)  # sampled crossings
    assert m["settling_time"] == pytest.approx(tau * math.log(50), abs=2 * DT)
    assert m["overshoot_percent"] == 0.0
    assert m["final_value"] == pytest.approx(a, rel=1e-9)
    assert "current" not in m and "rise_rise_time" not in m


def test_a_second_order_step_overshoots_as_its_damping_says():
    zeta, wn, a = 0.3, 2 * np.pi * 10, 0.01
    wd = wn * math.sqrt(1 - zeta**2)
    x = a * (1 - np.exp(-zeta * wn * T) * (np.cos(wd * T) + zeta * wn / wd * np.sin(wd * T)))
    m = experiment_metrics(Experiment("s2", 0.5, kind="step", amplitude=a), _table(x))
    overshoot = 100 * math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))
    assert m["overshoot_percent"] == pytest.approx(overshoot, abs=1e-3)  # sampled near the peak
    assert m["peak_time"] == pytest.approx(math.pi / wd, abs=2 * DT)


def test_a_pulse_reports_its_rise_and_its_fall():
    tau, a, width = 0.005, 0.01, 0.1
    exp = Experiment("pulse", 0.5, kind="pulse", amplitude=a, pulse_width=width)
    on = a * (1 - np.exp(-T / tau))
    x = np.where(T < width, on, a * (1 - math.exp(-width / tau)) * np.exp(-(T - width) / tau))
    m = experiment_metrics(exp, _table(x))
    _common(m, "")
    assert m["rise_rise_time"] == pytest.approx(tau * math.log(9), abs=2 * DT)
    assert m["rise_overshoot_percent"] == 0.0
    # the pulse's top, reached at its end (the rise is monotonic)
    assert m["rise_peak_time"] == pytest.approx(width, abs=2 * DT)
    # the fall from a (within e^-20) to 0 after the pulse: again tau ln 9 and tau ln 50
    assert m["fall_rise_time"] == pytest.approx(tau * math.log(9), abs=2 * DT)
    assert m["fall_settling_time"] == pytest.approx(tau * math.log(50), abs=2 * DT)
    keys = {k for k in m if k.startswith(("rise_", "fall_"))}
    assert keys == {"rise_rise_time", "rise_overshoot_percent", "rise_peak_time",
                    "fall_rise_time", "fall_settling_time"}  # fmt: skip
    assert "settling_time" not in m and "overshoot_percent" not in m


@pytest.mark.parametrize(
    "lag_deg, ref_deg", [(30.0, 0.0), (-20.0, 0.0), (350.0, 0.0), (-20.0, 170.0), (20.0, -170.0)]
)
def test_a_sine_reports_gain_lag_and_delay(lag_deg, ref_deg):
    # a reference phase near +/-180 deg puts the response's phase across the wrap
    f, a, gain = 10.0, 0.005, 0.8
    phi = math.radians(ref_deg)
    exp = Experiment("sine", 0.5, kind="sine", amplitude=a, frequency=f,
                     reference=lambda s: a * math.sin(2 * math.pi * f * s + phi))  # fmt: skip
    x = gain * a * np.sin(2 * np.pi * f * T + phi - math.radians(lag_deg))
    # the fit starts after two periods: what comes before does not count
    x = np.where(T < 2.0 / f, 0.3, x)
    m = experiment_metrics(exp, _table(x))
    _common(m, "")
    wrapped = (lag_deg + 180.0) % 360.0 - 180.0  # lags reported in (-180, 180]
    assert m["frequency"] == f
    assert m["amplitude_ratio"] == pytest.approx(gain, rel=1e-6)  # least squares, exact signal
    assert m["gain_db"] == pytest.approx(20 * math.log10(gain), abs=1e-5)
    assert m["phase_lag_deg"] == pytest.approx(wrapped, abs=1e-5)
    assert m["time_delay"] == pytest.approx(wrapped / 360.0 / f, abs=1e-8)


def test_an_unknown_kind_reports_the_common_figures_only():
    m = experiment_metrics(Experiment("x", 0.5, kind="other"), _table(0.0 * T))
    assert set(m) == {"figure", "spool_time_to_peak", "spool_peak", "peak_pressure_a",
                      "min_pressure_a", "peak_pressure_b", "min_pressure_b"}  # fmt: skip


def test_the_sine_fit_starts_after_two_periods():
    # 0.35 s at 10 Hz: 1.5 periods after the 0.2 s start, so one whole period is fitted
    f, a = 10.0, 0.005
    t = T[T <= 0.35 + DT / 2]
    exp = Experiment("sine", 0.35, kind="sine", amplitude=a, frequency=f,
                     reference=lambda s: a * math.sin(2 * math.pi * f * s))  # fmt: skip
    x = np.where(t < 0.2, -1.0, 0.5 * a * np.sin(2 * np.pi * f * t))
    tab = {k: (v[: t.size] if isinstance(v, np.ndarray) else v) for k, v in _table(x, t).items()}
    m = experiment_metrics(exp, tab)
    assert m["amplitude_ratio"] == pytest.approx(0.5, rel=1e-6)  # exact signal, least squares
    assert m["phase_lag_deg"] == pytest.approx(0.0, abs=1e-5)
