"""Fast unit tests of ffstwin.qtg.column_metrics on synthetic records: sinusoids of set
frequency and amplitude on polynomial trends (the ring), a set pressure ripple (the limit
cycle), and a fake column record whose release is a closed-form damped ring against a closed
form model (the Part 60 free response). No twin or simulation runs."""

import math

import numpy as np
import pytest
import scipy.signal  # noqa: F401  (ring_frequency imports it on first use: ~1 s, here at collection)

from ffstwin.qtg import column_metrics as cm
from ffstwin.qtg.column_metrics import column_metrics, limit_cycle, ring_frequency
from ffstwin.sim.column.run import ColumnConfig, ColumnRecord

FS = 2000.0
T = np.arange(0.0, 1.5, 1 / FS)


def trend(t):
    return 50.0 + 20.0 * t - 30.0 * t**2 + 5.0 * t**3  # removed exactly by the degree-7 fit


def ring(t, f, amplitude, phase=0.3):
    return amplitude * np.sin(2 * math.pi * f * t + phase)


def test_a_ring_on_a_trend_is_found_with_its_frequency_and_peak_to_peak():
    # 40 Hz, 4.0 peak to peak, inside [0.1, 0.7] s; a 10x larger 90 Hz ring outside the window
    # and a larger 300 Hz one beyond the band must not count
    outside = (T < 0.1) | (T > 0.75)
    y = trend(T) + ring(T, 40.0, 2.0) + np.where(outside, ring(T, 90.0, 20.0), 0.0)
    y += ring(T, 300.0, 5.0)
    f, p2p = ring_frequency(T, y, 0.1, 0.7, band=(5.0, 200.0))
    # the periodogram's bin is 2000 / 65536 = 0.03 Hz; the fitted sinusoid keeps > 99.5 % of
    # the amplitude at that offset over the 0.6 s window
    assert f == pytest.approx(40.0, abs=0.05)
    assert p2p == pytest.approx(4.0, rel=0.02)


@pytest.mark.parametrize("floor, found", [(3.9, True), (4.1, False)])
def test_a_ring_under_the_floor_is_not_reported_but_measured(floor, found):
    y = trend(T) + ring(T, 40.0, 2.0)
    f, p2p = ring_frequency(T, y, 0.1, 0.7, floor=floor)
    assert (f is not None) is found
    assert p2p == pytest.approx(4.0, rel=0.02)


@pytest.mark.parametrize(
    "f_ring, band, found",
    [
        # a periodogram bin of the 0.6 s window is 1 / 0.6 = 1.67 Hz from either edge
        (41.5, (40.0, 200.0), False),
        (42.0, (40.0, 200.0), True),
        (58.5, (5.0, 60.0), False),
        (58.0, (5.0, 60.0), True),
    ],
)
def test_a_peak_within_a_bin_of_the_bands_edge_is_no_ring(f_ring, band, found):
    y = trend(T) + ring(T, f_ring, 2.0)
    f, _ = ring_frequency(T, y, 0.1, 0.7, band=band)
    assert (f == pytest.approx(f_ring, abs=0.05)) if found else f is None


@pytest.mark.parametrize("f_ring, found", [(6.1, True), (200.2, False), (199.6, True)])
def test_the_default_band_is_5_to_200_hz_and_the_default_floor_zero(f_ring, found):
    # a 4 s window (bin 0.25 Hz): 6.1 Hz is 1.1 Hz inside the band, 200.2 Hz beyond it (its
    # leakage peaks on the edge); a 0.6 peak-to-peak ring counts with no floor
    t = np.arange(0.0, 4.0, 1 / FS)
    f, p2p = ring_frequency(t, 1.0 + ring(t, f_ring, 0.3), 0.0, 4.0)
    assert (f == pytest.approx(f_ring, abs=0.02)) if found else f is None
    if found:
        assert p2p == pytest.approx(0.6, rel=0.02)


# --- limit cycle --------------------------------------------------------------------------------

SUPPLY = 1.0e7
TL = np.arange(0.0, 3.0, 1 / FS)


def pressure(p2p_fraction, f=115.0):
    # a decaying transient, a 0.2 s pulse at 2.2 s (before the last 0.5 s), then the ripple
    dp = 3e6 * np.exp(-TL / 0.1) + np.where((TL > 2.2) & (TL < 2.4), 2e6, 0.0)
    return dp + ring(TL, f, 0.5 * p2p_fraction * SUPPLY, 0.0)


def test_a_limit_cycle_above_2_percent_of_supply_is_detected_with_its_frequency():
    out = limit_cycle(TL, pressure(0.10), SUPPLY)
    assert out["detected"] is True
    # 115 / 2000 = 23 / 400: some sample lies within pi/400 of each crest, so the sampled peak
    # to peak is the sine's to 1e-4
    assert out["ripple_fraction"] == pytest.approx(0.10, rel=1e-3)
    assert out["frequency_hz"] == pytest.approx(115.0, abs=0.1)  # a bin is 0.03 Hz
    assert set(out) == {"detected", "ripple_fraction", "frequency_hz"}


def test_the_limit_cycle_frequency_is_searched_from_1_to_900_hz_in_the_window_only():
    # a 450 Hz cycle (beyond the default 200 Hz band of a ring) in the last 0.5 s, after a
    # 10x stronger 300 Hz ring that stopped at 2.0 s
    dp = np.where((TL > 1.0) & (TL < 2.0), ring(TL, 300.0, 0.5 * SUPPLY), 0.0)
    dp += ring(TL, 450.0, 0.05 * SUPPLY, 0.0)
    out = limit_cycle(TL, dp, SUPPLY)
    assert out["detected"] is True and out["frequency_hz"] == pytest.approx(450.0, abs=0.1)


def test_a_limit_cycle_within_a_bin_of_900_hz_reads_no_frequency():
    # 898.5 Hz is 1.5 Hz from the band's 900 Hz edge, under the 0.5 s window's 2 Hz bin
    out = limit_cycle(TL, ring(TL, 898.5, 0.05 * SUPPLY), SUPPLY)
    assert out["detected"] is True and out["frequency_hz"] is None
    inside = limit_cycle(TL, ring(TL, 897.0, 0.05 * SUPPLY), SUPPLY)
    assert inside["frequency_hz"] == pytest.approx(897.0, abs=0.1)


def test_a_ripple_under_2_percent_of_supply_is_no_limit_cycle():
    out = limit_cycle(TL, pressure(0.018), SUPPLY)
    assert out == {
        "detected": False,
        "ripple_fraction": pytest.approx(0.018, rel=1e-3),
        "frequency_hz": None,
    }
    # a 1.2 s window takes in the 2 MPa pulse: 20 % of supply on top of the ripple, detected
    wide = limit_cycle(TL, pressure(0.018), SUPPLY, window=1.2)
    assert wide["detected"] is True and wide["ripple_fraction"] == pytest.approx(0.218, rel=1e-3)


# --- column_metrics on a fake record ------------------------------------------------------------


def record(t, position, model=None, **kw):
    n = t.size
    fields = dict(
        t=t,
        model_angle=position if model is None else model,
        column_position=position,
        piston_position=np.zeros(n),
        pressure_difference=np.zeros(n),
        loadcell_force=np.zeros(n),
        pilot_force=np.zeros(n),
        valve_current=np.zeros(n),
    )
    fields.update(kw)
    return ColumnRecord(**fields)


def test_the_runs_figures_and_the_supply_default():
    t = np.arange(0.0, 1.5, 1 / FS)
    position = 0.1 * np.sin(2 * math.pi * t)
    model = position.copy()
    model[100] += 0.004
    model[200] -= 0.007  # the largest tracking error, of either sign
    current = 0.01 * np.sin(2 * math.pi * 3 * t)
    current[50] = -0.015
    dp = np.linspace(-2e5, 2e5, t.size)
    rec = record(t, position, model, valve_current=current, pressure_difference=dp)
    cfg = ColumnConfig(scheme="lqr", linkage="rigid")
    out = column_metrics("hold", rec, cfg, 5e-4)
    assert out["input"] == "hold" and out["scheme"] == "lqr" and out["linkage"] == "rigid"
    assert out["valve_current_max_a"] == pytest.approx(0.015)
    assert out["pressure_difference_range_pa"] == pytest.approx([-2e5, 2e5])
    assert out["model_tracking_error_max_rad"] == pytest.approx(0.007)
    # the default supply is the column actuator's 1200 psi (Appendix B): 8.274 MPa; the last
    # 0.5 s of the ramp spans 4e5 / 3 Pa of it, 1.6 % (under the 2 % of a limit cycle)
    psi = 6894.757
    lc = out["limit_cycle"]
    assert lc["ripple_fraction"] == pytest.approx(4e5 / 3 / (1200 * psi), rel=2e-3)
    assert lc["detected"] is False and lc["frequency_hz"] is None
    assert out["oscillation_trip"] == {"tripped": False, "time_s": None, "cause": None}
    assert "part60" not in out and "loadcell_ring_hz" not in out
    given = column_metrics("hold", rec, cfg, 5e-4, supply_pressure=1e6)
    assert given["limit_cycle"]["ripple_fraction"] == pytest.approx(4e5 / 3 / 1e6, rel=2e-3)


@pytest.mark.parametrize(
    "tripped, cause, expect",
    [
        (None, None, (False, None, None)),
        (np.zeros(3000), None, (False, None, None)),
        ("from 1200", None, (True, 0.6, "oscillation")),
        ("from 1200", 2, (True, 0.6, "load cell out of range")),
        ("from 400", 3, (True, 0.2, "load cell disagrees with the actuator")),
    ],
)
def test_the_trip_time_and_cause(tripped, cause, expect):
    t = np.arange(3000) / FS
    if isinstance(tripped, str):
        k = int(tripped.split()[1])
        tripped = np.where(np.arange(3000) >= k, 1.0, 0.0)
    codes = None if cause is None else np.where(tripped > 0, cause, 0)
    rec = record(t, np.zeros(3000), tripped=tripped, trip_cause=codes)
    trip = column_metrics("hold", rec, ColumnConfig(), 5e-4, 1e7)["oscillation_trip"]
    assert (trip["tripped"], trip["time_s"], trip["cause"]) == (
        expect[0],
        pytest.approx(expect[1]) if expect[1] else None,
        expect[2],
    )
    assert cm.trip_cause(rec) == expect[2]


@pytest.mark.parametrize("p2p, found", [(0.03, True), (0.015, False)])
@pytest.mark.parametrize("name", ["pilot-step", "trim-step"])
def test_the_load_cell_ring_of_a_step_against_1_percent_of_the_step(name, p2p, found):
    # a -400 N step at 0.1 s, -800 N over the last 0.3 s (the step's size is the last 0.2 s
    # mean, 800 N: the floor 8 N); a 60 Hz ring of p2p x 400 N in [0.1, 0.7] s
    t = np.arange(0.0, 1.5, 1 / FS)
    force = np.where(t >= 0.1, -400.0, 0.0) + np.where(t >= 1.2, -400.0, 0.0)
    force += np.where((t >= 0.1) & (t <= 0.75), ring(t, 60.0, 0.5 * p2p * 400.0), 0.0)
    out = column_metrics(
        name, record(t, np.zeros(t.size), loadcell_force=force), ColumnConfig(), 5e-4, 1e7
    )
    assert out["loadcell_ring_peak_to_peak_n"] == pytest.approx(p2p * 400.0, rel=0.01)
    if found:  # 12 N against the 8 N floor
        assert out["loadcell_ring_hz"] == pytest.approx(60.0, abs=0.05)
    else:  # 6 N: under it
        assert out["loadcell_ring_hz"] is None
    assert "part60" not in out


# --- the release: Part 60 free response against the model -------------------------------------


def damped(t, zeta, wn, amp=0.05, release=1.0):
    """Held at amp until ``release``, then the free response of a 2nd-order system."""
    tau = np.clip(t - release, 0.0, None)
    wd = wn * math.sqrt(1 - zeta**2)
    x = np.exp(-zeta * wn * tau) * (
        np.cos(wd * tau) + zeta / math.sqrt(1 - zeta**2) * np.sin(wd * tau)
    )
    ramp = np.clip(t / 0.5, 0.0, 1.0)  # pushed there over 0.5 s
    return amp * np.where(t < release, ramp, x)


def closed_form(zeta, wn):
    """(t90, first zero, t10) after the release, and the overshoot ratio."""
    from scipy.optimize import brentq

    wd = wn * math.sqrt(1 - zeta**2)

    def x(tt):
        return math.exp(-zeta * wn * tt) * (
            math.cos(wd * tt) + zeta / math.sqrt(1 - zeta**2) * math.sin(wd * tt)
        )

    z1 = (math.pi - math.atan(math.sqrt(1 - zeta**2) / zeta)) / wd
    t90 = brentq(lambda tt: x(tt) - 0.9, 0.0, z1)
    t10 = brentq(lambda tt: x(tt) - 0.1, t90, z1)
    return t90, z1, t10, math.exp(-zeta * math.pi / math.sqrt(1 - zeta**2))


@pytest.mark.parametrize("scale, passed", [(1.03, True), (1.3, False)])
def test_the_release_is_judged_against_the_models_free_response(monkeypatch, scale, passed):
    zm, wm = 0.3, 2 * math.pi * 3.0
    zc, wc = 0.3, wm * scale
    t = np.arange(6000) / FS  # the release, 1.0 s, is a sample
    calls = []

    def fake_reference(name, config, dt):
        calls.append((name, config, dt))
        return t, damped(t, zm, wm)

    monkeypatch.setattr(cm, "reference_model_response", fake_reference)
    cfg = ColumnConfig()
    rec = record(t, damped(t, zc, wc))
    out = column_metrics("release", rec, cfg, 5e-4, 1e7)
    assert calls == [("release", cfg, 5e-4)]
    part60 = out["part60"]
    assert part60["kind"] == "underdamped" and part60["passed"] is passed
    assert part60["criteria"][0]["name"] == "time 0.9 Ad -> first zero [s]"
    fr = out["free_response"]
    assert fr["kind"] == "underdamped"
    # closed form; the trim is the last 0.3 s mean of a ring decayed to e^-10 of A_d and the
    # crossings are interpolated at 2 kHz: each time within 2e-5 s (release sample 5e-4 s)
    for who, (z, w) in (("model", (zm, wm)), ("column", (zc, wc))):
        t90, z1, t10, ratio = closed_form(z, w)
        assert fr[f"time_to_first_zero_{who}_s"] == pytest.approx(z1 - t90, abs=2e-5)
        assert fr[f"time_90_to_10_{who}_s"] == pytest.approx(t10 - t90, abs=2e-5)
        assert fr[f"release_to_first_zero_{who}_s"] == pytest.approx(z1, abs=2e-5)
        assert fr[f"release_to_10_{who}_s"] == pytest.approx(t10, abs=2e-5)
        # the sampled crest is within (wd dt)^2 / 2 ~ 2e-4 of the true one
        assert fr[f"overshoot_{who}_fraction"] == pytest.approx(ratio, rel=1e-3)
    assert len(fr) == 11
