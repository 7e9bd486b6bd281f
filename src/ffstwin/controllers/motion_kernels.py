"""Compiled kernels of the motion control module: inverse kinematics (the equations of
:mod:`ffstwin.mjcf.stewart_kinematics`), cushions, leg limits, and the whole tick
(:func:`motion_tick`, which :class:`ffstwin.controllers.motion_control.MotionControl` and
the native motion-base loop both run)."""

from __future__ import annotations

import math

from numba import njit

from ffstwin.controllers.motion_layout import MC_PARAM, MC_STATE

__all__ = [
    "leg_extensions",
    "cushion",
    "limit_legs",
    "motion_tick",
    "motion_event",
    "quintic_step",
]


@njit
def leg_extensions(pose, platform_anchors, base_anchors, neutral_height, neutral_length, out):
    """out_i = |p + R a_i - b_i| - L0_i [m] of a *cab* pose (x forward, y right, z down, +pitch
    nose up, +yaw nose right; :mod:`ffstwin.mjcf.stewart_kinematics`), computed in the world
    frame: y, z, pitch and yaw flip, then R = Rz(yaw) Ry(pitch) Rx(roll)."""
    x, y, z = pose[0], -pose[1], -pose[2]
    cr, sr = math.cos(pose[3]), math.sin(pose[3])
    cp, sp = math.cos(-pose[4]), math.sin(-pose[4])
    cy, sy = math.cos(-pose[5]), math.sin(-pose[5])
    r00, r01, r02 = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    r10, r11, r12 = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    r20, r21, r22 = -sp, cp * sr, cp * cr
    oz = neutral_height + z
    for i in range(6):
        ax, ay, az = platform_anchors[i, 0], platform_anchors[i, 1], platform_anchors[i, 2]
        vx = x + r00 * ax + r01 * ay + r02 * az - base_anchors[i, 0]
        vy = y + r10 * ax + r11 * ay + r12 * az - base_anchors[i, 1]
        vz = oz + r20 * ax + r21 * ay + r22 * az - base_anchors[i, 2]
        out[i] = math.sqrt(vx * vx + vy * vy + vz * vz) - neutral_length[i]


@njit
def cushion(e, soft, cushion_length):
    """In place: identity inside the cushions, tanh-compressed toward ``soft`` in them."""
    knee = soft - cushion_length
    for i in range(e.shape[0]):
        mag = abs(e[i])
        if mag > knee:
            e[i] = math.copysign(
                knee + cushion_length * math.tanh((mag - knee) / cushion_length), e[i]
            )


@njit(inline="always")
def _leg_acceleration(target, previous, extension, rate, i, dt, limits, low, high):
    """The acceleration leg ``i`` asks for this tick [m/s^2], within ``limits`` (acceleration,
    velocity, braking): toward the rate that lands it on its target, or, when it is far off,
    the rate from which it can close the gap braking at ``braking`` (no overshoot); and never
    faster toward ``low``/``high`` than it can stop there at ``braking``."""
    a_lim, v_lim, braking = limits
    e = extension[i]
    v_target = min(max((target[i] - previous[i]) / dt, -v_lim), v_lim)
    gap = target[i] - e - v_target * dt  # left if the leg moved with its target
    close = min(abs(gap) / dt, math.sqrt(2.0 * braking * abs(gap)))
    up = min(v_lim, math.sqrt(2.0 * braking * max(high - e, 0.0)))
    down = min(v_lim, math.sqrt(2.0 * braking * max(e - low, 0.0)))
    v_want = min(max(v_target + math.copysign(close, gap), -down), up)
    return min(max((v_want - rate[i]) / dt, -a_lim), a_lim)


@njit
def limit_legs(target, previous, extension, rate, acceleration, dt, limits, low, high, p, pressure):
    """In place on ``extension``/``rate``: follow ``target`` (``previous``: its value a tick
    ago) within the leg limits ``limits`` = (acceleration [m/s^2], velocity [m/s], braking
    [m/s^2]); ``acceleration`` receives each leg's commanded acceleration [m/s^2].

    Inside the limits the leg lands on its target every tick (deadbeat: a feasible command
    passes unchanged). A leg that falls behind - a cue beyond its velocity or acceleration -
    closes the gap at the rate sqrt(2 braking gap) relative to its target, the most from which
    it can still stop braking at ``braking``: it never overshoots and swings back at full
    acceleration, which is what turns a clipped cue into pressure spikes in the jacks. Toward
    the stroke ends ``low``/``high`` a leg is held to the speed it can stop from at
    ``braking`` (a leg running into the clamp would stop in one tick: a pressure spike). The leg
    accelerations are then scaled down together (their direction kept: a rigid motion stays
    one) until the dynamic pressure they need, ``leg_pressure @ a``, is within every leg's
    ``pressure_available`` (params ``p`` from index ``pressure`` on; a leg with 0 available is
    not checked).
    """
    n = target.shape[0]
    for i in range(n):
        acceleration[i] = _leg_acceleration(
            target, previous, extension, rate, i, dt, limits, low, high
        )
    scale = 1.0
    for i in range(n):
        available = p[pressure + n * n + i]
        if available > 0.0:
            need = 0.0
            for j in range(n):
                need += p[pressure + n * i + j] * acceleration[j]
            if abs(need) > available:
                scale = min(scale, available / abs(need))
    v_lim = limits[1]
    for i in range(n):
        acceleration[i] *= scale
        r = min(max(rate[i] + acceleration[i] * dt, -v_lim), v_lim)
        rate[i] = r
        extension[i] = min(max(extension[i] + r * dt, low), high)


# -- the whole tick of the motion control module, compiled ------------------------------------
_LX, _LV, _EXT, _RATE, _FROM, _TGT, _PREV, _ACC = (
    MC_STATE[f"{n}0"]
    for n in (
        "lowpass_x", "lowpass_v", "extension", "rate", "engage_from", "target", "target_previous",
        "acceleration",
    )
)  # fmt: skip
_MODE, _MT, _FADE, _FT, _PL = (
    MC_STATE[n] for n in ("mode", "mode_time", "fade", "fade_target", "power_lost")
)
_ET, _FT_P, _PS, _WN, _Z, _VL, _AL, _CL, _SM, _DT, _HALF, _H0, _BR, _PM, _PA = range(15)
_LP = MC_PARAM["leg_pressure00"]


@njit(inline="always")
def quintic_step(s):
    """Smooth 0 -> 1 step with zero rate and acceleration at both ends, s clipped to [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


@njit
def motion_event(state, code):
    """Apply a mode event (``EVENT_CODES``) to the state, as MotionControl's methods do."""
    if code == 0:  # engage
        if state[_MODE] == 0.0:
            state[_MODE] = 1.0
            state[_MT] = 0.0
            for i in range(6):
                state[_FROM + i] = state[_EXT + i]
    elif code == 1:  # fade_in
        state[_FT] = 1.0
    elif code == 2:  # fade_out
        state[_FT] = 0.0
    else:  # park (3), power_loss (4)
        if code == 4:
            state[_PL] = 1.0
            state[_FADE] = 0.0
        state[_FT] = 0.0
        if state[_MODE] != 0.0:
            state[_MODE] = 3.0
            state[_MT] = 0.0


@njit
def motion_tick(p, platform_anchors, base_anchors, neutral_length, state, cue):
    """One tick of the motion control module (see ``MotionControl.update``): updates ``state``;
    the jack extension commands [m] and rates [m/s] are ``state[extension*]``/``state[rate*]``.

    Returns:
        the weight of the cue in the command, quintic(fade) if the tick ends in neutral, else 0.
    """
    dt = p[_DT]
    state[_MT] += dt
    step = dt / p[_FT_P]
    mode = state[_MODE]
    goal = state[_FT] if mode == 2.0 else 0.0
    state[_FADE] += max(-step, min(step, goal - state[_FADE]))
    w = quintic_step(state[_FADE])
    wn, z = p[_WN], p[_Z]
    x = state[_LX : _LX + 6]
    v = state[_LV : _LV + 6]
    for k in range(6):
        acc = wn * wn * (w * cue[k] - x[k]) - 2 * z * wn * v[k]
        v[k] += dt * acc
        x[k] += dt * v[k]
    target = state[_TGT : _TGT + 6]
    previous = state[_PREV : _PREV + 6]
    for i in range(6):
        previous[i] = target[i]
    leg_extensions(x, platform_anchors, base_anchors, p[_H0], neutral_length, target)
    ext = state[_EXT : _EXT + 6]
    rate = state[_RATE : _RATE + 6]
    if mode == 0.0:  # resting: the target is where the legs are (an engage starts from there)
        for i in range(6):
            rate[i] = 0.0
            target[i] = ext[i]
            state[_ACC + i] = 0.0
        return 0.0
    bottom = -p[_HALF] + p[_SM]
    if mode == 1.0:
        s = quintic_step(state[_MT] / p[_ET])
        for i in range(6):
            target[i] = state[_FROM + i] + (target[i] - state[_FROM + i]) * s
        if state[_MT] >= p[_ET]:
            state[_MODE] = 2.0
            state[_MT] = 0.0
    elif mode == 3.0:  # parking: down to park_margin above the stops, slowing near there
        settled = True
        floor = -p[_HALF] + p[_PM]
        turn = p[_PA] * dt  # each leg's rate turns to the descent at park_acceleration
        for i in range(6):
            height = ext[i] - floor
            if p[_PM] > 0.0:  # in the air, on brakes: stop at the floor at park_acceleration
                speed = min(p[_PS], math.sqrt(2.0 * p[_PA] * max(height, 0.0)))
            else:  # onto the cushions: slowing to 5 % of the speed in their length
                speed = p[_PS] * min(max(height / p[_CL], 0.05), 1.0)
            r = min(max(-speed, rate[i] - turn), rate[i] + turn)
            target[i] = max(ext[i] + r * dt, floor)
            if not ext[i] <= floor + 1e-6:
                settled = False
        if settled:
            state[_MODE] = 0.0
            state[_MT] = 0.0
    if state[_MODE] == 2.0:
        cushion(target, p[_HALF] - p[_SM], p[_CL])
    low = -p[_HALF] + p[_PM] if mode == 3.0 else bottom  # parking may pass the stop margin
    for i in range(6):
        low = min(low, ext[i])  # a start below it is kept
    limits = (p[_AL], p[_VL], p[_BR])
    acc = state[_ACC : _ACC + 6]
    limit_legs(target, previous, ext, rate, acc, dt, limits, low, p[_HALF] - p[_SM], p, _LP)
    return w if state[_MODE] == 2.0 else 0.0
