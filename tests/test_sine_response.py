"""The steady-state sine measurement on a system whose answer is known: a lightly damped
second-order system H(s) = wn^2 / (s^2 + 2 zeta wn s + wn^2), started from rest (so its
transient rings at the resonance, as the motion base's oil-column modes do)."""

import math

import numpy as np
import pytest
from scipy import signal

from ffstwin.qtg.sine_response import fit_sine, log_grid, measure, unwrap_deg

ZETA = 0.05
FN = 6.0  # Hz
WN = 2 * math.pi * FN
SYSTEM = signal.lti([WN * WN], [1.0, 2 * ZETA * WN, WN * WN])


def exact(f: float) -> tuple[float, float]:
    """|H(j w)| [dB] and its phase [deg] (the reference)."""
    h = WN * WN / ((WN * WN - (2 * math.pi * f) ** 2) + 2j * ZETA * WN * 2 * math.pi * f)
    return 20 * math.log10(abs(h)), math.degrees(np.angle(h))


def second_order_run(f: float, amplitude: float = 0.01, disturbance=None):
    """``run(settle, periods)`` for measure(): the sine starts at t = 0.2 s from rest."""

    def run(settle: float, periods: int):
        start = 0.2
        t_fit = start + settle
        t = np.arange(0.0, t_fit + periods / f + 1e-9, 1.0 / (400 * f))
        u = np.where(t >= start, amplitude * np.sin(2 * math.pi * f * (t - start)), 0.0)
        _, y, _ = signal.lsim(SYSTEM, u, t)
        if disturbance is not None:
            y = y + disturbance(t)
        return t, u, y, t_fit

    return run


@pytest.mark.parametrize("f", [5.4, 5.8, 6.0, 6.2, 6.6])
def test_measure_recovers_gain_and_phase_near_the_resonance(f):
    # the transient decays with tau = 1 / (zeta wn) = 0.53 s; the detector must wait it out
    point, _ = measure(second_order_run(f), f)
    gain, phase = exact(f)
    assert point.settled
    # tolerances: the requirement's 0.1 dB / 1 deg; lsim's interpolation error at 400
    # samples per period is ~1e-4 relative (0.001 dB)
    assert point.gain_db == pytest.approx(gain, abs=0.1)
    assert point.phase_deg == pytest.approx(phase, abs=1.0)
    assert point.distortion < 0.01  # a linear plant: lsim's ~1e-4 only


def test_a_short_settle_is_flagged_not_believed():
    # 1.5 periods of settling then a 4-period fit (the old QTG read 2 periods): the transient
    # is still there, the halves disagree, and with no room to wait the point is unsettled
    f = 6.0
    point, _ = measure(second_order_run(f), f, settle=1.5 / f, max_settle=1.5 / f)
    gain, _ = exact(f)
    assert not point.settled
    assert abs(point.drift_db) > 0.05
    assert abs(point.gain_db - gain) > 0.1  # what it would have reported


def test_a_limit_cycle_shows_as_distortion():
    # a 55 Hz ring of 20 % of the response amplitude rides on the sine: the fit's residual
    # RMS / amplitude is 0.2 / sqrt(2) = 0.141 of it
    f = 1.0
    gain, _ = exact(f)
    amp = 0.01 * 10 ** (gain / 20)
    point, _ = measure(
        second_order_run(f, disturbance=lambda t: 0.2 * amp * np.sin(2 * math.pi * 55.0 * t)), f
    )
    assert point.distortion == pytest.approx(0.2 / math.sqrt(2), rel=0.02)
    assert point.gain_db == pytest.approx(gain, abs=0.01)  # orthogonal: the gain is untouched


def test_fit_sine_of_an_exact_sine_with_offset():
    t = np.linspace(0.0, 2.0, 2001)
    y = 0.3 * np.sin(2 * math.pi * 2.0 * t + 0.7) + 0.05
    fit = fit_sine(t, y, 2.0, 0.0, 2.0)
    # an exact sine over whole periods, least squares: rounding only
    assert (fit.amplitude, fit.phase, fit.offset) == pytest.approx((0.3, 0.7, 0.05), abs=1e-12)


def test_grid_and_unwrap():
    grid = log_grid(0.1, 20.0, 30)
    assert len(grid) == 30 and grid[0] == 0.1 and grid[-1] == 20.0
    assert np.all(np.diff(np.log(grid)) > 0)
    # a lag growing through -180 deg, wrapped as it is measured, unwraps monotonically
    true = -np.linspace(0.0, 300.0, 30)
    wrapped = (true + 180.0) % 360.0 - 180.0
    assert unwrap_deg(wrapped) == pytest.approx(true)


def test_noise_reads_as_noise_not_as_a_transient():
    # white sensor noise of 5 % of the response on a settled point: the halves differ by the
    # noise, which the tolerance follows (3 sigma of the residual's own scatter)
    f = 1.0
    gain, phase = exact(f)
    rng = np.random.default_rng(2)
    amp = 0.01 * 10 ** (gain / 20)
    run = second_order_run(f, disturbance=lambda t: 0.05 * amp * rng.standard_normal(t.size))
    point, _ = measure(run, f)
    assert point.settled
    # the requirement's 0.1 dB / 1 deg still: the fit averages the noise over its samples
    assert point.gain_db == pytest.approx(gain, abs=0.1)
    assert point.phase_deg == pytest.approx(phase, abs=1.0)
