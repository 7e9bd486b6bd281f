"""The compiled jack servo sample (thesis Fig 29), run natively inside the MuJoCo step of
each jack's EHV actuator and by :class:`~ffstwin.controllers.jack_servo.JackServo`."""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from ffstwin.controllers.jack_servo import (
    _A1,
    _A2,
    _AC,
    _AN,
    _B0,
    _B1,
    _B2,
    _DC,
    _DELAY,
    _DT,
    _DX,
    _HPA,
    _HPG,
    _HX,
    _HY,
    _IOFF,
    _ISC,
    _KA,
    _KDP,
    _KFF,
    _KP,
    _KV,
    _LIM,
    _N,
    _NINT,
    _PNOISE,
    _POFF,
    _PSC,
    _QNOISE,
    _QRES,
    _R,
    _SCHED,
    _SEED,
    _T,
    _U,
    _VL,
    _X,
    _XOFF,
    _XS,
    _Z,
)

__all__ = ["servo_sample", "gaussian"]

_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_M1 = np.uint64(0xBF58476D1CE4E5B9)
_M2 = np.uint64(0x94D049BB133111EB)


@njit(inline="always")
def _mix(z):
    """splitmix64's finaliser: a well-mixed 64-bit hash of z."""
    z = (z ^ (z >> np.uint64(30))) * _M1
    z = (z ^ (z >> np.uint64(27))) * _M2
    return z ^ (z >> np.uint64(31))


@njit
def gaussian(seed, stream, sample, channel):
    """A standard normal number that is a pure function of its integer arguments (Box-Muller
    on two splitmix64 hashes): sensor noise a rollout reproduces from the state alone."""
    z = _mix(np.uint64(seed) * _GOLDEN + np.uint64(stream))
    z = _mix(z + np.uint64(sample) * _GOLDEN)
    z = _mix(z + np.uint64(channel))
    u1 = (float(z >> np.uint64(11)) + 0.5) / 9007199254740992.0  # (0, 1)
    u2 = float(_mix(z + _GOLDEN) >> np.uint64(11)) / 9007199254740992.0
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


@njit
def servo_sample(
    p, s, target, length_raw, pressure_raw, velocity, pressure_reference, sample, stream
):
    """One sample of one jack servo (Fig 29); updates the states ``s`` in place.

    Args:
        p: packed parameters (``SERVO_PARAM``); s: states (``SERVO_STATE``), written.
        target: the commanded extension from mid-stroke [m] (the actuator's ctrl).
        length_raw: measured extension, sensor units; pressure_raw: p_A - p_B, sensor units.
        velocity: measured jack velocity [m/s]; its difference over the step is the
            measured acceleration.
        pressure_reference: the load pressure the commanded motion needs [Pa] (the motion
            computer's inverse dynamics; 0 if none): the pressure feedback acts on
            p_A - p_B less it, the oscillation, not the commanded acceleration.
        sample, stream: the sample's index (time / step) and the actuator's id, whose hash
            is the sensor noise (``position_noise``/``pressure_noise``, quantisation at
            ``position_resolution``).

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
    if rate != s[_R]:  # the commanded rate changed: its acceleration, spread over one tick
        s[_AC] = (rate - s[_R]) / (p[_NINT] * p[_DT])
        s[_AN] = p[_NINT]
        s[_R] = rate
    acceleration = 0.0
    if s[_AN] > 0.0:
        s[_AN] -= 1.0
        acceleration = s[_AC]
    measured_acceleration = (velocity - s[_VL]) / p[_DT]
    s[_VL] = velocity
    seed = int(p[_SEED])
    if p[_QNOISE] > 0.0:
        length_raw = length_raw + p[_QNOISE] * gaussian(seed, stream, sample, 0)
    if p[_QRES] > 0.0:
        length_raw = p[_QRES] * math.floor(length_raw / p[_QRES] + 0.5)
    if p[_PNOISE] > 0.0:
        pressure_raw = pressure_raw + p[_PNOISE] * gaussian(seed, stream, sample, 1)
    measured = length_raw * p[_XS] + p[_XOFF]
    dp = pressure_raw * p[_PSC] + p[_POFF] - pressure_reference
    hp = p[_HPA] * s[_HY] + p[_HPG] * (dp - s[_HX])
    s[_HX] = dp
    s[_HY] = hp
    kdp = p[_KDP]
    if p[_SCHED] > 0.0:  # the oil column stiffens toward the stroke's ends: less feedback
        r = p[_SCHED] * measured
        kdp *= math.sqrt(max(0.0, 1.0 - r * r))
    u = (
        p[_KP] * (s[_X] - measured)
        + p[_KFF] * rate
        + p[_KV] * (rate - velocity)
        + p[_KA] * (acceleration - measured_acceleration)
        - kdp * hp
    )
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
    if p[_DELAY] > 0.0:  # computed now, applied at the next sample
        out, s[_DC] = s[_DC], out
    s[_U] = out
    return out
