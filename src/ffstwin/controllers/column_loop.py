"""The control-loading loop as one native controller: load cell -> feel model -> follower.

Every physics step (2 kHz), inside the MuJoCo step of the column's EHV actuator:

1. the **load cell** (thesis Eq 35), sampled at the step start: compliant linkage, the link
   element's force -k L - c L' in the present state less the inertia of the effective mass
   beyond the cell, m_lc alpha R_b theta''; rigid, the piston's inertial force less the
   cylinder force, m_p x_p'' - A (p_A - p_B), less the same term. The accelerations are those
   of the last step, (theta'_now - theta'_last) / dt, with theta'_last a state of the loop:
   the reading is a function of the MuJoCo state alone, so rollouts reproduce it;
2. its torque alpha R_b F about the pivot, through the compensation filter (a notch at the
   linkage resonance or a low-pass against the oil-column ring; a biquad, or none);
3. the **feel model**: Eq 24/25 (:class:`~ffstwin.controllers.feel.SecondOrderFeel`) or the
   forward/aft-mass model (:class:`~ffstwin.controllers.feel.ForwardAftFeel`), trim torque
   from the actuator's ctrl [N m];
4. the **follower** (Fig 46 position, Fig 50 velocity, Fig 56 digital, LQR) -> valve current.

The arithmetic is that of the Python classes, operation for operation, so the native loop
and the Python objects agree to the last bit (``tests/test_column_loop.py``). Its states are
activations of the EHV actuator (``COLUMN_STATE``), its parameters the row ``COLUMN_PARAM``.
"""

from __future__ import annotations

import dataclasses
import math
from collections import namedtuple
from dataclasses import dataclass

import numpy as np
from numba import njit

from ffstwin.controllers.feel import ForwardAftFeel, NonlinearForces, SecondOrderFeel

__all__ = [
    "ColumnLoop",
    "column_sample",
    "COLUMN_STATE",
    "COLUMN_PARAM",
    "FEELS",
    "FOLLOWERS",
    "LOADCELLS",
]

FORCE_FIELDS = tuple(f.name for f in dataclasses.fields(NonlinearForces))

COLUMN_STATE = {
    name: i
    for i, name in enumerate(
        (
            "valve_command",  # the follower's output [A]
            "loadcell_force",  # the raw load-cell reading the step used [N]
            "feel_angle",
            "feel_rate",
            "feel_acceleration",  # the model (forward mass) [rad, rad/s, rad/s^2]
            "aft_angle",
            "aft_rate",  # the aft mass (forward/aft model) [rad, rad/s]
            "aft_count",  # forward steps since the last aft step [-]
            "feel_time",  # the model's clock (stick shaker) [s]
            "cable_torque",  # the last cable torque [N m]
            "filter_z1",
            "filter_z2",  # compensation filter memories (direct form II transposed)
            "last_column_rate",  # the column rate at the last step start [rad/s]
        )
    )
}

COLUMN_PARAM = {
    name: i
    for i, name in enumerate(
        (
            "feel",
            "follower",
            "loadcell",
            "filter_on",
            # load cell
            "linkage_actuator",
            "linkage_bias0",
            "linkage_bias1",
            "linkage_bias2",
            "column_dof",
            "column_qpos",
            "piston_mass_gear",
            "loadcell_inertial",
            "lever",
            # feel: Eq 24/25 (the aft mass of the forward/aft model)
            "inertia",
            "damping",
            "spring_rate",
            # forward/aft model
            "forward_inertia",
            "cable_stiffness",
            "cable_damping",
            "backlash",
            "aft_every",
            *FORCE_FIELDS,  # NonlinearForces, field by field
            "shaker_on",
            # followers
            "piston_per_angle",
            "current_limit",
            "position_gain_only",
            "flow_gain",
            "position_gain",
            "rate_gain",
            "acceleration_gain",
            "force_gain",
            "model_inertia",
            "lqr_k0",
            "lqr_k1",
            "lqr_k2",
            "lqr_k3",
            "lqr_k4",
            "lqr_k5",
            "lqr_area",
            "base_lever",
            "gear_ratio",
            "flow_per_spool",
            # compensation filter
            "filter_b0",
            "filter_b1",
            "filter_b2",
            "filter_a1",
            "filter_a2",
        )
    )
}

FEELS = {"eq24": 0, "forward-aft": 1}
FOLLOWERS = {"position": 0, "velocity": 1, "digital": 2, "lqr": 3}
LOADCELLS = {"linkage": 1, "rigid": 2}

# index records for the compiled code (numba freezes namedtuple globals as constants)
_S = namedtuple("ColumnStateIndex", COLUMN_STATE)(**COLUMN_STATE)
_P = namedtuple("ColumnParamIndex", COLUMN_PARAM)(**COLUMN_PARAM)


@dataclass(frozen=True)
class ColumnLoop:
    """The controller parameters of the column's EHV actuator (``make_ehv_actuator``).

    Args:
        feel: a :class:`SecondOrderFeel` or :class:`ForwardAftFeel` (its parameters; its
            present state is not used: the loop starts at rest).
        follower: one of the followers of :mod:`ffstwin.controllers.followers`.
        loadcell: "linkage" (the compliant link element) or "rigid".
        linkage_actuator: id of the link element (an affine passive actuator), and its
            ``linkage_bias`` (b0, b1, b2): force b0 + b1 L + b2 L' [N].
        column_dof, column_qpos: the column hinge's addresses in qvel and qpos.
        piston_mass_gear: m_p times the cylinder's gear [kg or kg m] (rigid load cell).
        loadcell_inertial: m_lc alpha R_b [kg m/rad] (Eq 35). lever: alpha R_b [m].
        loadcell_filter: biquad (b0, b1, b2, a1, a2) on the load-cell torque, or None.
        flow_per_spool: valve flow per spool displacement [m^2/s] (LQR's flow measurement).
    """

    feel: SecondOrderFeel | ForwardAftFeel
    follower: object
    loadcell: str
    linkage_actuator: int
    linkage_bias: tuple[float, float, float]
    column_dof: int
    column_qpos: int
    piston_mass_gear: float
    loadcell_inertial: float
    lever: float
    loadcell_filter: tuple[float, float, float, float, float] | None
    flow_per_spool: float

    def packed(self, dt: float) -> np.ndarray:
        """The parameter row (``COLUMN_PARAM``); ``dt`` is the step the loop runs at [s]."""
        row = np.zeros(len(COLUMN_PARAM))

        def put(name, value):
            row[COLUMN_PARAM[name]] = float(value)

        fo = self.follower
        g = fo.geometry
        put("follower", FOLLOWERS[fo.name])
        put("loadcell", LOADCELLS[self.loadcell])
        for name in (
            "linkage_actuator",
            "column_dof",
            "column_qpos",
            "piston_mass_gear",
            "loadcell_inertial",
            "lever",
            "flow_per_spool",
        ):
            put(name, getattr(self, name))
        for j in range(3):
            put(f"linkage_bias{j}", self.linkage_bias[j])
        feel = self.feel
        aft = feel.aft.params if isinstance(feel, ForwardAftFeel) else feel.params
        put("inertia", aft.inertia)
        put("damping", aft.scheduled_damping)
        put("spring_rate", aft.scheduled_spring_rate)
        if isinstance(feel, ForwardAftFeel):
            put("feel", FEELS["forward-aft"])
            for name in (
                "forward_inertia",
                "cable_stiffness",
                "cable_damping",
                "backlash",
                "aft_every",
            ):
                put(name, getattr(feel, name))
            f = feel.forces
            for name in FORCE_FIELDS:
                put(name, getattr(f, name))
            put("shaker_on", feel.shaker_on)
            put("model_inertia", feel.forward_inertia)
        else:
            put("feel", FEELS["eq24"])
            put("model_inertia", aft.inertia)
        put("piston_per_angle", g.piston_per_angle)
        put("current_limit", g.current_limit)
        put("base_lever", g.base_lever)
        put("gear_ratio", g.gear_ratio)
        if fo.name == "position":
            put("position_gain_only", fo.gain)
        else:
            put("flow_gain", fo.flow_gain)
            put("position_gain", fo.position_gain)
            put("rate_gain", fo.rate_gain)
        if fo.name == "digital":
            put("acceleration_gain", fo.acceleration_gain)
            put("force_gain", fo.force_gain)
        if fo.name == "lqr":
            for j in range(6):
                put(f"lqr_k{j}", fo.gain[j])
            put("lqr_area", fo.area)
        if self.loadcell_filter is not None:
            put("filter_on", 1.0)
            for name, v in zip(
                ("filter_b0", "filter_b1", "filter_b2", "filter_a1", "filter_a2"),
                self.loadcell_filter,
                strict=True,
            ):
                put(name, v)
        return row


@njit(cache=True, inline="always")
def _sat(i, limit):
    return max(-limit, min(limit, i))


@njit(cache=True)
def _nonlinear_torque(p, angle, rate, time):
    """``ffstwin.controllers.feel.nonlinear_torque``, the same operations."""
    tau = p[_P.viscous] * rate + p[_P.coulomb] * math.tanh(rate / p[_P.coulomb_velocity])
    if p[_P.detent_width] > 0.0:
        u = (angle - p[_P.detent_angle]) / p[_P.detent_width]
        if abs(u) < 1.0:
            tau += p[_P.detent_torque] * math.sin(math.pi * u)
    a = abs(angle)
    if a > p[_P.soft_stop_angle]:
        tau += math.copysign(p[_P.soft_stop_stiffness] * (a - p[_P.soft_stop_angle]), angle)
    if a > p[_P.hard_stop_angle]:
        tau += (
            math.copysign(p[_P.hard_stop_stiffness] * (a - p[_P.hard_stop_angle]), angle)
            + p[_P.hard_stop_damping] * rate
        )
    if p[_P.shaker_on] != 0.0 and p[_P.shaker_torque] > 0.0:
        tau += p[_P.shaker_torque] * math.sin(p[_P.shaker_frequency] * time)
    return tau


@njit(cache=True)
def _second_order(p, s, ia, ir, applied, trim, dt):
    """``SecondOrderFeel.step`` on states s[ia] (angle), s[ir] (rate); returns the acceleration."""
    g, b, inertia = p[_P.spring_rate], p[_P.damping], p[_P.inertia]
    acc = (trim + applied - g * s[ia] - b * s[ir]) / inertia
    s[ir] = (s[ir] + dt * (trim + applied - g * s[ia]) / inertia) / (
        1.0 + dt * b / inertia + dt * dt * g / inertia
    )
    s[ia] += dt * s[ir]
    return acc


@njit(cache=True)
def _forward_aft(p, s, applied, trim, dt):
    """``ForwardAftFeel.step``, the same operations."""
    xa, va = _S.aft_angle, _S.aft_rate
    x, v = _S.feel_angle, _S.feel_rate
    tau_in = applied
    breakout = p[_P.breakout]
    if breakout > 0.0 and abs(s[v]) < 1e-6:
        tau_in = 0.0 if abs(applied) <= breakout else applied - math.copysign(breakout, applied)
    half = p[_P.backlash] / 2.0
    stretch = s[x] - s[xa]
    if abs(stretch) <= half:
        cable = 0.0
    else:
        stretch -= math.copysign(half, stretch)
        cable = p[_P.cable_stiffness] * stretch + p[_P.cable_damping] * (s[v] - s[va])
    s[_S.cable_torque] = cable
    other = tau_in - _nonlinear_torque(p, s[x], s[v], s[_S.feel_time])
    i_f = p[_P.forward_inertia]
    acc = (other - cable) / i_f
    engaged = abs(s[x] - s[xa]) > p[_P.backlash] / 2.0
    k = p[_P.cable_stiffness] if engaged else 0.0
    c = p[_P.cable_damping] if engaged else 0.0
    s[v] = (s[v] * (1.0 + dt * c / i_f) + dt * (other - cable) / i_f) / (
        1.0 + dt * c / i_f + dt * dt * k / i_f
    )
    s[x] += dt * s[v]
    s[_S.feel_acceleration] = acc
    s[_S.feel_time] += dt
    count = math.floor(s[_S.aft_count] + 0.5) + 1.0
    every = p[_P.aft_every]
    if count >= every:
        count = 0.0
        _second_order(p, s, xa, va, s[_S.cable_torque], trim, dt * every)
    s[_S.aft_count] = count
    return acc


@njit(cache=True)
def column_sample(
    p,
    s,
    trim,
    piston,
    piston_rate,
    pressure_difference,
    spool_position,
    spool_velocity,
    qpos,
    qvel,
    lengths,
    velocities,
    cylinder_force,
    dt,
):
    """One step of the loop (module doc); updates the states ``s``, returns the valve current [A].

    Args:
        p: ``COLUMN_PARAM`` row; s: ``COLUMN_STATE`` states, written.
        trim: trim torque [N m]. piston, piston_rate: the cylinder's length [m] and rate [m/s].
        pressure_difference: p_A - p_B [Pa]; spool_position [m], spool_velocity [m/s].
        qpos, qvel: MuJoCo's; lengths, velocities: every actuator's length and rate.
        cylinder_force: the force the cylinder applied over the last step [N] (rigid cell).
    """
    dof = int(p[_P.column_dof])
    acceleration = (qvel[dof] - s[_S.last_column_rate]) / dt  # over the last step
    s[_S.last_column_rate] = qvel[dof]
    inertia_term = p[_P.loadcell_inertial] * acceleration
    if p[_P.loadcell] == 1.0:
        j = int(p[_P.linkage_actuator])
        raw = (
            p[_P.linkage_bias0]
            + p[_P.linkage_bias1] * lengths[j]
            + p[_P.linkage_bias2] * velocities[j]
            - inertia_term
        )
    else:
        raw = p[_P.piston_mass_gear] * acceleration - cylinder_force - inertia_term
    s[_S.loadcell_force] = raw
    torque = p[_P.lever] * raw
    if p[_P.filter_on] != 0.0:
        z1, z2 = _S.filter_z1, _S.filter_z2
        y = p[_P.filter_b0] * torque + s[z1]
        s[z1] = p[_P.filter_b1] * torque - p[_P.filter_a1] * y + s[z2]
        s[z2] = p[_P.filter_b2] * torque - p[_P.filter_a2] * y
        torque = y
    if p[_P.feel] == 0.0:
        acc = _second_order(p, s, _S.feel_angle, _S.feel_rate, torque, trim, dt)
        s[_S.feel_acceleration] = acc
    else:
        acc = _forward_aft(p, s, torque, trim, dt)
    angle, rate = s[_S.feel_angle], s[_S.feel_rate]
    follower = p[_P.follower]
    ppa = p[_P.piston_per_angle]
    limit = p[_P.current_limit]
    if follower == 0.0:
        i = _sat(p[_P.position_gain_only] * (ppa * angle - piston), limit)
    elif follower == 3.0:
        rb, al, area = p[_P.base_lever], p[_P.gear_ratio], p[_P.lqr_area]
        fps = p[_P.flow_per_spool]
        xb_ref, vb_ref = rb * angle, rb * rate
        p_ref = -torque / (ppa * area)
        theta = qpos[int(p[_P.column_qpos])]
        dtheta = qvel[dof]
        e0 = piston - al * xb_ref
        e1 = pressure_difference - p_ref
        e2 = fps * spool_position - area * al * vb_ref
        e3 = fps * spool_velocity - area * al * rb * acc
        e4 = rb * theta - xb_ref
        e5 = rb * dtheta - vb_ref
        k = _P.lqr_k0
        feedback = (
            p[k] * e0
            + p[k + 1] * e1
            + p[k + 2] * e2
            + p[k + 3] * e3
            + p[k + 4] * e4
            + p[k + 5] * e5
        )
        i = _sat(ppa * rate / p[_P.flow_gain] - feedback, limit)
    else:
        x_cmd = ppa * angle
        v_cmd = ppa * rate
        i = _sat(
            v_cmd / p[_P.flow_gain]
            + p[_P.position_gain] * (x_cmd - piston)
            + p[_P.rate_gain] * (v_cmd - piston_rate),
            limit,
        )
        if follower == 2.0:
            model_torque = p[_P.model_inertia] * acc
            i = _sat(
                i
                + p[_P.acceleration_gain] * ppa * acc
                + p[_P.force_gain] * (model_torque - torque),
                limit,
            )
    s[_S.valve_command] = i
    return i
