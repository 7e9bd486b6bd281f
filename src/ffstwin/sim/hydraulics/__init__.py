"""EHV servo valve + double-rod cylinder: parameters and compiled kernels (Eq 1-10)."""

from ffstwin.sim.hydraulics.kernel import (
    N_STATE,
    STATE,
    STATUS,
    advance,
    advance_actuator,
    status_message,
    valve_flows,
)
from ffstwin.sim.hydraulics.params import (
    N_PARAM,
    PARAM,
    CylinderParams,
    EhvActuatorParams,
    HydraulicSupplyParams,
    ServoValveParams,
)

__all__ = [
    "N_STATE",
    "STATE",
    "STATUS",
    "advance",
    "advance_actuator",
    "status_message",
    "valve_flows",
    "N_PARAM",
    "PARAM",
    "CylinderParams",
    "EhvActuatorParams",
    "HydraulicSupplyParams",
    "ServoValveParams",
    "initial_state",
]


def initial_state(params: EhvActuatorParams):
    """Rest state: coil and spool at null, both chambers at P_S/2 (thesis section 3.3)."""
    import numpy as np

    s = np.zeros(N_STATE)
    s[STATE["pressure_a"]] = s[STATE["pressure_b"]] = 0.5 * params.supply.supply_pressure
    return s
