"""The motion base on electric jacks (thesis section 11; :mod:`ffstwin.sim.motion.electric_base`):
the same geometry, motion control and cues as the hydraulic base, judged by the same measures."""

from __future__ import annotations

import math

import numpy as np
import pytest

from ffstwin.errors import FfstwinError
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_metrics import cue_limitation, sine_tracking
from ffstwin.sim.actuators.electric import ElectricJackParams
from ffstwin.sim.actuators.electric.energy import drive_energy, holding_power
from ffstwin.sim.motion.base import static_leg_forces
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile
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
    e = drive_energy(rec.t[late], rec.drive_energy[late], ElectricJackParams())
    by_hand = holding_power(ElectricJackParams(), static_leg_forces(electric.config.geometry))
    # (5 %: the hand figure takes the screw at rest halfway between its efficiencies and the
    # legs' static forces without the jacks' own masses)
    assert e.mean_input_power_w == pytest.approx(by_hand, rel=0.05)
    assert 1500.0 < by_hand < 4000.0  # six ~380 W windings through the drives, and standby
    assert e.chopper_j == 0.0


def test_a_1_hz_heave_takes_under_half_the_hydraulic_bases_energy(electric):
    from ffstwin.sim.hydraulics import HydraulicPowerUnit
    from ffstwin.sim.hydraulics.supply_energy import supply_energy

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


def test_a_power_loss_on_the_electric_base_is_refused_by_name(electric):
    profile = MotionProfile("loss", 2.0, lambda t: np.zeros(6),
                            events=((0.0, "fade_in"), (1.0, "power_loss")))  # fmt: skip
    with pytest.raises(FfstwinError, match="power loss on the electric base .* not built yet"):
        electric.run(profile)


def test_a_park_or_a_settled_start_on_the_electric_base_is_refused_by_name(electric):
    # (the motion control parks on the hydraulic stroke's stops, inside the electric cushions)
    profile = MotionProfile("park", 2.0, lambda t: np.zeros(6),
                            events=((0.0, "fade_in"), (1.0, "park")))  # fmt: skip
    with pytest.raises(FfstwinError, match="parking the electric base .* not built yet"):
        electric.run(profile)
    with pytest.raises(FfstwinError, match="starting it settled"):
        electric.run(make_profile("engage"))
    # the base is still usable at neutral after the refusals
    profile, rec = _sine(electric, "heave", 0.05, 1.0)
    assert abs(sine_tracking(rec, "heave", 1.0, profile.meta["fit_start"])["gain_db"]) < 0.1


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
    # what is not built yet is refused by name, nothing run
    for refused in ("power-loss", "engage"):
        assert main(["motion", "--profile", refused, "--actuators", "electric",
                     "--out", str(tmp_path / refused)]) == 2  # fmt: skip
        assert "not built yet" in capsys.readouterr().err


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
