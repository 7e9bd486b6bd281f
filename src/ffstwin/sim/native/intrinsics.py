"""numba intrinsics of the native code: raw addresses and calls into MuJoCo's C API.

Compiled into the native library only (:mod:`ffstwin.sim.native.build`); nothing at run time
imports this module.
"""

from __future__ import annotations

from llvmlite import ir
from numba import types
from numba.core import cgutils
from numba.extending import intrinsic

__all__ = ["as_voidptr", "address_of", "mj_step", "mj_get_state"]


@intrinsic
def as_voidptr(typingctx, address):
    """int64 address -> void* (for ``numba.carray``)."""
    sig = types.voidptr(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


@intrinsic
def address_of(typingctx, pointer):
    """void* -> int64 address."""
    sig = types.int64(types.voidptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], cgutils.intp_t)

    return sig, codegen


@intrinsic
def mj_step(typingctx, fn, m, d):
    """``mj_step(m, d)`` through its C address ``fn`` (all three int64 addresses)."""
    sig = types.void(types.int64, types.int64, types.int64)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(ir.VoidType(), [cgutils.voidptr_t, cgutils.voidptr_t])
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(
            f,
            [
                builder.inttoptr(args[1], cgutils.voidptr_t),
                builder.inttoptr(args[2], cgutils.voidptr_t),
            ],
        )
        return context.get_dummy_value()

    return sig, codegen


@intrinsic
def mj_get_state(typingctx, fn, m, d, out, spec):
    """``mj_getState(m, d, out, spec)`` through its C address ``fn``."""
    sig = types.void(types.int64, types.int64, types.int64, types.int64, types.int32)

    def codegen(context, builder, signature, args):
        fnty = ir.FunctionType(
            ir.VoidType(), [cgutils.voidptr_t, cgutils.voidptr_t, cgutils.voidptr_t, ir.IntType(32)]
        )
        f = builder.inttoptr(args[0], fnty.as_pointer())
        builder.call(f, [builder.inttoptr(a, cgutils.voidptr_t) for a in args[1:4]] + [args[4]])
        return context.get_dummy_value()

    return sig, codegen
