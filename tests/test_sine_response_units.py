"""Fast unit tests of the steady-state sine measurement (``ffstwin.qtg.sine_response``) on
synthetic time histories whose halves, phases and residuals are set by construction: the
detector's settled / unsettled decision at its stated tolerances (the defaults, and three
standard deviations of the residual's scatter), the settle doubling, the fit's window."""

import math

import numpy as np
import pytest

from ffstwin.qtg.sine_response import SineFit, fit_sine, log_grid, measure, unwrap_deg

N = 100  # samples per period


def piecewise_run(
    f: float,
    halves=((1.0, 0.0), (1.0, 0.0)),
    cmd=(1.0, 0.0),
    harmonic: float = 0.0,
    calls: list | None = None,
    drift=None,
    extra: bool = False,
):
    """``run(settle, periods)``: a command a_c sin(wt + p_c) and a response whose amplitude and
    phase [deg] are ``halves[0]`` over the fit window's first half and ``halves[1]`` over its
    second (``drift(settle)`` -> halves, when given), plus a 3rd harmonic of ``harmonic``
    amplitude (orthogonal to the fit over whole periods: it is all residual)."""

    seen = calls if calls is not None else []

    def run(settle: float, periods: int):
        seen.append((settle, periods))
        # a settle loop that never ends fails here, not by hanging (nor by filling the memory)
        if len(seen) > 20 or settle > 1e3:
            raise RuntimeError(f"measure called run {len(seen)} times, settle {settle:g} s")
        t0 = round(settle * f * N) / (f * N)  # on the sample grid
        t = np.arange(0, round((t0 + periods / f) * f * N) + 1) / (f * N)
        w = 2 * math.pi * f * t
        (a1, p1), (a2, p2) = drift(settle) if drift is not None else halves
        second = t > t0 + periods / 2 / f + 1e-9
        amp = np.where(second, a2, a1)
        ph = np.radians(np.where(second, p2, p1))
        y = amp * np.sin(w + ph) + harmonic * np.sin(3 * w) + 0.3
        u = cmd[0] * np.sin(w + math.radians(cmd[1]))
        if extra:  # samples after the window: not part of it
            t = np.append(t, t[-1] + np.arange(1, 50) / (f * N))
            y = np.append(y, np.full(49, 7.0))
            u = np.append(u, np.zeros(49))
            return t, u, y, t0
        return t, u, y, t0

    return run


def test_fit_periods_must_be_even_and_at_least_four():
    run = piecewise_run(1.0)
    for bad in (2, 3, 5):
        with pytest.raises(ValueError, match=f"fit_periods must be an even number >= 4, got {bad}"):
            measure(run, 1.0, fit_periods=bad, settle=1.0, max_settle=1.0)
    for good in (4, 6):
        point, (t, _, _) = measure(run, 1.0, fit_periods=good, settle=1.0, max_settle=1.0)
        assert point.window == pytest.approx((1.0, 1.0 + good))
        assert t.size == good * N + 1  # the window's samples, both ends included


def test_a_settled_point_reports_gain_phase_window_and_amplitudes():
    f = 2.0
    # response 0.5 at -30 deg, command 2 at +20 deg: gain 20 log10(0.25) = -12.04 dB, -50 deg
    run = piecewise_run(f, halves=((0.5, -30.0), (0.5, -30.0)), cmd=(2.0, 20.0))
    point, (t, u, y) = measure(run, f, settle=1.5, max_settle=1.5)
    assert point.settled
    # exact sines over whole periods: rounding only
    assert point.gain_db == pytest.approx(20 * math.log10(0.25), abs=1e-9)
    assert point.phase_deg == pytest.approx(-50.0, abs=1e-9)
    assert point.drift_db == pytest.approx(0.0, abs=1e-9)
    assert point.drift_deg == pytest.approx(0.0, abs=1e-9)
    assert point.frequency == f
    assert point.amplitude_cmd == pytest.approx(2.0, abs=1e-12)
    assert point.amplitude == pytest.approx(0.5, abs=1e-12)
    assert point.settle_time == 1.5
    assert point.window == pytest.approx((1.5, 1.5 + 4 / f))
    assert point.distortion == pytest.approx(0.0, abs=1e-9)
    assert t[0] == pytest.approx(1.5) and t[-1] == pytest.approx(3.5)
    assert u.size == y.size == t.size == 4 * N + 1
    assert y[0] == pytest.approx(0.5 * math.sin(2 * math.pi * f * 1.5 - math.radians(30)) + 0.3)


def test_phase_is_wrapped_to_plus_minus_180():
    # response at -170 deg, command at +30 deg: -200 deg is a 160 deg lead once wrapped
    run = piecewise_run(1.0, halves=((1.0, -170.0), (1.0, -170.0)), cmd=(1.0, 30.0))
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0)
    assert point.phase_deg == pytest.approx(160.0, abs=1e-9)
    # and the other way: +170 - (-30) = 200 deg -> -160 deg
    run = piecewise_run(1.0, halves=((1.0, 170.0), (1.0, 170.0)), cmd=(1.0, -30.0))
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0)
    assert point.phase_deg == pytest.approx(-160.0, abs=1e-9)


def test_drift_is_second_half_minus_first_and_wraps():
    # amplitude 1 then 1.2: +1.584 dB; phase 179 then -179 deg: a 2 deg drift, not -358
    run = piecewise_run(1.0, halves=((1.0, 179.0), (1.2, -179.0)))
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0)
    # each half is an exact sine but for the shared middle sample (1 of 201): 1e-4 dB, 0.01 deg
    assert point.drift_db == pytest.approx(20 * math.log10(1.2), abs=1e-3)
    assert point.drift_deg == pytest.approx(2.0, abs=0.02)
    assert not point.settled  # 1.6 dB is far outside the 0.05 dB default
    run = piecewise_run(1.0, halves=((1.0, -179.0), (1.0, 179.0)))
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0, tolerance_deg=2.5)
    assert point.drift_deg == pytest.approx(-2.0, abs=0.02)  # the shared middle sample
    assert point.settled  # within the 2.5 deg asked for


@pytest.mark.parametrize(
    "halves, settled",
    [
        (((1.0, 0.0), (10 ** (0.049 / 20), 0.0)), True),  # 0.049 dB: inside 0.05 dB
        (((1.0, 0.0), (10 ** (0.051 / 20), 0.0)), False),  # 0.051 dB: outside
        (((1.0, 0.0), (10 ** (-0.051 / 20), 0.0)), False),  # a fall counts as a rise does
        (((1.0, 0.0), (1.0, 0.49)), True),  # 0.49 deg: inside 0.5 deg
        (((1.0, 0.0), (1.0, 0.51)), False),
        (((1.0, 0.0), (1.0, -0.51)), False),
        (((1.0, 0.0), (1.0, 0.5)), True),  # exactly at the tolerance: inside
    ],
)
def test_default_tolerances_decide_settled(halves, settled):
    # no noise: the residual scatter allowance (step mismatch only, ~1e-3 dB) is below them
    point, _ = measure(piecewise_run(1.0, halves=halves), 1.0, settle=1.0, max_settle=1.0)
    assert point.settled is settled


def test_given_tolerances_are_used():
    halves = ((1.0, 0.0), (10 ** (0.15 / 20), 1.5))
    run = piecewise_run(1.0, halves=halves)
    assert not measure(run, 1.0, settle=1.0, max_settle=1.0)[0].settled
    assert not measure(run, 1.0, settle=1.0, max_settle=1.0, tolerance_db=0.2)[0].settled
    assert not measure(run, 1.0, settle=1.0, max_settle=1.0, tolerance_deg=2.0)[0].settled
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0, tolerance_db=0.2, tolerance_deg=2.0)
    assert point.settled


# A 3rd harmonic of amplitude c is residual r = c / sqrt 2; the halves' difference from the
# residual alone scatters by sigma = 2 (r / a) / sqrt(n_half) (relative / rad; n_half = 2 N + 1
# samples in the first half), and the module doc's tolerance is 3 sigma where that is more
# than the defaults: with c / a = 0.05 (a = 0.5): 3 sigma = 0.1300 dB and 0.857 deg.
C = 0.05
SIGMA = 2 * (C / math.sqrt(2)) / math.sqrt(2 * N + 1)
TOL_DB = 3 * 20 / math.log(10) * SIGMA
TOL_DEG = 3 * math.degrees(SIGMA)


@pytest.mark.parametrize(
    "halves, settled",
    [
        # margins of 3 %: the drift's own share of the residual moves r by < 1.2 %
        (((0.5, 0.0), (0.5 * 10 ** (0.97 * TOL_DB / 20), 0.0)), True),
        (((0.5, 0.0), (0.5 * 10 ** (1.03 * TOL_DB / 20), 0.0)), False),
        (((0.5, 0.0), (0.5, 0.97 * TOL_DEG)), True),
        (((0.5, 0.0), (0.5, 1.03 * TOL_DEG)), False),
    ],
)
def test_noise_widens_the_tolerance_to_three_sigma(halves, settled):
    assert TOL_DB > 0.1 and TOL_DEG > 0.8  # above the defaults: the noise allowance governs
    run = piecewise_run(1.0, halves=halves, harmonic=0.5 * C)
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0)
    assert point.settled is settled
    # the residual over the response amplitude (c / sqrt 2 / 1): the harmonic, up to 1.2 %
    # more through the halves' mismatch (0.9 deg of phase step: 0.0077 rms over 0.035)
    assert point.distortion == pytest.approx(C / math.sqrt(2), rel=0.02)


def test_distortion_is_relative_to_a_small_response():
    # response amplitude 0.01 with a 3rd harmonic of 0.002: residual 0.002 / sqrt 2, relative 0.141
    run = piecewise_run(1.0, halves=((0.01, 0.0), (0.01, 0.0)), harmonic=0.002)
    point, _ = measure(run, 1.0, settle=1.0, max_settle=1.0, tolerance_db=1.0, tolerance_deg=5)
    # 401 samples with both ends counted: the harmonic's rms is 1.2e-3 relative low
    assert point.distortion == pytest.approx(0.2 / math.sqrt(2), rel=3e-3)
    assert math.isfinite(point.distortion)


def test_default_settle_is_three_periods_but_at_least_one_second():
    for f, first in ((0.5, 6.0), (2.0, 1.5), (10.0, 1.0)):
        calls = []
        measure(piecewise_run(f, calls=calls), f)
        assert calls[0] == (pytest.approx(first), 4)


def test_settle_doubles_until_the_halves_agree():
    # a transient whose drift is 0.7 dB / settle: 0.7, 0.35, 0.175, 0.0875, 0.044 (settled)
    def drift(settle):
        return (1.0, 0.0), (10 ** (0.7 / settle / 20), 0.0)

    calls = []
    point, _ = measure(piecewise_run(1.0, drift=drift, calls=calls), 1.0, settle=1.0)
    assert [c[0] for c in calls] == [1.0, 2.0, 4.0, 8.0, 16.0]
    assert point.settled and point.settle_time == 16.0
    assert point.drift_db == pytest.approx(0.7 / 16, abs=1e-9)
    assert point.window[0] == pytest.approx(16.0)
    # max_settle 16: 16 itself is allowed
    calls = []
    point, _ = measure(piecewise_run(1.0, drift=drift, calls=calls), 1.0, settle=1.0, max_settle=16)
    assert point.settled and [c[0] for c in calls][-1] == 16.0
    # max_settle 15: doubling 8 would pass it; the point stays unsettled at 8
    calls = []
    point, _ = measure(piecewise_run(1.0, drift=drift, calls=calls), 1.0, settle=1.0, max_settle=15)
    assert not point.settled and point.settle_time == 8.0
    assert [c[0] for c in calls] == [1.0, 2.0, 4.0, 8.0]
    assert point.drift_db == pytest.approx(0.7 / 8, abs=1e-9)


def test_fit_sine_window_and_sample_count():
    t = np.arange(10) * 0.1  # t[3] = 0.30000000000000004, t[7] = 0.7000000000000001
    y = 2.0 * np.sin(2 * math.pi * 2.5 * t + 0.3) - 1.0
    # [0.3, 0.7] holds 5 samples: too few; the rounding of the sample times must not drop ends
    with pytest.raises(ValueError, match=r"fit_sine: 5 samples in \[0.3, 0.7\] s"):
        fit_sine(t, y, 2.5, 0.3, 0.7)
    fit = fit_sine(t, y, 2.5, 0.2, 0.9)  # 8 samples: enough
    assert isinstance(fit, SineFit)
    # 8 samples of an exact sine with offset: the least squares fit is exact
    assert (fit.amplitude, fit.phase, fit.offset) == pytest.approx((2.0, 0.3, -1.0), abs=1e-9)
    assert fit.residual_rms == pytest.approx(0.0, abs=1e-9)
    with pytest.raises(ValueError, match=r"7 samples in \[0.3, 0.9\] s"):
        fit_sine(t, y, 2.5, 0.3, 0.9)
    with pytest.raises(ValueError, match=r"7 samples in \[0.2, 0.8\] s"):
        fit_sine(t, y, 2.5, 0.2, 0.8)


def test_fit_sine_residual_is_the_rms_of_what_is_not_the_sine():
    t = np.arange(0, 1001) / 1000.0
    y = np.sin(2 * math.pi * 2.0 * t) + 0.1 * np.sin(2 * math.pi * 10.0 * t)
    fit = fit_sine(t, y, 2.0, 0.0, 1.0)
    # the 10 Hz part is orthogonal over whole periods: residual 0.1 / sqrt 2 (1001 samples, one
    # end counted twice: 1e-3 relative)
    assert fit.residual_rms == pytest.approx(0.1 / math.sqrt(2), rel=2e-3)
    assert fit.amplitude == pytest.approx(1.0, abs=1e-6)


def test_log_grid_rounds_to_four_digits():
    assert log_grid(0.1, 10.0, 5) == [0.1, 0.3162, 1.0, 3.162, 10.0]
    assert log_grid(1.0, 2.0, 2) == [1.0, 2.0]


def test_unwrap_keeps_a_first_point_inside_plus_minus_180():
    # a phase running from -170 deg through -180 (measured wrapped to +175): continuous
    assert unwrap_deg([-170.0, 175.0, 160.0]) == pytest.approx([-170.0, -185.0, -200.0])
    assert unwrap_deg([10.0, 20.0]) == pytest.approx([10.0, 20.0])


def test_the_window_ends_at_its_last_whole_period():
    run = piecewise_run(1.0, halves=((0.5, 10.0), (0.5, 10.0)), extra=True)
    point, (t, u, y) = measure(run, 1.0, settle=1.0, max_settle=1.0)
    # the samples after t1 (held at 7) are neither returned nor fitted
    assert t[-1] == pytest.approx(5.0) and t.size == 4 * N + 1 and y.max() < 1.0
    assert point.amplitude == pytest.approx(0.5, abs=1e-12)
    assert point.phase_deg == pytest.approx(10.0, abs=1e-9)


def test_default_max_settle_is_40_s():
    # never settles: from 20.5 s, doubling to 41 s would pass 40 s: one run only
    calls = []
    run = piecewise_run(1.0, halves=((1.0, 0.0), (2.0, 0.0)), calls=calls)
    point, _ = measure(run, 1.0, settle=20.5)
    assert not point.settled and [c[0] for c in calls] == [20.5]
    calls.clear()
    point, _ = measure(run, 1.0, settle=19.5)
    assert [c[0] for c in calls] == [19.5, 39.0]
