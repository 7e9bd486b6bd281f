"""The hydraulic motion base in MuJoCo: tracking, envelope, engage, power loss, bad input.

Tracking targets (issue 3): each DOF alone at 10 % of its excursion - reduced to the base's
rated 0.6 g where 10 % would exceed it (surge/sway at 2 Hz: 0.037 m instead of 0.08 m,
which would be 1.3 g) - gain within +/-1 dB up to 2 Hz, phase lag at 1 Hz under 10 deg,
tracking error at 0.5 Hz after the transient under 5 % of the amplitude.
"""

import math

import numpy as np
import pytest

from ffstwin.errors import FfstwinError
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_metrics import profile_metrics, sine_tracking
from ffstwin.sim.motion.base import jack_params, oil_column_modes, static_leg_forces
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile, sine_cue
from ffstwin.sim.scenarios.motion_profiles import (
    EXCURSIONS,
    make_profile,
    rated_amplitude,
    rated_corners,
)

G = StewartGeometry()


@pytest.fixture(scope="module")
def base():
    with MotionBaseSimulation() as mb:
        yield mb


def test_jack_sizing_rules():
    p = jack_params(G)
    modes = oil_column_modes(G, p)
    # heave is decoupled (CG on the axis): sqrt(sum k_h cos^2 / M) by hand
    k_h = 2 * 1.5e9 * G.piston_area**2 / p.cylinder.chamber_volume
    v = G.neutral_leg_vectors
    cos2 = (v[:, 2] / np.linalg.norm(v, axis=1)) ** 2
    heave = math.sqrt(k_h * cos2.sum() / G.moving_mass)
    assert np.min(np.abs(modes - heave)) / heave < 1e-9  # an eigenvalue vs by hand: rounding
    assert p.valve.spool_natural_frequency >= 3 * modes.max()  # valve -90 deg >= 3x load resonance
    # static load: six equal jacks carry the weight (J^T f = W)
    f = static_leg_forces(G)
    # symmetric legs: rounding only, of forces ~1e4 N
    assert np.ptp(f) < 1e-6 and np.sum(f * cos2**0.5) == pytest.approx(
        G.moving_mass * 9.81, rel=1e-9
    )


@pytest.mark.slow
@pytest.mark.parametrize("dof", DOF_NAMES)
def test_tracking_per_dof(base, dof):
    results = {}
    for f in (0.5, 1.0, 2.0):
        profile = make_profile(f"sine-{dof}", amplitude=rated_amplitude(dof, f), frequency=f)
        rec = base.run(profile)
        results[f] = sine_tracking(rec, dof, f, profile.meta["fit_start"])
        # the soft connect's design bound: solref 0.001 s holds 10 t under 0.5 mm (stewart.py)
        assert rec.loop_gap.max() < 0.5e-3
    for f, r in results.items():
        assert abs(r["gain_db"]) <= 1.0, f"{dof} {f} Hz gain {r['gain_db']:+.2f} dB"
    assert results[1.0]["phase_lag_deg"] < 10.0
    assert results[0.5]["tracking_error_percent"] < 5.0


@pytest.mark.slow
def test_envelope_reaches_excursions_with_tight_loop_closure(base):
    profile = make_profile("envelope")
    rec = base.run(profile)
    m = profile_metrics(profile, rec, G, -0.58)
    assert m["loop_gap_max_m"] < 0.5e-3  # the connect's 0.5 mm design bound; measured 0.07 mm
    # measured 0.9999-1.0002 of every excursion; 2 % (16 mm of surge) guards a limiter clipping
    # the rated envelope, it is no servo-accuracy figure
    for dof, a in EXCURSIONS.items():
        assert m["reached_max"][dof] > 0.98 * a and m["reached_min"][dof] < -0.98 * a


@pytest.mark.slow
def test_engage_from_cushions_and_power_loss_park(base):
    engage = make_profile("engage")
    rec = base.run(engage)
    m = profile_metrics(engage, rec, G, -0.58)
    assert m["final_mode"] == "neutral" and m["final_pose_error"] < 1e-3
    # the legs rise from their cushions along the engage's quintic: its peak rate is 15/8 of
    # the travel over the engage time (hand calculation: d/ds of 10s^3 - 15s^4 + 6s^5 at
    # s = 1/2), the servo following the slow rise to 0.5 % (measured 0.012 %)
    travel = rec.leg_length[-1] - rec.leg_length[0]
    peak = np.abs(rec.leg_velocity).max(axis=0)
    expected = 15 / 8 * np.abs(travel) / MotionBaseConfig().control.engage_time
    np.testing.assert_allclose(peak, expected, rtol=5e-3)
    loss = make_profile("power-loss")
    rec = base.run(loss)
    m = profile_metrics(loss, rec, G, -G.jack_stroke / 2)
    assert m["final_mode"] == "settled"
    # it comes to rest on its end-stop cushions (their soft contact lets it in by ~0.01 mm
    # under the payload), landing at most 0.02 m/s in the last 10 mm
    assert abs(m["hard_stop_clearance_min_m"]) < 1e-4
    assert m["landing_speed_max"] < 0.02
    # and the commanded pose is the descent it commands, not neutral: 1 mm at the end
    assert np.max(np.abs(rec.pose[-1] - rec.pose_cmd[-1])[:3]) < 1e-3
    assert rec.pose_cmd[-1, 2] > 0.6  # heave: 0.6 m and more down (cab z is down)
    assert m["pressure_min_pa"] > 0.0  # no chamber ever cavitates (the kernel would raise)
    assert m["supply_pressure_min_pa"] > 5e6


def _limited(m):
    return max(
        m["leg_velocity_limited_fraction"],
        m["leg_acceleration_limited_fraction"],
        m["leg_pressure_limited_fraction"],
    )


@pytest.mark.slow
@pytest.mark.parametrize("dof", DOF_NAMES)
def test_the_rated_envelopes_hardest_sines_fly_unlimited(base, dof):
    # the two corners of the DOF's rated envelope (full excursion at the rated velocity; the
    # rated velocity at the rated acceleration), 0.1 % inside: no leg limit touched, tracked
    # within 0.5 dB (measured <= 0.17 dB) and no chamber under 10 % of supply (measured >= 24 %)
    supply = base.config.jack_params.supply.supply_pressure
    for amplitude, f in rated_corners(dof):
        profile = make_profile(f"sine-{dof}", amplitude=0.999 * amplitude, frequency=0.999 * f)
        m = profile_metrics(profile, base.run(profile), G, -0.58)
        assert _limited(m) == 0.0, (dof, amplitude, f, m)
        assert abs(m["gain_db"]) < 0.5 and m["phase_lag_deg"] < 5.0, (dof, f, m["gain_db"])
        assert m["pressure_min_pa"] > 0.1 * supply, (dof, f, m["pressure_min_pa"])


@pytest.mark.slow
def test_cues_beyond_the_rating_complete_limited_and_reported(base):
    # issue 8's cases. 0.3 rad of pitch at 0.5 Hz (54 deg/s, 170 deg/s^2) is inside the
    # rating: tracked within 1 dB, every chamber above 10 % of supply. Beyond it (surge 0.8 m
    # at 0.5 Hz: 0.8 g; roll 0.349 rad at 1 Hz: 790 deg/s^2; surge 0.08 m at 2 Hz: 1.3 g) and
    # the combined profile: the run completes, the limitation is reported, no chamber is
    # emptied (measured >= 2.0 MPa: above 5 % of supply)
    supply = base.config.jack_params.supply.supply_pressure
    profile = make_profile("sine-pitch", amplitude=0.3, frequency=0.5)
    m = profile_metrics(profile, base.run(profile), G, -0.58)
    assert abs(m["gain_db"]) < 1.0 and m["pressure_min_pa"] > 0.1 * supply
    assert _limited(m) == 0.0
    for name, amplitude, f in (
        ("sine-surge", 0.8, 0.5),
        ("sine-roll", 0.349, 1.0),
        ("sine-surge", 0.08, 2.0),
        ("combined", None, None),
    ):
        profile = make_profile(name, amplitude=amplitude, frequency=f)
        m = profile_metrics(profile, base.run(profile), G, -0.58)
        assert _limited(m) > 0.0, (name, f)
        assert m["pressure_min_pa"] > 0.05 * supply, (name, f, m["pressure_min_pa"])


def test_rated_velocity_and_acceleration_in_heave(base):
    # 0.6 m/s and 0.6 g together: a heave sine of w = 0.6 g / 0.6 m/s = 9.81 rad/s, A = 0.061 m
    w = 9.81
    f = w / (2 * math.pi)
    a = 0.6 / w
    rec = base.run(
        MotionProfile(
            "rated",
            2.0 + 3.0 / f + 2.0 / f,
            sine_cue("heave", a, f, start=2.0),
            events=((0.0, "fade_in"),),
        )
    )
    r = sine_tracking(rec, "heave", f, 2.0 + 3.0 / f)
    assert abs(r["gain_db"]) < 1.0 and r["phase_lag_deg"] < 10.0  # issue 3's targets (top)


def test_profile_arguments_are_checked_before_a_run():
    from ffstwin.sim.scenarios.motion_profiles import check_profile_args

    check_profile_args("sine-roll", -0.3, 0.05)  # either sign, the lowest frequency
    assert make_profile("sine-heave", frequency=0.05).duration == pytest.approx(
        102.0
    )  # 2 s + 5 periods
    for args, msg in (
        (("sine-heave", None, 1e-3), r"\[0.05, 50\] Hz .* 102 s at 0.05 Hz.*got 0.001"),
        (("sine-heave", None, math.nan), "got nan"),
        (("sine-heave", math.inf, None), "got inf"),
        (("sine-heave", 0.0, None), "nonzero"),
        (("envelope", 0.1, None), "--profile envelope takes no --amplitude:"),
        (("power-loss", 0.1, 1.0), "takes no --amplitude or --frequency:"),
        (("engage", None, 0.5), "takes no --frequency:"),
    ):
        with pytest.raises(FfstwinError, match=msg):
            check_profile_args(*args)
        with pytest.raises(FfstwinError, match=msg):
            make_profile(*args)


def test_bad_inputs(base):
    with pytest.raises(FfstwinError, match="unknown DOF 'twist'"):
        make_profile("sine-twist")
    with pytest.raises(FfstwinError, match="unknown motion profile"):
        make_profile("barrel-roll")
    with pytest.raises(FfstwinError, match="--amplitude for heave"):
        make_profile("sine-heave", amplitude=0.9)
    with pytest.raises(FfstwinError, match="unknown event 'jump'"):
        MotionProfile("x", 1.0, lambda t: np.zeros(6), events=((0.5, "jump"),))
    with pytest.raises(FfstwinError, match="not an integer divisor"):
        MotionBaseSimulation(MotionBaseConfig(motion_rate=300.0))
    nan_profile = MotionProfile(
        "nan",
        1.0,
        lambda t: np.array([0, 0, math.nan if t > 0.2 else 0, 0, 0, 0]),
        events=((0.0, "fade_in"),),
    )
    with pytest.raises(FfstwinError, match=r"bad: \['heave'\]"):
        base.run(nan_profile)


def test_engage_from_the_stops_is_smooth(base):
    # resting on the hard stops, the first command must be where the jacks are: no jump
    rec = base.run(make_profile("engage"))
    assert (
        np.abs(rec.leg_velocity).max() < 0.25
    )  # the quintic lift's own peak is 1.875 x 0.6 m / 5 s
    assert np.abs(rec.current).max() < 0.05
