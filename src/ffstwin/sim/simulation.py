"""A MuJoCo simulation that owns its hydraulic coupling and checks its health each step."""

from __future__ import annotations

from collections.abc import Mapping

import mujoco

from ffstwin.controllers.jack_servo import JackServo
from ffstwin.errors import SimulationError
from ffstwin.sim.coupling import HydraulicCoupling
from ffstwin.sim.hydraulics import EhvActuatorParams

__all__ = ["Simulation"]

_FATAL_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
)


class Simulation:
    """(model, data) plus the EHV coupling of its hydraulic actuators; a context manager.

    MuJoCo's silent auto-reset on a diverging state is disabled: a NaN or exploding
    acceleration raises :class:`SimulationError` naming the time instead.

    Args:
        model: compiled model.
        ehv: actuator name -> EHV parameters (empty for a model with built-in actuators).
        keyframe: name of the keyframe to reset to, or None for the model defaults.
        servo: optional jack servo run natively each step on the EHV actuators (see
            :class:`~ffstwin.sim.coupling.HydraulicCoupling`).
    """

    def __init__(self, model: mujoco.MjModel, ehv: Mapping[str, EhvActuatorParams] | None = None,
                 keyframe: str | None = None, servo: JackServo | None = None):
        self.model = model
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.data = mujoco.MjData(model)
        self.keyframe = keyframe
        self.coupling = HydraulicCoupling(model, self.data, ehv, servo) if ehv else None
        self._warning_counts = self.data.warning.number  # a live view
        self._fatal = tuple(int(w) for w in _FATAL_WARNINGS)

    def __enter__(self) -> Simulation:
        if self.coupling is not None:
            self.coupling.install()
        self.reset()
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        if self.coupling is not None:
            self.coupling.close()

    def reset(self) -> None:
        """Back to the keyframe (or defaults) with the hydraulics at rest."""
        if self.keyframe is None:
            mujoco.mj_resetData(self.model, self.data)
        else:
            key = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, self.keyframe)
            if key < 0:
                raise SimulationError(f"model has no keyframe named {self.keyframe!r}")
            mujoco.mj_resetDataKeyframe(self.model, self.data, key)
        if self.coupling is not None:
            self.coupling.clear_status()
            self.coupling.reset_hydraulics()
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps, then check the hydraulics and MuJoCo's warnings.

        Raises:
            SimulationError: naming time, actuator and state, if the run left its domain.
        """
        mujoco.mj_step(self.model, self.data, nstep)
        self.check()

    def check(self) -> None:
        """Raise :class:`SimulationError` if the hydraulics or MuJoCo reported divergence."""
        if self.coupling is not None and self.coupling.failed:
            self.coupling.check()
        counts = self._warning_counts
        for w in self._fatal:
            if counts[w]:
                name = mujoco.mjtWarning(w).name
                index = self.data.warning[w].lastinfo
                raise SimulationError(
                    f"MuJoCo {name} at t={self.time:.6f} s (DOF {index}): the mechanical state "
                    f"diverged (NaN, Inf or huge value)", time=self.time)
