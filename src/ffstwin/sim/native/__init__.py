"""The native library: every compiled kernel of the twin in one cached object file.

The actuator callback ``mjcb_act_dyn`` (a pure function of ``mjModel``/``mjData``: it reads an
ffstwin actuator's row of ``actuator_user`` and its block of ``act`` and writes only
``act_dot``, see :mod:`ffstwin.sim.actuators.layout`), the native closed loops
(:mod:`ffstwin.sim.native.loops`) and the valve-flow kernels are compiled by numba once per key
(:mod:`ffstwin.sim.native.build`) and mapped into each process without numba
(:mod:`ffstwin.sim.native.loader`).

Only :mod:`ffstwin.sim.coupling` installs the callback; :mod:`ffstwin.sim.native_loop` calls the
loops.
"""

from __future__ import annotations

from ffstwin.sim.native.loader import NativeLibrary, library

__all__ = ["NativeLibrary", "library", "call", "prepare", "callback_pointer"]


def call(name: str, *values) -> int:
    """Run the native entry ``name`` (see :data:`ffstwin.sim.native.entries.ENTRIES`)."""
    return library().call(name, *values)


def prepare(name: str, *values):
    """The native entry ``name`` packed once for many calls
    (:class:`~ffstwin.sim.native.loader.PreparedCall`)."""
    return library().prepare(name, *values)


def callback_pointer():
    """The compiled ``mjcb_act_dyn`` as a ctypes function pointer."""
    return library().callback
