"""The native library's entry points and how Python hands them their arguments.

Every entry but the actuator callback has one C signature, ``int64 f(const int64 *argv)``:
``argv`` packs the arguments in order, a scalar in one slot (an ``int`` as itself, a
``float`` as its bytes), an array as its address followed by its shape (a strided 1-D view
as address, length and step in items). :func:`pack` builds ``argv`` from Python values and
refuses what the compiled code could misread: a wrong dtype, a wrong number of dimensions, a
non-contiguous array, an array the entry writes that is read-only. Arrays the entry only
reads are converted (copied if need be); arrays it writes must be passed as they are, since a
copy would lose the result. The compiled side unpacks with the same table
(:mod:`ffstwin.sim.native.build` generates it), so the two cannot disagree.

No numba here: this is the run-time side.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["Arg", "Entry", "ENTRIES", "pack", "FAILED"]

FAILED = -(2**63)  # what an entry returns when its compiled code raised


@dataclass(frozen=True)
class Arg:
    """One argument: ``kind`` is ``"int"``, ``"float"`` or an array ``"<dtype>[<dims>]"``
    (``"f8[:]"``, ``"f8[:,:]"``, ``"i8[:]"``, ``"i4[::]"`` for a strided 1-D view);
    ``written`` if the entry writes into it."""

    name: str
    kind: str
    written: bool = False

    @property
    def dtype(self) -> np.dtype | None:
        return None if self.kind in ("int", "float") else np.dtype(self.kind.split("[")[0])

    @property
    def strided(self) -> bool:
        return self.kind.endswith("[::]")

    @property
    def ndim(self) -> int:
        if self.dtype is None:
            return 0
        return 1 if self.strided else self.kind.count(":")

    @property
    def slots(self) -> int:
        if self.dtype is None:
            return 1
        return 3 if self.strided else 1 + self.ndim


@dataclass(frozen=True)
class Entry:
    """A compiled entry: ``function`` in ``module`` called with ``args``."""

    name: str
    module: str
    function: str
    args: tuple[Arg, ...]
    returns_count: bool = True  # the function returns an integer (else the entry returns 0)

    @property
    def slots(self) -> int:
        return sum(a.slots for a in self.args)


def _args(spec: str) -> tuple[Arg, ...]:
    """``"name:kind name:kind! ..."`` (``!`` marks a written array) -> args."""
    out = []
    for item in spec.split():
        name, kind = item.split(":", 1)
        out.append(Arg(name, kind.rstrip("!"), kind.endswith("!")))
    return tuple(out)


_LOOP = "fns:i8[:] m:int d:int ctrl:f8[:]! "
_MOTION = (
    "jack_ids:i8[:] act:f8[:]! status_adr:i8[:] warnings:i4[::] fatal:i8[:] states:f8[:,:]! "
    "spec:int mc_params:f8[:] platform_anchors:f8[:,:] base_anchors:f8[:,:] "
    "neutral_length:f8[:] mc_state:f8[:]! cues:f8[:,:]! event_times:f8[:] "
    "event_codes:i8[:] steps_per_tick:int qvel:f8[:] jack_dofs:i8[:] "
    "piston_area:float accumulator:f8[:]! actuator_user:f8[:,:]! "
    "supply_column:int sensordata:f8[:] sensor_adr:i8[:] site_xpos:f8[:,:] "
    "gap_sites:i8[:,:] weights:f8[:]! extensions:f8[:,:]! modes:f8[:]! "
    "supplies:f8[:]! sensors:f8[:,:]! gaps:f8[:]! load_ids:i8[:] leg_inertia:f8[:,:] "
    "rates:f8[:]! load_limit:float input_ids:i8[:] inputs:f8[:,:] qpos:f8[:] "
    "jack_qpos:i8[:] schedule_ticks:i8[:] schedule_cells:i8[:,:] "
    "schedule_values:f8[:] trip:f8[:]! leg_errors:f8[:,:]! bus:f8[:]!"
)
_HEALTH = "act:f8[:] status_adr:i8[:] warnings:i4[::] fatal:i8[:] states:f8[:,:]! spec:int "
ENTRIES = {
    e.name: e
    for e in (
        Entry(
            "run_inputs",
            "ffstwin.sim.native.loops",
            "run_inputs",
            _args(_LOOP + "ids:i8[:] inputs:f8[:,:] " + _HEALTH.strip()),
        ),
        Entry(
            "run_motion",
            "ffstwin.sim.native.loops",
            "run_motion",
            _args(
                _LOOP + _MOTION + " online:int wo_params:f8[:] wo_state:f8[:]! "
                "wo_cache:f8[:,:]! wo_work:f8[:,:]! wo_f:f8[:,:] wo_w:f8[:,:] "
                "wo_platform:f8[:,:] wo_base:f8[:,:] wo_neutral:f8[:] wo_out:f8[:,:]! "
                "effects:f8[:]"
            ),
        ),
        Entry(
            "washout_run",
            "ffstwin.washout.kernel",
            "washout_run",
            _args(
                "p:f8[:] state:f8[:]! cache:f8[:,:]! work:f8[:,:]! f_in:f8[:,:] w_in:f8[:,:] "
                "platform_anchors:f8[:,:] base_anchors:f8[:,:] neutral_length:f8[:] out:f8[:,:]!"
            ),
        ),
        Entry(
            "valve_flows",
            "ffstwin.sim.actuators.hydraulic.kernel",
            "valve_flows_kernel",
            _args(
                "spool_position:f8[:] pressure_a:f8[:] pressure_b:f8[:] p:f8[:] "
                "flow_a:f8[:]! flow_b:f8[:]!"
            ),
            returns_count=False,
        ),
        Entry(
            "orifice_flows",
            "ffstwin.sim.actuators.hydraulic.kernel",
            "orifice_flows_kernel",
            _args(
                "spool_position:f8[:] pressure_a:f8[:] pressure_b:f8[:] supply_pressure:f8[:] "
                "p:f8[:] flows:f8[:,:]!"
            ),
            returns_count=False,
        ),
    )
}


def pack(entry: Entry, values: tuple) -> tuple[np.ndarray, list]:
    """``argv`` for ``entry`` and the arrays it points into (keep them alive for the call).

    Raises:
        TypeError: a value the compiled code could misread (names entry and argument).
    """
    if len(values) != len(entry.args):
        raise TypeError(f"{entry.name}: {len(values)} arguments for {len(entry.args)}")
    argv = np.zeros(entry.slots, dtype=np.int64)
    keep = []
    k = 0
    for arg, value in zip(entry.args, values, strict=True):
        if arg.kind == "int":
            argv[k] = int(value)
            k += 1
            continue
        if arg.kind == "float":
            argv[k : k + 1].view(np.float64)[0] = float(value)
            k += 1
            continue
        a = value if arg.written else np.asarray(value, dtype=arg.dtype)
        if not isinstance(a, np.ndarray) or a.dtype != arg.dtype or a.ndim != arg.ndim:
            got = f"{a.dtype}, {a.ndim}-D" if isinstance(a, np.ndarray) else type(a).__name__
            raise TypeError(
                f"{entry.name}: argument {arg.name!r} must be a {arg.ndim}-D {arg.dtype} array, "
                f"got {got}"
            )
        if arg.written and not a.flags.writeable:
            raise TypeError(f"{entry.name}: argument {arg.name!r} must be writeable")
        if arg.strided:
            step, rem = divmod(a.strides[0], a.itemsize)
            if rem or step <= 0:
                raise TypeError(f"{entry.name}: argument {arg.name!r}: stride {a.strides[0]} B")
            argv[k : k + 3] = (a.ctypes.data, a.shape[0], step)
        else:
            if not a.flags.c_contiguous:
                if arg.written:
                    raise TypeError(f"{entry.name}: argument {arg.name!r} must be C-contiguous")
                a = np.ascontiguousarray(a)
            argv[k] = a.ctypes.data
            argv[k + 1 : k + 1 + a.ndim] = a.shape
        keep.append(a)
        k += arg.slots
    return argv, keep
