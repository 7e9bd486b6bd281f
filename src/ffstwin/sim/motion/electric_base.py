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
* **interlocks**: the tracking-error trip applies the holding brakes and lets the DC bus
  decay (the drives lose power); a power loss (the DC bus, the brake chopper, the park on what
  the bus holds), a park and a settled start (a parking position above the electric jacks'
  cushions) are not built yet and are refused by name.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_STATE, ElectricServoParams
from ffstwin.sim.actuators.electric import ELECTRIC_PARAM, ELECTRIC_STATE, ElectricJackParams
from ffstwin.sim.actuators.layout import MODEL_OFFSET
from ffstwin.sim.motion.jack_capability import JackCapability

__all__ = [
    "ACTUATORS",
    "electric_servo",
    "electric_preloaded_states",
    "electric_capability",
    "ELECTRIC_OVERSHOOT_ALLOWANCE",
    "BUS_COLUMN",
    "BRAKE_COLUMN",
    "POWER_LOSS_REFUSED",
    "PARK_REFUSED",
]

ACTUATORS = ("hydraulic", "electric")
# the electric servo's closed loop peaks little (+0.01 dB at 1 Hz on a leg): the budget keeps
# 15 % of the force for its overshoot where the hydraulic keeps 70 %
ELECTRIC_OVERSHOOT_ALLOWANCE = 1.15
BUS_COLUMN = MODEL_OFFSET + ELECTRIC_PARAM["bus_voltage"]  # the supply the trip decays
BRAKE_COLUMN = MODEL_OFFSET + ELECTRIC_PARAM["brake_command"]  # the switch the trip throws
POWER_LOSS_REFUSED = (
    "a power loss on the electric base (its DC bus and brake chopper, the park on what the bus "
    "holds) is not built yet: fly it on the hydraulic base"
)
# the motion control parks (and a settled base rests) on the jacks' bottom end stops, 20 mm
# inside the hydraulic stroke; an electric jack's cushions start 80 mm before its stops, so a
# park there would drive the legs into them against their servos (and the stops' keyframe
# starts them 80 mm deep: 0.57 MN under each leg): a parking position above the cushions, with
# the brakes, is not built yet
PARK_REFUSED = (
    "parking the electric base (and starting it settled: engage) is not built yet - its "
    "cushions start above the hydraulic stroke's stops; start it at neutral"
)


def electric_servo(jack: ElectricJackParams, servo: ElectricServoParams, area: float,
                   steps_per_tick: int) -> ElectricServoParams:  # fmt: skip
    """The servo of each jack of the base: ``servo``'s gains with the jack's own constants,
    the load reference's scale (``area`` [m^2]) and the tick's interpolation."""
    return dataclasses.replace(
        servo,
        force_per_current=jack.force_per_current,
        current_limit=jack.drive.current_limit,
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


def electric_preloaded_states(jack: ElectricJackParams, forces: np.ndarray,
                              extensions: np.ndarray) -> np.ndarray:  # fmt: skip
    """States (6, ``ELECTRIC_STATE``) holding the static ``forces`` (6,) [N] with the rods at
    ``extensions`` (6,) [m]: the rotor wound F / k_s onto the screw, the current K_t' i = F e."""
    s = np.zeros((len(forces), len(ELECTRIC_STATE)))
    s[:, ELECTRIC_STATE["motor_current"]] = forces * _rest_efficiency(jack) / jack.force_per_current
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
