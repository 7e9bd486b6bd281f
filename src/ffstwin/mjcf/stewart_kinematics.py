"""Inverse and forward kinematics, leg Jacobian and workspace check of the motion base.

Two pose conventions, one conversion:

* **cab pose** - the motion system's interface (cues, motion commands, recorded and plotted
  poses, CSV columns, the CLI): the aerospace convention of the cab at neutral, x forward,
  y right, z down; +roll right side down, +pitch nose up, +yaw nose right (Z-Y-X Euler
  angles), as cueing algorithms and flight models use it;
* **world pose** - this module's kinematics and the MJCF (MuJoCo's world: x forward, y left,
  z up): position p = (x, y, neutral_height + z), rotation R = Rz(yaw) Ry(pitch) Rx(roll).

The two frames differ by a half turn about x, S = diag(1, -1, -1), and
S Rz(psi) Ry(theta) Rx(phi) S = Rz(-psi) Ry(-theta) Rx(phi): a pose converts by flipping y,
z, pitch and yaw (:func:`world_pose`, :func:`cab_pose`), exactly at any attitude.
Leg length L_i = |p + R a_i - b_i| (joint centre to joint centre).
"""

from __future__ import annotations

import math

import numpy as np

from ffstwin.errors import FfstwinError
from ffstwin.mjcf.stewart_geometry import StewartGeometry

__all__ = [
    "WorkspaceError",
    "rotation",
    "leg_vectors",
    "leg_lengths",
    "leg_jacobian",
    "forward_kinematics",
    "joint_angles",
    "check_workspace",
    "euler_from_rotation",
    "DOF_NAMES",
    "CAB_SIGNS",
    "world_pose",
    "cab_pose",
]

DOF_NAMES = ("surge", "sway", "heave", "roll", "pitch", "yaw")
CAB_SIGNS = np.array([1.0, -1.0, -1.0, 1.0, -1.0, -1.0])  # cab pose = CAB_SIGNS * world pose


def world_pose(pose) -> np.ndarray:
    """World pose(s) of cab pose(s) ``pose`` (..., 6) (see the module doc)."""
    return np.asarray(pose, dtype=float) * CAB_SIGNS


def cab_pose(pose) -> np.ndarray:
    """Cab pose(s) of world pose(s) ``pose`` (..., 6): the same flip, its own inverse."""
    return np.asarray(pose, dtype=float) * CAB_SIGNS


class WorkspaceError(FfstwinError):
    """A pose or set of leg lengths outside what the motion base can reach."""


def rotation(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """R = Rz(yaw) Ry(pitch) Rx(roll), shape (3, 3)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def euler_from_rotation(r: np.ndarray) -> tuple[float, float, float]:
    """(roll, pitch, yaw) of R = Rz Ry Rx; pitch in (-pi/2, pi/2)."""
    pitch = -math.asin(max(-1.0, min(1.0, r[2, 0])))
    return math.atan2(r[2, 1], r[2, 2]), pitch, math.atan2(r[1, 0], r[0, 0])


def _pose_array(pose) -> np.ndarray:
    p = np.asarray(pose, dtype=float)
    if p.shape != (6,):
        raise WorkspaceError(
            f"pose must have 6 components (x, y, z, roll, pitch, yaw), got shape {p.shape}"
        )
    if not np.all(np.isfinite(p)):
        bad = [DOF_NAMES[i] for i in np.flatnonzero(~np.isfinite(p))]
        raise WorkspaceError(f"pose has non-finite {', '.join(bad)}: {p.tolist()}")
    return p


def leg_vectors(geometry: StewartGeometry, pose) -> np.ndarray:
    """b_i -> platform joint i in the base frame, shape (6, 3) [m]."""
    p = _pose_array(pose)
    r = rotation(p[3], p[4], p[5])
    origin = np.array([p[0], p[1], geometry.neutral_height + p[2]])
    return origin + geometry.platform_anchors @ r.T - geometry.base_anchors


def leg_lengths(geometry: StewartGeometry, pose) -> np.ndarray:
    """|p + R a_i - b_i|, shape (6,) [m]."""
    return np.linalg.norm(leg_vectors(geometry, pose), axis=1)


def _jacobian(geometry, r, origin):
    arm = geometry.platform_anchors @ r.T
    v = origin + arm - geometry.base_anchors
    length = np.linalg.norm(v, axis=1)
    u = v / length[:, None]
    return np.hstack([u, np.cross(arm, u)]), length


def leg_jacobian(geometry: StewartGeometry, pose) -> np.ndarray:
    """dL/d[v, omega] at ``pose``, shape (6, 6): rows u_i^T, ((R a_i) x u_i)^T.

    v is the platform-origin velocity and omega the angular velocity, both in the base frame.
    """
    p = _pose_array(pose)
    r = rotation(p[3], p[4], p[5])
    return _jacobian(geometry, r, np.array([p[0], p[1], geometry.neutral_height + p[2]]))[0]


def forward_kinematics(
    geometry: StewartGeometry, lengths, guess=None, tol: float = 1e-12, max_iter: int = 50
) -> np.ndarray:
    """Pose whose leg lengths are ``lengths``, by Newton on (p, R) with R <- exp([dtheta]) R.

    Raises:
        WorkspaceError: if Newton does not converge (lengths outside the workspace) or
            converges to a singular configuration.
    """
    target = np.asarray(lengths, dtype=float)
    if target.shape != (6,) or not np.all(np.isfinite(target)) or np.any(target <= 0):
        raise WorkspaceError(
            f"forward_kinematics needs 6 positive finite leg lengths, got {target.tolist()}"
        )
    g = np.zeros(6) if guess is None else _pose_array(guess)
    r = rotation(g[3], g[4], g[5])
    origin = np.array([g[0], g[1], geometry.neutral_height + g[2]])
    for _ in range(max_iter):
        jac, length = _jacobian(geometry, r, origin)
        res = length - target
        if np.max(np.abs(res)) < tol:
            roll, pitch, yaw = euler_from_rotation(r)
            return np.array(
                [origin[0], origin[1], origin[2] - geometry.neutral_height, roll, pitch, yaw]
            )
        if np.linalg.cond(jac) > 1e10:
            break
        step = np.linalg.solve(jac, -res)
        origin = origin + step[:3]
        theta = step[3:]
        angle = np.linalg.norm(theta)
        if angle > 0:
            k = theta / angle
            kx = np.array([[0, -k[2], k[1]], [k[2], 0, -k[0]], [-k[1], k[0], 0]])
            r = (np.eye(3) + math.sin(angle) * kx + (1 - math.cos(angle)) * kx @ kx) @ r
        if np.linalg.norm(step) > 10 * geometry.neutral_height:
            break
    raise WorkspaceError(
        f"forward_kinematics did not converge for leg lengths {np.round(target, 6).tolist()} m "
        f"(outside the workspace or singular)"
    )


def joint_angles(geometry: StewartGeometry, pose) -> tuple[np.ndarray, np.ndarray]:
    """Deflection of each base and platform joint from its neutral direction [rad], shapes (6,)."""
    p = _pose_array(pose)
    v = leg_vectors(geometry, p)
    u = v / np.linalg.norm(v, axis=1)[:, None]
    n = geometry.neutral_leg_vectors
    n = n / np.linalg.norm(n, axis=1)[:, None]
    base = np.arccos(np.clip(np.sum(u * n, axis=1), -1, 1))
    r = rotation(p[3], p[4], p[5])
    u_plat = u @ r  # leg direction in the platform frame
    plat = np.arccos(np.clip(np.sum(u_plat * n, axis=1), -1, 1))
    return base, plat


def check_workspace(geometry: StewartGeometry, pose, margin: float = 0.0) -> np.ndarray:
    """Leg lengths of ``pose`` after checking stroke (minus ``margin`` [m] at each end) and joints.

    Raises:
        WorkspaceError: naming the pose, the first violating leg (1-based) and the limit.
    """
    p = _pose_array(pose)
    lengths = leg_lengths(geometry, p)
    mid = geometry.neutral_leg_length
    half = geometry.jack_stroke / 2 - margin
    txt = ", ".join(f"{n}={v:.4g}" for n, v in zip(DOF_NAMES, p, strict=True))
    for i, (length, m) in enumerate(zip(lengths, mid, strict=True)):
        if length > m + half:
            raise WorkspaceError(
                f"pose ({txt}) unreachable: leg {i + 1} length {length:.4f} m exceeds the "
                f"extended limit {m + half:.4f} m"
            )
        if length < m - half:
            raise WorkspaceError(
                f"pose ({txt}) unreachable: leg {i + 1} length {length:.4f} m is below the "
                f"retracted limit {m - half:.4f} m"
            )
    base, plat = joint_angles(geometry, p)
    for i in range(6):
        if base[i] > geometry.max_base_joint_angle:
            raise WorkspaceError(
                f"pose ({txt}) unreachable: leg {i + 1} base joint at "
                f"{math.degrees(base[i]):.1f} deg "
                f"exceeds {math.degrees(geometry.max_base_joint_angle):.1f} deg"
            )
        if plat[i] > geometry.max_platform_joint_angle:
            raise WorkspaceError(
                f"pose ({txt}) unreachable: leg {i + 1} platform joint at "
                f"{math.degrees(plat[i]):.1f} deg exceeds "
                f"{math.degrees(geometry.max_platform_joint_angle):.1f} deg"
            )
    return lengths
