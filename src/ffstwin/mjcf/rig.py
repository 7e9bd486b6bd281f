"""Part A test rig: a double-rod cylinder pushing its 9 kg load against damper and spring.

The cylinder lies along the world x axis (gravity plays no part, as in thesis Eq 11):
a fixed barrel, and a moving body (piston + rod + load, mass M_p) on a slide joint
``piston`` whose position is the piston displacement X_p from mid-stroke. The load's
viscous damping B_L and spring K_L are the joint's damping and stiffness (MuJoCo
integrates the damping implicitly); the stroke end stops are the joint's limits.

The actuator ``cylinder`` on the joint is left as a plain motor here: ffstwin.sim turns
it into the EHV actuator (``make_ehv_actuator``), or :func:`build_rig_spec` with
``actuator="position"`` makes it MuJoCo's built-in position servo for benchmarks.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco

from ffstwin.mjcf.defaults import add_floor_material, add_visual_default
from ffstwin.validation import check_choice, check_range

__all__ = ["RigParams", "build_rig_spec", "ACTUATOR", "JOINT"]

ACTUATOR = "cylinder"
JOINT = "piston"
ACTUATOR_KINDS = ("motor", "position")


@dataclass(frozen=True)
class RigParams:
    """Load and geometry of the Part A rig (thesis section 5 table, Appendix B).

    Attributes:
        moving_mass: M_p, piston + rod + load [kg] (thesis: 9 kg).
        viscous_damping: B_L [N s/m] (App B: fv = 2000 N s/m).
        load_stiffness: K_L [N/m] (App B: KL = 2000 N/m; the section 5 table prints 2 N/m).
        half_stroke: end-stop travel from mid-stroke [m] (see CylinderParams.half_stroke).
        timestep: physics step [s]; 0.1 ms keeps the piston within 0.3 % and the chamber
            pressures within 0.1 % of P_S of a Radau solution (tests/test_part_a_reference).
        end_stop_timeconst: solref time constant of the stroke end stops [s].
        end_stop_dampratio: solref damping ratio of the end stops [-].
        bore_radius: drawn barrel radius [m] (visual only; A_p = 645 mm^2 is ~14 mm radius).
    """

    moving_mass: float = 9.0  # kg (thesis: 9 kg)
    viscous_damping: float = 2000.0  # N s/m (App B: fv = 2000)
    load_stiffness: float = 2000.0  # N/m (App B: KL = 2000)
    half_stroke: float = 0.040  # m
    timestep: float = 1e-4  # s
    end_stop_timeconst: float = 0.002  # s
    end_stop_dampratio: float = 1.0  # -
    bore_radius: float = 0.0143  # m, sqrt(645e-6/pi)

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "moving_mass", self.moving_mass, "kg", 0.0, 1e6, low_open=True)
        check_range(o, "viscous_damping", self.viscous_damping, "N s/m", 0.0, 1e9)
        check_range(o, "load_stiffness", self.load_stiffness, "N/m", 0.0, 1e12)
        check_range(o, "half_stroke", self.half_stroke, "m", 0.0, 10.0, low_open=True)
        check_range(o, "timestep", self.timestep, "s", 0.0, 0.01, low_open=True)
        check_range(o, "end_stop_timeconst", self.end_stop_timeconst, "s", 2.0 * self.timestep, 1.0)
        check_range(o, "end_stop_dampratio", self.end_stop_dampratio, "-", 0.0, 10.0, low_open=True)
        check_range(o, "bore_radius", self.bore_radius, "m", 0.0, 1.0, low_open=True)


def build_rig_spec(
    params: RigParams | None = None, actuator: str = "motor", position_gain: float = 1e5
) -> mujoco.MjSpec:
    """Build the rig as an ``MjSpec`` with scene (floor, light, camera ``side``).

    Args:
        params: rig parameters (defaults: thesis Part A).
        actuator: "motor" (to be made an EHV by ffstwin.sim) or "position" (MuJoCo's
            built-in position servo, gain ``position_gain`` [N/m], for benchmarks).
        position_gain: kp of the built-in servo [N/m].
    """
    p = params or RigParams()
    check_choice("build_rig_spec", "actuator", actuator, ACTUATOR_KINDS)
    spec = mujoco.MjSpec()
    spec.modelname = "ffstwin_part_a_rig"
    spec.compiler.degree = False
    spec.option.timestep = p.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [0.0, 0.0, -9.81]
    spec.visual.global_.offwidth = 1280
    spec.visual.global_.offheight = 720

    visual = add_visual_default(spec)
    rig = spec.add_default("rig", spec.default)
    rig.joint.damping = [p.viscous_damping, 0.0, 0.0]
    rig.joint.stiffness = [p.load_stiffness, 0.0, 0.0]
    rig.joint.armature = 0.0
    rig.joint.solref_limit = [p.end_stop_timeconst, p.end_stop_dampratio]

    spec.add_material(name="steel", rgba=[0.62, 0.64, 0.68, 1])
    spec.add_material(name="chrome", rgba=[0.85, 0.86, 0.9, 1], specular=0.8)
    spec.add_material(name="load", rgba=[0.85, 0.45, 0.15, 1])
    add_floor_material(spec, 8)

    world = spec.worldbody
    world.add_light(
        name="key",
        pos=[0.2, -0.6, 1.0],
        dir=[-0.2, 0.6, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,
    )
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[1, 1, 0.05],
        pos=[0, 0, -0.1],
        material="floor",
        default=visual,
    )
    world.add_camera(name="side", pos=[0.0, -0.55, 0.12], xyaxes=[1, 0, 0, 0, 0.2, 1])

    barrel_len = 2 * p.half_stroke + 0.04
    r = p.bore_radius
    barrel = world.add_body(name="barrel", pos=[0, 0, 0])
    barrel.add_geom(
        name="barrel",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[1.6 * r, barrel_len / 2, 0],
        quat=[0.7071068, 0, 0.7071068, 0],
        material="steel",
        rgba=[0.6, 0.62, 0.66, 0.45],
        default=visual,
    )
    barrel.add_geom(
        name="mount",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.02, 0.03, 0.045],
        pos=[-barrel_len / 2 - 0.02, 0, -0.045 + 0.0],
        material="steel",
        default=visual,
    )
    barrel.add_site(name="stop_retract", pos=[-p.half_stroke, 0, 0], size=[0.004, 0, 0])
    barrel.add_site(name="stop_extend", pos=[p.half_stroke, 0, 0], size=[0.004, 0, 0])

    piston = barrel.add_body(name="piston", pos=[0, 0, 0])
    piston.add_joint(
        name=JOINT,
        type=mujoco.mjtJoint.mjJNT_SLIDE,
        axis=[1, 0, 0],
        default=rig,
        range=[-p.half_stroke, p.half_stroke],
        limited=mujoco.mjtLimited.mjLIMITED_TRUE,
    )
    # The whole moving mass M_p sits in one inertial; the geoms are drawn only.
    piston.add_geom(
        name="piston_head",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[1.5 * r, 0.008, 0],
        quat=[0.7071068, 0, 0.7071068, 0],
        material="chrome",
        default=visual,
    )
    rod_len = barrel_len / 2 + 0.1
    piston.add_geom(
        name="rod",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.45 * r, rod_len / 2, 0],
        pos=[rod_len / 2, 0, 0],
        quat=[0.7071068, 0, 0.7071068, 0],
        material="chrome",
        default=visual,
    )
    piston.add_geom(
        name="load",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.03, 0.04, 0.04],
        pos=[rod_len + 0.03, 0, 0],
        material="load",
        default=visual,
    )
    piston.mass = p.moving_mass
    piston.ipos = [0, 0, 0]
    piston.inertia = [0.01, 0.01, 0.01]
    piston.explicitinertial = True
    piston.add_site(name="rod_end", pos=[rod_len, 0, 0], size=[0.005, 0, 0])

    act = spec.add_actuator(name=ACTUATOR, target=JOINT, trntype=mujoco.mjtTrn.mjTRN_JOINT)
    if actuator == "position":
        act.set_to_position(kp=position_gain)
    spec.add_sensor(
        name="piston_position",
        type=mujoco.mjtSensor.mjSENS_JOINTPOS,
        objname=JOINT,
        objtype=mujoco.mjtObj.mjOBJ_JOINT,
    )
    spec.add_sensor(
        name="piston_velocity",
        type=mujoco.mjtSensor.mjSENS_JOINTVEL,
        objname=JOINT,
        objtype=mujoco.mjtObj.mjOBJ_JOINT,
    )
    spec.add_key(name="mid_stroke", qpos=[0.0])
    return spec
