"""The compiled electric jack servo sample (:mod:`ffstwin.controllers.electric_servo`), run
natively inside the MuJoCo step of each electric jack."""

from __future__ import annotations

import math

from numba import njit

from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_PARAM as P
from ffstwin.controllers.electric_servo import ELECTRIC_SERVO_STATE as S

__all__ = ["electric_servo_sample", "TARGET_TOLERANCE"]

TARGET_TOLERANCE = 1e-12  # m: a command closer than this to the last is the same command

_KP, _KFF, _KV, _KI = (P["position_gain"], P["velocity_feedforward"], P["velocity_gain"],
                       P["integral_gain"])  # fmt: skip
_MFF, _KF, _AREA, _LIM = (P["acceleration_feedforward"], P["force_per_current"],
                          P["force_reference_area"], P["current_limit"])  # fmt: skip
_NINT, _DT, _DELAY, _QRES = (P["interpolation_steps"], P["timestep"], P["computation_delay"],
                             P["position_resolution"])  # fmt: skip
_U, _X, _DX, _N, _T = (S["current_command"], S["interpolated_command"], S["command_increment"],
                       S["remaining_steps"], S["last_target"])  # fmt: skip
_CF, _CK, _CP, _CC = (P["cogging_force"], P["cogging_wavenumber"], P["cogging_phase"],
                      P["cogging_compensation"])  # fmt: skip
_R, _AC, _AN, _INT, _DC = (S["command_rate"], S["command_acceleration"],
                           S["acceleration_steps"], S["velocity_integral"],
                           S["delayed_command"])  # fmt: skip


@njit
def electric_servo_sample(p, s, target, encoder_position, encoder_velocity, force_reference):
    """One sample of one electric jack servo; updates the states ``s`` in place.

    Args:
        p: packed parameters (``ELECTRIC_SERVO_PARAM``); s: states (``ELECTRIC_SERVO_STATE``).
        target: the commanded extension from mid-stroke [m] (the actuator's ctrl).
        encoder_position, encoder_velocity: the rotor's angle and rate as extension [m, m/s].
        force_reference: the load the commanded motion needs, in the hydraulic convention's
            Pa (times ``force_reference_area``; 0 if none).

    Returns:
        the current command [A], saturated; NaN propagates (the kernel then reports it).
    """
    # a new command: interpolate to it over interpolation_steps. (Not ``!=``: the state comes
    # back from MuJoCo's act += act_dot dt, which cannot always return a value next to zero
    # exactly - a command of 1e-17 m after 1e-3 m came back 1 ulp off and restarted the
    # interpolation mid-tick, a 78 m/s^2 feed-forward kick)
    if not abs(target - s[_T]) <= TARGET_TOLERANCE:  # (a NaN is new: it propagates)
        s[_T] = target
        s[_N] = p[_NINT]
        s[_DX] = (target - s[_X]) / p[_NINT]
    rate = 0.0
    if s[_N] > 0.0:
        s[_N] -= 1.0
        s[_X] = s[_T] if s[_N] <= 0.0 else s[_X] + s[_DX]
        rate = s[_DX] / p[_DT]
    if rate != s[_R]:  # the commanded rate changed: its acceleration, spread over one tick
        s[_AC] = (rate - s[_R]) / (p[_NINT] * p[_DT])
        s[_AN] = p[_NINT]
        s[_R] = rate
    acceleration = 0.0
    if s[_AN] > 0.0:
        s[_AN] -= 1.0
        acceleration = s[_AC]
    x = encoder_position
    if p[_QRES] > 0.0:
        x = p[_QRES] * math.floor(x / p[_QRES] + 0.5)
    v_ref = p[_KFF] * rate + p[_KP] * (s[_X] - x)
    error = v_ref - encoder_velocity
    feedforward = (p[_MFF] * acceleration + p[_AREA] * force_reference) / p[_KF]
    if p[_CC] != 0.0 and p[_CF] != 0.0:  # anti-cogging: the motor's cogging fed forward
        feedforward += p[_CC] * p[_CF] * math.sin(p[_CK] * x + p[_CP]) / p[_KF]
    lim = p[_LIM]
    proportional = p[_KV] * error + feedforward
    integral = s[_INT] + p[_KI] * error
    # anti-windup: the integral grows outward only up to where the output meets the limit
    # (not held short of it: the output reaches the limit and stays there)
    out = proportional + integral
    if out > lim and integral > s[_INT]:
        integral = max(s[_INT], lim - proportional)
    elif out < -lim and integral < s[_INT]:
        integral = min(s[_INT], -lim - proportional)
    out = proportional + integral
    s[_INT] = integral
    out = min(max(out, -lim), lim)
    if p[_DELAY] > 0.0:
        applied = s[_DC]
        s[_DC] = out
    else:
        applied = out
    s[_U] = applied
    return applied
