"""MJCF of the elevator control-loading channel (thesis 10.4-10.9, Figs 36-37, 45), MjSpec.

* ``column``: hinge at the column pivot (y axis), inertia J about it; pilot grip site at
  R_p above the pivot, link attachment at R_b below it.
* ``piston``: slide joint of the control-loading actuator piston (0 at mid-stroke); actuator
  ``cylinder`` on it (made an EHV by ffstwin.sim); the piston mass is the rod's.
* the **linkage** from piston to column base through the bell crank (ratio alpha) is the fixed
  tendon ``linkage``, length x_p - alpha R_b theta (= x_p - alpha x_b, Eq 32):
  - compliant: the passive affine actuator ``linkage_spring`` on the tendon makes the force
    -k L - c dL/dt (Eq 32); it **is** the load cell, read by the ``loadcell`` actuatorfrc
    sensor (positive = tension pulling the piston toward the column);
  - rigid (Eq 31): x_p = alpha R_b theta exactly, so the piston has no joint of its own: the
    ``cylinder`` actuator acts on the column hinge with gear alpha R_b (its length is x_p) and
    the piston mass is added to the column as m_p (alpha R_b)^2. (A joint-equality constraint
    would be only as stiff as the light piston makes it - about twice k here.) The load
    cell is then A p - m_p x_p'' (:func:`linkage_force`); ``loadcell`` is absent.
* ``pilot``: a motor on the column hinge with gear R_p: ctrl = pilot force at the grip [N].
* forward/aft **end stops**: real contacts between the column's stop pads and two fixed
  blocks, with tunable solref/solimp (``default class="end_stop"``, collision group 3);
* drawn (``visual`` class, group 2; no mass, no contact): the stop pad and blocks, the bell
  crank's bracket, the load cell at the rod end and the link (``linkage_drawn``, a spatial
  tendon column base -> bell crank -> load cell with no stiffness: only drawn), so replays show
  the mechanism.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import mujoco

from ffstwin.errors import ParameterError
from ffstwin.mjcf.defaults import add_visual_default
from ffstwin.validation import check_choice, check_range

__all__ = ["ColumnGeometry", "build_column_spec", "LinkageForce", "LINKAGES"]

LINKAGES = ("compliant", "rigid")


@dataclass(frozen=True)
class ColumnGeometry:
    """Column, linkage and stops (SI; Appendix B values in the comments).

    Attributes:
        column_inertia: J about the pivot [kg m^2] (J = 422.56 N cm s^2).
        base_lever: R_b [m] (25.4 cm). pilot_lever: R_p [m] (79.6925 cm).
        gear_ratio: bell-crank alpha [-] (0.59).
        linkage_stiffness: k [N/m] (10695 N/cm). linkage_damping: c [N s/m] (28.372 N s/cm).
        piston_mass: moving mass of piston and rod [kg] (not in the thesis).
        loadcell_mass: effective mass between the load cell and the column base [kg]
            (App B: m_loadcell = 0.1 kg, Eq 35): the cell reads the link force less its inertia.
        column_mass: the column's mass [kg] (not in the thesis; only its inertia J matters while
            its centre of mass is on the pivot).
        mass_offset: its centre of mass from the pivot (forward, up) [m] in the column's frame:
            (0, 0), the thesis' balanced column; a forward offset makes the cab's heave (and
            gravity) load the load cell by m d (g + a_z) / (alpha R_b), the up offset its surge
            and pitch tilt. J stays the inertia about the pivot.
        stop_angle: column travel from neutral to each end stop [rad] (not in the thesis: 15 deg).
        stop_timeconst, stop_dampratio: solref of the stop contacts [s, -].
        stop_solimp: solimp (dmin, dmax, width [m]) of the stop contacts.
        timestep: physics step [s].
    """

    column_inertia: float = 4.2256
    base_lever: float = 0.254
    pilot_lever: float = 0.796925
    gear_ratio: float = 0.59
    linkage_stiffness: float = 1.0695e6
    linkage_damping: float = 2837.2
    piston_mass: float = 2.0
    loadcell_mass: float = 0.1
    column_mass: float = 1.0
    mass_offset: tuple[float, float] = (0.0, 0.0)
    stop_angle: float = math.radians(15.0)
    stop_timeconst: float = 0.005
    stop_dampratio: float = 1.0
    stop_solimp: tuple[float, float, float] = (0.9, 0.95, 0.002)
    timestep: float = 5e-4

    def __post_init__(self) -> None:
        o = type(self).__name__
        for name, unit in (
            ("column_inertia", "kg m^2"),
            ("base_lever", "m"),
            ("pilot_lever", "m"),
            ("gear_ratio", "-"),
            ("linkage_stiffness", "N/m"),
            ("linkage_damping", "N s/m"),
            ("piston_mass", "kg"),
        ):
            check_range(o, name, getattr(self, name), unit, 0.0, None, low_open=True)
        check_range(o, "loadcell_mass", self.loadcell_mass, "kg", 0.0, 100.0)
        check_range(o, "column_mass", self.column_mass, "kg", 0.0, 1000.0, low_open=True)
        for k, v in enumerate(self.mass_offset):
            check_range(o, f"mass_offset[{k}]", v, "m", -1.0, 1.0)
        dx, dz = self.mass_offset
        if self.column_mass * (dx * dx + dz * dz) >= self.column_inertia:
            raise ParameterError(
                f"{o}.mass_offset {self.mass_offset}: m d^2 = "
                f"{self.column_mass * (dx * dx + dz * dz):g} kg m^2 must stay below the column's "
                f"inertia about the pivot {self.column_inertia:g} kg m^2"
            )
        check_range(o, "stop_angle", self.stop_angle, "rad", 0.0, math.pi / 3, low_open=True)
        check_range(o, "timestep", self.timestep, "s", 0.0, 0.002, low_open=True)
        check_range(o, "stop_timeconst", self.stop_timeconst, "s", 2 * self.timestep, 1.0)
        check_range(o, "stop_dampratio", self.stop_dampratio, "-", 0.0, 10.0, low_open=True)
        d0, d1, w = self.stop_solimp
        check_range(o, "stop_solimp[0]", d0, "-", 0.0, 1.0, low_open=True, high_open=True)
        check_range(o, "stop_solimp[1]", d1, "-", d0, 1.0, high_open=True)
        check_range(o, "stop_solimp[2]", w, "m", 0.0, 1.0, low_open=True)

    @property
    def linkage_frequency(self) -> float:
        """sqrt(k alpha^2 R_b^2 / J) [rad/s]: the column on the compliant link."""
        return math.sqrt(
            self.linkage_stiffness * self.gear_ratio**2 * self.base_lever**2 / self.column_inertia
        )


def build_column_spec(
    geometry: ColumnGeometry | None = None, linkage: str = "compliant"
) -> mujoco.MjSpec:
    """The control-loading channel as an MjSpec (see module doc)."""
    g = geometry or ColumnGeometry()
    check_choice("build_column_spec", "linkage", linkage, LINKAGES)
    spec = mujoco.MjSpec()
    spec.modelname = f"ffstwin_elevator_column_{linkage}"
    spec.compiler.degree = False
    spec.option.timestep = g.timestep
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.gravity = [
        0.0,
        0.0,
        0.0,
    ]  # the thesis' column is balanced (Eq 29 has no weight term)

    visual = add_visual_default(spec)
    stop = spec.add_default("end_stop", spec.default)
    stop.geom.contype = 1
    stop.geom.conaffinity = 1
    stop.geom.condim = 1
    stop.geom.solref = [g.stop_timeconst, g.stop_dampratio]
    stop.geom.solimp = [*g.stop_solimp, 0.5, 2.0]
    stop.geom.group = 3

    spec.add_material(name="column", rgba=[0.2, 0.22, 0.25, 1])
    spec.add_material(name="grip", rgba=[0.1, 0.1, 0.1, 1])
    spec.add_material(name="steel", rgba=[0.6, 0.62, 0.66, 1])
    spec.add_material(name="spring", rgba=[0.9, 0.6, 0.1, 1])
    w = spec.worldbody
    w.add_light(
        name="key",
        pos=[0.5, -1.5, 1.5],
        dir=[-0.3, 1, -1],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=False,
    )
    w.add_camera(name="side", pos=[0.25, -2.2, 0.25], xyaxes=[1, 0, 0, 0, 0, 1])
    w.add_geom(
        name="floor_plate",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[0.6, 0.2, 0.01],
        pos=[0.1, 0, -0.4],
        material="steel",
        default=visual,
    )

    rb, rp = g.base_lever, g.pilot_lever
    col = w.add_body(name="column")
    col.add_joint(
        name="column", type=mujoco.mjtJoint.mjJNT_HINGE, axis=[0, 1, 0], damping=[0.0, 0.0, 0.0]
    )
    dx, dz = g.mass_offset
    col.mass = g.column_mass
    col.ipos = [dx, 0, dz]
    j_col = g.column_inertia + (
        g.piston_mass * (g.gear_ratio * rb) ** 2 if linkage == "rigid" else 0.0
    )
    j_com = j_col - g.column_mass * (dx * dx + dz * dz)  # J about the pivot stays j_col
    col.inertia = [j_col, j_com, j_col]
    col.explicitinertial = True
    col.add_geom(
        name="column_tube",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, 0, -rb, 0, 0, rp],
        size=[0.02, 0, 0],
        material="column",
        default=visual,
    )
    col.add_geom(
        name="grip",
        type=mujoco.mjtGeom.mjGEOM_CAPSULE,
        fromto=[0, -0.12, rp, 0, 0.12, rp],
        size=[0.025, 0, 0],
        material="grip",
        default=visual,
    )
    col.add_site(name="grip", pos=[0, 0, rp], size=[0.02, 0, 0])
    col.add_site(name="column_base", pos=[0, 0, -rb], size=[0.015, 0, 0])
    pad_r = 0.5 * rp
    col.add_geom(
        name="stop_pad",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[0.02, 0, 0],
        pos=[0, 0, pad_r],
        default=stop,
        rgba=[0.8, 0.2, 0.2, 1],
    )
    # fixed stop blocks at +/- stop_angle along the pad's arc (the pad's surface meets them
    # there), each as its contact geom (hidden collision group 3, menagerie style) and drawn
    for name, sgn in (("forward_stop", 1.0), ("aft_stop", -1.0)):
        a = sgn * (g.stop_angle + 0.02 / pad_r + 0.01 / pad_r)
        for suffix, cls in (("", stop), ("_drawn", visual)):
            w.add_geom(
                name=name + suffix,
                type=mujoco.mjtGeom.mjGEOM_BOX,
                size=[0.01, 0.03, 0.03],
                pos=[pad_r * math.sin(a), 0, pad_r * math.cos(a)],
                euler=[0, a, 0],
                default=cls,
                rgba=[0.7, 0.1, 0.1, 1],
            )
    col.add_geom(
        name="stop_pad_drawn",
        type=mujoco.mjtGeom.mjGEOM_SPHERE,
        size=[0.026, 0, 0],  # a little proud of the 20 mm tube, to be seen
        pos=[0, 0, pad_r],
        default=visual,
        rgba=[0.8, 0.2, 0.2, 1],
    )
    # the bell crank's bracket, on the frame between the column base and the actuator rod (the
    # crank ratio alpha itself acts through the ``linkage`` tendon's coefficients)
    w.add_geom(
        name="bell_crank",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.018, 0.03, 0],
        pos=[0.06, 0, -rb - 0.025],
        quat=[0.7071068, 0.7071068, 0, 0],
        material="steel",
        default=visual,
    )
    w.add_site(name="bell_crank", pos=[0.06, 0, -rb - 0.025], size=[0.008, 0, 0])

    # actuator piston below the column, moving along x; x_b = R_b theta in the same sense
    cyl = w.add_body(name="cylinder_barrel", pos=[0.35, 0, -rb - 0.05])
    cyl.add_geom(
        name="barrel",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.03, 0.12, 0],
        quat=[0.7071068, 0, 0.7071068, 0],
        material="steel",
        rgba=[0.6, 0.62, 0.66, 0.5],
        default=visual,
    )
    piston = cyl.add_body(name="piston")
    if linkage == "compliant":
        piston.add_joint(
            name="piston",
            type=mujoco.mjtJoint.mjJNT_SLIDE,
            axis=[-1, 0, 0],
            range=[-0.05, 0.05],
            limited=mujoco.mjtLimited.mjLIMITED_TRUE,
        )
    piston.mass = g.piston_mass if linkage == "compliant" else 1e-3
    piston.ipos = [0, 0, 0]
    piston.inertia = [0.01, 0.01, 0.01]
    piston.explicitinertial = True
    piston.add_geom(
        name="rod",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.01, 0.12, 0],
        pos=[-0.12, 0, 0],
        quat=[0.7071068, 0, 0.7071068, 0],
        material="steel",
        default=visual,
    )
    piston.add_site(name="rod_end", pos=[-0.24, 0, 0], size=[0.012, 0, 0])
    # the load cell at the rod end, between the rod and the link
    piston.add_geom(
        name="load_cell",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.016, 0.012, 0],
        pos=[-0.252, 0, 0],
        quat=[0.7071068, 0, 0.7071068, 0],
        rgba=[0.15, 0.45, 0.85, 1],
        default=visual,
    )
    piston.add_site(name="load_cell", pos=[-0.264, 0, 0], size=[0.008, 0, 0])
    # the link drawn: column base -> bell crank -> load cell (a spatial tendon with no
    # stiffness, actuator or limit: it is only drawn; the physics is the ``linkage`` tendon)
    drawn = spec.add_tendon(name="linkage_drawn", width=0.006, rgba=[0.9, 0.6, 0.1, 1])
    drawn.wrap_site("column_base")
    drawn.wrap_site("bell_crank")
    drawn.wrap_site("load_cell")

    if linkage == "compliant":
        tendon = spec.add_tendon(name="linkage")
        tendon.wrap_joint("piston", 1.0)
        tendon.wrap_joint("column", -g.gear_ratio * rb)
        link = spec.add_actuator(
            name="linkage_spring", target="linkage", trntype=mujoco.mjtTrn.mjTRN_TENDON
        )
        link.gaintype = mujoco.mjtGain.mjGAIN_FIXED
        link.gainprm[0] = 0.0
        link.biastype = mujoco.mjtBias.mjBIAS_AFFINE
        link.biasprm[:3] = [0.0, -g.linkage_stiffness, -g.linkage_damping]
        link.ctrllimited = mujoco.mjtLimited.mjLIMITED_FALSE
        spec.add_actuator(name="cylinder", target="piston", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    else:
        cyl_act = spec.add_actuator(
            name="cylinder", target="column", trntype=mujoco.mjtTrn.mjTRN_JOINT
        )
        cyl_act.gear[0] = g.gear_ratio * rb
    pilot = spec.add_actuator(name="pilot", target="column", trntype=mujoco.mjtTrn.mjTRN_JOINT)
    pilot.gear[0] = rp

    if linkage == "compliant":
        spec.add_sensor(
            name="loadcell",
            type=mujoco.mjtSensor.mjSENS_ACTUATORFRC,
            objname="linkage_spring",
            objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
        )
    spec.add_sensor(
        name="column_angle",
        type=mujoco.mjtSensor.mjSENS_JOINTPOS,
        objname="column",
        objtype=mujoco.mjtObj.mjOBJ_JOINT,
    )
    spec.add_sensor(
        name="column_rate",
        type=mujoco.mjtSensor.mjSENS_JOINTVEL,
        objname="column",
        objtype=mujoco.mjtObj.mjOBJ_JOINT,
    )
    spec.add_sensor(
        name="piston_position",
        type=mujoco.mjtSensor.mjSENS_ACTUATORPOS,
        objname="cylinder",
        objtype=mujoco.mjtObj.mjOBJ_ACTUATOR,
    )
    # the specific force at the pivot, in the column base's frame: what the cab's motion puts on
    # the column's mass (the loop's motion compensation reads it; 0 on a fixed column)
    w.add_site(name="pivot", pos=[0, 0, 0], size=[0.01, 0, 0], group=4)
    spec.add_sensor(
        name="pivot_accelerometer",
        type=mujoco.mjtSensor.mjSENS_ACCELEROMETER,
        objname="pivot",
        objtype=mujoco.mjtObj.mjOBJ_SITE,
    )
    spec.add_key(name="neutral", qpos=[0.0] * (2 if linkage == "compliant" else 1))
    return spec


class LinkageForce:
    """Reads the load-cell force [N] (tension positive, the compliant ``loadcell`` sign).

    The link force - compliant: the ``loadcell`` sensor (-k L - c L'); rigid: the cylinder force
    less the piston's inertial force, m_p x_p'' - F_cylinder - minus the inertia of the effective
    mass beyond the cell, m_lc alpha x_b'' (Eq 35), from the last step's accelerations.
    """

    def __init__(
        self,
        model: mujoco.MjModel,
        piston_mass: float,
        loadcell_mass: float = 0.0,
        gear_ratio: float = 0.59,
        base_lever: float = 0.254,
        prefix: str = "",
    ):
        """``prefix``: the column's name prefix in a composed model (``"column/"``)."""
        sid = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, prefix + "loadcell")
        self.sensor = int(model.sensor_adr[sid]) if sid >= 0 else -1
        self.actuator = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_ACTUATOR, prefix + "cylinder")
        self.gear = float(model.actuator_gear[self.actuator, 0])
        self.dof = int(
            model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, prefix + "column")]
        )
        self.piston_mass = piston_mass
        self.inertial = loadcell_mass * gear_ratio * base_lever  # m_lc alpha R_b [kg m/rad]

    def __call__(self, data: mujoco.MjData) -> float:
        inertia = self.inertial * data.qacc[self.dof]
        if self.sensor >= 0:
            return float(data.sensordata[self.sensor]) - inertia
        # the piston: m_p x_p'' = F_cylinder + F_link  ->  F_link = m_p x_p'' - F_cylinder
        return (
            float(
                self.piston_mass * self.gear * data.qacc[self.dof]
                - data.actuator_force[self.actuator]
            )
            - inertia
        )
