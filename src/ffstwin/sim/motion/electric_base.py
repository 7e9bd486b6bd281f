"""The motion base on electric jacks (thesis section 11): the same Stewart geometry, each leg a
ball-screw jack (:mod:`ffstwin.sim.actuators.electric`) under its drive's servo
(:mod:`ffstwin.controllers.electric_servo`), the motion control unchanged.

What changes with the technology, and how the motion base sees it:

* **servo**: the electric servo, its extension command once a tick as the hydraulic one's,
  interpolated over the tick; the motion computer's load reference (the ``jack<i>_load``
  actuators' ctrl, Pa of the hydraulic convention) times the piston area is its force
  feed-forward, and the rotor's own inertia J (2 pi / L)^2 its acceleration feed-forward;
* **preload** at neutral: each jack's rotor wound onto the screw by the static load (F / k_s)
  with the drive's current holding it, the servo's integral seeded with that current;
* **capability**: the leg velocity at which the back-EMF and the winding's drop at the
  holding current meet the drive's voltage limit, (V - R i) / K_e'; the force a jack can add
  for acceleration, the drive's current limit through the screw's forward efficiency, less
  the breakaway and the static load - handed to the motion control's pressure check as
  "pressure" over the piston area, so the check is the same code for either technology (the
  rotor's inertia added on the legs' diagonal);
* **stroke**: the commands end ``CUSHION_CLEARANCE`` before the jacks' cushions (where the
  hydraulic ones end 20 mm before the end stops), and the base parks there, on its brakes
  (:func:`electric_control`): a settled electric base rests 60 mm above its bottom stops,
  its drives off;
* **power** (:mod:`ffstwin.sim.actuators.electric.bus`): the six drives on one DC bus; the
  drives and brakes sequenced through a park and an engage; on a power loss the bus is its
  capacitors alone, fed by what the descending payload regenerates, the chopper burning the
  excess; below its undervoltage, or on a tracking-error trip, the drives switch off with
  their windings shorted and the brakes applied.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_STATE, ElectricServoParams
from ffstwin.controllers.motion_control import MotionControlParams
from ffstwin.errors import ParameterError
from ffstwin.sim.actuators.electric import ELECTRIC_PARAM, ELECTRIC_STATE, ElectricJackParams
from ffstwin.sim.actuators.layout import MODEL_OFFSET
from ffstwin.sim.motion.jack_capability import JackCapability

__all__ = [
    "ACTUATORS",
    "electric_servo",
    "electric_preloaded_states",
    "holding_current",
    "electric_capability",
    "ELECTRIC_OVERSHOOT_ALLOWANCE",
    "BUS_COLUMN",
    "BRAKE_COLUMN",
    "ENABLE_COLUMN",
    "CUSHION_CLEARANCE",
    "ELECTRIC_PARK_SPEED",
    "electric_control",
]

ACTUATORS = ("hydraulic", "electric")
# the electric servo's closed loop peaks little (+0.01 dB at 1 Hz on a leg): the budget keeps
# 15 % of the force for its overshoot where the hydraulic keeps 70 %
ELECTRIC_OVERSHOOT_ALLOWANCE = 1.15
BUS_COLUMN = MODEL_OFFSET + ELECTRIC_PARAM["bus_voltage"]  # the supply (the bus voltage)
BRAKE_COLUMN = MODEL_OFFSET + ELECTRIC_PARAM["brake_command"]  # the switch the trip throws
ENABLE_COLUMN = MODEL_OFFSET + ELECTRIC_PARAM["drive_enabled"]
# the electric jacks' commands end this far before their cushions (the hydraulic ones' end
# stop_margin before the end stops), and the base parks there, on its brakes
CUSHION_CLEARANCE = 0.01  # m
# a power loss parks the electric base on what its bus holds, within 10 s from the top of its
# rated heave (0.99 m of leg travel): a descent at 0.15 m/s (the hydraulic base's 0.10 m/s
# took 11.7 s)
ELECTRIC_PARK_SPEED = 0.15  # m/s


def electric_control(control: MotionControlParams, jack: ElectricJackParams,
                     half_stroke: float) -> MotionControlParams:  # fmt: skip
    """The motion control's stroke on electric jacks: its commands never pass
    ``CUSHION_CLEARANCE`` before the cushions (the stop margin raised to there: 0.06 m of the
    0.6 m half stroke by default), its soft limit begins where ``control``'s does (0.48 m: the
    cushion length shortened by what the margin grew) and a park ends at that margin, above
    the bottom cushions, on the brakes, descending at ``ELECTRIC_PARK_SPEED`` at least.

    Raises:
        ParameterError: cushions that leave the soft limit under 10 mm.
    """
    margin = max(control.stop_margin, half_stroke - jack.cushion.start + CUSHION_CLEARANCE)
    soft = half_stroke - control.stop_margin - control.cushion_length  # where it begins
    length = half_stroke - margin - soft
    if length < 0.01:
        raise ParameterError(
            f"ElectricJackParams.cushion.start {jack.cushion.start:g} m: the motion control's "
            f"commands end {CUSHION_CLEARANCE:g} m before it, {length * 1e3:.0f} mm above the "
            f"soft limit's start ({soft:g} m; at least 10 mm)"
        )
    return dataclasses.replace(control, stop_margin=margin, cushion_length=length,
                               park_margin=margin,
                               park_speed=max(control.park_speed, ELECTRIC_PARK_SPEED))  # fmt: skip


def electric_servo(jack: ElectricJackParams, servo: ElectricServoParams, area: float,
                   steps_per_tick: int) -> ElectricServoParams:  # fmt: skip
    """The servo of each jack of the base: ``servo``'s gains with the jack's own constants
    (its cogging map too: the drive's anti-cogging, ``cogging_compensation`` of it), the load
    reference's scale (``area`` [m^2]) and the tick's interpolation."""
    m, lead = jack.motor, jack.screw.force_per_torque
    return dataclasses.replace(
        servo,
        force_per_current=jack.force_per_current,
        current_limit=jack.drive.current_limit,
        cogging_force=m.cogging_torque * lead,
        cogging_wavenumber=m.cogging_cycles * lead,
        cogging_phase=m.cogging_phase,
        acceleration_feedforward=jack.rotor_mass,
        force_reference_offset=1,
        force_reference_area=area,
        interpolation_steps=steps_per_tick,
    )


def _rest_efficiency(jack: ElectricJackParams) -> float:
    """The screw's force ratio at rest, the mean of 1/eta_f and eta_b (the kernel's blend at
    zero power)."""
    s = jack.screw
    return 0.5 * (1.0 / s.forward_efficiency + s.backdrive_efficiency)


def holding_current(jack: ElectricJackParams, forces: np.ndarray) -> np.ndarray:
    """The motor current [A] that holds each static force ``forces`` [N] at rest:
    K_t' i = F (1/eta_f + eta_b) / 2."""
    return np.asarray(forces, dtype=float) * _rest_efficiency(jack) / jack.force_per_current


def electric_preloaded_states(
    jack: ElectricJackParams, forces: np.ndarray, extensions: np.ndarray, parked: bool = False
) -> np.ndarray:
    """States (6, ``ELECTRIC_STATE``) holding the static ``forces`` (6,) [N] with the rods at
    ``extensions`` (6,) [m]: the rotor wound F / k_s onto the screw, the current K_t' i = F e
    (``parked``: no current, the brake applied holds it)."""
    s = np.zeros((len(forces), len(ELECTRIC_STATE)))
    if parked:
        s[:, ELECTRIC_STATE["brake"]] = 1.0
    else:
        s[:, ELECTRIC_STATE["motor_current"]] = holding_current(jack, forces)
    s[:, ELECTRIC_STATE["rotor_position"]] = extensions + forces / jack.screw.axial_stiffness
    s[:, ELECTRIC_STATE["rod_force"]] = forces
    return s


def electric_capability(jack: ElectricJackParams, static_forces: np.ndarray,
                        leg_inertia: np.ndarray, area: float) -> JackCapability:  # fmt: skip
    """The base's leg capability at neutral on ``jack`` (module doc), in the pressure terms of
    :class:`~ffstwin.sim.motion.jack_capability.JackCapability` (forces over ``area``)."""
    m, d, s = jack.motor, jack.drive, jack.screw
    forces = np.abs(np.asarray(static_forces, dtype=float))
    holding = forces * _rest_efficiency(jack) / jack.force_per_current
    ke = m.torque_constant * s.force_per_torque
    velocity = float(np.min((d.voltage_limit - m.winding_resistance * holding) / ke))
    most = jack.force_per_current * d.current_limit * s.forward_efficiency - s.breakaway_friction
    available = most - forces
    inertia = np.asarray(leg_inertia, dtype=float) + jack.rotor_mass * np.eye(len(forces))
    return JackCapability(
        velocity,
        float(np.min(available / np.abs(inertia.sum(axis=1)))),
        float(np.min(available / np.abs(inertia).sum(axis=1))),
        forces / area,
        available / area,
        0.0,
        ELECTRIC_OVERSHOOT_ALLOWANCE,
    )


def electric_record_rows(act: np.ndarray, model_adr: np.ndarray, servo_adr: np.ndarray) -> dict:
    """The record's electric arrays from logged act rows: the current command [A], the rod
    force [N] and the winding's energy so far [J], (n, 6) each."""
    return {
        "current": act[:, servo_adr + ELECTRIC_SERVO_STATE["current_command"]],
        "jack_force": act[:, model_adr + ELECTRIC_STATE["rod_force"]],
        "drive_energy": act[:, model_adr + ELECTRIC_STATE["electrical_energy"]],
    }
