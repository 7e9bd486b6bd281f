"""The cost of merely holding the payload at neutral: mains power, by hand and measured.

Held still at neutral, the jacks' valves sit just off null (each spool offset enough to hold
its static load pressure) and the pressure-compensated pump delivers what the four metering
edges leak through the radial clearance (:func:`ffstwin.sim.actuators.hydraulic.holding_flow`).

* **By hand** (:func:`holding_power_by_hand`): that closed form at each jack's static load
  pressure p_L = F / A_p (:func:`~ffstwin.sim.motion.base.static_leg_forces`, the platform
  and payload's weight on the legs; the jacks' own moving masses left out).
* **Measured** (:func:`measured_holding_power`): the motion base run at neutral with a zero
  cue, the record's supply flow (the kernel's orifice flows of the logged states) through
  the power unit, its mean over a window after the servo has settled.

As measured now (default base and power unit): 2581 W by hand, 2586 W measured (9.6e-5
m^3/s, 5.8 L/min, of null leakage at 20.7 MPa: 1.99 kW of hydraulic power). The 0.2 % between
them is the jacks' own moving masses, which the hand form leaves out (the measured chambers
hold 2.61 MPa of load, the platform's weight alone 2.54 MPa). An engage from the cushions
ends holding the same (2586 W over its last second).
"""

from __future__ import annotations

import numpy as np

from ffstwin.sim.actuators.hydraulic import holding_power, supply_energy
from ffstwin.sim.motion.base import static_leg_forces
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile

__all__ = ["holding_power_by_hand", "measured_holding_power", "hold_profile"]


def holding_power_by_hand(config: MotionBaseConfig | None = None) -> float:
    """Mains power to hold the payload still at neutral [W], from the closed form
    (:func:`ffstwin.sim.actuators.hydraulic.holding_power` at the static load pressures)."""
    c = config or MotionBaseConfig()
    params = c.jack_params
    load = static_leg_forces(c.geometry) / params.cylinder.piston_area
    return holding_power(params, load, c.power_unit)


def hold_profile(duration: float) -> MotionProfile:
    """A zero cue at neutral for ``duration`` [s] (engaged and preloaded from the start)."""
    return MotionProfile("hold", duration, lambda t: np.zeros(6), start_mode="neutral")


def measured_holding_power(
    config: MotionBaseConfig | None = None, settle: float = 2.0, window: float = 1.0
) -> float:
    """Mean mains power over ``window`` [s] of a hold at neutral after ``settle`` [s] [W].

    The run starts from the preloaded neutral states (chambers at P_S/2 +- p_L/2, spools at
    null); the servo brings the spools to their holding offset, the supply flow is within 3 % of
    its final value by 0.1 s, 0.5 % by 1 s and 0.02 % by 2 s (the pressure loop's slow tail).
    """
    c = config or MotionBaseConfig()
    with MotionBaseSimulation(c) as mb:
        rec = mb.run(hold_profile(settle + window))
    sel = rec.t >= rec.t[-1] - window
    e = supply_energy(
        rec.t[sel],
        rec.supply_pressure[sel],
        rec.supply_flow[sel],
        c.power_unit,
        c.jack_params.supply.supply_pressure,
    )
    return e.mean_input_power_w
