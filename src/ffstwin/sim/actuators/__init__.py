"""The actuator interface of the native coupling (parameter rows and activation blocks)."""

from ffstwin.sim.actuators.layout import (
    CONTROLLERS,
    HEADER,
    MODELS,
    ROW_SIZE,
    block_size,
    controller_state_count,
)

__all__ = ["CONTROLLERS", "HEADER", "MODELS", "ROW_SIZE", "block_size", "controller_state_count"]
