"""The electric jack (thesis section 11): brushless servo motor, servo drive, ball screw,
cushions and holding brake; parameters, sizing and the compiled kernel.

The compiled kernel (:mod:`ffstwin.sim.actuators.electric.kernel`) is imported on first use of
``advance_electric``: a simulation runs it from the prebuilt native library and never imports
numba.
"""

from ffstwin.sim.actuators.electric.params import (
    ELECTRIC_PARAM,
    BallScrewParams,
    BrushlessMotorParams,
    CushionParams,
    DcBusParams,
    ElectricJackParams,
    HoldingBrakeParams,
    ServoDriveParams,
)
from ffstwin.sim.actuators.electric.states import (
    ELECTRIC_STATE,
    ELECTRIC_STATUS,
    N_ELECTRIC_STATE,
    electric_status_message,
)

__all__ = [
    "ELECTRIC_PARAM",
    "ELECTRIC_STATE",
    "ELECTRIC_STATUS",
    "N_ELECTRIC_STATE",
    "BallScrewParams",
    "BrushlessMotorParams",
    "CushionParams",
    "DcBusParams",
    "ElectricJackParams",
    "HoldingBrakeParams",
    "ServoDriveParams",
    "advance_electric",
    "electric_status_message",
]


def __getattr__(name: str):
    if name == "advance_electric":
        from ffstwin.sim.actuators.electric import kernel

        return kernel.advance_electric
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
