"""Simulation. The core: the MuJoCo coupling, simulation, runner, recording, the native library,
linearisation, the actuator interface and hydraulics, faults; one package per subsystem
(``motion``, ``column``, the composed ``twin``), then ``studies`` and ``scenarios``."""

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
