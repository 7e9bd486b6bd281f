"""Byte offsets of the ``mjModel``/``mjData`` fields the native callback reads.

The offsets follow from MuJoCo's own description of its structs (``mujoco.introspect``)
under the C layout rules of the platform (natural alignment), and are then *verified*
against the live objects: every pointer field must hold the address of the array the
Python bindings expose, every size field its value, ``opt.timestep`` its bytes. A MuJoCo
build whose layout differs is refused before any callback runs.
"""

from __future__ import annotations

import ctypes
import functools

import mujoco
import numpy as np
from mujoco.introspect import ast_nodes, structs

__all__ = ["MODEL_FIELDS", "DATA_FIELDS", "offsets", "verify", "LayoutError"]

# (name in the struct, kind) the callback reads; "opt.timestep" is a nested field.
MODEL_FIELDS = (
    "nq",
    "nv",
    "nu",
    "na",
    "nuser_actuator",
    "nsensordata",
    "actuator_user",
    "actuator_actadr",
    "actuator_actnum",
    "actuator_dyntype",
    "opt.timestep",
)
DATA_FIELDS = (
    "time",
    "qpos",
    "qvel",
    "act",
    "act_dot",
    "ctrl",
    "actuator_length",
    "actuator_velocity",
    "sensordata",
)

_PRIMITIVE = {
    "mjtNum": 8,
    "double": 8,
    "mjtSize": 8,
    "int64_t": 8,
    "uint64_t": 8,
    "size_t": 8,
    "uintptr_t": 8,
    "int": 4,
    "unsigned int": 4,
    "float": 4,
    "mjtBool": 1,
    "mjtByte": 1,
    "char": 1,
    "unsigned char": 1,
}


class LayoutError(RuntimeError):
    """This MuJoCo build's struct layout is not the one the native callback was made for."""


def _size_align(t) -> tuple[int, int]:
    if isinstance(t, ast_nodes.PointerType):
        return 8, 8
    if isinstance(t, ast_nodes.ArrayType):
        size, align = _size_align(t.inner_type)
        return size * int(np.prod(t.extents)), align
    if isinstance(t, ast_nodes.ValueType):
        if t.name in _PRIMITIVE:
            n = _PRIMITIVE[t.name]
            return n, n
        if t.name.startswith("mjt"):  # enums are ints
            return 4, 4
        return _struct_layout(t.name)[1:]
    if isinstance(t, ast_nodes.AnonymousStructDecl):
        return _fields_layout(t.fields)[1:]
    raise LayoutError(f"cannot lay out MuJoCo type {t!r}")


def _fields_layout(fields) -> tuple[dict[str, int], int, int]:
    offset, align_max, table = 0, 1, {}
    for f in fields:
        size, align = _size_align(f.type)
        offset = (offset + align - 1) // align * align
        table[f.name] = offset
        if isinstance(f.type, ast_nodes.AnonymousStructDecl):
            for sub, off in _fields_layout(f.type.fields)[0].items():
                table[f"{f.name}.{sub}"] = offset + off
        elif isinstance(f.type, ast_nodes.ValueType) and f.type.name in structs.STRUCTS:
            for sub, off in _struct_layout(f.type.name)[0].items():
                table[f"{f.name}.{sub}"] = offset + off
        offset += size
        align_max = max(align_max, align)
    return table, (offset + align_max - 1) // align_max * align_max, align_max


@functools.cache
def _struct_layout(name: str) -> tuple[dict[str, int], int, int]:
    return _fields_layout(structs.STRUCTS[name].fields)


@functools.cache
def offsets() -> dict[str, int]:
    """``{"model.<field>": offset, "data.<field>": offset}`` in bytes."""
    model, data = _struct_layout("mjModel")[0], _struct_layout("mjData")[0]
    out = {f"model.{k}": model[k] for k in MODEL_FIELDS}
    out.update({f"data.{k}": data[k] for k in DATA_FIELDS})
    return out


def _read(address: int, fmt: str):
    return np.frombuffer(ctypes.string_at(address, np.dtype(fmt).itemsize), dtype=fmt)[0]


def verify(model: mujoco.MjModel, data: mujoco.MjData | None = None) -> None:
    """Check the computed offsets against ``model`` (and ``data``).

    Raises:
        LayoutError: naming the first field whose bytes are not where the layout says.
    """
    off = offsets()
    for name in MODEL_FIELDS:
        at = model._address + off[f"model.{name}"]
        if name == "opt.timestep":
            ok = _read(at, "<f8") == model.opt.timestep
        elif name.startswith("actuator_"):
            arr = getattr(model, name)
            ok = arr.size == 0 or int(_read(at, "<u8")) == arr.ctypes.data
        else:
            ok = int(_read(at, "<i8")) == getattr(model, name)
        if not ok:
            raise LayoutError(
                f"mjModel.{name} is not at byte {off[f'model.{name}']} in MuJoCo "
                f"{mujoco.__version__}: the native callback cannot run on this build"
            )
    if data is not None:
        for name in DATA_FIELDS:
            at = data._address + off[f"data.{name}"]
            if name == "time":
                if _read(at, "<f8") != data.time:
                    raise LayoutError(
                        f"mjData.time is not at byte {off['data.time']} "
                        f"in MuJoCo {mujoco.__version__}"
                    )
                continue
            arr = getattr(data, name)
            if arr.size and int(_read(at, "<u8")) != arr.ctypes.data:
                raise LayoutError(
                    f"mjData.{name} is not at byte {off[f'data.{name}']} in MuJoCo "
                    f"{mujoco.__version__}: the native callback cannot run on this build"
                )
