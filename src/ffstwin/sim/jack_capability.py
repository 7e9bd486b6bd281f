"""What each jack of the motion base can do, from its hydraulics: leg velocity and acceleration.

**Velocity.** Moving steadily at full spool opening, the meter-in and meter-out orifices pass
the same flow, so with the static load pressure difference dp_L the chambers sit at
p_A = (P_S + P_R + dp_L) / 2 and p_B = (P_S + P_R - dp_L) / 2 (extending; mirrored
retracting), and the leg velocity is the valve flow there over the piston area, Q / A: the
kernel's own orifice law (:func:`ffstwin.sim.hydraulics.valve_flows`) at the travel limit.
The slower direction of the most loaded jack is the capability; the motion control keeps
``velocity_margin`` of it for the servo to correct with.

**Acceleration.** Accelerating needs a dynamic pressure difference on top of the static one;
keeping both chambers at least ``pressure_margin`` of P_S above return (no cavitation), a jack
can add (P_S - P_R)(1 - 2 margin) - |dp_L| in its adverse direction. The legs' inertia
(:func:`ffstwin.sim.motion_run.leg_inertia`) turns leg accelerations into leg forces. Two
bounds follow: ``acceleration``, every leg accelerating alike (a heave: the signed row sums),
and ``acceleration_any``, any leg pattern at once (the absolute row sums; the legs of a
rotation push against each other, so this one is about 9x lower). A per-leg limit at
``acceleration_any`` would clip the rated 0.6 g heave and 300 deg/s^2 pitch, so the motion
control checks the pressure itself: it scales each tick's leg accelerations down together
until ``leg_inertia @ a / A`` is within every leg's ``pressure_available``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffstwin.sim.hydraulics import PARAM, EhvActuatorParams, valve_flows

__all__ = ["JackCapability", "jack_capability"]


@dataclass(frozen=True)
class JackCapability:
    """The base's leg capability at neutral (SI)."""

    velocity: float  # m/s: the slowest full-opening leg velocity under the static load
    acceleration: float  # m/s^2: all legs alike (heave), within the chamber pressure margins
    acceleration_any: float  # m/s^2: any pattern of legs at once, within the margins
    static_load_pressure: np.ndarray  # (6,) Pa, p_A - p_B holding the payload at neutral
    pressure_available: np.ndarray  # (6,) Pa a leg can add for acceleration, either way
    pressure_margin: float  # of P_S above return that no chamber goes below

    def velocity_limit(self, margin: float = 0.85) -> float:
        """The motion control's leg velocity limit [m/s]: ``margin`` of the velocity (the
        servo's room to correct)."""
        return margin * self.velocity


def jack_capability(
    params: EhvActuatorParams,
    static_load_pressure: np.ndarray,
    leg_inertia: np.ndarray,
    pressure_margin: float = 0.1,
) -> JackCapability:
    """Capability of jacks with ``params`` holding ``static_load_pressure`` (6,) [Pa], legs of
    inertia ``leg_inertia`` (6, 6) [kg] (see the module doc)."""
    row = params.packed(1e-3)
    ps, pr = row[PARAM["supply_pressure"]], row[PARAM["return_pressure"]]
    area = params.cylinder.piston_area
    x = params.valve.spool_travel_limit
    load = np.asarray(static_load_pressure, dtype=float)
    speeds = []
    for sign in (1.0, -1.0):  # extending: meter in to A; retracting: to B
        pa = (ps + pr + load) / 2
        pb = (ps + pr - load) / 2
        qa, qb = valve_flows(np.full(6, sign * x), pa, pb, row)
        speeds.append(np.abs(qa) / area)
    velocity = float(np.min(speeds))
    available = (ps - pr) * (1 - 2 * pressure_margin) - np.abs(load)
    inertia = np.asarray(leg_inertia, dtype=float)
    alike = np.abs(inertia.sum(axis=1))
    any_pattern = np.abs(inertia).sum(axis=1)
    return JackCapability(
        velocity,
        float(np.min(available * area / alike)),
        float(np.min(available * area / any_pattern)),
        load,
        available,
        pressure_margin,
    )
