"""Compiled per-tick kernels of the motion control module (inverse kinematics, cushions,
leg limits); same equations as :mod:`ffstwin.mjcf.stewart_kinematics` and
:class:`ffstwin.controllers.motion_control.MotionControl`, without numpy's per-call overhead."""

from __future__ import annotations

import math

from numba import njit

__all__ = ["leg_extensions", "cushion", "limit_legs"]


@njit(cache=True)
def leg_extensions(pose, platform_anchors, base_anchors, neutral_height, neutral_length, out):
    """out_i = |p + R a_i - b_i| - L0_i with R = Rz(yaw) Ry(pitch) Rx(roll) [m]."""
    cr, sr = math.cos(pose[3]), math.sin(pose[3])
    cp, sp = math.cos(pose[4]), math.sin(pose[4])
    cy, sy = math.cos(pose[5]), math.sin(pose[5])
    r00, r01, r02 = cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr
    r10, r11, r12 = sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr
    r20, r21, r22 = -sp, cp * sr, cp * cr
    oz = neutral_height + pose[2]
    for i in range(6):
        ax, ay, az = platform_anchors[i, 0], platform_anchors[i, 1], platform_anchors[i, 2]
        vx = pose[0] + r00 * ax + r01 * ay + r02 * az - base_anchors[i, 0]
        vy = pose[1] + r10 * ax + r11 * ay + r12 * az - base_anchors[i, 1]
        vz = oz + r20 * ax + r21 * ay + r22 * az - base_anchors[i, 2]
        out[i] = math.sqrt(vx * vx + vy * vy + vz * vz) - neutral_length[i]


@njit(cache=True)
def cushion(e, soft, cushion_length):
    """In place: identity inside the cushions, tanh-compressed toward ``soft`` in them."""
    knee = soft - cushion_length
    for i in range(e.shape[0]):
        mag = abs(e[i])
        if mag > knee:
            e[i] = math.copysign(knee + cushion_length * math.tanh((mag - knee) / cushion_length), e[i])


@njit(cache=True)
def limit_legs(target, extension, rate, dt, acceleration_limit, velocity_limit, low, high):
    """In place on ``extension``/``rate``: follow ``target`` within the leg limits."""
    for i in range(target.shape[0]):
        v_req = (target[i] - extension[i]) / dt
        a = min(max((v_req - rate[i]) / dt, -acceleration_limit), acceleration_limit)
        r = min(max(rate[i] + a * dt, -velocity_limit), velocity_limit)
        rate[i] = r
        extension[i] = min(max(extension[i] + r * dt, low), high)
