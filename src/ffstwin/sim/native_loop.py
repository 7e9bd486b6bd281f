"""Closed loops stepped natively: no Python between physics steps.

The loops themselves are compiled into the native library (:mod:`ffstwin.sim.native.loops`):
they call MuJoCo's own ``mj_step`` and ``mj_getState`` (through the C addresses passed in
here), set the inputs and run the host-rate controllers (the motion control module) between
them, write the lossless state log and check health after every step. A loop stops at the
first step whose actuator status or a fatal MuJoCo warning is set and returns how many steps
it completed; the caller (:mod:`ffstwin.sim.runner`) turns that into the
:class:`SimulationError` that names time, actuator and state, with the log kept up to the
failure. The GIL is released while a loop runs.
"""

from __future__ import annotations

import ctypes
import functools
import glob
import os

import mujoco

from ffstwin.sim import native

__all__ = ["mujoco_functions", "run_inputs", "run_motion", "ACCUMULATOR", "TRIP"]

# the accumulator vector of run_motion
ACCUMULATOR = {
    name: i
    for i, name in enumerate(
        ("precharge_pressure", "volume", "leakage_flow", "gas_volume", "supply_pressure")
    )
}

# the tracking-error trip vector of run_motion: the limit [m], the persistence [ticks], the
# ticks in a row beyond it, the tick it tripped (-1: not), the servo's position scale and
# offset columns of actuator_user, the supply's decay per tick once dumped, the leg (-1), the
# column of the jacks' anti_cavitation switch (set once tripped)
TRIP = {
    name: i
    for i, name in enumerate(
        (
            "limit",
            "persistence",
            "count",
            "tick",
            "scale_column",
            "offset_column",
            "decay",
            "leg",
            "anti_cavitation_column",
        )
    )
}


@functools.cache
def mujoco_functions() -> tuple[int, int]:
    """C addresses of ``mj_step`` and ``mj_getState`` in the loaded MuJoCo library."""
    folder = os.path.dirname(mujoco.__file__)
    paths = sorted(
        glob.glob(os.path.join(folder, "libmujoco.so*"))
        + glob.glob(os.path.join(folder, "libmujoco*.dylib"))
        + glob.glob(os.path.join(folder, "mujoco*.dll"))
    )
    if not paths:
        raise RuntimeError(f"the MuJoCo shared library was not found in {folder}")
    lib = ctypes.CDLL(paths[0])  # the library the bindings loaded: the same handle
    return (
        ctypes.cast(lib.mj_step, ctypes.c_void_p).value,
        ctypes.cast(lib.mj_getState, ctypes.c_void_p).value,
    )


def run_inputs(fns, m, d, ctrl, ids, inputs, act, status_adr, warnings, fatal, states, spec):
    """Per physics step k: ``ctrl[ids] = inputs[k]``, ``mj_step``, the state into ``states[k]``.

    Returns:
        the number of steps completed before a failure (``inputs.shape[0]`` if none).
    """
    return native.call(
        "run_inputs", fns, m, d, ctrl, ids, inputs, act, status_adr, warnings, fatal, states, spec
    )


def run_motion(*args):
    """The motion base's closed loop: per tick the events due, the accumulator after a power
    loss, the motion control module on ``cues[k]``, its extension commands into the jack
    servos' ctrl, ``steps_per_tick`` physics steps, the state into ``states[k + 1]``.

    The arguments are those of :func:`ffstwin.sim.native.loops.run_motion` (its docstring has
    them; :data:`ffstwin.sim.native.entries.ENTRIES` their types).

    Returns:
        the number of ticks completed before a failure.
    """
    return native.call("run_motion", *args)
