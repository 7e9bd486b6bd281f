"""Simulation: hydraulics kernels, the MuJoCo coupling, the runner, recording, scenarios."""

from ffstwin.sim.coupling import CallbackLease, HydraulicCoupling, make_ehv_actuator
from ffstwin.sim.recording import StateLog, load_log
from ffstwin.sim.simulation import Simulation

__all__ = [
    "CallbackLease",
    "HydraulicCoupling",
    "make_ehv_actuator",
    "Simulation",
    "StateLog",
    "load_log",
]
