"""Native (GIL-free) MuJoCo actuator callback compiled with numba ``cfunc``.

MuJoCo calls ``mjcb_act_dyn(m, d, id)`` once per actuator per physics step. A Python
callable there costs microseconds (GIL, wrappers, dispatch); a C function pointer costs
nanoseconds. The compiled callback finds its arrays through one process-wide binding
table (int64 addresses) whose own address is a compile-time constant, so the callback
is compiled once per process (well under a second) and the hydraulic kernel it calls
comes from numba's on-disk cache.

Only :mod:`ffstwin.sim.coupling` uses this module.
"""

from __future__ import annotations

import ctypes
import secrets
import struct

import numpy as np
from numba import carray, cfunc, types
from numba.core import cgutils
from numba.extending import intrinsic

from ffstwin.controllers.jack_servo import N_SERVO_PARAM, N_SERVO_STATE, jack_servo_step
from ffstwin.sim.hydraulics.kernel import N_STATE, advance_actuator
from ffstwin.sim.hydraulics.params import N_PARAM

__all__ = ["TABLE", "SLOT", "STATUS_FIELDS", "N_COMMAND", "callback_pointer", "control_pointer", "field_offset"]

# Servo command row per EHV actuator: length command [m], its rate [m/s], the time it holds at [s].
N_COMMAND = 3

# Binding-table slots (int64 each).
SLOT = {name: i for i, name in enumerate((
    "data", "count", "slot_of_actuator", "act_adr", "act", "act_dot", "ctrl",
    "actuator_length", "actuator_velocity", "params", "status", "time_offset",
    "timestep_offset", "nu", "servo_on", "servo_commands", "servo_states", "servo_params",
))}
TABLE = np.zeros(len(SLOT) + 2, dtype=np.int64)  # lives as long as the process

# Status record (float64): code, actuator id, time, then the offending state.
STATUS_FIELDS = ("code", "actuator", "time", "command", "position", "velocity") + tuple(
    f"state_{j}" for j in range(N_STATE))


@intrinsic
def _as_voidptr(typingctx, address):
    sig = types.voidptr(types.int64)

    def codegen(context, builder, signature, args):
        return builder.inttoptr(args[0], cgutils.voidptr_t)

    return sig, codegen


@intrinsic
def _address_of(typingctx, pointer):
    sig = types.int64(types.voidptr)

    def codegen(context, builder, signature, args):
        return builder.ptrtoint(args[0], cgutils.intp_t)

    return sig, codegen


_CALLBACK = None
_CONTROL = None


def _compile():
    table_address = TABLE.ctypes.data
    n_slot = TABLE.shape[0]
    s_data, s_count, s_slot, s_adr = SLOT["data"], SLOT["count"], SLOT["slot_of_actuator"], SLOT["act_adr"]
    s_act, s_dot, s_ctrl = SLOT["act"], SLOT["act_dot"], SLOT["ctrl"]
    s_len, s_vel, s_par, s_st = SLOT["actuator_length"], SLOT["actuator_velocity"], SLOT["params"], SLOT["status"]
    s_toff, s_dtoff, s_nu = SLOT["time_offset"], SLOT["timestep_offset"], SLOT["nu"]
    n_state = N_STATE
    n_param = N_PARAM
    n_status = len(STATUS_FIELDS)

    @cfunc(types.float64(types.voidptr, types.voidptr, types.int32), nopython=True, cache=False)
    def act_dyn(m, d, actuator_id):
        tbl = carray(_as_voidptr(table_address), (n_slot,), np.int64)
        d_address = _address_of(d)
        status = carray(_as_voidptr(tbl[s_st]), (n_status,), np.float64)
        if tbl[s_data] != d_address:
            # Another mjData is being stepped while our callback is installed: refuse.
            if status[0] == 0.0:
                status[0] = -1.0
                status[1] = actuator_id
            return 0.0
        nu = tbl[s_nu]
        if actuator_id < 0 or actuator_id >= nu:
            return 0.0
        count = tbl[s_count]
        slot_of = carray(_as_voidptr(tbl[s_slot]), (nu,), np.int64)
        slot = slot_of[actuator_id]
        if slot < 0:
            return 0.0
        adr = carray(_as_voidptr(tbl[s_adr]), (count,), np.int64)[slot]
        act = carray(_as_voidptr(tbl[s_act] + 8 * adr), (n_state,), np.float64)
        act_dot = carray(_as_voidptr(tbl[s_dot] + 8 * adr), (n_state,), np.float64)
        command = carray(_as_voidptr(tbl[s_ctrl]), (nu,), np.float64)[actuator_id]
        length = carray(_as_voidptr(tbl[s_len]), (nu,), np.float64)[actuator_id]
        velocity = carray(_as_voidptr(tbl[s_vel]), (nu,), np.float64)[actuator_id]
        params = carray(_as_voidptr(tbl[s_par] + 8 * n_param * slot), (n_param,), np.float64)
        dt = carray(_as_voidptr(_address_of(m) + tbl[s_dtoff]), (1,), np.float64)[0]
        # the kernel writes the new state into act_dot, turned into a rate in place below
        code = advance_actuator(act, act_dot, command, length, velocity, params, dt)
        if code != 0:
            if status[0] == 0.0:
                status[0] = code
                status[1] = actuator_id
                status[2] = carray(_as_voidptr(d_address + tbl[s_toff]), (1,), np.float64)[0]
                status[3] = command
                status[4] = length
                status[5] = velocity
                for j in range(n_state):
                    status[6 + j] = act_dot[j]
            for j in range(n_state):
                act_dot[j] = 0.0
            return 0.0
        for j in range(n_state):
            act_dot[j] = (act_dot[j] - act[j]) / dt
        return 0.0

    return act_dyn


def _compile_control():
    table_address = TABLE.ctypes.data
    n_slot = TABLE.shape[0]
    s_data, s_count, s_adr = SLOT["data"], SLOT["count"], SLOT["act_adr"]
    s_slot_ids = SLOT["slot_of_actuator"]
    s_act, s_ctrl, s_len = SLOT["act"], SLOT["ctrl"], SLOT["actuator_length"]
    s_on, s_cmd, s_st, s_par = SLOT["servo_on"], SLOT["servo_commands"], SLOT["servo_states"], SLOT["servo_params"]
    s_toff, s_nu = SLOT["time_offset"], SLOT["nu"]
    n_cmd = N_COMMAND
    n_sst = N_SERVO_STATE
    n_spar = N_SERVO_PARAM

    @cfunc(types.void(types.voidptr, types.voidptr), nopython=True, cache=False)
    def control(m, d):
        tbl = carray(_as_voidptr(table_address), (n_slot,), np.int64)
        if tbl[s_on] == 0 or tbl[s_data] != _address_of(d):
            return
        count = tbl[s_count]
        nu = tbl[s_nu]
        slot_of = carray(_as_voidptr(tbl[s_slot_ids]), (nu,), np.int64)
        adr = carray(_as_voidptr(tbl[s_adr]), (count,), np.int64)
        act = carray(_as_voidptr(tbl[s_act]), (adr[count - 1] + 6,), np.float64)
        ctrl = carray(_as_voidptr(tbl[s_ctrl]), (nu,), np.float64)
        length = carray(_as_voidptr(tbl[s_len]), (nu,), np.float64)
        commands = carray(_as_voidptr(tbl[s_cmd]), (count, n_cmd), np.float64)
        states = carray(_as_voidptr(tbl[s_st]), (count, n_sst), np.float64)
        params = carray(_as_voidptr(tbl[s_par]), (count, n_spar), np.float64)
        now = carray(_as_voidptr(_address_of(d) + tbl[s_toff]), (1,), np.float64)[0]
        cmd = np.empty(count)
        vel = np.empty(count)
        meas = np.empty(count)
        dp = np.empty(count)
        out = np.empty(count)
        ids = np.empty(count, dtype=np.int64)
        for a in range(nu):
            k = slot_of[a]
            if k >= 0:
                ids[k] = a
        for k in range(count):
            vel[k] = commands[k, 1]
            cmd[k] = commands[k, 0] + commands[k, 1] * (now - commands[k, 2])
            meas[k] = length[ids[k]]
            dp[k] = act[adr[k] + 3] - act[adr[k] + 4]
        jack_servo_step(cmd, vel, meas, dp, states, params, out)
        for k in range(count):
            ctrl[ids[k]] = out[k]

    return control


def control_pointer():
    """The compiled servo callback (``mjcb_control``) as a ctypes function pointer."""
    global _CONTROL
    if _CONTROL is None:
        _CONTROL = _compile_control()
    return _CONTROL.ctypes


def callback_pointer():
    """The compiled callback as a ctypes function pointer (compiled on first use)."""
    global _CALLBACK
    if _CALLBACK is None:
        _CALLBACK = _compile()
    return _CALLBACK.ctypes


def field_offset(struct_address: int, read_value, write_value, limit: int = 1 << 22) -> int:
    """Byte offset of a float64 field inside a MuJoCo struct, found with sentinels.

    Writes two random sentinel values through ``write_value`` and returns the one
    8-byte-aligned offset at which both appear (scanning stops at the first match, so
    it never reads past the field). Restores the field's value.

    Raises:
        RuntimeError: if the field cannot be located within ``limit`` bytes.
    """
    original = read_value()
    try:
        for _ in range(4):
            sentinel = struct.unpack("<d", struct.pack("<Q", (secrets.randbits(51) | (0x3F9 << 52))))[0]
            write_value(sentinel)
            pattern = struct.pack("<d", sentinel)
            offset = 0
            chunk = 256  # small reads: never more than 248 bytes past the field
            found = -1
            while offset < limit and found < 0:
                block = ctypes.string_at(struct_address + offset, chunk)
                pos = block.find(pattern)
                while pos >= 0 and pos % 8 != 0:
                    pos = block.find(pattern, pos + 1)
                if pos >= 0:
                    found = offset + pos
                offset += chunk - 8
            if found < 0:
                break
            check = struct.unpack("<d", struct.pack("<d", -sentinel))[0]
            write_value(check)
            if ctypes.string_at(struct_address + found, 8) == struct.pack("<d", check):
                return found
        raise RuntimeError("could not locate a MuJoCo struct field for the native callback")
    finally:
        write_value(original)
