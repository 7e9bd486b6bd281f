"""The electric jack's servo (thesis section 11): a drive's cascade of position and velocity
loops over its current loop, one per jack, at the servo rate (the physics step).

Per jack, with SI signals:

1. **interpolation**: the motion computer's extension command (the actuator's ctrl, once a
   motion tick) is interpolated linearly over ``interpolation_steps`` physics steps, its rate
   fed forward, the rate's change spread over one tick as the commanded acceleration (as the
   hydraulic jack servo, :mod:`ffstwin.controllers.jack_servo`);
2. **position loop** on the motor encoder (the rotor's angle as extension, quantised at
   ``position_resolution``; collocated with the motor, so the screw's compliance stays outside
   the loops): v_ref = ``velocity_feedforward`` x the commanded rate + ``position_gain`` x
   (command - x_m) [1/s];
3. **velocity loop**, PI on the encoder's rate: i = ``velocity_gain`` (v_ref - v_m) + its
   integral over ``integral_time`` [s] (anti-windup: growing outward only up to where the
   output meets the limit), plus the **current feed-forward** of the commanded acceleration
   (``acceleration_feedforward`` [kg], the rotor's and a share of the payload's inertia) and
   of the load force the motion computer's inverse dynamics asks (the ctrl of the actuator
   ``force_reference_offset`` places after the jack's, in Pa of the hydraulic convention,
   times ``force_reference_area`` [m^2]), all over the motor's force per ampere;
4. saturation at ``current_limit`` [A] (the drive's), applied ``computation_delay`` samples
   after the encoder was read.

Defaults, designed for the default jack on the default base (the rigid plant seen by the
velocity loop: K_t' / (m s), m = the rotor's 617 kg plus ~2.5 t of platform a leg carries in
heave): the velocity loop crosses over at ~20 Hz (K_V = 1130 A s/m), its integral at a
quarter of that, the position loop at 30 1/s; the screw's resonance pair (52 Hz with the rod
held, 118 Hz free) sits above it with the motor-side (collocated) feedback.

The servo runs natively inside the MuJoCo step (:mod:`ffstwin.sim.coupling`), one
:func:`~ffstwin.controllers.electric_servo_kernel.electric_servo_sample` per jack and physics
step; its states are activations of the jack's actuator, ahead of the electric model's.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffstwin.validation import check_int_range, check_range

__all__ = [
    "ElectricServoParams",
    "ELECTRIC_SERVO_STATE",
    "ELECTRIC_SERVO_PARAM",
    "electric_servo_initial_state",
]

ELECTRIC_SERVO_STATE = {
    name: i
    for i, name in enumerate(
        (
            "current_command",  # the output [A], held for recording
            "interpolated_command",  # [m]
            "command_increment",  # per physics step [m]
            "remaining_steps",
            "last_target",  # the ctrl last seen [m]
            "command_rate",  # [m/s]
            "command_acceleration",  # [m/s^2], spread over one tick
            "acceleration_steps",
            "velocity_integral",  # the PI's integral term [A]
            "delayed_command",  # computed last sample, applied this one [A]
        )
    )
}

ELECTRIC_SERVO_PARAM = {
    name: i
    for i, name in enumerate(
        (
            "position_gain",
            "velocity_feedforward",
            "velocity_gain",
            "integral_gain",  # velocity_gain dt / integral_time [A/(m/s) per sample]
            "acceleration_feedforward",
            "force_per_current",
            "force_reference_offset",
            "force_reference_area",
            "current_limit",
            "interpolation_steps",
            "timestep",
            "computation_delay",
            "position_resolution",
            "position_scale",  # the rod's transducer (the tracking trip's reading), as the
            "position_offset",  # hydraulic servo's
            "cogging_force",  # the drive's cogging map: amplitude at the rod [N],
            "cogging_wavenumber",  # [rad/m] and phase [rad] of the motor's
            "cogging_phase",
            "cogging_compensation",  # the share of it fed forward [-]
        )
    )
}


@dataclass(frozen=True)
class ElectricServoParams:
    """Gains of one electric jack's servo (module doc for each term).

    Attributes:
        force_per_current: the motor's force at the rod per ampere, K_t 2 pi / L [N/A] (the
            jack's ``ElectricJackParams.force_per_current``).
        current_limit: the drive's peak current [A].
        cogging_force, cogging_wavenumber, cogging_phase: the drive's map of its motor's
            cogging, F sin(k x + phi) at the encoder's position x [N, rad/m, rad] (the jack's:
            :func:`~ffstwin.sim.motion.electric_base.electric_servo` copies them; 0: none).
        cogging_compensation: the share of the map fed forward as current (1: all of it, the
            anti-cogging of servo drives; 0: off) [-].
    """

    position_gain: float = 30.0  # 1/s
    velocity_feedforward: float = 1.0  # -
    velocity_gain: float = 1130.0  # A s/m
    integral_time: float = 0.032  # s
    acceleration_feedforward: float = 3100.0  # kg
    force_per_current: float = 345.575  # N/A (2.2 N m/A through a 40 mm lead)
    force_reference_offset: int = 0  # 0: none
    force_reference_area: float = 0.0  # m^2 (the Pa of the reference to N)
    current_limit: float = 420.0  # A (the default jack's drive)
    interpolation_steps: int = 4
    computation_delay: int = 1
    position_resolution: float = 0.04 / 2**20  # m: a 20-bit encoder on the 40 mm lead
    position_scale: float = 1.0
    position_offset: float = 0.0
    cogging_force: float = 0.0  # N
    cogging_wavenumber: float = 0.0  # rad/m
    cogging_phase: float = 0.0  # rad
    cogging_compensation: float = 1.0  # -

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "position_gain", self.position_gain, "1/s", 0.0, 1e4)
        check_range(o, "velocity_feedforward", self.velocity_feedforward, "-", 0.0, 2.0)
        check_range(o, "velocity_gain", self.velocity_gain, "A s/m", 0.0, 1e7)
        check_range(o, "integral_time", self.integral_time, "s", 0.0, 100.0, low_open=True)
        check_range(o, "acceleration_feedforward", self.acceleration_feedforward, "kg", 0.0,
                    1e6)  # fmt: skip
        check_range(o, "force_per_current", self.force_per_current, "N/A", 0.0, 1e7,
                    low_open=True)  # fmt: skip
        check_int_range(o, "force_reference_offset", self.force_reference_offset, 0, 1000)
        check_range(o, "force_reference_area", self.force_reference_area, "m^2", 0.0, 10.0)
        check_range(o, "current_limit", self.current_limit, "A", 0.0, 1e4, low_open=True)
        check_int_range(o, "interpolation_steps", self.interpolation_steps, 1, 100_000)
        check_int_range(o, "computation_delay", self.computation_delay, 0, 1)
        check_range(o, "position_resolution", self.position_resolution, "m", 0.0, 0.01)
        check_range(o, "position_scale", self.position_scale, "-", 0.0, 1e9, low_open=True)
        check_range(o, "position_offset", self.position_offset, "m", -1.0, 1.0)
        check_range(o, "cogging_force", self.cogging_force, "N", 0.0, 1e6)
        check_range(o, "cogging_wavenumber", self.cogging_wavenumber, "rad/m", 0.0, 1e7)
        check_range(o, "cogging_phase", self.cogging_phase, "rad", -10.0, 10.0)
        check_range(o, "cogging_compensation", self.cogging_compensation, "-", 0.0, 2.0)

    def packed(self, dt: float) -> np.ndarray:
        """Parameter row (``ELECTRIC_SERVO_PARAM``) for the sample period ``dt`` [s]."""
        check_range(type(self).__name__, "dt", dt, "s", 0.0, 1.0, low_open=True)
        values = dict(
            position_gain=self.position_gain,
            velocity_feedforward=self.velocity_feedforward,
            velocity_gain=self.velocity_gain,
            integral_gain=self.velocity_gain * dt / self.integral_time,
            acceleration_feedforward=self.acceleration_feedforward,
            force_per_current=self.force_per_current,
            force_reference_offset=float(self.force_reference_offset),
            force_reference_area=self.force_reference_area,
            current_limit=self.current_limit,
            interpolation_steps=float(self.interpolation_steps),
            timestep=dt,
            computation_delay=float(self.computation_delay),
            position_resolution=self.position_resolution,
            position_scale=self.position_scale,
            position_offset=self.position_offset,
            cogging_force=self.cogging_force,
            cogging_wavenumber=self.cogging_wavenumber,
            cogging_phase=self.cogging_phase,
            cogging_compensation=self.cogging_compensation,
        )
        row = np.zeros(len(ELECTRIC_SERVO_PARAM))
        for name, v in values.items():
            row[ELECTRIC_SERVO_PARAM[name]] = v
        return row


def electric_servo_initial_state(packed: np.ndarray, extension: float,
                                 current: float) -> np.ndarray:  # fmt: skip
    """Servo activations at rest, commanding ``extension`` [m] (the rod's reading; the host
    then commands it as ctrl) with the velocity integral holding ``current`` [A] (the static
    load's), so that neither kicks the loop at the start."""
    p = ELECTRIC_SERVO_PARAM
    s = np.zeros(len(ELECTRIC_SERVO_STATE))
    x = extension * packed[p["position_scale"]] + packed[p["position_offset"]]
    s[ELECTRIC_SERVO_STATE["interpolated_command"]] = x
    s[ELECTRIC_SERVO_STATE["last_target"]] = x
    for name in ("velocity_integral", "current_command", "delayed_command"):
        s[ELECTRIC_SERVO_STATE[name]] = current
    return s
