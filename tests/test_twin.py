"""The composed twin (issue 11, part 1): the column in the cab of the motion base, one model,
one coupling, one native loop; the platform's motion in the load cell, and the column loop's
motion compensation taking it out."""

import math

import mujoco
import numpy as np
import pytest

from ffstwin.mjcf.stewart import build_stewart_spec
from ffstwin.mjcf.twin import PREFIX, attach_column
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation
from ffstwin.sim.motion.run import MotionProfile, sine_cue
from ffstwin.sim.twin.run import TwinConfig, TwinSimulation

PITCH, HZ = 0.05, 1.0  # rad, Hz: a cab pitch sine well inside the base's rating


def test_the_column_rides_on_the_platform():
    """One model: the column's bodies are the platform's children (its pivot moves with the
    cab), no contact between the column and the cab at neutral, the keyframes complete."""
    spec = build_stewart_spec()
    n_base = spec.compile().nq
    attach_column(spec)
    m = spec.compile()
    assert m.nq == n_base + 2 and m.key("neutral").qpos.size == m.nq
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, m.key("neutral").id)
    mujoco.mj_forward(m, d)
    assert d.ncon == 0
    pivot = d.xpos[m.body(PREFIX + "column").id].copy()
    free = m.jnt_qposadr[m.joint("platform").id]
    d.qpos[free + 2] += 0.1  # heave the platform up 10 cm
    mujoco.mj_forward(m, d)
    assert np.allclose(d.xpos[m.body(PREFIX + "column").id] - pivot, [0, 0, 0.1])


def _pitch_run(compensation: bool, amplitude: float = PITCH):
    cfg = TwinConfig(column=ColumnConfig(motion_compensation=compensation))
    with TwinSimulation(cfg) as tw:
        assert len(tw.sim.coupling.names) == 7  # six jacks and the column's cylinder
        profile = MotionProfile("pitch", 6.0, sine_cue("pitch", amplitude, HZ),
                                events=((0.0, "fade_in"),))  # fmt: skip
        r = tw.run(profile)
    sel = r.column.t > 3.0  # after the fade and the sine's ramp: steady state
    return r, sel


def test_cab_pitch_loads_the_cell_through_the_column_inertia_and_is_compensated():
    """A 0.05 rad, 1 Hz cab pitch, hands off: with the compensation the column follows the cab
    and the cell carries J alpha / (alpha_bc R_b) (hand calculation with the measured pitch,
    within 3 %); without it the feel model takes that load for the pilot's and the column
    swings 10x more (0.28 vs 0.028 deg measured). Motion off: nothing (< 1 mN)."""
    on, sel = _pitch_run(True)
    off, _ = _pitch_run(False)
    still, _ = _pitch_run(True, amplitude=0.0)
    geo = ColumnConfig().geometry
    pitch = np.ptp(on.motion.pose[sel, 4]) / 2
    alpha = pitch * (2 * math.pi * HZ) ** 2
    expected = geo.column_inertia * alpha / (geo.gear_ratio * geo.base_lever)
    # 3 %: the hand takes the cab's pitch alone, the column's own 0.028 deg swing is 1 % of it
    # (measured +0.9 %)
    assert np.ptp(on.column.loadcell_force[sel]) / 2 == pytest.approx(expected, rel=0.03)
    swing_on = np.ptp(on.column.column_position[sel]) / 2
    swing_off = np.ptp(off.column.column_position[sel]) / 2
    assert swing_off > 5 * swing_on and math.degrees(swing_on) < 0.05
    # (the base settling from its preload in the first second: under 0.1 N)
    assert np.abs(still.column.loadcell_force[sel]).max() < 1e-3
    assert np.abs(still.column.loadcell_force).max() < 0.1
    # the 0.1 N above as an angle, 0.1 N alpha R_b / G = 9.2e-6 rad; measured 3.8e-7
    assert np.abs(still.column.column_position).max() < 1e-5
    # 2x the connect's 0.5 mm design bound (stewart.py) for the column on the cab; measured 0.07 mm
    assert on.motion.loop_gap.max() < 1e-3 and not on.column.tripped.any()


UNBALANCE = dict(column_mass=10.0, mass_offset=(0.05, 0.0))  # 0.5 kg m forward of the pivot


def _heave_run(compensation: bool, amplitude: float, hz: float = 1.2):
    import dataclasses

    geometry = dataclasses.replace(ColumnConfig().geometry, **UNBALANCE)
    cfg = TwinConfig(column=ColumnConfig(geometry=geometry, motion_compensation=compensation))
    with TwinSimulation(cfg) as tw:
        cue = sine_cue("heave", amplitude, hz) if amplitude else (lambda t: np.zeros(6))
        r = tw.run(MotionProfile("heave", 6.0, cue, events=((0.0, "fade_in"),)))
    return r, r.column.t > 3.0


def test_heave_loads_an_unbalanced_column_through_its_mass_and_is_compensated():
    """A column with its 10 kg centre of mass 5 cm ahead of the pivot, hands off.

    Platform still: the cell carries its weight's moment, m g d / (alpha R_b) = 32.73 N
    (hand calculation, 0.1 %: gravity is exact); without the compensation the feel model takes
    it for the pilot's and the column sags by m g d / G (the feel spring G) more than with it
    (1 %: the difference cancels the follower's own static error under the load).
    Heave 0.1 m at 1.2 Hz: the cell swings by m d a / (alpha R_b) with a the measured heave
    acceleration amplitude (3 %); the compensated column swings 5x less than the
    uncompensated one and under 0.015 deg (measured 0.009 vs 0.090 deg)."""
    geo = ColumnConfig().geometry
    lever = geo.gear_ratio * geo.base_lever
    m, d = UNBALANCE["column_mass"], UNBALANCE["mass_offset"][0]
    still_on, sel = _heave_run(True, 0.0)
    still_off, _ = _heave_run(False, 0.0)
    weight = m * 9.81 * d
    assert still_on.column.loadcell_force[sel].mean() == pytest.approx(weight / lever, rel=1e-3)
    sag = still_off.column.column_position[sel].mean() - still_on.column.column_position[sel].mean()
    assert sag == pytest.approx(weight / ColumnConfig().feel.spring_rate, rel=0.01)
    on, sel = _heave_run(True, 0.1)
    off, _ = _heave_run(False, 0.1)
    w = 2 * math.pi * 1.2
    accel = np.ptp(on.motion.pose[sel, 2]) / 2 * w * w
    assert np.ptp(on.column.loadcell_force[sel]) / 2 == pytest.approx(m * d * accel / lever,
                                                                      rel=0.03)  # fmt: skip
    swing_on = np.ptp(on.column.column_position[sel]) / 2
    swing_off = np.ptp(off.column.column_position[sel]) / 2
    assert swing_off > 5 * swing_on and math.degrees(swing_on) < 0.015
    # motion off: the cell's reading does not move
    assert np.ptp(still_on.column.loadcell_force[sel]) < 1e-3


def test_a_column_on_its_own_has_no_motion_compensation():
    with ColumnSimulation() as cs:
        assert cs.channel.motion_dof == -1


def test_the_column_in_a_still_cab_is_the_column_alone():
    """The pilot-step input (force sampled at every 2 ms tick in the twin, every 0.5 ms step
    alone: the step falls on a tick, so the same input): the column in the cab of a base held
    at neutral follows the column on its own to 1e-5 of its deflection and its load cell to
    0.05 % - the composition adds nothing but the cab (which the column moves by < 1e-5 rad)."""
    from ffstwin.sim.column.run import _input_profile

    cfg = ColumnConfig()
    pilot, trim, duration = _input_profile("pilot-step", cfg)
    with ColumnSimulation(cfg) as cs:
        alone = cs.run("pilot-step")
    with TwinSimulation() as tw:
        r = tw.run(MotionProfile("still", duration, lambda t: np.zeros(6)), pilot, trim)
    c = r.column
    angle = np.interp(c.t, alone.t, alone.column_position)
    force = np.interp(c.t, alone.t, alone.loadcell_force)
    assert np.abs(c.column_position - angle).max() < 1e-5 * np.abs(angle).max()
    assert np.abs(c.loadcell_force - force).max() < 5e-4 * np.abs(force).max()
    # the column's reaction rocks the cab on its servos: measured 9.6e-7 rad, 1e-5 is ~10x it
    assert np.abs(r.motion.pose[:, 3:]).max() < 1e-5
    assert c.pilot_force.max() == pytest.approx(pilot(duration))


def test_a_non_finite_pilot_input_is_refused_before_running():
    from ffstwin.errors import FfstwinError

    with TwinSimulation() as tw:
        profile = MotionProfile("still", 1.0, lambda t: np.zeros(6))
        with pytest.raises(FfstwinError, match=r"column/pilot' at t=0.5000 s is not finite"):
            tw.run(profile, pilot_force=lambda t: math.nan if t >= 0.5 else 0.0)
