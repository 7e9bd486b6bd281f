"""Fast unit tests of :mod:`ffstwin.qtg.motion_tests` (Part 60 3.b-3.c, transport delay, leg
balance): the twin replaced by stand-in plants whose response is set by hand (the cue itself
plus Gaussian bumps of known second derivative, offsets per repetition, a delayed ramp, legs
of set amplitude and phase), so every figure is known in closed form; no twin runs."""

import dataclasses
import math
from types import SimpleNamespace

import numpy as np
import pytest

from ffstwin.qtg import motion_tests as mt
from ffstwin.sim.motion.run import MotionBaseConfig

RATE = 500.0  # Hz, the default motion rate
G_RATED = 0.6 * 9.81  # m/s^2, the base's rated linear acceleration


class FakeBase:
    """Stands in for MotionBaseSimulation: ``plant(t, cmd)`` -> dict of record fields."""

    plant = None
    seen: list = []
    skip = 0  # ticks dropped from the record's start (a record that does not start at 0)

    def __init__(self, cfg):
        self.cfg = cfg

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def run(self, profile):
        FakeBase.seen.append((self.cfg, profile))
        n = int(round(profile.duration * self.cfg.motion_rate))
        t = np.arange(n) / self.cfg.motion_rate
        cmd = np.array([profile.cue(ti) for ti in t])
        assert cmd.shape == (n, 6)  # the twin takes 6-DOF poses only
        FakeBase.profile = profile
        k = FakeBase.skip
        return SimpleNamespace(t=t[k:], pose_cmd=cmd[k:], **{
            name: x[k:] for name, x in FakeBase.plant(t, cmd).items()})  # fmt: skip


@pytest.fixture
def base(monkeypatch):
    monkeypatch.setattr(mt, "MotionBaseSimulation", FakeBase)
    FakeBase.seen, FakeBase.skip = [], 0
    return FakeBase


def _bump(t, t0, c, s):
    """c exp(-(t - t0)^2 / 2 s^2): its second derivative peaks at t0 with -c / s^2 and
    integrates (squared) to c^2 / s^3 x 3 sqrt(pi) / 4."""
    return c * np.exp(-((t - t0) ** 2) / (2 * s * s))


# --- turn-around (3.b) -------------------------------------------------------------------------


def test_turn_around_noise_at_the_reversals_of_a_surge_sine(base):
    """Surge 0.5 Hz, 0.08 m (10 % of 0.8 m; 0.6 g allows 0.60 m, 1 m/s 0.32 m). The fade
    (0.5 s) and a one-period ramp, the fit from 3.5 s over 3 periods (to 9.5 s): velocity
    reversals of 0.08 sin(pi (t - 0.5)) at 4, 5, ..., 9 s. A bump of 0.02 m/s^2 peak 0.09 s
    after the 6 s reversal is turn-around noise; one of 0.08 m/s^2 at 7.5 s (0.5 s from any
    reversal) only counts in the RMS."""
    s = 0.02
    near, far = (6.09, 0.02 * s * s), (7.5, 0.08 * s * s)  # (t0, c): peaks c / s^2

    def plant(t, cmd):
        pose = cmd.copy()
        pose[:, 0] += _bump(t, *near, s) + _bump(t, *far, s)
        return {"pose": pose}

    base.plant = plant
    trace = {}
    r = mt.turn_around("surge", 0.5, trace=trace)
    cfg, profile = base.seen[0]
    assert cfg.control.fade_time == 0.5  # the QTG configuration
    assert profile.name == "sine-surge-0.5" and profile.events == ((0.0, "fade_in"),)
    assert profile.duration == pytest.approx(9.5, abs=1e-12)  # 0.5 + 1.5 / f + 3 / f
    assert r["dof"] == "surge" and r["frequency_hz"] == 0.5 and r["unit"] == "m/s^2"
    assert r["amplitude"] == pytest.approx(0.08, rel=1e-12)  # round-off
    assert r["reversals"] == 6
    # the bumps leak ~1e-5 rad into the fitted phase: 1e-4 s
    np.testing.assert_allclose(trace["reversals"], [4, 5, 6, 7, 8, 9], atol=1e-4)
    # the double central difference (step 4 ms) of a 20 ms bump: 1 % low; 2 %
    assert r["turnaround_peak_noise"] == pytest.approx(0.02, rel=0.02)
    # as the peak: the difference scheme errs 1 %
    assert r["turnaround_peak_noise_g"] == pytest.approx(0.02 / 9.81, rel=0.02)
    ts = trace["t"]
    # round-off
    assert ts[0] == pytest.approx(3.5, abs=1e-12) and ts[-1] == pytest.approx(9.494, abs=1e-9)
    energy = 3 * math.sqrt(math.pi) / 4 * (near[1] ** 2 + far[1] ** 2) / s**3
    rms = math.sqrt(energy / (ts.size / RATE))
    assert r["rms_noise"] == pytest.approx(rms, rel=0.03)  # the difference's 1-2 %, as above
    assert trace["residual"].shape == ts.shape
    # an exact sine: 0.08 pi^2, the fit is exact but for the bumps' 1e-6 leak
    assert r["ideal_peak_acceleration"] == pytest.approx(0.08 * math.pi**2, rel=1e-4)


def test_turn_around_of_an_angular_dof_is_in_rad_per_s2(base):
    """Pitch at 0.5 Hz: 2 deg (10 % of 20 deg); a clean sine has only the central
    differences' error, w^4 A (4 ms)^2 / 12 ~ 5e-6 rad/s^2; no g figure for a rotation."""
    base.plant = lambda t, cmd: {"pose": cmd.copy()}
    r = mt.turn_around("pitch", 0.5)
    assert r["unit"] == "rad/s^2" and "turnaround_peak_noise_g" not in r
    assert r["amplitude"] == pytest.approx(math.radians(2.0), rel=1e-12)  # round-off
    assert 0 <= r["turnaround_peak_noise"] < 1e-4 and r["rms_noise"] < 1e-4
    assert base.seen[0][1].name == "sine-pitch-0.5"


# --- repeatability (3.c) -----------------------------------------------------------------------

START, BURST, PERIOD = 1.0, 3.0, 4.5  # s at 1 Hz: fade 0.5 + 0.5, 3 periods, + 1.5 s rest


def _burst_offsets(offsets, with_cue=True):
    """PRP force: 10 x the surge cue plus ``offsets[r]`` over burst r (nothing in the rests)."""

    def plant(t, cmd):
        f = np.zeros((t.size, 3))
        if with_cue:
            f[:, 0] = 10 * cmd[:, 0]
        for r, off in enumerate(offsets):
            k0 = int(round((START + r * PERIOD) * RATE))
            f[k0 : k0 + int(round(BURST * RATE)), 1] += off
        return {"pose": cmd.copy(), "prp_specific_force": f}

    return plant


def test_repeatability_within_tolerance(base):
    """Surge at 1 Hz (0.08 m), 3 bursts; burst 1 is 0.2 m/s^2 off, burst 2 0.1: the largest
    difference from the first is 0.2 m/s^2 = 0.0204 g, within Part 60's 0.05 g."""
    base.plant = _burst_offsets([0.0, 0.2, -0.1])
    trace = {}
    r = mt.repeatability("surge", 1.0, trace=trace)
    assert r["dof"] == "surge" and r["frequency_hz"] == 1.0 and r["repeats"] == 3
    assert r["amplitude"] == pytest.approx(0.08, rel=1e-12)  # round-off
    assert r["max_deviation"] == pytest.approx(0.2, abs=1e-12)  # round-off of x + 0.2 - x
    assert r["max_deviation_g"] == pytest.approx(0.2 / 9.81, abs=1e-12)
    assert r["tolerance_g"] == 0.05 and r["passed"] is True
    profile = base.seen[0][1]
    assert profile.name == "repeat-surge" and profile.events == ((0.0, "fade_in"),)
    assert profile.duration == pytest.approx(START + 3 * PERIOD, abs=1e-12)  # round-off
    traces = trace["traces"]
    assert traces.shape == (3, 1500, 3)
    np.testing.assert_array_equal(trace["t"], np.arange(1500) / RATE)  # k / rate: exact
    # each burst's window starts with its burst: the offsets sit on every one of its samples
    for r_, off in enumerate([0.0, 0.2, -0.1]):
        np.testing.assert_array_equal(traces[r_, :, 1], np.full(1500, off))
    np.testing.assert_allclose(traces[1, :, 0], traces[0, :, 0], atol=1e-12)  # the same cue


def test_repeatability_fails_beyond_0_05_g_and_passes_on_it(base):
    base.plant = _burst_offsets([0.0, 0.0, -0.5])
    r = mt.repeatability("surge", 1.0)
    assert r["max_deviation"] == pytest.approx(0.5, abs=1e-12) and r["passed"] is False  # round-off
    # exactly 0.05 g (one ulp: the bursts differ by the offset alone): still within +/-0.05 g
    base.plant = _burst_offsets([0.0, 0.05 * 9.81], with_cue=False)
    r = mt.repeatability("surge", 1.0, repeats=2)
    assert r["max_deviation"] == 0.05 * 9.81 and r["passed"] is True
    assert r["repeats"] == 2


def test_repeatability_cue_is_a_raised_cosine_windowed_burst(base):
    """The cue by hand: zero before the start and in the rests, a raised cosine over the first
    and last period (at a quarter period 0.5 (1 - cos(pi / 4)) = 0.1464 of the amplitude at the
    sine's crest), the full amplitude between; three bursts, then nothing."""
    base.plant = _burst_offsets([0.0, 0.0, 0.0])
    mt.repeatability("surge", 1.0, rest=1.5)
    cue = base.seen[0][1].cue
    a = 0.08
    w = 0.5 * (1 - math.cos(math.pi / 4))

    def x(t):
        return cue(t)[0]

    assert x(0.9) == 0.0 and x(START) == 0.0
    assert x(START + 0.25) == pytest.approx(a * w, rel=1e-9)  # round-off
    assert x(START + 1.25) == pytest.approx(a, rel=1e-9)
    assert x(START + 2.75) == pytest.approx(-a * w, rel=1e-9)  # the last period, at a trough
    assert x(START + 3.2) == 0.0  # rest
    assert x(START + PERIOD + 1.25) == pytest.approx(a, rel=1e-9)
    assert x(START + 2 * PERIOD + 2.75) == pytest.approx(-a * w, rel=1e-9)  # round-off
    assert x(START + 3 * PERIOD + 1.25) == 0.0  # after the third
    assert np.count_nonzero(cue(START + 1.25)) == 1  # surge only


# --- transport delay ---------------------------------------------------------------------------

D, R = 0.0111, 0.1  # s: the stand-in's dead time and ramp (off the 2 ms ticks)


def _ramp(top=1.0, offset=0.0007):
    """Heave: ``offset`` until D after the step, then a ramp over R to ``top`` of the step."""

    def plant(t, cmd):
        pose = np.zeros_like(cmd)
        pose[:, 2] = offset + 0.003 * top * np.clip((t - 1.0 - D) / R, 0.0, 1.0)
        return {"pose": pose}

    return plant


def test_transport_delay_of_a_delayed_ramp(base):
    """Step at 1.0 s (fade 0.5 + 0.5); the pose (from its pre-step 0.7 mm) reaches 5 % of the
    step at D + 0.05 R = 16.1 ms, half at D + 0.5 R = 61.1 ms: 16 % of the 100 ms budget."""
    base.plant = _ramp()
    trace = {}
    r = mt.transport_delay("heave", 0.003, trace=trace)
    # linear interpolation of a linear ramp between ticks: exact but for round-off
    assert r["transport_delay_ms"] == pytest.approx(16.1, abs=1e-6)
    assert r["half_step_ms"] == pytest.approx(61.1, abs=1e-6)  # the exact ramp: round-off
    assert r["share_of_budget"] == pytest.approx(0.161, abs=1e-8)  # the exact ramp: round-off
    assert r["dof"] == "heave" and r["step"] == 0.003 and r["onset_fraction"] == 0.05
    profile = base.seen[0][1]
    # round-off
    assert profile.name == "delay-heave" and profile.duration == pytest.approx(1.5, abs=1e-12)
    assert profile.events == ((0.0, "fade_in"),)
    assert profile.cue(0.999)[2] == 0.0 and profile.cue(1.0)[2] == 0.003
    assert np.count_nonzero(profile.cue(1.2)) == 1
    # the trace: from 50 ms before the step (0 there), the step's share at the end
    # 475 / 500 is 1.0 - 0.05 to the bit: that tick is shown; round-off of 0.95 - 1.0
    assert trace["t"][0] == pytest.approx(-0.05, abs=1e-12) and trace["t"][-1] > 0.49
    # the ramp has ended: exact but for round-off
    assert trace["response"][0] == 0.0 and trace["response"][-1] == pytest.approx(1.0)
    assert trace["t"].shape == trace["response"].shape


def test_transport_delay_onset_fraction_and_never_reached(base):
    """A 10 % onset is reached at D + 0.1 R = 21.1 ms; a plant that only gets to 30 % of the
    step has no half-step time; one that never moves has no delay at all."""
    base.plant = _ramp()
    r = mt.transport_delay("heave", 0.003, onset=0.1)
    assert r["transport_delay_ms"] == pytest.approx(21.1, abs=1e-6)  # exact ramp, round-off
    base.plant = _ramp(top=0.3)
    r = mt.transport_delay("heave", 0.003)
    assert r["half_step_ms"] is None
    # 5 % of the step is a sixth of the 30 % ramp: D + R / 6 (exact ramp, round-off)
    assert r["transport_delay_ms"] == pytest.approx(1e3 * (D + R / 6), abs=1e-6)
    base.plant = _ramp(top=0.0)
    r = mt.transport_delay("heave", 0.003)
    assert r["transport_delay_ms"] is None and r["half_step_ms"] is None
    assert r["share_of_budget"] is None


# --- leg balance -------------------------------------------------------------------------------


def test_leg_balance_amplitude_and_phase_spreads(base):
    """Heave 0.5 Hz (0.05 m): extensions of 10 mm but jack 5's 10.6 mm (mean 10.1: 4.95 %
    off), jack 5 2 deg behind; p_A - p_B of 1 MPa but 0.9 and 1.1 MPa (mean 1 MPa: 10 %),
    phases around 180 deg from 178 to 182 (4 deg once unwrapped, not 358)."""
    w = math.pi
    amp_x = 0.01 * np.array([1, 1, 1, 1, 1, 1.06])
    ph_x = np.radians([0, 0, 0, 0, 0, -2])
    amp_p = 1e6 * np.array([1, 0.9, 1, 1, 1.1, 1])
    ph_p = np.radians([178, 179, 180, 181, 182, 180])

    def plant(t, cmd):
        x = 1.5 + amp_x * np.sin(w * t[:, None] + ph_x)
        dp = amp_p * np.sin(w * t[:, None] + ph_p)
        return {"pose": cmd.copy(), "leg_length": x, "pressure_a": 5e6 + dp / 2,
                "pressure_b": 5e6 - dp / 2}  # fmt: skip

    base.plant = plant
    r = mt.leg_balance("heave", 0.5)
    assert r["dof"] == "heave" and r["frequency_hz"] == 0.5
    assert r["amplitude"] == pytest.approx(0.05, rel=1e-12)  # 10 % of 0.5 m, round-off
    # exact sines, least squares: round-off only
    assert r["extension_amplitude_spread_percent"] == pytest.approx(100 * 0.05 / 1.01, rel=1e-9)
    assert r["extension_phase_spread_deg"] == pytest.approx(2.0, abs=1e-7)  # round-off
    # round-off
    assert r["pressure_difference_amplitude_spread_percent"] == pytest.approx(10.0, rel=1e-9)
    assert r["pressure_difference_phase_spread_deg"] == pytest.approx(4.0, abs=1e-7)  # round-off
    profile = base.seen[0][1]
    # 0.5 s fade + 1.5 periods to the fit, 4 periods fitted
    assert profile.name == "sine-heave-0.5" and profile.duration == pytest.approx(11.5, abs=1e-12)
    assert profile.cue(0.5 + 2.5)[2] == pytest.approx(0.05, rel=1e-9)  # a crest after the ramp


def test_leg_balance_above_2_hz_uses_a_sixth_of_the_rated_acceleration(base):
    """At 4 Hz the heave amplitude is 0.1 g / w^2 = 1.55 mm (by hand)."""
    base.plant = lambda t, cmd: {
        "pose": cmd.copy(),
        "leg_length": 1.5 + np.tile(np.sin(8 * math.pi * t)[:, None], (1, 6)) * 1e-3,
        "pressure_a": np.tile(np.sin(8 * math.pi * t)[:, None], (1, 6)),
        "pressure_b": np.zeros((t.size, 6)),
    }
    r = mt.leg_balance("heave", 4.0)
    # the rated 0.6 g over six: round-off
    assert r["amplitude"] == pytest.approx(0.1 * 9.81 / (8 * math.pi) ** 2, rel=1e-12)
    assert r["extension_amplitude_spread_percent"] == pytest.approx(0.0, abs=1e-9)  # round-off
    assert r["pressure_difference_phase_spread_deg"] == pytest.approx(0.0, abs=1e-7)  # round-off


# --- defaults, configuration, edges ------------------------------------------------------------

CFG250 = dataclasses.replace(MotionBaseConfig(), motion_rate=250.0)


def test_defaults_and_the_configuration_given(base):
    """Each test's documented defaults (surge 0.5 Hz turn-around, surge 1 Hz x 3 repeatability,
    a 3 mm heave step, heave 0.5 Hz balance), and the configuration passed reaches the twin
    (here a 250 Hz motion rate), with the QTG fade."""
    base.plant = lambda t, cmd: {
        "pose": cmd.copy(), "prp_specific_force": np.zeros((t.size, 3)),
        "leg_length": 1.5 + np.tile(np.sin(math.pi * t)[:, None], (1, 6)),
        "pressure_a": np.tile(np.sin(math.pi * t)[:, None], (1, 6)),
        "pressure_b": np.zeros((t.size, 6)),
    }  # fmt: skip
    r = mt.turn_around()
    assert (r["dof"], r["frequency_hz"]) == ("surge", 0.5)
    r = mt.repeatability()
    assert (r["dof"], r["frequency_hz"], r["repeats"]) == ("surge", 1.0, 3)
    r = mt.transport_delay()
    assert (r["dof"], r["step"]) == ("heave", 0.003)
    r = mt.leg_balance()
    assert (r["dof"], r["frequency_hz"]) == ("heave", 0.5)
    base.seen = []
    mt.turn_around(config=CFG250)
    mt.repeatability(config=CFG250)
    mt.transport_delay(config=CFG250)
    mt.leg_balance(config=CFG250)
    assert [c.motion_rate for c, _ in base.seen] == [250.0] * 4
    assert all(c.control.fade_time == 0.5 for c, _ in base.seen)


def test_turn_around_reversals_follow_the_response_at_the_window_edges(base):
    """A response 0.501 s behind the 0.5 Hz cue reverses at k + 0.501 s: the one at 3.501 s,
    a tick into the window (3.5 s), counts, 6 in all; 0.493 s behind, the one at 9.493 s
    between the window's last two ticks (9.492, 9.494 s) counts too. The record starting a
    tick late (at 2 ms) changes nothing."""
    for lag, first, last in ((0.501, 3.501, 8.501), (0.493, 4.493, 9.493)):
        base.plant = lambda t, cmd, lag=lag: {
            "pose": np.array([base.profile.cue(ti - lag) for ti in t])
        }
        base.skip = 1
        trace = {}
        r = mt.turn_around("roll", 0.5, trace=trace)
        assert r["reversals"] == 6
        # an exact delayed sine: the fit's round-off only
        assert trace["reversals"][0] == pytest.approx(first, abs=1e-6)
        # as the first: round-off of the fit
        assert trace["reversals"][-1] == pytest.approx(last, abs=1e-6)
        # roll (the first rotation) is in rad/s^2, with no g figure
        assert r["unit"] == "rad/s^2" and "turnaround_peak_noise_g" not in r
        assert r["turnaround_peak_noise"] < 1e-4  # the differences' error only, as for pitch


def test_repeatability_at_2_hz_bursts_of_three_periods(base):
    """At 2 Hz: bursts of 1.5 s (3 periods) in periods of 3 s, 750 ticks each, amplitude
    0.6 g / (4 pi)^2 = 37.3 mm; the raised cosine over the first period reaches
    0.5 (1 - cos(pi / 4)) at a quarter period (0.125 s), at the sine's crest."""
    base.plant = _burst_offsets([], with_cue=False)
    trace = {}
    r = mt.repeatability("surge", 2.0, trace=trace)
    a = G_RATED / (4 * math.pi) ** 2
    assert r["amplitude"] == pytest.approx(a, rel=1e-12)  # round-off
    profile = base.seen[0][1]
    assert profile.duration == pytest.approx(1.0 + 3 * 3.0, abs=1e-12)  # round-off
    assert trace["traces"].shape == (3, 750, 3)
    w = 0.5 * (1 - math.cos(math.pi / 4))
    assert profile.cue(1.0 + 0.125)[0] == pytest.approx(a * w, rel=1e-9)  # round-off
    assert profile.cue(1.0 + 0.625)[0] == pytest.approx(a, rel=1e-9)  # past the first period
    assert profile.cue(1.0 + 1.6)[0] == 0.0  # the rest after the first burst


def test_transport_delay_interpolates_between_the_ticks_around_the_onset(base):
    """A response bending at 1.018 s (a tick): 7 % of the step by then from 1.0111 s, then
    steeply to the full step at 1.024 s. 5 % is reached on the first segment, at
    0.0111 + 0.05 / 0.07 x 0.0069 s after the step: the ticks either side of it interpolate
    it exactly (the next two, on the steep segment, would not)."""

    def plant(t, cmd):
        pose = np.zeros_like(cmd)
        pose[:, 2] = 0.003 * np.interp(t, [1.0111, 1.018, 1.024], [0.0, 0.07, 1.0])
        return {"pose": pose}

    base.plant = plant
    r = mt.transport_delay("heave", 0.003)
    expected = 1e3 * (0.0111 + 0.05 / 0.07 * (1.018 - 1.0111))
    assert r["transport_delay_ms"] == pytest.approx(expected, abs=1e-6)  # round-off


def test_turn_around_finds_every_reversal_at_high_frequency(base):
    """At 35 Hz the fit window (0.5 s fade + 1.5 periods = 0.5429 s to 0.622 s, less the last
    two ticks) holds the reversals of sin(w (t - 0.5)) at 0.5 + (0.25 + k / 2) / 35 s,
    k = 3 .. 8: six, as at any frequency (the cue itself: no noise but the differences')."""
    base.plant = lambda t, cmd: {"pose": cmd.copy()}
    trace = {}
    r = mt.turn_around("surge", 35.0, trace=trace)
    assert r["reversals"] == 6
    expected = 0.5 + (0.25 + np.arange(3, 9) / 2) / 35.0
    np.testing.assert_allclose(trace["reversals"], expected, atol=1e-9)  # exact sine: round-off
    assert r["turnaround_peak_noise"] is not None


def test_transport_delay_with_a_zero_onset_is_the_first_tick_after_the_step(base):
    """An onset fraction of 0 is met by the first tick after the step where the pose has not
    gone back: for a pose ramping from the step on, at once (0 ms after it)."""
    base.plant = lambda t, cmd: {
        "pose": np.column_stack([np.zeros((t.size, 2)), 0.003 * np.clip((t - 1.0) / R, 0, 1),
                                 np.zeros((t.size, 3))])
    }  # fmt: skip
    r = mt.transport_delay("heave", 0.003, onset=0.0)
    assert r["transport_delay_ms"] == 0.0  # the tick at the step (t = 1.0 s exactly) on
