"""What each jack of the motion base can do, from its hydraulics: leg velocity and acceleration.

**Velocity.** Moving steadily at full spool opening, the meter-in and meter-out orifices pass
the same flow, so with the static load pressure difference dp_L the chambers sit at
p_A = (P_S + P_R + dp_L) / 2 and p_B = (P_S + P_R - dp_L) / 2 (extending; mirrored
retracting), and the leg velocity is the valve flow there over the piston area, Q / A: the
kernel's own orifice law (:func:`ffstwin.sim.actuators.hydraulic.valve_flows`) at the travel limit.
The slower direction of the most loaded jack is the capability; the motion control keeps
``velocity_margin`` of it for the servo to correct with.

**Acceleration.** Accelerating needs a dynamic pressure difference on top of the static one;
keeping both chambers at least ``pressure_margin`` of P_S above return (no cavitation), a jack
can add (P_S - P_R)(1 - 2 margin) - |dp_L| in its adverse direction. The legs' inertia
(:func:`ffstwin.sim.motion.run.leg_inertia`) turns leg accelerations into leg forces. Two
bounds follow: ``acceleration``, every leg accelerating alike (a heave: the signed row sums),
and ``acceleration_any``, any leg pattern at once (the absolute row sums; the legs of a
rotation push against each other, so this one is about 9x lower). A per-leg limit at
``acceleration_any`` would clip the rated 0.6 g heave and 300 deg/s^2 pitch, so the motion
control checks the pressure itself: it scales each tick's leg accelerations down together
until ``leg_inertia @ a / A`` is within every leg's ``pressure_budget``: the available pressure
over ``overshoot_allowance`` (1.7). The bound is on the *commanded* accelerations, and the
closed loop amplifies them: by its gain (+1 dB at 2 Hz, up to +3 dB, the QTG's bound, at its
peak), and more where a limited command's acceleration has a corner (a clipped sine near the
surge-pitch mode: leg pressures 1.5x those commanded). With 1/1.41 of the pressure a 0.08 m,
2 Hz surge (1.3 g) cavitated a jack; with 1/1.7 it, 0.12 m at 2 Hz and 0.35 rad of roll at
1 Hz fly limited with every chamber above 2 MPa, while the rated envelope's hardest sine (300
deg/s^2 of pitch, 6.96 MPa at neutral) stays inside the budget (8.25 MPa) and is not limited.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffstwin.sim.actuators.hydraulic import PARAM, EhvActuatorParams, valve_flows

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
    overshoot_allowance: float  # budget = available / this: room for the loop's overshoot

    @property
    def pressure_budget(self) -> np.ndarray:
        """(6,) Pa of dynamic pressure the motion control lets the commanded leg accelerations
        need: ``pressure_available / overshoot_allowance``."""
        return self.pressure_available / self.overshoot_allowance

    def velocity_limit(self, margin: float = 0.85) -> float:
        """The motion control's leg velocity limit [m/s]: ``margin`` of the velocity (the
        servo's room to correct)."""
        return margin * self.velocity


def jack_capability(
    params: EhvActuatorParams,
    static_load_pressure: np.ndarray,
    leg_inertia: np.ndarray,
    pressure_margin: float = 0.1,
    overshoot_allowance: float = 1.7,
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
        overshoot_allowance,
    )
