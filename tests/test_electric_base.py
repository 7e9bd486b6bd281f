"""The motion base on electric jacks (thesis section 11; :mod:`ffstwin.sim.motion.electric_base`):
the same geometry, motion control and cues as the hydraulic base, judged by the same measures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_metrics import cue_limitation, sine_tracking
from ffstwin.sim.actuators.electric import ElectricJackParams
from ffstwin.sim.actuators.electric.bus import BUS, DRIVE_STATES
from ffstwin.sim.actuators.electric.energy import drive_energy, holding_power
from ffstwin.sim.motion.base import static_leg_forces
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile
from ffstwin.sim.motion.session import MotionSession
from ffstwin.sim.scenarios.motion_profiles import make_profile, rated_corners


@pytest.fixture(scope="module")
def electric():
    with MotionBaseSimulation(MotionBaseConfig(actuators="electric")) as mb:
        yield mb


def _sine(mb, dof, amplitude, frequency):
    profile = make_profile(f"sine-{dof}", amplitude, frequency)  # (the ramp and 4 periods)
    return profile, mb.run(profile)


def test_a_1_hz_heave_is_tracked_within_a_tenth_of_a_db_and_two_degrees(electric):
    # the bar: +/-1 dB and < 10 deg at 1 Hz; measured +0.01 dB, 1.80 deg
    profile, rec = _sine(electric, "heave", 0.1, 1.0)
    m = sine_tracking(rec, "heave", 1.0, profile.meta["fit_start"])
    assert abs(m["gain_db"]) < 0.1
    assert 0.0 < m["phase_lag_deg"] < 2.5
    assert max(m["crosstalk_max"].values()) < 1e-4
    assert np.all(np.isnan(rec.pressure_a))  # no chambers
    assert rec.loop_gap.max() < 1e-3


@pytest.mark.slow
@pytest.mark.parametrize("dof", DOF_NAMES)
def test_every_rated_corner_flies_unlimited_and_tracked(electric, dof):
    for amplitude, frequency in rated_corners(dof):
        profile, rec = _sine(electric, dof, amplitude, frequency)
        limited = cue_limitation(rec)
        assert limited["leg_velocity_limited_fraction"] == 0.0, (dof, frequency)
        assert limited["leg_acceleration_limited_fraction"] == 0.0, (dof, frequency)
        assert limited["leg_pressure_limited_fraction"] == 0.0, (dof, frequency)
        m = sine_tracking(rec, dof, frequency, profile.meta["fit_start"])
        assert abs(m["gain_db"]) < 1.0 and m["phase_lag_deg"] < 10.0, (dof, frequency, m)
        assert np.max(np.abs(rec.current)) < ElectricJackParams().drive.current_limit


def test_holding_at_neutral_costs_the_copper_loss_by_hand_within_5_percent(electric):
    profile = MotionProfile("hold", 3.0, lambda t: np.zeros(6), events=((0.0, "fade_in"),))
    rec = electric.run(profile)
    late = rec.t > 1.0
    jack = ElectricJackParams()
    e = drive_energy(rec.t[late], rec.drive_energy[late], jack)
    forces = static_leg_forces(electric.config.geometry)
    by_hand = holding_power(jack, forces)
    # where a rotor comes to rest on its cogging decides the current that holds it: the
    # motor's own +/-F_cog (471 N at the rod, +/-1.36 A of the 61 A; the drive's anti-cogging
    # feeds it forward), so the hand figure is a band
    cog = jack.motor.cogging_torque * jack.screw.force_per_torque
    rest = 0.5 * (1 / jack.screw.forward_efficiency + jack.screw.backdrive_efficiency)
    low, high = (holding_power(jack, forces + sign * cog / rest) for sign in (-1.0, 1.0))
    # (5 % of it: the hand figure takes the screw at rest halfway between its efficiencies
    # and the legs' static forces without the jacks' own masses; measured 2715 W against
    # 2459-2668 W, 1.8 % above)
    assert 0.95 * low < e.mean_input_power_w < 1.05 * high
    assert 1500.0 < by_hand < 4000.0  # six ~380 W windings through the drives, and standby
    assert e.chopper_j == 0.0


def test_a_1_hz_heave_takes_under_half_the_hydraulic_bases_energy(electric):
    from ffstwin.sim.actuators.hydraulic import HydraulicPowerUnit
    from ffstwin.sim.actuators.hydraulic.supply_energy import supply_energy

    _, rec = _sine(electric, "heave", 0.1, 1.0)
    e = drive_energy(rec.t, rec.drive_energy, electric.config.electric_jack)
    with MotionBaseSimulation() as hydraulic:
        _, hrec = _sine(hydraulic, "heave", 0.1, 1.0)
        ps = hydraulic.config.jack_params.supply.supply_pressure
        h = supply_energy(hrec.t, hrec.supply_pressure, hrec.supply_flow, HydraulicPowerUnit(), ps)
    assert e.energy_input_j < 0.5 * h.energy_input_j
    # the legs rise and fall together: what they return lowering the payload no other drive
    # takes, and the diode front end cannot return it: the chopper burns most of it
    assert e.chopper_j > 0.5 * e.regenerated_j


def _session(mb, start, events, cue, seconds):
    """A session of ``seconds`` on ``mb`` from ``start`` with ``events``, the cab pose ``cue``
    held; returns (record, bus state names per chunk end [(t, state, voltage)], bus)."""
    states = {v: k for k, v in DRIVE_STATES.items()}
    s = MotionSession(mb, start, events)
    chunk = 250
    seen = []
    for _ in range(int(seconds * mb.config.motion_rate) // chunk):
        s.advance(np.tile(cue, (chunk, 1)))
        seen.append((s.time, states[int(s.bus[BUS["drive_state"]])], s.bus[BUS["voltage"]]))
    return s.finish(), seen, s.bus.copy()


def _platform_acceleration(mb, rec, cutoff=10.0, commanded=False):
    """|d^2 x / dt^2| of the platform origin [m/s^2] per tick (of its ``commanded`` pose),
    low-passed at ``cutoff`` Hz (a zero-phase 2nd-order Butterworth: what a seated pilot
    feels, not the 60 Hz ring of the screws)."""
    from scipy.signal import butter, filtfilt

    rate = mb.config.motion_rate
    b, a = butter(2, cutoff / (rate / 2))
    x = filtfilt(b, a, (rec.pose_cmd if commanded else rec.pose)[:, :3], axis=0)
    return np.gradient(np.gradient(x, 1 / rate, axis=0), 1 / rate, axis=0)


@pytest.mark.slow
def test_it_engages_off_its_brakes_and_parks_back_on_them_above_its_cushions(electric):
    g = electric.config.geometry
    parked = -g.jack_stroke / 2 + electric.control.park_margin
    # the commands end 10 mm before the cushions (0.55 m), the soft limit begins where the
    # hydraulic one does (0.48 m), and the base parks 60 mm above its stops
    assert electric.control.stop_margin == pytest.approx(0.06)
    assert electric.control.cushion_length == pytest.approx(0.06)
    assert parked == pytest.approx(-0.54)
    rec, seen, _ = _session(electric, "settled", ((0.0, "engage"), (6.0, "park")), np.zeros(6),
                            15.0)  # fmt: skip
    ext = rec.leg_length - g.neutral_leg_length
    np.testing.assert_allclose(ext[0], parked, atol=1e-5)  # (3 um: the screws under the load)
    # the drives take up the load while the brakes hold, then release: the rise is the
    # engage's quintic, the servo following it (peak rate 15/8 of the travel over 5 s)
    travel = ext[np.searchsorted(rec.t, 5.5)] - ext[0]
    peak = np.abs(rec.leg_velocity[rec.t < 5.5]).max(axis=0)
    np.testing.assert_allclose(peak, 15 / 8 * np.abs(travel) / 5.0, rtol=5e-3)
    # ... and the brakes open without a jolt: the cab's acceleration within 0.05 m/s^2 of the
    # lift's own (measured 0.035; the drives' torque held against the brakes until they
    # opened - without it the servos' integrals had wound 23 % off: 0.21 m/s^2)
    jolt = _platform_acceleration(electric, rec) - _platform_acceleration(
        electric, rec, commanded=True
    )
    assert np.linalg.norm(jolt, axis=1)[rec.t < 0.5].max() < 0.05
    # the park: each leg turned to the descent at 2 m/s^2, down at 0.15 m/s, onto the brakes
    modes = np.array(rec.mode)
    assert modes[-1] == "settled" and np.abs(ext[-1] - parked).max() < 2e-4
    assert ext.min() > -electric.config.electric_jack.cushion.start  # never in a cushion
    landed = rec.t[np.flatnonzero((modes == "settled") & (rec.t > 6.0))[0]]
    after = [state for t, state, _ in seen if t > landed + 0.5]
    assert after and set(after) == {"parked"}  # the brakes on, the drives off after 0.1 s
    # ... and the brakes hold the payload where it landed, with no current
    k = np.searchsorted(rec.t, landed + 0.5)
    assert np.abs(ext[-1] - ext[k]).max() < 1e-5
    acc = np.linalg.norm(_platform_acceleration(electric, rec), axis=1)
    assert acc[(rec.t > 6.0) & (rec.t < 14.5)].max() < 0.3 * 9.81  # (2.4 m/s^2: the turn)


WORST_POSES = {  # of the single-DOF rated excursions, the longest descents (leg travel)
    "heave-top": ("heave", -0.5),  # all six legs at +0.449 m: 0.99 m to park
    "roll-20": ("roll", math.radians(20.0)),  # one leg at +0.418 m, another at -0.366 m
}


@pytest.mark.slow
@pytest.mark.parametrize("name", WORST_POSES)
def test_a_power_loss_at_the_worst_rated_pose_parks_on_what_the_bus_holds(electric, name):
    dof, value = WORST_POSES[name]
    pose = np.zeros(6)
    pose[DOF_NAMES.index(dof)] = 0.999 * value
    rec, seen, bus = _session(electric, "neutral", ((0.0, "fade_in"), (4.0, "power_loss")),
                              pose, 16.0)  # fmt: skip
    g, jack = electric.config.geometry, electric.config.electric_jack
    ext = rec.leg_length - g.neutral_leg_length
    assert ext[np.searchsorted(rec.t, 3.9)].max() > 0.4  # (the pose it lost power at)
    modes = np.array(rec.mode)
    settled = rec.t[np.flatnonzero(modes == "settled")[0]]
    assert settled - 4.0 < 10.0  # parked within 10 s
    # on its own bus: the payload's descent regenerates, the chopper holds the bus at 760 V;
    # the drives keep control all the way down (never under the 400 V trip before it settled)
    v = rec.supply_pressure  # (the bus voltage on electric jacks)
    assert np.all(v[rec.t < 4.0] == jack.nominal_bus_voltage)
    descent = (rec.t > 4.1) & (rec.t < settled)
    assert v[descent].min() > jack.bus.undervoltage and v.max() <= jack.bus.chopper_voltage
    assert bus[BUS["chopper_energy"]] > 10e3
    # no cushion met, nothing to the end stops, no more than 0.5 g at the cab
    assert -ext.min() < jack.cushion.start and ext.max() < jack.cushion.start
    acc = np.linalg.norm(_platform_acceleration(electric, rec), axis=1)[rec.t > 4.0]
    assert acc.max() < 0.5 * 9.81  # (measured 2.3-2.5 m/s^2: each leg turned at 2 m/s^2)
    assert [s for t, s, _ in seen if t > settled + 0.5][-1] in ("parked", "off")


def test_the_capability_is_the_drives_voltage_and_current(electric):
    cap = electric.capability
    jack = ElectricJackParams()
    ke = jack.motor.torque_constant * jack.screw.force_per_torque
    assert cap.velocity < jack.drive.voltage_limit / ke  # less the winding's drop
    assert cap.velocity > 1.27  # the rated envelope's fastest leg (60 deg/s of pitch)
    most = jack.force_per_current * jack.drive.current_limit * jack.screw.forward_efficiency
    area = electric.config.jack_params.cylinder.piston_area
    assert np.all(cap.pressure_available * area < most)
    assert math.isfinite(cap.acceleration) and cap.acceleration > 0.6 * 9.81


def test_ffstwin_motion_flies_the_electric_base_and_reports_its_energy(tmp_path, capsys):
    import csv
    import json

    from ffstwin.cli import main

    out = tmp_path / "e"
    args = ["motion", "--profile", "sine-heave", "--frequency", "1", "--amplitude", "0.1",
            "--duration", "5", "--actuators", "electric", "--out", str(out),
            "--no-plots"]  # fmt: skip
    assert main(args) == 0
    said = capsys.readouterr().out
    assert "electric jacks:" in said and "the brake chopper burned" in said
    m = json.loads((out / "metrics.json").read_text())
    assert m["energy_input_j"] > 0.0 and "pressure_min_pa" not in m
    assert abs(m["gain_db"]) < 0.1 and m["jack_force_max_n"] > 20e3
    with open(out / "sine-heave.csv") as f:
        header = next(csv.reader(f))
    assert {"heave", "heave_cmd", "force_0", "current_5"} <= set(header)
    assert not any(h.startswith("pressure_") for h in header)
    # the engage off the brakes and the power-loss park, with their figures
    for profile in ("power-loss", "engage"):
        assert main(["motion", "--profile", profile, "--actuators", "electric", "--no-plots",
                     "--out", str(tmp_path / profile)]) == 0  # fmt: skip
    m = json.loads((tmp_path / "power-loss" / "metrics.json").read_text())
    assert m["final_mode"] == "settled" and m["park_time"] < 10.0
    assert m["cushion_clearance_min_m"] > 0.0 and m["bus_voltage_max_v"] == 760.0
    assert m["mains_time_s"] == pytest.approx(4.0, abs=0.01) and "supply_pressure_min_pa" not in m
    assert abs(m["hard_stop_clearance_min_m"] - 0.06) < 1e-3  # parked 60 mm above the stops


def test_the_composed_twin_runs_on_electric_jacks_with_the_hydraulic_loader():
    import dataclasses

    from ffstwin.sim.twin.run import TwinConfig, TwinSimulation

    cfg = dataclasses.replace(TwinConfig(), motion=MotionBaseConfig(actuators="electric"))
    with TwinSimulation(cfg) as twin:
        assert set(twin.sim.coupling.models) == {"ehv", "electric"}  # the column's, the legs'
        profile = make_profile("sine-pitch", 0.05, 0.5)
        rec = twin.run(profile, pilot_force=20.0)
    m = sine_tracking(rec.motion, "pitch", 0.5, profile.meta["fit_start"])
    assert abs(m["gain_db"]) < 0.1
    assert rec.column.t[-1] == pytest.approx(profile.duration)


def test_the_surge_mode_stays_within_the_qtgs_3_db_with_the_whole_feed_forward():
    # the QTG's measurement at the surge mode's frequencies (the full sweep, 200 s here, peaks
    # +1.72 dB at 4.04 Hz); with the hydraulic share of the feed-forward, 0.85, it peaked
    # +4.10 dB at 4.6 Hz
    import dataclasses

    from ffstwin.qtg.motion_frequency_response import frequency_response

    cfg = MotionBaseConfig(actuators="electric")
    fr = frequency_response(dofs=("surge",), frequencies=(4.0, 4.6), config=cfg,
                            amplitudes={"qtg": 1.0}, refine=False)  # fmt: skip
    gains = [p.gain_db for p in fr.points["surge"]["qtg"]]
    assert max(gains) < 3.0 and not fr.failures
    short = dataclasses.replace(cfg, electric_load_feedforward=0.85)
    fr = frequency_response(dofs=("surge",), frequencies=(4.6,), config=short,
                            amplitudes={"qtg": 1.0}, refine=False)  # fmt: skip
    assert fr.points["surge"]["qtg"][0].gain_db > 3.0


@pytest.mark.slow
def test_the_motion_qtg_and_the_report_run_on_the_electric_base(tmp_path, capsys):
    import json

    from ffstwin.cli import main

    args = ["qtg", "motion", "--actuators", "electric", "--dofs", "heave",
            "--frequencies", "0.5,2", "--out", str(tmp_path / "m")]  # fmt: skip
    assert main(args) == 0
    assert "no chambers (electric jacks)" in capsys.readouterr().out
    r = json.loads((tmp_path / "m" / "motion_qtg.json").read_text())
    assert r["actuators"] == "electric"
    assert r["frequency_response"]["summary"]["heave"]["qtg"]["min_chamber_pressure_pa"] is None
    # a symmetric heave loads the six screws alike (to 0.01 %), the jack force for p_A - p_B
    assert r["leg_balance"]["jack_force_amplitude_spread_percent"] < 0.01
    assert "pressure_difference_amplitude_spread_percent" not in r["leg_balance"]
    args = ["qtg", "report", "--actuators", "electric", "--sections",
            "turn-around,transport-delay", "--out", str(tmp_path / "r")]  # fmt: skip
    assert main(args) == 0
    report = json.loads((tmp_path / "r" / "report.json").read_text())
    assert report["configuration"]["actuators"] == "electric" and report["passed"]
    assert "electric jacks" in report["sections"]["transport-delay"]["basis"]
