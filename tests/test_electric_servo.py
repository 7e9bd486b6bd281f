"""The electric jack in MuJoCo under its servo (thesis section 11): one vertical leg carrying a
2.5 t share of the platform, the jack's kernel and servo run natively in the MuJoCo step."""

from __future__ import annotations

import math

import mujoco
import numpy as np
import pytest

from ffstwin.controllers.electric_servo import ElectricServoParams
from ffstwin.controllers.jack_servo import JackServoParams
from ffstwin.errors import SimulationError
from ffstwin.sim.actuators.electric import ELECTRIC_STATE, ElectricJackParams
from ffstwin.sim.coupling import CouplingError, make_electric_actuator, pack_row
from ffstwin.sim.simulation import Simulation

DT = 5e-4
MASS = 2500.0  # kg, about a leg's share of platform and payload in heave
TICK = 4  # physics steps per motion tick (500 Hz)


def _leg(jack=None, servo=None):
    spec = mujoco.MjSpec()
    spec.option.timestep = DT
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -9.81]
    body = spec.worldbody.add_body(name="load", pos=[0.0, 0.0, 1.0])
    body.add_joint(name="jack", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[0, 0, 1],
                   range=[-0.6, 0.6], limited=mujoco.mjtLimited.mjLIMITED_TRUE)  # fmt: skip
    body.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1], mass=MASS)
    a = spec.add_actuator(name="jack", target="jack", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    make_electric_actuator(a, jack or ElectricJackParams(), servo or ElectricServoParams(), DT)
    return spec.compile()


def _fly(command, seconds, jack=None, servo=None):
    """(t, rod position, ctrl, states (n, 7)) of the leg flown on ``command(t)`` [m], set
    once a motion tick."""
    m = _leg(jack, servo)
    with Simulation(m) as sim:
        d = sim.data
        block = sim.coupling.blocks[0]
        n = int(round(seconds / DT))
        x, cmd = np.zeros(n), np.zeros(n)
        states = np.zeros((n, len(ELECTRIC_STATE)))
        for k in range(n):
            if k % TICK == 0:
                d.ctrl[0] = command(k * DT)
            sim.step()
            x[k], cmd[k] = d.qpos[0], d.ctrl[0]
            states[k] = d.act[block.model_adr : block.model_adr + len(ELECTRIC_STATE)]
        return DT * np.arange(1, n + 1), x, cmd, states


def _fit(t, y, f):
    """(amplitude, phase [rad], mean) of ``y`` at ``f`` [Hz] (least squares)."""
    a = np.column_stack([np.sin(2 * math.pi * f * t), np.cos(2 * math.pi * f * t),
                         np.ones_like(t)])  # fmt: skip
    s, c, mean = np.linalg.lstsq(a, y, rcond=None)[0]
    return math.hypot(s, c), math.atan2(c, s), mean


def test_it_holds_the_load_on_the_screws_compliance_without_a_limit_cycle():
    t, x, _, s = _fly(lambda t: 0.0, 2.0)
    jack = ElectricJackParams()
    weight = MASS * 9.81
    late = t > 1.0
    # the encoder holds the rotor at the command: the rod sits the screw's compression lower
    assert np.mean(x[late]) == pytest.approx(-weight / jack.screw.axial_stiffness, rel=0.02)
    # nothing moves once settled: no hunting against the dry friction, no ring
    assert np.ptp(x[late]) < 1e-7  # m (the encoder's step is 3.8e-8 m)
    assert np.ptp(s[late, ELECTRIC_STATE["rod_force"]]) < 0.01 * weight
    # the holding current carries the weight through the screw, K_t' i within the breakaway
    # and the cogging of m g (the efficiency at rest between 1/eta_f and eta_b)
    i = s[-1, ELECTRIC_STATE["motor_current"]]
    slack = jack.screw.breakaway_friction + jack.motor.cogging_torque * jack.screw.force_per_torque
    assert abs(jack.force_per_current * i - weight) < 0.05 * weight + slack
    # holding costs the copper loss R i^2, and that is what the winding draws
    e = s[:, ELECTRIC_STATE["electrical_energy"]]
    cu = s[:, ELECTRIC_STATE["copper_energy"]]
    held = (e[-1] - e[late][0]) / (t[-1] - t[late][0])
    assert held == pytest.approx(jack.motor.winding_resistance * i * i, rel=0.01)
    assert (cu[-1] - cu[late][0]) / (t[-1] - t[late][0]) == pytest.approx(held, rel=0.01)


def test_a_50_mm_step_settles_without_overshoot():
    t, x, _, _ = _fly(lambda t: 0.0 if t < 0.5 else 0.05, 1.5)
    offset = np.mean(x[(t > 0.3) & (t < 0.5)])  # the static compression
    rise = x - offset
    after = t >= 0.5
    assert rise[after][np.searchsorted(t[after], 0.65)] > 0.9 * 0.05  # 90 % within 0.15 s
    assert np.max(rise) < 1.05 * 0.05
    assert abs(np.mean(rise[t > 1.3]) - 0.05) < 1e-4


def test_a_1_hz_sine_is_tracked_within_a_tenth_of_a_db_and_a_degree():
    # the velocity and acceleration feed-forward carry the motion; measured +0.01 dB, -0.11 deg
    def command(t):
        return 0.1 * math.sin(2 * math.pi * (t - 1.0)) if t > 1.0 else 0.0

    t, x, cmd, s = _fly(command, 5.0)
    w = t > 2.0
    ax, px, _ = _fit(t[w], x[w], 1.0)
    ac, pc, _ = _fit(t[w], cmd[w], 1.0)
    assert 20 * math.log10(ax / ac) == pytest.approx(0.0, abs=0.1)
    assert abs(math.degrees(px - pc)) < 1.0
    # in the steady sine the drive is nowhere near its limit (the sine starts at full speed:
    # its first instant saturates)
    assert np.max(np.abs(s[w, ELECTRIC_STATE["motor_current"]])) < 0.5 * 420.0


def test_a_saturating_step_drives_the_current_to_its_limit_not_short_of_it():
    # a 0.4 m step asks more than a 120 A drive has: the output sits at the limit (the
    # integral grows only up to where the output meets it) and the jack still arrives
    limit = 120.0
    servo = ElectricServoParams(current_limit=limit)
    t, x, _, s = _fly(lambda t: 0.0 if t < 0.2 else 0.4, 2.5, servo=servo)
    i = s[:, ELECTRIC_STATE["motor_current"]]
    assert np.max(i) == pytest.approx(limit, rel=1e-3)  # (the current loop's lag: 1 kHz)
    assert abs(np.mean(x[t > 2.2]) - 0.4) < 2e-4


def test_a_controller_of_the_other_technology_is_refused():
    with pytest.raises(CouplingError, match="jack_servo controller does not drive an electric"):
        pack_row(ElectricJackParams(), JackServoParams(), DT)


def test_a_state_gone_non_finite_stops_the_run_naming_the_electric_jack():
    # (a NaN ctrl MuJoCo itself refuses first: mjWARN_BADCTRL, also named)
    from ffstwin.sim.actuators.electric import ELECTRIC_PARAM
    from ffstwin.sim.actuators.layout import MODEL_OFFSET

    m = _leg()
    with Simulation(m) as sim:
        sim.step(10)
        m.actuator_user[0, MODEL_OFFSET + ELECTRIC_PARAM["rotor_mass"]] = math.nan
        with pytest.raises(SimulationError, match="actuator 'jack' failed at t=0.005000 s: "
                           "non-finite electric-jack state.*rod position.*electric state "
                           r"\(frozen at the failure\): motor_current="):  # fmt: skip
            sim.step(2)


def test_a_non_finite_command_is_not_taken_for_the_last_one():
    # the servo takes a NaN command as a new one (not as "the same as before"): its current
    # goes NaN, which the jack's kernel reports as a non-finite input (status 1)
    from ffstwin.controllers.electric_servo import (
        electric_servo_initial_state,
    )
    from ffstwin.controllers.electric_servo_kernel import electric_servo_sample

    p = ElectricServoParams().packed(DT)
    s = electric_servo_initial_state(p, 0.0, 60.0)
    assert math.isfinite(electric_servo_sample(p, s, 0.0, 0.0, 0.0, 0.0))
    electric_servo_sample(p, s, math.nan, 0.0, 0.0, 0.0)
    assert math.isnan(electric_servo_sample(p, s, math.nan, 0.0, 0.0, 0.0))


def test_the_drives_anti_cogging_feeds_the_motors_cogging_forward():
    """The servo's current with its cogging map minus the one without, at the same state and
    encoder reading: F_cog sin(k x + phi) / K_t' times the compensation (after the one
    sample's computation delay), the motor's own cogging term with its sign."""
    from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_STATE
    from ffstwin.controllers.electric_servo_kernel import electric_servo_sample

    sample = getattr(electric_servo_sample, "py_func", electric_servo_sample)
    jack = ElectricJackParams()
    lead = jack.screw.force_per_torque
    cog = dict(cogging_force=jack.motor.cogging_torque * lead,
               cogging_wavenumber=jack.motor.cogging_cycles * lead, cogging_phase=0.3)  # fmt: skip
    x = 0.123456
    out = {}
    for share in (0.0, 0.5, 1.0):
        p = ElectricServoParams(force_per_current=jack.force_per_current,
                                position_resolution=0.0, cogging_compensation=share,
                                **cog).packed(5e-4)  # fmt: skip
        s = np.zeros(len(ELECTRIC_SERVO_STATE))
        s[ELECTRIC_SERVO_STATE["interpolated_command"]] = s[ELECTRIC_SERVO_STATE["last_target"]] = x
        sample(p, s, x, x, 0.0, 0.0)
        out[share] = sample(p, s, x, x, 0.0, 0.0)  # (the first sample's, delayed by one)
    expected = cog["cogging_force"] * math.sin(cog["cogging_wavenumber"] * x + 0.3)
    expected /= jack.force_per_current
    assert abs(expected) > 0.5  # (a real share of the 1.36 A amplitude at this x)
    assert out[1.0] - out[0.0] == pytest.approx(expected, rel=1e-9)
    assert out[0.5] - out[0.0] == pytest.approx(0.5 * expected, rel=1e-9)
