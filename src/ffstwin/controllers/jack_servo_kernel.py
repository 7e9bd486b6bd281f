"""The compiled jack servo sample (thesis Fig 29), run natively inside the MuJoCo step of
each jack's EHV actuator and by :class:`~ffstwin.controllers.jack_servo.JackServo`."""

from __future__ import annotations

from numba import njit

from ffstwin.controllers.jack_servo import (
    _A1,
    _A2,
    _B0,
    _B1,
    _B2,
    _DT,
    _DX,
    _HPA,
    _HPG,
    _HX,
    _HY,
    _IOFF,
    _ISC,
    _KDP,
    _KFF,
    _KP,
    _LIM,
    _N,
    _NINT,
    _POFF,
    _PSC,
    _T,
    _U,
    _X,
    _XOFF,
    _XS,
    _Z,
)

__all__ = ["servo_sample"]


@njit(cache=True)
def servo_sample(p, s, target, length_raw, pressure_raw):
    """One sample of one jack servo (Fig 29); updates the states ``s`` in place.

    Args:
        p: packed parameters (``SERVO_PARAM``); s: states (``SERVO_STATE``), written.
        target: the commanded extension from mid-stroke [m] (the actuator's ctrl).
        length_raw: measured extension, sensor units; pressure_raw: p_A - p_B, sensor units.

    Returns:
        the valve current [A], saturated; NaN propagates (the hydraulics then report it).
    """
    if target != s[_T]:  # a new command: interpolate to it over interpolation_steps
        s[_T] = target
        s[_N] = p[_NINT]
        s[_DX] = (target - s[_X]) / p[_NINT]
    rate = 0.0
    if s[_N] > 0.0:
        s[_N] -= 1.0
        s[_X] = s[_T] if s[_N] <= 0.0 else s[_X] + s[_DX]
        rate = s[_DX] / p[_DT]
    measured = length_raw * p[_XS] + p[_XOFF]
    dp = pressure_raw * p[_PSC] + p[_POFF]
    hp = p[_HPA] * s[_HY] + p[_HPG] * (dp - s[_HX])
    s[_HX] = dp
    s[_HY] = hp
    u = p[_KP] * (s[_X] - measured) + p[_KFF] * rate - p[_KDP] * hp
    # notch, direct form II transposed (a leaf kernel: nothing compiled from other files)
    y = p[_B0] * u + s[_Z]
    s[_Z] = p[_B1] * u - p[_A1] * y + s[_Z + 1]
    s[_Z + 1] = p[_B2] * u - p[_A2] * y
    out = y * p[_ISC] + p[_IOFF]
    lim = p[_LIM]
    if out > lim:
        out = lim
    elif out < -lim:
        out = -lim
    s[_U] = out
    return out
