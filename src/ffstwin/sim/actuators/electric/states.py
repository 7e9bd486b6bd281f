"""The electric jack's state vector and status codes (the layout of
:mod:`ffstwin.sim.actuators.electric.kernel`, without numba)."""

from __future__ import annotations

__all__ = ["ELECTRIC_STATE", "N_ELECTRIC_STATE", "ELECTRIC_STATUS", "electric_status_message"]

ELECTRIC_STATE = {
    name: i
    for i, name in enumerate(
        (
            "motor_current",
            "rotor_position",
            "rotor_velocity",
            "brake",
            "electrical_energy",
            "copper_energy",
            "rod_force",
        )
    )
}
N_ELECTRIC_STATE = len(ELECTRIC_STATE)

ELECTRIC_STATUS = {
    0: "ok",
    1: "non-finite input (command, rod position or velocity)",
    5: "non-finite electric-jack state",
    6: "the physics timestep differs from the one the controller was discretised for",
}


def electric_status_message(code: int) -> str:
    """Text of an electric-jack kernel status code."""
    return ELECTRIC_STATUS.get(int(code), f"unknown status {code}")
