"""MJCF of the six-jack motion base, built with ``mujoco.MjSpec`` (thesis Fig 23).

One kinematic tree per leg from the world: a base body on the base joint with two hinges
(the universal joint, ``leg<i>_u1``/``leg<i>_u2``), carrying the cylinder barrel, and a rod
body on the slide joint ``jack<i>`` (0 at mid-stroke, range +/- stroke/2: the jack end
stops / cushions). The platform with the cab and payload is a free body; each rod's top
site is tied to its platform joint site by a ``connect`` equality (the spherical joint).
Loop closure uses solref (0.001, 1): stiff enough to hold the joint gap well under 0.5 mm
with a 10 t payload at a 0.5 ms step, and >= 2 timesteps as MuJoCo's stability needs.

Named things: actuators ``jack<i>`` (plain motors here; ffstwin.sim makes them EHVs), each
followed by ``jack<i>_load`` (no force: the servo's load-pressure reference input [Pa]), sites
``leg<i>_top``, ``platform_joint<i>``, ``pilot_reference_point``, sensors ``jack<i>_position``,
``jack<i>_velocity``, ``prp_accelerometer``, ``prp_gyro``, camera ``replay``, keyframes
``neutral`` (mid-stroke) and ``settled`` (all jacks on their bottom cushions).
"""

from __future__ import annotations

import math

import mujoco
import numpy as np

from ffstwin.mjcf.defaults import add_floor_material, add_visual_default
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import forward_kinematics, leg_vectors, rotation
from ffstwin.validation import check_choice, check_range

__all__ = ["build_stewart_spec", "leg_frames", "hinge_angles", "pose_qpos", "JACKS", "TIMESTEP"]

JACKS = tuple(f"jack{i}" for i in range(6))
TIMESTEP = 5e-4  # s
LOOP_SOLREF = (0.001, 1.0)


_CAMERA_POS = (10.5, -10.5, 5.0)


def _look_at(pos, target) -> list[float]:
    """MJCF ``xyaxes`` of a camera at ``pos`` looking at ``target`` with z up."""
    back = np.asarray(pos, float) - np.asarray(target, float)
    back /= np.linalg.norm(back)
    x = np.cross([0.0, 0.0, 1.0], back)
    x /= np.linalg.norm(x)
    return [*x, *np.cross(back, x)]


def leg_frames(geometry: StewartGeometry) -> np.ndarray:
    """Rotation (columns x, y, z in the base frame) of each leg's base body; z along the
    neutral leg."""
    frames = np.empty((6, 3, 3))
    for i, v in enumerate(geometry.neutral_leg_vectors):
        z = v / np.linalg.norm(v)
        x = np.cross(z, [0.0, 0.0, 1.0])
        x /= np.linalg.norm(x)
        frames[i] = np.column_stack([x, np.cross(z, x), z])
    return frames


def hinge_angles(geometry: StewartGeometry, pose) -> np.ndarray:
    """(u1, u2) of each universal joint for the platform at ``pose``, shape (6, 2) [rad].

    The leg direction in the leg frame is
    Rx(u1) Ry(u2) e_z = (sin u2, -sin u1 cos u2, cos u1 cos u2).
    """
    v = leg_vectors(geometry, pose)
    out = np.empty((6, 2))
    for i, (f, vi) in enumerate(zip(leg_frames(geometry), v, strict=True)):
        u = f.T @ (vi / np.linalg.norm(vi))
        out[i] = (math.atan2(-u[1], u[2]), math.asin(max(-1.0, min(1.0, u[0]))))
    return out


def _quat_from_matrix(r: np.ndarray) -> np.ndarray:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r).ravel())
    return q


def pose_qpos(geometry: StewartGeometry, pose) -> np.ndarray:
    """The full qpos (legs u1, u2, jack, then the platform free joint) for a platform pose."""
    p = np.asarray(pose, float)
    lengths = np.linalg.norm(leg_vectors(geometry, p), axis=1)
    hinges = hinge_angles(geometry, p)
    legs = np.column_stack([hinges, lengths - geometry.neutral_leg_length]).ravel()
    origin = [p[0], p[1], geometry.neutral_height + p[2]]
    return np.concatenate([legs, origin, _quat_from_matrix(rotation(p[3], p[4], p[5]))])


def build_stewart_spec(
    geometry: StewartGeometry | None = None,
    actuator: str = "motor",
    position_gain: float = 2e7,
    position_damping: float = 2e5,
    timestep: float = TIMESTEP,
) -> mujoco.MjSpec:
    """The motion base with floor, lights and the ``replay`` camera.

    Args:
        geometry: the base (default: Level-D-class, 10 t payload).
        actuator: "motor" (to be made EHVs by ffstwin.sim) or "position" (built-in servos of
            gain ``position_gain`` [N/m] and damping ``position_damping`` [N s/m], zeta ~0.5 for
            the ~2 t each jack carries, for benchmarks).
        timestep: physics step [s].
    """
    g = geometry or StewartGeometry()
    check_choice("build_stewart_spec", "actuator", actuator, ("motor", "position"))
    check_range("build_stewart_spec", "timestep", timestep, "s", 0.0, LOOP_SOLREF[0] / 2)
    spec = mujoco.MjSpec()
    spec.modelname = "ffstwin_motion_base"
    spec.compiler.degree = False  # every angle in this builder is in radians
    spec.option.timestep = timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    # CG: the 18 loop-closure rows converge as tightly as with Newton (same poses to 1e-9 m
    # over a heave run) at ~15 % less cost per step
    spec.option.solver = mujoco.mjtSolver.mjSOL_CG
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720

    visual = add_visual_default(spec)
    jack = spec.add_default("jack", spec.default)
    jack.joint.damping = [2000.0, 0.0, 0.0]  # seal friction, N s/m
    jack.joint.solref_limit = [0.004, 1.0]  # end-of-stroke cushions
    ujoint = spec.add_default("ujoint", spec.default)
    ujoint.joint.damping = [50.0, 0.0, 0.0]
    ujoint.joint.armature = 1.0

    spec.add_material(name="steel", rgba=[0.55, 0.57, 0.6, 1])
    spec.add_material(name="chrome", rgba=[0.85, 0.86, 0.9, 1], specular=0.8)
    spec.add_material(name="cab", rgba=[0.92, 0.92, 0.88, 1])
    spec.add_material(name="platform", rgba=[0.25, 0.35, 0.55, 1])
    add_floor_material(spec, 6)

    w = spec.worldbody
    w.add_light(
        name="key",
        pos=[4, -6, 10],
        dir=[-0.4, 0.6, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,
    )
    w.add_light(
        name="fill",
        pos=[-6, 4, 8],
        dir=[0.6, -0.4, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,
        diffuse=[0.4, 0.4, 0.4],
    )
    w.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[8, 8, 0.1],
        pos=[0, 0, -0.3],
        material="floor",
        default=visual,
    )
    w.add_geom(
        name="base_plate",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[g.base_radius + 0.3, 0.15, 0],
        pos=[0, 0, -0.15],
        material="steel",
        default=visual,
    )
    w.add_camera(name="replay", pos=_CAMERA_POS, xyaxes=_look_at(_CAMERA_POS, [0.0, 0.0, 1.9]))

    frames = leg_frames(g)
    l0 = g.neutral_leg_length
    barrel_len = l0[0] - g.jack_stroke / 2 - 0.1
    bore_r = g.bore_diameter / 2
    for i, (b, f) in enumerate(zip(g.base_anchors, frames, strict=True)):
        base = w.add_body(name=f"leg{i}_base", pos=b, quat=_quat_from_matrix(f))
        base.add_joint(
            name=f"leg{i}_u1",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[1, 0, 0],
            default=ujoint,
            range=[-g.max_base_joint_angle, g.max_base_joint_angle],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        base.add_joint(
            name=f"leg{i}_u2",
            type=mujoco.mjtJoint.mjJNT_HINGE,
            axis=[0, 1, 0],
            default=ujoint,
            range=[-g.max_base_joint_angle, g.max_base_joint_angle],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        base.mass = g.cylinder_mass
        base.ipos = [0, 0, barrel_len / 2]
        base.inertia = [g.cylinder_mass * barrel_len**2 / 12] * 2 + [g.cylinder_mass * 0.01]
        base.explicitinertial = True
        base.add_geom(
            name=f"leg{i}_barrel",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[2.2 * bore_r, barrel_len / 2, 0],
            pos=[0, 0, barrel_len / 2],
            material="steel",
            default=visual,
        )
        rod = base.add_body(name=f"leg{i}_rod")
        rod.add_joint(
            name=JACKS[i],
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[0, 0, 1],
            default=jack,
            range=[-g.jack_stroke / 2, g.jack_stroke / 2],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
        rod_len = g.jack_stroke + 0.1
        rod.mass = g.rod_mass
        rod.ipos = [0, 0, l0[i] - rod_len / 2]
        rod.inertia = [g.rod_mass * rod_len**2 / 12] * 2 + [g.rod_mass * 0.001]
        rod.explicitinertial = True
        rod.add_geom(
            name=f"leg{i}_rod",
            type=mujoco.mjtGeom.mjGEOM_CYLINDER,
            size=[g.rod_diameter / 2, rod_len / 2, 0],
            pos=[0, 0, l0[i] - rod_len / 2],
            material="chrome",
            default=visual,
        )
        rod.add_site(name=f"leg{i}_top", pos=[0, 0, l0[i]], size=[0.03, 0, 0])
        base.add_site(name=f"leg{i}_bottom", pos=[0, 0, 0], size=[0.03, 0, 0])

    platform = w.add_body(name="platform", pos=[0, 0, g.neutral_height])
    platform.add_freejoint(name="platform")
    total = g.moving_mass
    cg = np.array(g.payload_cg) * g.payload_mass / total  # platform structure CG at its origin
    # parallel-axis: payload about the combined CG, plus a plate for the platform structure
    d_pay = np.array(g.payload_cg) - cg
    plate_i = g.platform_mass * g.platform_radius**2 * np.array([0.25, 0.25, 0.5])
    inertia = (
        np.array(g.payload_inertia)
        + g.payload_mass * (d_pay @ d_pay - d_pay**2)
        + plate_i
        + g.platform_mass * (cg @ cg - cg**2)
    )
    platform.mass = total
    platform.ipos = cg
    platform.inertia = inertia
    platform.explicitinertial = True
    platform.add_geom(
        name="platform_frame",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[g.platform_radius + 0.15, 0.08, 0],
        pos=[0, 0, 0.0],
        material="platform",
        default=visual,
    )
    cx, cy, cz = g.cab_size
    platform.add_geom(
        name="cab",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[cx / 2, cy / 2, cz / 2],
        pos=[0.1, 0, 0.08 + cz / 2],
        material="cab",
        default=visual,
    )
    platform.add_geom(
        name="cab_nose",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.35, cy / 2 - 0.2, cz / 3],
        pos=[0.1 + cx / 2 + 0.35, 0, 0.08 + cz / 2],
        material="cab",
        default=visual,
    )
    platform.add_site(name="pilot_reference_point", pos=g.pilot_reference_point, size=[0.05, 0, 0])
    for i, a in enumerate(g.platform_anchors):
        platform.add_site(name=f"platform_joint{i}", pos=a, size=[0.03, 0, 0])
        spec.add_equality(
            name=f"loop{i}",
            type=mujoco.mjtEq.mjEQ_CONNECT,
            objtype=mujoco.mjtObj.mjOBJ_SITE,
            name1=f"leg{i}_top",
            name2=f"platform_joint{i}",
            solref=list(LOOP_SOLREF),
        )

    for name in JACKS:
        act = spec.add_actuator(name=name, target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        if actuator == "position":
            act.set_to_position(kp=position_gain, kv=position_damping)
        # the servo card's second input, right after its jack: the load-pressure reference the
        # motion computer sends [Pa]; it applies no force (gain and bias 0)
        ref = spec.add_actuator(name=f"{name}_load", target=name, trntype=mujoco.mjtTrn.mjTRN_JOINT)
        ref.gainprm[0] = 0.0
        ref.biasprm[:] = 0.0
        spec.add_sensor(
            name=f"{name}_position",
            type=mujoco.mjtSensor.mjSENS_JOINTPOS,
            objname=name,
            objtype=mujoco.mjtObj.mjOBJ_JOINT,
        )
        spec.add_sensor(
            name=f"{name}_velocity",
            type=mujoco.mjtSensor.mjSENS_JOINTVEL,
            objname=name,
            objtype=mujoco.mjtObj.mjOBJ_JOINT,
        )
    spec.add_sensor(
        name="prp_accelerometer",
        type=mujoco.mjtSensor.mjSENS_ACCELEROMETER,
        objname="pilot_reference_point",
        objtype=mujoco.mjtObj.mjOBJ_SITE,
    )
    spec.add_sensor(
        name="prp_gyro",
        type=mujoco.mjtSensor.mjSENS_GYRO,
        objname="pilot_reference_point",
        objtype=mujoco.mjtObj.mjOBJ_SITE,
    )

    spec.add_key(name="neutral", qpos=pose_qpos(g, np.zeros(6)))
    settled = forward_kinematics(g, g.neutral_leg_length - g.jack_stroke / 2)
    spec.add_key(name="settled", qpos=pose_qpos(g, settled))
    return spec
