"""EHV servo valve + double-rod cylinder: parameters and compiled kernels (Eq 1-10), and
what their supply takes from the mains (:mod:`ffstwin.sim.actuators.hydraulic.supply_energy`).

The compiled kernels (:mod:`ffstwin.sim.actuators.hydraulic.kernel`) are imported on first use of
``advance``/``advance_actuator``: a simulation runs them from the prebuilt native library
(:mod:`ffstwin.sim.native`) and never imports numba.
"""

from ffstwin.sim.actuators.hydraulic.flows import ORIFICES, orifice_flows, valve_flows
from ffstwin.sim.actuators.hydraulic.params import (
    N_PARAM,
    PARAM,
    CylinderParams,
    EhvActuatorParams,
    HydraulicSupplyParams,
    ServoValveParams,
)
from ffstwin.sim.actuators.hydraulic.states import N_STATE, STATE, STATUS, status_message
from ffstwin.sim.actuators.hydraulic.supply_energy import (
    HydraulicPowerUnit,
    PowerBalance,
    SupplyEnergy,
    holding_flow,
    holding_power,
    power_balance,
    pump_flow,
    supply_energy,
    supply_flow,
)

__all__ = [
    "N_STATE",
    "STATE",
    "STATUS",
    "advance",
    "advance_actuator",
    "status_message",
    "valve_flows",
    "orifice_flows",
    "ORIFICES",
    "HydraulicPowerUnit",
    "PowerBalance",
    "SupplyEnergy",
    "power_balance",
    "pump_flow",
    "holding_flow",
    "holding_power",
    "supply_energy",
    "supply_flow",
    "N_PARAM",
    "PARAM",
    "CylinderParams",
    "EhvActuatorParams",
    "HydraulicSupplyParams",
    "ServoValveParams",
    "initial_state",
]


def __getattr__(name: str):
    if name in ("advance", "advance_actuator"):
        from ffstwin.sim.actuators.hydraulic import kernel

        return getattr(kernel, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def initial_state(params: EhvActuatorParams):
    """Rest state: coil and spool at null, both chambers at P_S/2 (thesis section 3.3)."""
    import numpy as np

    s = np.zeros(N_STATE)
    s[STATE["pressure_a"]] = s[STATE["pressure_b"]] = 0.5 * params.supply.supply_pressure
    return s
