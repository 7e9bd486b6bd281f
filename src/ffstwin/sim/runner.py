"""Running a :class:`~ffstwin.sim.Simulation` on a schedule of inputs, logging as it goes.

The controllers that run at the physics rate (jack servos, the PID servo, the hydraulics)
are native and live inside the MuJoCo step; what is left per physics step here is setting
the inputs, the step itself and the state log. Health is checked every ``check_every``
steps and at the end: an actuator failure carries its own time (its status block), so a
late check still names the step that failed.
"""

from __future__ import annotations

import mujoco
import numpy as np

from ffstwin.errors import SimulationError
from ffstwin.sim.recording import StateLog
from ffstwin.sim.simulation import Simulation

__all__ = ["run_steps", "check_inputs", "reference_times", "CHECK_EVERY"]

CHECK_EVERY = 20  # physics steps between health checks


def reference_times(n_steps: int, dt: float) -> np.ndarray:
    """The times t_0 .. t_n MuJoCo reaches, accumulated step by step as ``mj_step`` does [s]."""
    steps = np.full(n_steps + 1, dt)
    steps[0] = 0.0
    return np.add.accumulate(steps)


def check_inputs(sim: Simulation, controls: np.ndarray, actuators, t0: float = 0.0) -> None:
    """Raise :class:`SimulationError` naming the time and actuator of a non-finite input."""
    bad = ~np.isfinite(controls)
    if bad.any():
        k, j = np.argwhere(bad)[0]
        name = mujoco.mj_id2name(sim.model, mujoco.mjtObj.mjOBJ_ACTUATOR, int(actuators[j]))
        t = t0 + k * sim.model.opt.timestep
        raise SimulationError(f"input of actuator {name!r} at t={t:.6f} s is {controls[k, j]!r}: "
                              f"commands must be finite", time=t)


def run_steps(sim: Simulation, controls: np.ndarray, actuators=None, log: StateLog | None = None,
              check_every: int = CHECK_EVERY) -> None:
    """Step ``sim`` once per row of ``controls``, logging the state after every step.

    Args:
        sim: an entered simulation.
        controls: shape (n_steps, len(actuators)): ctrl of ``actuators`` during step k.
        actuators: actuator ids the columns of ``controls`` drive (default: the first ones).
        log: state log appended after every step (and once before the first, if empty).

    Raises:
        SimulationError: a non-finite input (before stepping), or a failure (the log keeps
            every step up to it).
    """
    controls = np.asarray(controls, dtype=float)
    if controls.ndim != 2:
        raise ValueError(f"controls must have shape (n_steps, n_inputs), got {controls.shape}")
    actuators = np.arange(controls.shape[1]) if actuators is None else np.asarray(actuators, dtype=np.int64)
    check_inputs(sim, controls, actuators, sim.time)
    sim.require_entered()
    m, d = sim.model, sim.data
    if log is not None and log.count == 0:
        log.append(d)
    ctrl = d.ctrl
    step = mujoco.mj_step
    single = controls.shape[1] == 1
    a0 = int(actuators[0]) if single else 0
    column = controls[:, 0] if single else None
    try:
        for k in range(controls.shape[0]):
            if single:
                ctrl[a0] = column[k]
            else:
                ctrl[actuators] = controls[k]
            step(m, d)
            if log is not None:
                log.append(d)
            if (k + 1) % check_every == 0:
                sim.check()
        sim.check()
    except SimulationError as err:
        if log is not None and err.time is not None:
            log.truncate_after(err.time)  # the log ends at the last healthy state
        raise
