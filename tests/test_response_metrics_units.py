"""Fast unit tests of the time-response figures of merit (``ffstwin.qtg.response_metrics``) on
analytic signals whose answers are known in closed form: a first-order step (rise time
tau ln 9, 2 % settling tau ln 50), an underdamped second-order step (overshoot
exp(-pi zeta / sqrt(1 - zeta^2)), peak at pi / wd), sines of set amplitude and phase."""

import math

import numpy as np
import pytest

from ffstwin.qtg.response_metrics import sine_fit, step_metrics, time_to_peak

DT = 1e-4


def first_order(tau: float, t_step: float, start: float, target: float, t_end: float = 5.0):
    t = np.arange(0.0, t_end, DT)
    y = np.where(t >= t_step, start + (target - start) * (1 - np.exp(-(t - t_step) / tau)), start)
    return t, y


def second_order(zeta: float, wn: float, t_end: float = 10.0):
    t = np.arange(0.0, t_end, DT)
    wd = wn * math.sqrt(1 - zeta**2)
    phi = math.acos(zeta)
    y = 1 - np.exp(-zeta * wn * t) / math.sqrt(1 - zeta**2) * np.sin(wd * t + phi)
    return t, y


def test_first_order_step_rise_settling_and_no_overshoot():
    tau, t_step = 0.2, 0.5
    t, y = first_order(tau, t_step, start=1.0, target=3.0)
    m = step_metrics(t, y, target=3.0, start=1.0, t_step=t_step)
    # sampled at DT: each crossing is late by less than one sample
    assert m["rise_time"] == pytest.approx(tau * math.log(9.0), abs=2 * DT)
    # 2 % band of a first-order step: tau ln 50, relative to the step time
    assert m["settling_time"] == pytest.approx(tau * math.log(50.0), abs=2 * DT)
    assert m["overshoot_percent"] == 0.0  # monotone: the peak is below the target
    # the peak of a monotone rise is the last sample: t_end - DT - t_step
    assert m["peak_time"] == pytest.approx(t[-1] - t_step, abs=1e-12)
    assert m["final_value"] == y[-1]
    # 1 - exp(-4.5 / 0.2) of a 2-unit step: the error is 2 exp(-22.5) ~ 3.4e-10
    assert m["steady_state_error"] == pytest.approx(2 * math.exp(-(t[-1] - t_step) / tau))
    assert m["steady_state_error"] > 0


def test_a_downward_step_is_measured_as_a_step():
    # the same first order, from 2 down to -1: the fractions are of the step, sign included
    tau, t_step = 0.1, 0.0
    t, y = first_order(tau, t_step, start=2.0, target=-1.0, t_end=2.0)
    m = step_metrics(t, y, target=-1.0, start=2.0, t_step=t_step)
    assert m["rise_time"] == pytest.approx(tau * math.log(9.0), abs=2 * DT)
    assert m["settling_time"] == pytest.approx(tau * math.log(50.0), abs=2 * DT)
    assert m["steady_state_error"] < 0  # still above the target: target - y < 0
    assert m["final_value"] == pytest.approx(-1.0, abs=1e-6)


def test_settle_band_is_a_fraction_of_the_step():
    tau = 0.2
    t, y = first_order(tau, 0.0, start=0.0, target=10.0)
    m = step_metrics(t, y, target=10.0, settle_band=0.05)
    # 5 % band: tau ln 20
    assert m["settling_time"] == pytest.approx(tau * math.log(20.0), abs=2 * DT)


def test_second_order_overshoot_and_peak_time():
    zeta, wn = 0.3, 10.0
    t, y = second_order(zeta, wn)
    m = step_metrics(t, y, target=1.0)
    wd = wn * math.sqrt(1 - zeta**2)
    overshoot = 100 * math.exp(-math.pi * zeta / math.sqrt(1 - zeta**2))
    # the peak is flat: sampled at DT, the maximum is within (wd DT)^2 of the true one
    assert m["overshoot_percent"] == pytest.approx(overshoot, abs=1e-4)
    assert m["peak_time"] == pytest.approx(math.pi / wd, abs=DT)
    # the 2 % envelope exp(-zeta wn t) / sqrt(1 - zeta^2) = 0.02 bounds the settling time
    envelope = -math.log(0.02 * math.sqrt(1 - zeta**2)) / (zeta * wn)
    assert 0.5 * envelope < m["settling_time"] <= envelope + DT


def test_time_before_the_step_does_not_count():
    # a spike before the step (t < t_step) must not be the peak, nor a 10 % crossing
    tau, t_step = 0.2, 1.0
    t, y = first_order(tau, t_step, start=0.0, target=1.0)
    y = y.copy()
    y[(t > 0.2) & (t < 0.3)] = 5.0
    m = step_metrics(t, y, target=1.0, t_step=t_step)
    assert m["rise_time"] == pytest.approx(tau * math.log(9.0), abs=2 * DT)
    assert m["overshoot_percent"] == 0.0
    assert m["peak_time"] > 3.0
    assert m["settling_time"] == pytest.approx(tau * math.log(50.0), abs=2 * DT)


def test_a_response_that_never_settles_or_rises():
    t = np.arange(0.0, 2.0, 0.01)
    # stuck at 5 % of the step: no 10 % crossing, no rise time, never inside the band
    m = step_metrics(t, np.full(t.size, 0.05), target=1.0)
    assert m["rise_time"] is None and m["settling_time"] is None
    # reaches 10 % but not 90 %: no rise time either
    m = step_metrics(t, np.full(t.size, 0.5), target=1.0)
    assert m["rise_time"] is None
    # the last sample leaves the band: not settled, whatever came before
    y = np.ones(t.size)
    y[-1] = 1.5
    m = step_metrics(t, y, target=1.0)
    assert m["settling_time"] is None
    assert m["steady_state_error"] == pytest.approx(-0.5) and m["final_value"] == 1.5
    assert m["overshoot_percent"] == pytest.approx(50.0)
    assert m["peak_time"] == pytest.approx(t[-1])


def test_a_response_inside_the_band_from_the_start_settles_at_zero():
    t = np.arange(0.0, 1.0, 0.01)
    y = np.full(t.size, 1.01)  # 1 % off, inside the 2 % band everywhere
    m = step_metrics(t, y, target=1.0, t_step=0.3)
    assert m["settling_time"] == 0.0
    assert m["rise_time"] == 0.0  # both crossings at the step itself
    assert m["overshoot_percent"] == pytest.approx(1.0)
    assert m["steady_state_error"] == pytest.approx(-0.01)


def test_settling_is_the_first_sample_back_inside_the_band():
    t = np.arange(0.0, 1.0, 0.1)
    y = np.array([0.0, 0.5, 1.2, 0.9, 1.05, 1.01, 0.99, 1.0, 1.0, 1.0])
    m = step_metrics(t, y, target=1.0)
    # last sample outside 2 %: index 4 (1.05); settled at the next one, t = 0.5
    assert m["settling_time"] == pytest.approx(0.5)
    # 10 % at index 1 (0.5), 90 % at index 2 (1.2): 0.1 s; the peak 1.2 at 0.2 s
    assert m["rise_time"] == pytest.approx(0.1)
    assert m["peak_time"] == pytest.approx(0.2)
    assert m["overshoot_percent"] == pytest.approx(20.0)
    # exactly at the band's edge counts as inside (> band is outside); 1.25 and 0.25 are exact
    y2 = np.array([0.0, 1.0, 1.0, 1.25, 1.0])
    m2 = step_metrics(np.arange(5.0), y2, target=1.0, settle_band=0.25)
    assert m2["settling_time"] == pytest.approx(1.0)
    # uneven samples: the crossings are the first samples at 10 % (t = 1) and 90 % (t = 1.5)
    t4, y4 = np.array([0.0, 1.0, 1.5, 3.0, 3.2]), np.array([0.0, 0.5, 0.95, 1.0, 1.0])
    m4 = step_metrics(t4, y4, 1.0)
    assert m4["rise_time"] == pytest.approx(0.5)
    # exactly 10 % and 90 % count as reached
    m3 = step_metrics(np.arange(4.0), np.array([0.0, 0.1, 0.9, 1.0]), target=1.0)
    assert m3["rise_time"] == pytest.approx(1.0)


@pytest.mark.parametrize("phase", [-2.5, -0.4, 0.0, 1.1, 3.0])
def test_sine_fit_recovers_amplitude_and_phase(phase):
    f, a = 2.0, 0.7
    t = np.arange(0.0, 3.3, 1e-3)
    y = a * np.sin(2 * math.pi * f * t + phase) + 0.4
    amp, ph = sine_fit(t, y, f, 0.5)
    # an exact sine (with offset) over whole periods: least squares leaves rounding only
    assert amp == pytest.approx(a, abs=1e-9)
    assert ph == pytest.approx(phase, abs=1e-9)


def test_sine_fit_uses_only_whole_periods_after_t_start():
    f, a = 2.0, 0.5
    t = np.arange(0.0, 4.7, 1e-3)
    y = a * np.sin(2 * math.pi * f * t)
    # a transient before t_start = 1 and a bump in the trailing part period (after 4.5 s) are
    # outside the fitted window (7 whole periods from t_start): the fit is exact
    y = y + np.where(t < 1.0, 3.0 * np.exp(-t), 0.0) + np.where(t > 4.55, 2.0 * (t - 4.55), 0.0)
    amp, ph = sine_fit(t, y, f, 1.0)
    assert amp == pytest.approx(a, abs=1e-9)
    assert ph == pytest.approx(0.0, abs=1e-9)


def test_sine_fit_needs_a_whole_period():
    f = 2.0
    # exactly one period after t_start (up to rounding of the sample times): enough
    t = np.linspace(0.3, 0.8, 501)
    y = np.sin(2 * math.pi * f * t + 0.2)
    amp, ph = sine_fit(t, y, f, 0.3)
    assert (amp, ph) == pytest.approx((1.0, 0.2), abs=1e-9)
    # (t_end - t_start) f just below 1 by rounding (0.999999999...) still counts as one
    t = np.linspace(0.1, 0.1 + 0.5 * (1 - 1e-12), 501)
    amp, _ = sine_fit(t, np.sin(2 * math.pi * f * t), f, 0.1)
    assert amp == pytest.approx(1.0, abs=1e-6)
    message = "^sine_fit needs at least one whole period after t_start$"
    with pytest.raises(ValueError, match=message):
        sine_fit(t, np.sin(2 * math.pi * f * t), f, 0.15)


def test_time_to_peak_is_the_first_time_near_the_largest_magnitude():
    t = np.arange(0.0, 1.0, 0.01)
    y = np.zeros(t.size)
    y[20] = 0.9995  # within 0.1 % of the maximum: counts, and comes first
    y[30] = -1.0  # the largest magnitude is negative
    y[50] = 0.5
    assert time_to_peak(t, y) == pytest.approx(0.20)
    # a looser fraction finds an earlier, smaller excursion (0.6 >= 0.5 of 1.0)
    y_low = y.copy()
    y_low[10] = 0.6
    assert time_to_peak(t, y_low, 0.5) == pytest.approx(0.10)
    y[20] = 0.998  # below 99.9 %: the peak itself
    assert time_to_peak(t, y) == pytest.approx(0.30)
    # exactly the fraction counts as reached
    y2 = np.array([0.0, 0.5, 1.0])
    assert time_to_peak(np.arange(3.0), y2, fraction=0.5) == pytest.approx(1.0)
    # the fraction is of the maximum, whatever its size: 0.8 of 4 is 3.2
    y3 = np.array([0.0, 3.0, 3.3, 4.0])
    assert time_to_peak(np.arange(4.0), y3, fraction=0.8) == pytest.approx(2.0)
