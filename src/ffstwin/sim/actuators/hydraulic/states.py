"""The EHV actuator's state vector and status codes (the layout of
:mod:`ffstwin.sim.actuators.hydraulic.kernel`, without numba)."""

from __future__ import annotations

__all__ = ["STATE", "N_STATE", "STATUS", "status_message"]

STATE = {
    name: i
    for i, name in enumerate(
        (
            "coil_current",
            "spool_position",
            "spool_velocity",
            "pressure_a",
            "pressure_b",
            "piston_force",
        )
    )
}
N_STATE = len(STATE)

STATUS = {
    0: "ok",
    1: "non-finite input (command, piston position or velocity)",
    2: "chamber volume collapsed (piston beyond its oil column)",
    3: "chamber pressure below the lower limit (cavitation is not modelled)",
    4: "chamber pressure above the upper limit (relief is not modelled)",
    5: "non-finite hydraulic state",
    6: "the physics timestep differs from the one the controller was discretised for",
}


def status_message(code: int) -> str:
    """Text of a kernel status code."""
    return STATUS.get(int(code), f"unknown status {code}")
