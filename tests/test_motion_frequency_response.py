"""Part 60 3.a's sweep (:mod:`ffstwin.qtg.motion_frequency_response`) run on an analytic plant:
the twin replaced by a second-order system w^2 / (s^2 + 2 zeta w s + w^2) simulated by
scipy.signal.lsim, so every measured point, the refinement around the gain peak and the
bisected -90 deg crossing are checked against scipy.signal.freqs and the textbook second
order (-90 deg at w, |H| = 1 / (2 zeta) there), in a fraction of a second per point."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.signal import freqs, lsim

from ffstwin.errors import SimulationError
from ffstwin.qtg import motion_frequency_response as mfr
from ffstwin.qtg.sine_response import SinePoint
from ffstwin.sim.motion.run import MotionBaseConfig

F_N, ZETA = 2.5, 0.4  # Hz, -: the analytic plant's mode
NUM, DEN = [(2 * math.pi * F_N) ** 2], [1.0, 2 * ZETA * 2 * math.pi * F_N, (2 * math.pi * F_N) ** 2]
GRID = (0.5, 1.0, 2.0, 4.0, 8.0)
FAILING = 8.0  # Hz: the plant "cavitates" there
P_A, P_B = 3e6, 2e6  # Pa, the chambers' pressures the plant reports


class AnalyticBase:
    """Stands in for MotionBaseSimulation: the pose is the cue through NUM / DEN per DOF
    (the cue at the motion rate, linearly interpolated by lsim), from rest."""

    def __init__(self, cfg):
        self.rate = cfg.motion_rate

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def run(self, profile):
        # the longest run of this grid: 0.5 s fade + the 24 s settling cap + 4 periods at 0.5 Hz
        assert profile.duration < 60.0, profile.duration
        frequency = float(profile.name.rsplit("-", 1)[1])  # "fr-<dof>-<f>"
        if frequency == FAILING:
            raise SimulationError(f"jack 3 cavitated at {frequency:g} Hz")
        t = np.arange(int(profile.duration * self.rate) + 1) / self.rate
        cmd = np.array([profile.cue(ti) for ti in t])
        pose = np.zeros_like(cmd)
        for k in np.flatnonzero(np.abs(cmd).max(axis=0) > 0):
            pose[:, k] = lsim((NUM, DEN), cmd[:, k], t)[1]
        n = t.size
        return SimpleNamespace(t=t, pose_cmd=cmd, pose=pose, pressure_a=np.full(n, P_A),
                               pressure_b=np.full(n, P_B))  # fmt: skip


def _h(f):
    return freqs(NUM, DEN, worN=2 * math.pi * np.atleast_1d(f))[1]


@pytest.fixture(scope="module")
def sweep():
    """Heave at both amplitudes on the analytic plant, refined, with the fit windows."""
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(mfr, "MotionBaseSimulation", AnalyticBase)
        histories = {}
        fr = mfr.frequency_response(("heave",), GRID, histories=histories, threads=2)
    return fr, histories


def test_every_point_is_the_analytic_response(sweep):
    """Each measured point against scipy.signal.freqs of the plant: within the measurement's
    own settling tolerances (0.05 dB, 0.5 deg; lsim's interpolation of a 500 Hz sine errs by
    < 1e-3 of it), settled, undistorted (a linear plant)."""
    fr, _ = sweep
    for label in mfr.AMPLITUDES:
        f, gain, phase = fr.series("heave", label)
        h = _h(f)
        np.testing.assert_allclose(gain, 20 * np.log10(np.abs(h)), atol=0.05)
        np.testing.assert_allclose(phase, np.degrees(np.unwrap(np.angle(h))), atol=0.5)
        pts = fr.points["heave"][label]
        assert all(p.settled for p in pts)
        # the fit's residual is the start transient's remainder, e^{-zeta w t_settle}
        assert max(p.distortion for p in pts) < 5e-3
        assert fr.pressure_min["heave"][label] == [P_B] * len(pts)


def test_the_sweep_refines_around_the_peak_and_bisects_the_crossing(sweep):
    """The gain peak of a second order is at f_n sqrt(1 - 2 zeta^2) = 2.06 Hz: the grid's
    largest point (2 Hz) gets geometric midpoints with both neighbours; the -90 deg crossing
    (exactly f_n) is bisected until the phase steps by less than 15 deg, and its log
    interpolation then lands within 0.5 % of f_n (the phase's inflection point is there)."""
    fr, _ = sweep
    f, gain, phase = fr.series("heave")
    for mid in (math.sqrt(1.0 * 2.0), math.sqrt(2.0 * 4.0)):
        assert np.any(np.isclose(f, mid, rtol=1e-12))  # the same sqrt(a b): rounding
    assert set(GRID) - {FAILING} <= set(f.tolist()) and FAILING not in f
    k = int(np.flatnonzero(phase <= -90.0)[0])
    assert abs(phase[k] - phase[k - 1]) < mfr.PHASE_STEP
    assert fr.phase_90_frequency("heave") == pytest.approx(F_N, rel=5e-3)
    peak, f_peak = fr.peak("heave")
    # the refined peak: 1 / (2 zeta sqrt(1 - zeta^2)) = 2.73 dB at 2.06 Hz, to the grid
    assert peak == pytest.approx(20 * math.log10(1 / (2 * ZETA * math.sqrt(1 - ZETA**2))), abs=0.1)
    assert f_peak == pytest.approx(F_N * math.sqrt(1 - 2 * ZETA**2), rel=0.1)


def test_failed_runs_are_reported_and_fail_the_targets(sweep):
    """The 8 Hz runs that raised are named with DOF, frequency and amplitude in the failures
    (one per amplitude), missing from the points, and fail the DOF's design targets; the
    analytic plant misses the flatness (+2.7 dB peak) and lag (20.9 deg at 1 Hz) targets."""
    fr, histories = sweep
    assert len(fr.failures["heave"]) == 2
    assert all(m.startswith("heave 8 Hz, amplitude ") and "cavitated" in m
               for m in fr.failures["heave"])  # fmt: skip
    r = mfr.design_targets(fr)["heave"]
    assert r["failed_runs"] and not r["passed"] and not r["full_band"]
    assert r["band_hz"] == [0.5, 4.0]
    assert r["peak"] and not r["flat"] and not r["lag_at_1hz"]
    # at 1 Hz (a grid point): atan(2 zeta r / (1 - r^2)), r = 0.4, by hand
    # abs=0.5: the measurement's own phase settling tolerance (as in the analytic test)
    assert r["lag_at_1hz_deg"] == pytest.approx(math.degrees(math.atan2(0.32, 0.84)), abs=0.5)
    # one fit window per measured point: (t, command, response) over >= 4 periods
    n_points = sum(len(pts) for pts in fr.points["heave"].values())
    assert len(histories) == n_points
    window = histories[f"heave_{1.0:.3f}_{2:g}"]
    # first to last sample: one sample short of the 4 periods
    assert window.shape[1] == 3 and np.ptp(window[:, 0]) == pytest.approx(4 / 2.0, rel=1e-2)


def test_summary_and_json_of_a_linear_plant(sweep):
    """A linear plant's gain does not move with amplitude: the spread between the QTG
    amplitude and its third is the measurement's noise only (< 0.01 dB: lsim is linear to
    round-off); the JSON carries every point with its chamber pressure and the failures."""
    fr, _ = sweep
    s = fr.summary()["heave"]
    assert s["amplitude_spread_db"] < 0.01
    assert s["qtg"]["all_settled"] and s["qtg"]["min_chamber_pressure_pa"] == P_B
    assert s["qtg"]["phase_90_frequency_hz"] == fr.phase_90_frequency("heave")
    j = fr.to_json()
    assert len(j["failures"]) == 2
    pts = j["points"]["heave"]["third"]
    assert len(pts) == len(fr.points["heave"]["third"]) and pts[0]["pressure_min_pa"] == P_B
    assert pts[0]["frequency"] == 0.5


def _point(f, gain, phase):
    return SinePoint(f, gain, phase, True, 0.0, 0.0, 0.0, 1.0, (0.0, 1.0), 1.0, 1.0)


def test_empty_and_disjoint_measurements_are_reported_as_such():
    """An amplitude with no point is None in the summary and fails its targets; two
    amplitudes measured at no common frequency have no spread; a crossing at the first point
    is that point's frequency."""
    fr = mfr.FrequencyResponse(
        points={"surge": {"qtg": [], "third": []},
                "sway": {"qtg": [_point(1.0, 0.0, -95.0)], "third": [_point(2.0, 0.0, -120.0)]}},
        pressure_min={"surge": {"qtg": [], "third": []}, "sway": {"qtg": [1e6], "third": [2e6]}},
    )  # fmt: skip
    s = fr.summary()
    assert s["surge"] == {"qtg": None, "third": None}
    assert s["sway"]["amplitude_spread_db"] is None
    assert s["sway"]["qtg"]["phase_90_frequency_hz"] == 1.0
    r = mfr.design_targets(fr)
    assert r["surge"] == {"passed": False, "failed_runs": False}
    assert r["sway"]["lag_at_1hz_deg"] == pytest.approx(95.0)  # the one point, at 1 Hz


def test_the_qtg_configuration_adds_sensor_noise_only_where_there_is_none():
    """The QTG runs with a 0.5 s fade and the transducers' noise of SENSOR_NOISE, unless the
    configuration brings its own."""
    cfg = mfr.qtg_config()
    assert cfg.control.fade_time == 0.5
    for name, value in mfr.SENSOR_NOISE.items():
        assert getattr(cfg.servo, name) == value
    base = MotionBaseConfig()
    own = dataclasses.replace(base, servo=dataclasses.replace(base.servo, pressure_noise=5e4))
    cfg = mfr.qtg_config(own)
    assert cfg.servo.pressure_noise == 5e4 and cfg.servo.position_noise == base.servo.position_noise


def test_the_qtg_amplitude_drops_to_a_sixth_of_the_rated_acceleration_above_2_hz():
    """Above 2 Hz the amplitude is a sixth of what the rated 0.6 g allows: A w^2 = 0.1 g, by
    hand at 5 Hz for heave (the acceleration bound is the binding one there); at 2 Hz and
    below the full rated acceleration bounds it."""
    a = mfr.qtg_amplitude("heave", 5.0)
    # the base's rating is 0.6 x 9.81 m/s^2; round-off only
    assert a * (2 * math.pi * 5.0) ** 2 == pytest.approx(0.6 * 9.81 / 6, rel=1e-12)
    for f in (0.5, 1.0, 2.0):
        assert mfr.qtg_amplitude("heave", f) * (2 * math.pi * f) ** 2 <= 0.6 * 9.81 * (1 + 1e-12)
