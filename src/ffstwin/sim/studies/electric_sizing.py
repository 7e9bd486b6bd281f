"""Sizing of the electric jack for the rated envelope of the motion base (thesis section 11).

For each DOF's two hardest rated sines
(:func:`~ffstwin.sim.scenarios.motion_profiles.rated_corners`: full excursion at the rated
velocity, the rated velocity at the rated acceleration) the worst
jack's force is taken at the sine's peak acceleration, where the pose is at its extreme: the
static force holding the payload there (:func:`~ffstwin.sim.motion.base.static_leg_forces`)
plus the inertial force J^-T M a of the platform and payload (M:
:func:`~ffstwin.sim.motion.base.platform_mass_matrix`, J the leg Jacobian at that pose), plus
what the motor spends on its own rotor, m_r a_leg, and the nut's Coulomb friction. The peak
leg velocity is the larger of the rated DOFs' legs (J v at neutral) and the motion control's
leg velocity limit. Then, through the screw (lead L, forward efficiency eta_f):

* motor torque T = F L / (2 pi eta_f), speed n = v / L [rev/s], current T / K_t;
* back-EMF K_e 2 pi n and the winding's drop R i against the drive's voltage limit;
* the screw's first whirling (critical) speed, Euler-Bernoulli on the root diameter,
  omega_c = (lambda / l)^2 (d_r / 4) sqrt(E / rho), lambda = 3.927 fixed-supported (pi simply
  supported), l the free span: a 50 mm shaft over 1.5 m whirls at 2680 / 4190 rpm (REFERENCES);
* the DN value d n [mm rpm], a ball screw's speed rating (up to ~150 000 for ground screws);
* the cushions' energy at full penetration, 0.4 k d^2.5, against the kinetic energy of the
  leg's effective mass (the diagonal of J^-T M J^-1 plus the rod and the rotor) at the limit.

The default jack (:class:`~ffstwin.sim.actuators.electric.params.ElectricJackParams`) on the
default base, as :func:`jack_sizing` computes it (tests/test_electric_jack.py checks the
margins): see :func:`jack_sizing`'s return for the figures.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES, leg_jacobian
from ffstwin.sim.actuators.electric.params import ElectricJackParams
from ffstwin.validation import check_range

__all__ = ["JackSizing", "jack_sizing", "critical_speed", "LEG_VELOCITY_LIMIT"]

STEEL_MODULUS = 2.06e11  # Pa, the screw's Young's modulus
STEEL_DENSITY = 7850.0  # kg/m^3
FIXED_SUPPORTED = 3.9266  # lambda of the first whirling mode, one end fixed, one supported
SIMPLY_SUPPORTED = math.pi
NUT_LENGTH = 0.15  # m of screw the nut and bearings take beyond the stroke: the free span
LEG_VELOCITY_LIMIT = 1.43  # m/s, the motion control's leg velocity limit on today's base


def critical_speed(
    root_diameter: float,
    span: float,
    end_factor: float = FIXED_SUPPORTED,
    modulus: float = STEEL_MODULUS,
    density: float = STEEL_DENSITY,
) -> float:
    """The first whirling speed of a screw shaft [rev/min] (module doc), ``root_diameter`` and
    ``span`` [m]; ``end_factor`` lambda (``FIXED_SUPPORTED``, ``SIMPLY_SUPPORTED``)."""
    check_range("critical_speed", "root_diameter", root_diameter, "m", 0.0, 1.0, low_open=True)
    check_range("critical_speed", "span", span, "m", 0.0, 100.0, low_open=True)
    omega = (end_factor / span) ** 2 * root_diameter / 4.0 * math.sqrt(modulus / density)
    return omega * 60.0 / (2.0 * math.pi)


@dataclass(frozen=True)
class JackSizing:
    """The electric jack against the rated envelope (SI unless the name says; module doc)."""

    static_force: float  # N, the most loaded jack holding the payload at neutral
    peak_force: float  # N at the rod, the worst jack over the rated corners
    peak_motor_force: float  # N: peak_force + the rotor's inertia + the nut's friction
    peak_case: str  # which DOF and corner gives it
    peak_velocity: float  # m/s, the fastest leg the jack must fly
    peak_power: float  # W, peak_motor_force x peak_velocity (an upper bound)
    motor_peak_torque: float  # N m, through the forward efficiency
    motor_holding_torque: float  # N m, at static_force (no motion: F L / 2 pi)
    motor_peak_speed_rpm: float
    peak_current: float  # A
    current_limit: float  # A
    back_emf_at_peak: float  # V, plus the winding's drop at the peak current
    voltage_limit: float  # V
    holding_copper_loss: float  # W per jack at static_force
    rotor_mass: float  # kg at the rod
    screw_span: float  # m
    screw_critical_speed_rpm: float  # fixed-supported
    critical_speed_use: float  # motor_peak_speed / critical
    dn_value: float  # mm rpm
    leg_effective_mass: float  # kg, the worst leg (platform share + rod + rotor)
    leg_kinetic_energy: float  # J at peak_velocity
    cushion_energy: float  # J at the cushions' full penetration

    def as_dict(self) -> dict:
        return asdict(self)


def _corners():
    from ffstwin.sim.scenarios.motion_profiles import rated_corners

    return {dof: rated_corners(dof) for dof in DOF_NAMES}


def jack_sizing(
    geometry: StewartGeometry | None = None, params: ElectricJackParams | None = None
) -> JackSizing:
    """Size ``params`` (default jack) for ``geometry``'s rated envelope (module doc)."""
    from ffstwin.sim.motion.base import platform_mass_matrix, static_leg_forces
    from ffstwin.sim.scenarios.motion_profiles import VELOCITY_LIMITS

    g = geometry or StewartGeometry()
    p = params or ElectricJackParams()
    lead, eta_f = p.screw.lead, p.screw.forward_efficiency
    mass = platform_mass_matrix(g)
    m_r = p.rotor_mass
    static = float(np.max(np.abs(static_leg_forces(g))))
    peak, peak_motor, case = 0.0, 0.0, ""
    for dof, corners in _corners().items():
        k = DOF_NAMES.index(dof)
        for name, (amplitude, frequency) in zip(("excursion", "acceleration"), corners,
                                                strict=True):  # fmt: skip
            w = 2.0 * math.pi * frequency
            for sign in (1.0, -1.0):
                pose = np.zeros(6)
                pose[k] = sign * amplitude
                accel = np.zeros(6)
                accel[k] = -sign * amplitude * w * w  # at the extreme, toward neutral
                jac = leg_jacobian(g, pose)
                leg_acc = jac @ accel
                forces = static_leg_forces(g, pose) + np.linalg.solve(jac.T, mass @ accel)
                motor = np.abs(forces + m_r * leg_acc) + p.screw.coulomb_friction
                j = int(np.argmax(motor))
                if motor[j] > peak_motor:
                    peak, peak_motor = float(abs(forces[j])), float(motor[j])
                    case = f"{dof} {name} corner ({amplitude:.3g} at {frequency:.3g} Hz)"
    jac0 = leg_jacobian(g, np.zeros(6))
    legs = max(float(np.max(np.abs(jac0[:, k]))) * VELOCITY_LIMITS[d]
               for k, d in enumerate(DOF_NAMES))  # fmt: skip
    velocity = max(legs, LEG_VELOCITY_LIMIT)
    m, d = p.motor, p.drive
    torque = peak_motor * lead / (2.0 * math.pi * eta_f)
    holding = static * lead / (2.0 * math.pi)
    rev_s = velocity / lead
    current = torque / m.torque_constant
    span = g.jack_stroke + NUT_LENGTH
    critical = critical_speed(p.screw.root_diameter, span)
    inertia = np.linalg.inv(jac0).T @ mass @ np.linalg.inv(jac0)
    effective = float(np.max(np.diag(inertia))) + g.rod_mass + m_r
    depth = g.jack_stroke / 2.0 - p.cushion.start
    return JackSizing(
        static_force=static,
        peak_force=peak,
        peak_motor_force=peak_motor,
        peak_case=case,
        peak_velocity=velocity,
        peak_power=peak_motor * velocity,
        motor_peak_torque=torque,
        motor_holding_torque=holding,
        motor_peak_speed_rpm=rev_s * 60.0,
        peak_current=current,
        current_limit=d.current_limit,
        back_emf_at_peak=m.torque_constant * 2.0 * math.pi * rev_s + m.winding_resistance * current,
        voltage_limit=d.voltage_limit,
        holding_copper_loss=(holding / m.torque_constant) ** 2 * m.winding_resistance,
        rotor_mass=m_r,
        screw_span=span,
        screw_critical_speed_rpm=critical,
        critical_speed_use=rev_s * 60.0 / critical,
        dn_value=p.screw.nominal_diameter * 1e3 * rev_s * 60.0,
        leg_effective_mass=effective,
        leg_kinetic_energy=0.5 * effective * velocity * velocity,
        cushion_energy=0.4 * p.cushion.stiffness * max(depth, 0.0) ** 2.5,
    )
