"""The hydraulic motion base: six EHV jacks sized for the Stewart geometry.

Jack sizing (defaults for :class:`~ffstwin.mjcf.stewart_geometry.StewartGeometry`):

* supply 20.7 MPa (3000 psi), bulk modulus 1.5 GPa (thesis), oil 867 kg/m^3;
* annulus A = pi/4 (0.125^2 - 0.070^2) = 8.42e-3 m^2: the static load is 21.4 kN a jack
  (11.5 t on six legs tilted 28 deg), and a 0.6 g sway needs 70 kN of the worst jack,
  well under A P_S = 174 kN, so the valve keeps a pressure drop to pass flow;
* chamber volume at mid-stroke A (stroke/2 + 0.05 m dead length) + 0.5 L of hose = 5.98 L;
* valve: port width 160 mm x 1 mm travel (Q = 848 L/min at the static load, 1.68 m/s of jack
  speed: the motion control's 85 % of it, 1.43 m/s, covers the 1.27 m/s legs of the rated
  60 deg/s pitch), I_sat = 0.2 A, radial clearance 0.5 um. Per ampere of current and near null
  it is the valve of half the port width, I_sat and clearance (w sqrt(x^2 + c^2) is the same):
  the servo's loop gain and its design are those of that valve, the flow at full opening is
  twice it. Spool omega_n = 2 pi 60 Hz, zeta 0.7: its -90 deg frequency, 60 Hz,
  is 3.1x the highest oil-column mode of the loaded base (heave, 19.1 Hz; the six modes of
  the platform on the six oil springs k_h = 2 beta A^2 / V = 3.56e7 N/m are 6.9, 6.9, 11.1,
  15.9, 17.2, 19.1 Hz - see :func:`oil_column_modes`).
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ffstwin.controllers.jack_servo import JackServoParams
from ffstwin.mjcf.stewart import JACKS, TIMESTEP, build_stewart_spec, pose_qpos
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import forward_kinematics, leg_jacobian
from ffstwin.sim.actuators.hydraulic import (
    STATE,
    CylinderParams,
    EhvActuatorParams,
    HydraulicSupplyParams,
    ServoValveParams,
    initial_state,
)
from ffstwin.sim.coupling import make_ehv_actuator

__all__ = [
    "jack_params",
    "build_motion_base",
    "static_leg_forces",
    "preloaded_states",
    "oil_column_modes",
    "platform_mass_matrix",
    "valve_phase_90_frequency",
    "SUPPLY_PRESSURE",
]

SUPPLY_PRESSURE = 20.7e6  # Pa (3000 psi)
DEAD_LENGTH = 0.05  # m of oil column beyond half stroke in each chamber
HOSE_VOLUME = 0.5e-3  # m^3 per chamber


def jack_params(
    geometry: StewartGeometry | None = None, supply_pressure: float = SUPPLY_PRESSURE
) -> EhvActuatorParams:
    """EHV + cylinder parameters of one motion-base jack (see module doc for the sizing)."""
    g = geometry or StewartGeometry()
    area = g.piston_area
    return EhvActuatorParams(
        valve=ServoValveParams(
            spool_natural_frequency=2 * math.pi * 60.0,
            spool_damping_ratio=0.7,
            saturation_current=0.2,
            spool_travel_limit=1e-3,
            port_width=0.16,
            radial_clearance=0.5e-6,
        ),
        supply=HydraulicSupplyParams(supply_pressure=supply_pressure),
        cylinder=CylinderParams(
            piston_area=area,
            chamber_volume=area * (g.jack_stroke / 2 + DEAD_LENGTH) + HOSE_VOLUME,
            half_stroke=g.jack_stroke / 2,
        ),
        substeps=4,
    )


def build_motion_base(
    geometry: StewartGeometry | None = None,
    timestep: float = TIMESTEP,
    jack: EhvActuatorParams | None = None,
    servo: JackServoParams | None = None,
    extend=None,
    electric=None,
    parked=None,
):
    """(spec, model) of the base with its six jacks made EHV actuators under the jack servo.

    Each jack's ctrl is its extension command from mid-stroke [m], interpolated by the servo
    over ``servo.interpolation_steps`` physics steps (see :mod:`ffstwin.controllers.jack_servo`).
    ``extend(spec)``, if given, adds to the base's spec before the jacks are made EHVs and it is
    compiled (the composed twin attaches the column there). ``electric``: (jack, servo) of
    electric jacks instead (:mod:`ffstwin.sim.motion.electric_base`; the servo as the jacks
    take it). ``parked``: the legs' extension from mid-stroke [m] of the ``settled`` keyframe
    (default: on the bottom end stops, -stroke / 2; the electric base parks above its
    cushions).
    """
    spec = build_stewart_spec(geometry, timestep=timestep)
    if parked is not None:
        g = geometry or StewartGeometry()
        key = spec.key("settled")
        key.qpos = pose_qpos(g, forward_kinematics(g, g.neutral_leg_length + parked))
    if extend is not None:
        extend(spec)
    if electric is not None:
        from ffstwin.sim.coupling import make_electric_actuator

        for name in JACKS:
            make_electric_actuator(spec.actuator(name), electric[0], electric[1], timestep)
        return spec, spec.compile()
    params = jack or jack_params(geometry)
    c = params.cylinder
    servo = dataclasses.replace(
        servo or JackServoParams(),
        pressure_reference_offset=1,
        pressure_gain_scheduling=c.piston_area / c.chamber_volume,
    )
    for name in JACKS:  # jack<i>_load, the servo's pressure reference, follows its jack
        make_ehv_actuator(spec.actuator(name), params, controller=servo, timestep=timestep)
    return spec, spec.compile()


def static_leg_forces(geometry: StewartGeometry, pose=None, gravity: float = 9.81) -> np.ndarray:
    """Jack forces (extension positive) holding the platform + payload still at ``pose`` [N].

    Solves J^T f = -W for the gravity wrench W of the moving mass about the platform origin
    (leg masses neglected), J the leg Jacobian.
    """
    g = geometry
    pose = np.zeros(6) if pose is None else np.asarray(pose, float)
    from ffstwin.mjcf.stewart_kinematics import rotation

    r = rotation(*pose[3:])
    cg_offset = r @ (np.array(g.payload_cg) * g.payload_mass / g.moving_mass)
    weight = np.array([0.0, 0.0, -g.moving_mass * gravity])
    wrench = np.concatenate([weight, np.cross(cg_offset, weight)])
    return np.linalg.solve(leg_jacobian(g, pose).T, -wrench)


def preloaded_states(geometry: StewartGeometry, params: EhvActuatorParams, pose=None) -> np.ndarray:
    """Hydraulic states (6, 6) with chamber pressures balancing the static load at ``pose``."""
    forces = static_leg_forces(geometry, pose)
    s = np.tile(initial_state(params), (6, 1))
    load = forces / params.cylinder.piston_area
    ps = params.supply.supply_pressure
    s[:, STATE["pressure_a"]] = ps / 2 + load / 2
    s[:, STATE["pressure_b"]] = ps / 2 - load / 2
    s[:, STATE["piston_force"]] = forces
    return s


def platform_mass_matrix(geometry: StewartGeometry) -> np.ndarray:
    """6x6 rigid-body mass matrix of platform + payload about the platform origin, [v, omega]."""
    g = geometry
    m = g.moving_mass
    cg_pay = np.array(g.payload_cg)
    cg = cg_pay * g.payload_mass / m
    inertia = (
        np.diag(g.payload_inertia)
        + g.payload_mass * ((cg_pay @ cg_pay) * np.eye(3) - np.outer(cg_pay, cg_pay))
        + g.platform_mass * g.platform_radius**2 * np.diag([0.25, 0.25, 0.5])
    )
    skew = np.array([[0, -cg[2], cg[1]], [cg[2], 0, -cg[0]], [-cg[1], cg[0], 0]])
    return np.block([[m * np.eye(3), -m * skew], [m * skew, inertia]])


def oil_column_modes(geometry: StewartGeometry, params: EhvActuatorParams) -> np.ndarray:
    """Natural frequencies of the platform on the six oil springs at neutral [rad/s], ascending.

    Generalised eigenvalues of (J^T k_h J, M) with k_h = 2 beta A^2 / V_c per jack (both
    chambers V_c at mid-stroke), J the leg Jacobian, M :func:`platform_mass_matrix`.
    """
    import scipy.linalg

    c = params.cylinder
    k_h = 2 * params.supply.bulk_modulus * c.piston_area**2 / c.chamber_volume
    jac = leg_jacobian(geometry, np.zeros(6))
    w2 = scipy.linalg.eigh(k_h * jac.T @ jac, platform_mass_matrix(geometry), eigvals_only=True)
    return np.sqrt(w2)


def valve_phase_90_frequency(params: EhvActuatorParams) -> float:
    """Frequency where the 2nd-order spool lags 90 deg: omega_n [rad/s]."""
    return params.valve.spool_natural_frequency
