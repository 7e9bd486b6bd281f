"""A MuJoCo simulation that owns its actuator binding and fails loud."""

from __future__ import annotations

import os
import time
from collections.abc import Mapping

import mujoco

from ffstwin.errors import SimulationError
from ffstwin.sim.actuators.hydraulic import EhvActuatorParams
from ffstwin.sim.coupling import CallbackLease, HydraulicCoupling, ffstwin_actuators

__all__ = ["Simulation", "FATAL_WARNINGS", "mark_first_step", "FIRST_STEP_ENV"]

FIRST_STEP_ENV = "FFSTWIN_FIRST_STEP_FILE"
_first_step_marked = False


def mark_first_step() -> None:
    """Benchmark hook: with ``$FFSTWIN_FIRST_STEP_FILE`` set, write the wall-clock time
    (``time.time()``) of the process's first physics step there, once."""
    global _first_step_marked
    if _first_step_marked:
        return
    _first_step_marked = True
    path = os.environ.get(FIRST_STEP_ENV)
    if path:
        with open(path, "w") as f:
            f.write(repr(time.time()))


FATAL_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQACC,
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADCTRL,
)
_WHAT = {
    int(mujoco.mjtWarning.mjWARN_BADCTRL): (
        "actuator",
        "a control was NaN, infinite or beyond 1e10 (MuJoCo zeroed every control)",
    ),
}


class Simulation:
    """(model, data) plus the binding of its ffstwin actuators; a context manager.

    Steps only inside its ``with`` block. MuJoCo's silent auto-reset on a diverging state
    is disabled, and a bad control (``mjWARN_BADCTRL``) is fatal: a NaN or exploding
    state, or a NaN command, raises :class:`SimulationError` naming the time instead.

    Args:
        model: compiled model.
        ehv: actuator name -> EHV parameters to write into the model's rows; None binds the
            EHV actuators the model was built with (none for built-in actuators).
        keyframe: name of the keyframe to reset to, or None for the model defaults.

    Raises:
        SimulationError: unknown keyframe. CouplingError: see :class:`HydraulicCoupling`.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        ehv: Mapping[str, EhvActuatorParams] | None = None,
        keyframe: str | None = None,
    ):
        self.model = model
        model.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_AUTORESET
        self.data = mujoco.MjData(model)
        self.keyframe = keyframe
        self._key_id(keyframe)
        bind = ehv if ehv else (None if ffstwin_actuators(model) else False)
        self.coupling = HydraulicCoupling(model, self.data, bind) if bind is not False else None
        self._warning_counts = self.data.warning.number  # a live view
        self._fatal = tuple(int(w) for w in FATAL_WARNINGS)
        self._lease: CallbackLease | None = None
        self._entered = False

    def _key_id(self, keyframe: str | None) -> int:
        if keyframe is None:
            return -1
        key = mujoco.mj_name2id(self.model, mujoco.mjtObj.mjOBJ_KEY, keyframe)
        if key < 0:
            raise SimulationError(f"model has no keyframe named {keyframe!r}")
        return key

    @property
    def active(self) -> bool:
        """True inside the ``with`` block (the native callback is leased)."""
        return self._lease is not None and self._lease.active

    def __enter__(self) -> Simulation:
        if self.coupling is not None and not self.active:
            self._lease = CallbackLease(owner=self)
        try:
            self.reset()
        except BaseException:
            self.close()
            raise
        self._entered = True
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        """Release the native callback (idempotent; a dropped simulation releases it too)."""
        self._entered = False
        if self._lease is not None:
            self._lease.release()
            self._lease = None

    def reset(self) -> None:
        """Back to the keyframe (or defaults), the hydraulics at rest, controllers holding."""
        key = self._key_id(self.keyframe)
        if key < 0:
            mujoco.mj_resetData(self.model, self.data)
        else:
            mujoco.mj_resetDataKeyframe(self.model, self.data, key)
        if self.coupling is not None:
            self.coupling.reset_hydraulics()
            mujoco.mj_forward(self.model, self.data)
            self.coupling.reset_controllers()
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        return float(self.data.time)

    def step(self, nstep: int = 1) -> None:
        """Advance ``nstep`` physics steps, then check the actuators and MuJoCo's warnings.

        Raises:
            SimulationError: outside the ``with`` block; or naming time, actuator and state,
                if the run left its domain.
        """
        self.require_entered()
        mark_first_step()
        mujoco.mj_step(self.model, self.data, nstep)
        self.check()

    def require_entered(self) -> None:
        """Raise :class:`SimulationError` outside the ``with`` block."""
        if not self._entered or (self.coupling is not None and not self.active):
            raise SimulationError(
                "the Simulation is stepped outside its 'with' block: enter it first "
                "(the actuators' callback is only installed inside)"
            )

    def check(self) -> None:
        """Raise :class:`SimulationError` if an actuator or MuJoCo reported a failure."""
        if self.coupling is not None and self.coupling.failed:
            self.coupling.check()
        counts = self._warning_counts
        for w in self._fatal:
            if counts[w]:
                name = mujoco.mjtWarning(w).name
                index = self.data.warning[w].lastinfo
                what, why = _WHAT.get(
                    w, ("DOF", "the mechanical state diverged (NaN, Inf or huge value)")
                )
                if what == "actuator":
                    label = mujoco.mj_id2name(
                        self.model, mujoco.mjtObj.mjOBJ_ACTUATOR, index
                    ) or str(index)
                    where = f"actuator {label!r}"
                else:
                    where = f"DOF {index}"
                raise SimulationError(
                    f"MuJoCo {name} at t={self.time:.6f} s ({where}): {why}", time=self.time
                )
