"""Fast unit tests of :mod:`ffstwin.qtg.motion_frequency_response` beside the analytic-plant
sweep of ``test_motion_frequency_response.py``: the refinement rules (midpoints around each
gain peak, the bisected -90 deg crossing) on points set by hand, one measurement against a
stand-in twin, the design targets at their exact limits, the summary's and JSON's content, the
QTG amplitudes and configuration; no twin runs."""

import dataclasses
import math
import os
import threading
from concurrent.futures import ThreadPoolExecutor
from types import SimpleNamespace

import numpy as np
import pytest

from ffstwin.errors import SimulationError
from ffstwin.qtg import motion_frequency_response as mfr
from ffstwin.qtg.sine_response import SinePoint
from ffstwin.sim.motion.run import MotionBaseConfig

G_RATED = 0.6 * 9.81  # m/s^2, the base's rated linear acceleration


def _point(f, gain=0.0, phase=-10.0, settled=True, distortion=0.0):
    return SinePoint(f, gain, phase, settled, 0.0, 0.0, distortion, 1.0, (0.0, 1.0), 1.0, 1.0)


# --- refinement --------------------------------------------------------------------------------


def _sweep(freqs, gains, phases, add=None):
    """A _Sweep holding the given points; its measure() records the frequencies asked for and,
    with ``add`` (f -> (gain, phase)), adds that point."""
    sweep = mfr._Sweep(None, "heave", 1.0, None)
    for f, g, p in zip(freqs, gains, phases, strict=True):
        sweep.points[f] = (_point(f, g, p), 0.0)
    asked = []

    def measure(mb, f):
        asked.append(f)
        if add is not None and f not in sweep.points:
            sweep.points[f] = (_point(f, *add(f)), 0.0)

    sweep.measure = measure
    return sweep, asked


def test_refine_asks_for_midpoints_around_every_local_gain_peak():
    """Frequencies 0.1 x 2^k: a point is a peak when its gain is at least both neighbours'
    (ties count; the ends never are): here k = 1, 2, 5, 6, 9, 11. Each peak asks for the
    geometric midpoints with its neighbours, 0.1 x 2^(k -/+ 1/2), in two passes (the stand-in
    adds nothing, so the second pass asks the same); no phase reaches -90 deg."""
    freqs = [0.1 * 2.0**k for k in range(13)]
    gains = [6, 6, 6, 3, 1, 2, 2, 0, 3, 9, 4, 5, 0]
    sweep, asked = _sweep(freqs, gains, [-10.0] * 13)
    sweep.refine(None)
    one_pass = [0.1 * 2.0 ** (k + h) for k in (1, 2, 5, 6, 9, 11) for h in (-0.5, 0.5)]
    # sqrt of a product of powers of two: round-off
    np.testing.assert_allclose(asked, one_pass * 2, rtol=1e-12)


def test_refine_bisects_a_phase_step_four_times_at_most():
    """A phase that steps from -10 to -170 deg at 5 Hz never gets a step below 15 deg: four
    bisections of the interval holding it, 2^2.5, 2^2.25, 2^2.375, 2^2.3125 Hz (each the
    geometric midpoint of the last point above and the first below -90 deg), then it stops.
    The gain falls with frequency: no peaks."""
    sweep, asked = _sweep(
        [1.0, 2.0, 4.0, 8.0], [0.0, -1.0, -2.0, -3.0], [-10.0, -10.0, -10.0, -170.0],
        add=lambda f: (-f, -10.0 if f < 5.0 else -170.0),
    )  # fmt: skip
    sweep.refine(None)
    # round-off
    np.testing.assert_allclose(asked, 2.0 ** np.array([2.5, 2.25, 2.375, 2.3125]), rtol=1e-12)


def test_refine_stops_once_the_phase_step_is_below_15_deg():
    """Phase -30 deg per Hz: the 2.83-4 Hz interval (-84.9 to -120 deg) is bisected at 3.36 Hz
    (-100.9), then 2.83-3.36 (16.1 deg) at 3.08 Hz; 2.83-3.08 is 7.6 deg: done."""
    freqs = [1.0, 2.0, 2.0**1.5, 4.0, 8.0]
    sweep, asked = _sweep(freqs, [-f for f in freqs], [-30.0 * f for f in freqs],
                          add=lambda f: (-f, -30.0 * f))  # fmt: skip
    sweep.refine(None)
    np.testing.assert_allclose(asked, [2.0**1.75, 2.0**1.625], rtol=1e-12)  # round-off


def test_refine_phase_limits_exactly():
    """A step of exactly 15 deg is bisected (below 15 stops); a point at exactly -90 deg is
    the crossing; a crossing at the first point, or none, is not bisected."""
    sweep, asked = _sweep([1.0, 2.0, 4.0], [0, -1, -2], [-80.0, -95.0, -120.0],
                          add=lambda f: (-f, -85.0))  # fmt: skip
    sweep.refine(None)
    assert asked == [math.sqrt(2.0)]  # then 1.41-2 steps 10 deg
    # -90 exactly at 2 Hz: 1-2 Hz bisected (not 2-4), the new points at -10 deg
    sweep, asked = _sweep([1.0, 2.0, 4.0], [0, -1, -2], [-10.0, -90.0, -170.0],
                          add=lambda f: (-f, -10.0))  # fmt: skip
    sweep.refine(None)
    # round-off
    np.testing.assert_allclose(asked, 2.0 ** np.array([0.5, 0.75, 0.875, 0.9375]), rtol=1e-12)
    # -90.5 at 2 Hz is below -90 (a -91 deg threshold would move the crossing to 2-4 Hz)
    sweep, asked = _sweep([1.0, 2.0, 4.0], [0, -1, -2], [-10.0, -90.5, -170.0],
                          add=lambda f: (-f, -10.0))  # fmt: skip
    sweep.refine(None)
    assert asked[0] == pytest.approx(math.sqrt(2.0), rel=1e-12)  # round-off
    for phases in ([-100.0, -120.0, -150.0], [-10.0, -20.0, -30.0]):
        sweep, asked = _sweep([1.0, 2.0, 4.0], [0, -1, -2], phases)
        sweep.refine(None)
        assert asked == []


# --- one measurement ---------------------------------------------------------------------------


class HalfGain:
    """A stand-in twin: the pose is half the cue (0 dB - 6.02 dB, no lag); it records the
    profiles, can fail, and reports chamber pressures down to 1.5 MPa."""

    def __init__(self, fail=False, rate=500.0, gain=None):
        self.profiles, self.fail, self.rate = [], fail, rate
        self.gain = gain or (lambda f: 0.5)

    def run(self, profile):
        self.profiles.append(profile)
        # the longest run asked here: 0.5 s fade + 15 s settling + 4 periods at 0.2 Hz (35.5 s)
        assert profile.duration < 60.0, profile.duration
        if self.fail:
            raise SimulationError("jack 2 cavitated")
        n = int(round(profile.duration * self.rate))
        t = np.arange(n) / self.rate
        cmd = np.array([profile.cue(ti) for ti in t])
        pa = np.full((n, 6), 3e6)
        pa[n // 2, 4] = 1.5e6
        gain = self.gain(float(profile.name.rsplit("-", 1)[1]))  # "fr-<dof>-<f>"
        return SimpleNamespace(t=t, pose_cmd=cmd, pose=gain * cmd, pressure_a=pa,
                               pressure_b=np.full((n, 6), 2e6))  # fmt: skip


def test_measure_one_point_on_a_half_gain_plant():
    """Heave at 1 Hz, a third of the QTG amplitude (0.05 m / 3): the profile starts its sine
    after the 0.5 s fade, fits 4 periods after 3 s of settling, plus two ticks; the point is
    -6.02 dB, 0 deg, settled; its lowest chamber pressure is 1.5 MPa; the history is kept
    under "heave_0.333_1". Asking again measures nothing."""
    cfg = mfr.qtg_config()
    histories = {}
    sweep = mfr._Sweep(cfg, "heave", 1.0 / 3.0, histories)
    mb = HalfGain()
    sweep.measure(mb, 1.0)
    (profile,) = mb.profiles
    assert profile.name == "fr-heave-1" and profile.events == ((0.0, "fade_in"),)
    # 0.5 s fade + 3 s settle + 4 periods + 2 ticks of 2 ms: round-off
    assert profile.duration == pytest.approx(7.504, abs=1e-12)
    assert profile.cue(0.5)[2] == 0.0 and profile.cue(0.4)[2] == 0.0  # nothing before the fade
    # the crest after the one-period ramp: the third of 0.05 m
    assert profile.cue(0.5 + 1.25)[2] == pytest.approx(0.05 / 3, rel=1e-9)
    pts, pmin = sweep.sorted()
    (p,) = pts
    assert p.gain_db == pytest.approx(20 * math.log10(0.5), abs=1e-9)  # exact sines: round-off
    assert p.phase_deg == pytest.approx(0.0, abs=1e-7) and p.settled
    assert pmin == [1.5e6]
    window = histories["heave_0.333_1"]
    assert window.shape[1] == 3 and np.allclose(window[:, 2], 0.5 * window[:, 1])
    sweep.measure(mb, 1.0)
    assert len(mb.profiles) == 1 and sweep.failures == []


def test_a_point_that_never_settles_stops_at_24_s():
    """A gain that grows 1 % per second never settles; at 0.2 Hz the first settling time is 3
    periods (15 s), and doubling it to 30 s would pass the 24 s cap: one run, unsettled."""
    cfg = mfr.qtg_config()
    sweep = mfr._Sweep(cfg, "heave", 1.0, None)

    class Growing(HalfGain):
        def run(self, profile):
            r = super().run(profile)
            r.pose = r.pose_cmd * (1 + 0.01 * r.t[:, None])
            return r

    mb = Growing()
    sweep.measure(mb, 0.2)
    (p,), _ = sweep.sorted()
    assert not p.settled and p.settle_time == 15.0 and len(mb.profiles) == 1


def test_a_failed_run_is_named_and_not_retried():
    cfg = mfr.qtg_config()
    sweep = mfr._Sweep(cfg, "heave", 1.0, {})
    mb = HalfGain(fail=True)
    sweep.measure(mb, 1.0)
    sweep.measure(mb, 1.0)
    # 10 % of heave's 0.5 m (the 0.6 g bound is 0.15 m at 1 Hz, the 0.8 m/s one 0.13 m)
    assert sweep.failures == ["heave 1 Hz, amplitude 0.05: jack 2 cavitated"]
    assert sweep.failed == {1.0} and len(mb.profiles) == 1
    assert sweep.sorted() == ([], []) and sweep.histories == {}


# --- the sweep ---------------------------------------------------------------------------------


class StandIn:
    """MotionBaseSimulation stand-in for frequency_response: HalfGain runs; records the
    configuration and the thread of every run, and can wait at a barrier."""

    barrier = None
    threads: set = set()
    configs: list = []

    def __init__(self, cfg):
        StandIn.configs.append(cfg)
        # a gain peak at 1 Hz
        self.inner = HalfGain(rate=cfg.motion_rate, gain=lambda f: 2.0 if f == 1.0 else 1.0)

    def __enter__(self):
        if StandIn.barrier is not None:
            StandIn.barrier.wait()
        return self

    def __exit__(self, *exc):
        return False

    def run(self, profile):
        StandIn.threads.add(threading.get_ident())
        if profile.name.endswith("-3"):
            raise SimulationError("relief valve")
        return self.inner.run(profile)


@pytest.fixture
def stand_in(monkeypatch):
    monkeypatch.setattr(mfr, "MotionBaseSimulation", StandIn)
    StandIn.barrier, StandIn.threads, StandIn.configs = None, set(), []
    StandIn.workers = []

    class Pool(ThreadPoolExecutor):
        """Records the pool size asked for."""

        def __init__(self, max_workers=None, **kw):
            StandIn.workers.append(max_workers)
            super().__init__(max_workers=max_workers, **kw)

    monkeypatch.setattr(mfr, "ThreadPoolExecutor", Pool)
    return StandIn


def test_frequency_response_with_its_defaults_runs_a_twin_per_sweep_in_parallel(stand_in):
    """Two amplitudes of one DOF: two sweeps, one thread each by default (on >= 2 CPUs; both
    must be in at once to pass the barrier); a failure is filed under its DOF; histories are
    collected per point; the configuration passed is the QTG version of the one given."""
    assert (os.cpu_count() or 1) >= 2
    stand_in.barrier = threading.Barrier(2, timeout=5)
    histories = {}
    cfg = dataclasses.replace(MotionBaseConfig(), motion_rate=250.0)
    fr = mfr.frequency_response(("sway",), (1.0, 3.0), config=cfg, histories=histories)
    assert stand_in.workers == [2] and len(stand_in.threads) == 2  # min(2 sweeps, CPUs)
    assert all(c.motion_rate == 250.0 and c.control.fade_time == 0.5 for c in stand_in.configs)
    assert set(fr.points["sway"]) == {"qtg", "third"}
    assert [p.frequency for p in fr.points["sway"]["qtg"]] == [1.0]
    assert len(fr.failures["sway"]) == 2 and set(fr.failures) == {"sway"}
    assert sorted(histories) == ["sway_0.333_1", "sway_1.000_1"]


def test_frequency_response_threads_and_amplitudes(stand_in, monkeypatch):
    """threads=1 runs both sweeps on one thread; with no CPU count known, one thread too; the
    amplitudes given replace the default two."""
    fr = mfr.frequency_response(("heave",), (1.0,), amplitudes={"half": 0.5, "x": 0.25},
                                refine=False, threads=1)  # fmt: skip
    assert stand_in.workers == [1] and len(stand_in.threads) == 1
    assert set(fr.points["heave"]) == {"half", "x"}
    # the fit of an exact sampled sine: round-off
    assert fr.points["heave"]["half"][0].amplitude_cmd == pytest.approx(0.025, rel=1e-6)
    stand_in.threads = set()
    monkeypatch.setattr(os, "cpu_count", lambda: None)
    mfr.frequency_response(("heave",), (1.0,), refine=False)
    assert stand_in.workers[-1] == 1 and len(stand_in.threads) == 1


def test_frequency_response_refines_by_default(stand_in):
    """A plant with its gain peak at 1 Hz: refining by default adds the geometric midpoints
    with its neighbours, twice: 2^-1/2 and 2^1/2 Hz, then 2^-1/4 and 2^1/4 Hz."""
    fr = mfr.frequency_response(("heave",), (0.5, 1.0, 2.0), amplitudes={"qtg": 1.0})
    f = [p.frequency for p in fr.points["heave"]["qtg"]]
    expected = 2.0 ** np.array([-1.0, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0])
    np.testing.assert_allclose(f, expected, rtol=1e-12)  # round-off of the square roots


# --- summary, JSON, peak and crossing ----------------------------------------------------------


def _two_labels():
    return mfr.FrequencyResponse(
        points={"pitch": {
            "qtg": [_point(1.0, 0.5, -40.0, distortion=0.01), _point(2.0, 2.0, -80.0),
                    _point(4.0, -1.0, -100.0)],
            "third": [_point(1.0, 0.25, -50.0), _point(2.0, 1.0, -60.0, settled=False),
                      _point(4.0, 1.5, -70.0, distortion=0.03), _point(8.0, -6.0, -120.0)],
        }},
        pressure_min={"pitch": {"qtg": [1e6, 2e6, 3e6], "third": [4e6, 0.5e6, 5e6, 6e6]}},
    )  # fmt: skip


def test_summary_per_amplitude_and_the_spread_between_them():
    """QTG: peak 2 dB at 2 Hz, -90 deg between 2 (-80) and 4 Hz (-100), half-way in log:
    2 sqrt 2 Hz; the third: peak 1.5 dB at 4 Hz, -90 deg between 4 (-70) and 8 Hz (-120),
    at 2/5 of the way: 4 x 2^0.4; its 2 Hz point unsettled. The spread at the common 1, 2,
    4 Hz: 0.25, 1.0, 2.5 dB."""
    s = _two_labels().summary()["pitch"]
    assert s["qtg"] == {
        "peak_gain_db": 2.0, "peak_frequency_hz": 2.0,
        # round-off
        "phase_90_frequency_hz": pytest.approx(2 * math.sqrt(2.0), rel=1e-12),
        "all_settled": True, "max_distortion": 0.01, "min_chamber_pressure_pa": 1e6,
    }  # fmt: skip
    assert s["third"] == {
        "peak_gain_db": 1.5, "peak_frequency_hz": 4.0,
        # round-off
        "phase_90_frequency_hz": pytest.approx(4 * 2.0**0.4, rel=1e-12),
        "all_settled": False, "max_distortion": 0.03, "min_chamber_pressure_pa": 0.5e6,
    }  # fmt: skip
    assert s["amplitude_spread_db"] == pytest.approx(2.5, abs=1e-12)
    one = mfr.FrequencyResponse(
        points={"pitch": {"qtg": _two_labels().points["pitch"]["qtg"]}},
        pressure_min={"pitch": {"qtg": [1e6, 2e6, 3e6]}},
    )
    assert "amplitude_spread_db" not in one.summary()["pitch"]  # one amplitude: no spread


def test_to_json_points_pressures_and_failures():
    fr = _two_labels()
    fr.failures = {"pitch": ["pitch 16 Hz: boom"], "roll": ["roll 1 Hz: bang"]}
    j = fr.to_json()
    assert set(j) == {"summary", "points", "failures"}
    assert j["summary"] == fr.summary()
    third = j["points"]["pitch"]["third"]
    assert [p["pressure_min_pa"] for p in third] == [4e6, 0.5e6, 5e6, 6e6]
    assert third[1]["frequency"] == 2.0 and third[1]["settled"] is False
    assert j["failures"] == ["pitch 16 Hz: boom", "roll 1 Hz: bang"]
    fr.pressure_min["pitch"]["third"] = [4e6]  # a point without its pressure: inconsistent
    with pytest.raises(ValueError):
        fr.to_json()


def test_crossing_at_and_just_below_minus_90():
    """Exactly -90 deg at a point is that point's frequency; -90.5 at 2 Hz after -10 at 1 Hz
    crosses at 80/80.5 of the log interval (below -91 would put it at 2-4 Hz)."""
    assert mfr._crossing(np.array([1.0, 2.0, 4.0]), np.array([-10.0, -90.0, -170.0])) == 2.0
    got = mfr._crossing(np.array([1.0, 2.0, 4.0]), np.array([-10.0, -90.5, -170.0]))
    assert got == pytest.approx(2.0 ** (80 / 80.5), rel=1e-12)  # round-off
    assert mfr._crossing(np.array([1.0, 2.0]), np.array([-10.0, -20.0])) is None
    # at the first point: its frequency itself (exp(log 0.1) would be 0.1 + 1 ulp)
    assert mfr._crossing(np.array([0.1, 1.0]), np.array([-90.0, -120.0])) == 0.1


# --- design targets ----------------------------------------------------------------------------


def _fr(freqs, gains, phases, settled=True, failures=None, label="qtg"):
    pts = [_point(f, g, p, settled) for f, g, p in zip(freqs, gains, phases, strict=True)]
    return mfr.FrequencyResponse(
        points={"roll": {label: pts}}, pressure_min={"roll": {label: [1e6] * len(pts)}},
        failures=failures or {},
    )  # fmt: skip


FULL = (0.1, 1.0, 2.0, 5.0, 20.0)


def test_targets_met_exactly_on_their_limits():
    """Peak exactly +3 dB (at most 3), flat exactly 1 dB to 2 Hz (within +/-1), 9.99 deg lag
    at 1 Hz (below 10): all met over the full 0.1-20 Hz band; passed."""
    fr = _fr(FULL, [0.5, -1.0, 1.0, 3.0, -10.0], [-1.0, -9.99, -20.0, -60.0, -170.0])
    r = mfr.design_targets(fr)["roll"]
    assert r == {
        "peak": True, "flat": True, "lag_at_1hz": True, "settled": True, "failed_runs": False,
        "band_hz": [0.1, 20.0], "full_band": True, "peak_gain_db": 3.0,
        # round-off
        "flat_max_abs_db": 1.0, "lag_at_1hz_deg": pytest.approx(9.99, abs=1e-12),
        "passed": True,
    }  # fmt: skip


def test_targets_just_missed():
    """A lag of exactly 10 deg at 1 Hz is not below 10: that target alone fails the DOF; a
    3.01 dB peak or 1.01 dB at 2 Hz fails theirs; an unsettled point or a failed run fails
    the DOF with every target met."""
    phases = [-1.0, -10.0, -20.0, -60.0, -170.0]
    r = mfr.design_targets(_fr(FULL, [0.5, -1.0, 1.0, 3.0, -10.0], phases))["roll"]
    assert r["lag_at_1hz"] is False and r["peak"] and r["flat"] and r["passed"] is False
    good = [-1.0, -9.0, -20.0, -60.0, -170.0]
    r = mfr.design_targets(_fr(FULL, [0.5, -1.0, 1.0, 3.01, -10.0], good))["roll"]
    assert r["peak"] is False and r["passed"] is False
    r = mfr.design_targets(_fr(FULL, [0.5, -1.0, 1.01, 2.0, -10.0], good))["roll"]
    assert r["flat"] is False and r["flat_max_abs_db"] == 1.01 and r["passed"] is False
    r = mfr.design_targets(_fr(FULL, [0, 0, 0, 0, 0], good, settled=False))["roll"]
    assert r["settled"] is False and r["passed"] is False
    fr = _fr(FULL, [0, 0, 0, 0, 0], good, failures={"roll": ["roll 3 Hz: stop"]})
    r = mfr.design_targets(fr)["roll"]
    assert r["failed_runs"] is True and r["passed"] is False


def test_flatness_is_judged_to_2_hz_only():
    """1.5 dB at 2.5 Hz is past the flat band (2 Hz, with 1e-9 Hz of round-off allowed: a
    point at 2 + 1e-9 Hz still counts, 2.0 Hz - 1e-9 is inside either way)."""
    good = [-1.0, -9.0, -20.0, -60.0, -170.0]
    r = mfr.design_targets(_fr((0.1, 1.0, 2.0, 2.5, 20.0), [0, 0, 0.5, 1.5, 0], good))["roll"]
    assert r["flat"] is True and r["flat_max_abs_db"] == 0.5
    r = mfr.design_targets(_fr((0.1, 1.0, 2.0 + 1e-9, 2.5, 20.0), [0, 0, 1.5, 0, 0], good))
    assert r["roll"]["flat"] is False


def test_the_band_decides_what_can_be_judged():
    """From 4 Hz up: no flatness, no lag at 1 Hz (None, not judged), passed on the peak; the
    full band is 0.1 (+1e-9) to 20 (-1e-9) Hz inclusive, anything narrower is not."""
    r = mfr.design_targets(_fr((4.0, 8.0, 20.0), [0, 1, 0], [-90, -100, -120]))["roll"]
    assert r["flat"] is None and r["flat_max_abs_db"] is None
    assert r["lag_at_1hz"] is None and r["lag_at_1hz_deg"] is None
    assert r["passed"] is True and r["full_band"] is False and r["band_hz"] == [4.0, 20.0]
    r = mfr.design_targets(_fr((1.5, 2.0, 20.0), [0, 0, 0], [-20, -30, -120]))["roll"]
    assert r["lag_at_1hz"] is None and r["flat"] is True  # 1 Hz below the band
    for band, full in [
        ((0.1 + 1e-9, 20.0 - 1e-9), True),
        ((0.1 + 2e-9, 20.0), False),
        ((0.1, 20.0 - 2e-9), False),
        ((0.5, 20.0), False),
        ((0.1, 19.5), False),
        ((0.1, 25.0), True),
    ]:
        fr = _fr((band[0], 1.0, band[1]), [0, 0, 0], [-1, -5, -120])
        assert mfr.design_targets(fr)["roll"]["full_band"] is full, band
    # only the last point counts for the top of the band
    fr = _fr((0.1, 1.0, 20.0, 10.0), [0, 0, 0, 0], [-1, -5, -120, -150])
    assert mfr.design_targets(fr)["roll"]["full_band"] is False


def test_targets_of_another_amplitude_label():
    fr = _fr(FULL, [0.5, -1.0, 1.0, 3.0, -10.0], [-1.0, -9.0, -20.0, -60.0, -170.0], label="third")
    r = mfr.design_targets(fr, "third")["roll"]
    assert r["passed"] is True and r["peak_gain_db"] == 3.0


def test_peak_and_crossing_of_another_amplitude_label():
    fr = _two_labels()
    assert fr.peak("pitch", "third") == (1.5, 4.0)
    # round-off
    assert fr.phase_90_frequency("pitch", "third") == pytest.approx(4 * 2.0**0.4, rel=1e-12)


# --- QTG amplitude and configuration -------------------------------------------------------------


def test_qtg_amplitudes_by_hand():
    """Heave: 10 % of 0.5 m at 0.5 Hz (0.6 g would allow 0.60 m); at 2 Hz the 0.6 g bound,
    0.6 g / (4 pi)^2 = 37.3 mm; above 2 Hz (2.5 Hz) a sixth of it; a fraction given is used."""
    assert mfr.qtg_amplitude("heave", 0.5) == pytest.approx(0.05, rel=1e-12)  # round-off
    assert mfr.qtg_amplitude("heave", 0.5, fraction=0.2) == pytest.approx(0.1, rel=1e-12)
    # round-off
    assert mfr.qtg_amplitude("heave", 2.0) == pytest.approx(G_RATED / (4 * math.pi) ** 2, rel=1e-12)
    # round-off
    assert mfr.qtg_amplitude("heave", 2.5) == pytest.approx(
        G_RATED / 6 / (5 * math.pi) ** 2,
        rel=1e-12,  # round-off
    )  # round-off


def test_qtg_config_keeps_a_servo_with_any_sensor_imperfection():
    """A servo with only a position resolution keeps its (zero) noises."""
    base = MotionBaseConfig()
    own = dataclasses.replace(base, servo=dataclasses.replace(base.servo, position_resolution=5e-6))
    cfg = mfr.qtg_config(own)
    assert cfg.servo.position_resolution == 5e-6
    assert cfg.servo.pressure_noise == base.servo.pressure_noise == 0.0
    assert cfg.servo.position_noise == base.servo.position_noise == 0.0
