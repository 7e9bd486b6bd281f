"""The compiled control-loading loop (:mod:`ffstwin.controllers.column_loop` describes it):
load cell, feel model and follower, one call per physics step inside the MuJoCo step of the
column's EHV actuator."""

from __future__ import annotations

import math

from numba import njit

from ffstwin.controllers.column_loop import _P, _S

__all__ = ["column_sample"]


@njit(inline="always")
def _sat(i, limit):
    return max(-limit, min(limit, i))


@njit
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


@njit
def _second_order(p, s, ia, ir, applied, trim, dt):
    """``SecondOrderFeel.step`` on states s[ia] (angle), s[ir] (rate); returns the acceleration."""
    g, b, inertia = p[_P.spring_rate], p[_P.damping], p[_P.inertia]
    acc = (trim + applied - g * s[ia] - b * s[ir]) / inertia
    s[ir] = (s[ir] + dt * (trim + applied - g * s[ia]) / inertia) / (
        1.0 + dt * b / inertia + dt * dt * g / inertia
    )
    s[ia] += dt * s[ir]
    return acc


@njit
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


@njit(inline="always")
def _adapt_compliance(p, s, column_angle, a, dt):
    """``StaticCompensation.adapt``, the same operations."""
    s[_S.static_error] += a * (column_angle - s[_S.feel_angle] - s[_S.static_error])
    f = s[_S.static_force]
    floor = p[_P.adaptation_floor]
    step = p[_P.adaptation_rate] * dt * s[_S.static_error] * p[_P.piston_per_angle] * f
    adjust = s[_S.compliance_adjust] + step / (f * f + floor * floor)
    s[_S.compliance_adjust] = min(max(adjust, p[_P.adjust_low]), p[_P.adjust_high])


@njit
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
    sensordata,
):
    """One step of the loop (module doc); updates the states ``s``, returns the valve current [A].

    Args:
        p: ``COLUMN_PARAM`` row; s: ``COLUMN_STATE`` states, written.
        trim: trim torque [N m]. piston, piston_rate: the cylinder's length [m] and rate [m/s].
        pressure_difference: p_A - p_B [Pa]; spool_position [m], spool_velocity [m/s].
        qpos, qvel: MuJoCo's; lengths, velocities: every actuator's length and rate.
        cylinder_force: the force the cylinder applied over the last step [N] (rigid cell).
        sensordata: MuJoCo's (the pivot's accelerometer, for the motion compensation).
    """
    # the loop's clock: the time at this step's end, whichever monitors run (trip stamps)
    s[_S.monitor_clock] += dt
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
    raw = p[_P.loadcell_gain] * raw + p[_P.loadcell_offset]  # (1, 0: healthy; faults set them)
    if p[_P.cell_monitor_on] != 0.0:
        raw = _cell_monitor(p, s, raw, cylinder_force, dt)
    s[_S.loadcell_force] = raw  # what the cell reads
    md = int(p[_P.motion_dof])
    if md >= 0:  # the cab's angular acceleration loads the cell through the column's inertia:
        alpha = (qvel[md] - s[_S.last_motion_rate]) / dt  # not the pilot's, taken out
        s[_S.last_motion_rate] = qvel[md]
        raw += p[_P.motion_inertia] * alpha / p[_P.lever]
        sa = int(p[_P.pivot_accelerometer])
        if sa >= 0:  # ... and the specific force at the pivot through its mass unbalance
            theta = qpos[int(p[_P.column_qpos])]
            c, sn = math.cos(theta), math.sin(theta)
            mx, mz = p[_P.unbalance_x], p[_P.unbalance_z]
            rx = c * mx + sn * mz  # m r, the offset turned with the column about y
            rz = c * mz - sn * mx
            raw += (rz * sensordata[sa] - rx * sensordata[sa + 2]) / p[_P.lever]
    a = p[_P.static_filter]  # the linkage stretches under the force it carries: the reading
    s[_S.static_force] += a * (s[_S.loadcell_force] - s[_S.static_force])
    s[_S.static_pressure] += a * (pressure_difference - s[_S.static_pressure])
    if p[_P.adaptation_rate] > 0.0:  # MRAC: the compliance from the static model error
        _adapt_compliance(p, s, qpos[int(p[_P.column_qpos])], a, dt)
    shift = -(p[_P.static_compliance] + s[_S.compliance_adjust]) * s[_S.static_force]
    leak = p[_P.leakage_current_gain] * s[_S.static_pressure]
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
        i = _sat(p[_P.position_gain_only] * (ppa * angle + shift - piston) + leak, limit)
    elif follower == 3.0:
        rb, al, area = p[_P.base_lever], p[_P.gear_ratio], p[_P.lqr_area]
        fps = p[_P.flow_per_spool]
        xb_ref, vb_ref = rb * angle, rb * rate
        p_ref = -torque / (ppa * area)
        theta = qpos[int(p[_P.column_qpos])]
        dtheta = qvel[dof]
        e0 = piston - al * xb_ref - shift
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
        i = _sat(ppa * rate / p[_P.flow_gain] - feedback + leak, limit)
    else:
        x_cmd = ppa * angle + shift
        v_cmd = ppa * rate
        i = _sat(
            leak
            + v_cmd / p[_P.flow_gain]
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
    if p[_P.monitor_on] != 0.0:
        i = _monitor(p, s, pressure_difference, dt, i)
    if s[_S.tripped] != 0.0:  # by either monitor: the valve to null (latched)
        i = 0.0
    s[_S.valve_command] = i
    return i


@njit(inline="always")
def _trip(s, cause):
    if s[_S.tripped] == 0.0:
        s[_S.tripped] = 1.0
        s[_S.trip_time] = s[_S.monitor_clock]
        s[_S.trip_cause] = cause


@njit(inline="always")
def _cell_monitor(p, s, raw, cylinder_force, dt):
    """The load-cell monitor's step (``ffstwin.controllers.loadcell_monitor``): returns the
    reading the loop uses (the last good one for a rejected reading)."""
    if abs(raw) > p[_P.cell_range]:
        s[_S.loadcell_rejects] += 1.0
        raw = s[_S.loadcell_good]
    else:
        s[_S.loadcell_rejects] = max(0.0, s[_S.loadcell_rejects] - p[_P.cell_reject_leak])
        s[_S.loadcell_good] = raw
    if s[_S.loadcell_rejects] >= p[_P.cell_reject_limit]:
        _trip(s, 2.0)
    # the cell's torque about the pivot and the cylinder's: equal and opposite when steady
    total = p[_P.lever] * raw + p[_P.piston_per_angle] * cylinder_force
    s[_S.cell_disagreement] += p[_P.cell_filter] * (total - s[_S.cell_disagreement])
    if abs(s[_S.cell_disagreement]) > p[_P.cell_threshold]:
        s[_S.cell_disagreement_time] += dt
        if s[_S.cell_disagreement_time] >= p[_P.cell_persistence]:
            _trip(s, 3.0)
    else:
        s[_S.cell_disagreement_time] = 0.0
    return raw


@njit(inline="always")
def _monitor(p, s, pressure_difference, dt, i):
    """The oscillation monitor's step (``ffstwin.controllers.oscillation_monitor``): returns the
    valve current, null once tripped."""
    hp = p[_P.monitor_highpass] * (
        s[_S.monitor_highpass_out] + pressure_difference - s[_S.monitor_last_pressure]
    )
    if s[_S.monitor_clock] <= dt:  # the first step: no difference to take yet
        hp = 0.0
    last = s[_S.monitor_highpass_out]
    s[_S.monitor_highpass_out] = hp
    s[_S.monitor_last_pressure] = pressure_difference
    if (hp > 0.0) != (last > 0.0) and last != 0.0:  # a half cycle ended: judge its peak
        peak = s[_S.monitor_peak]
        if (
            peak > p[_P.monitor_threshold]
            and peak >= p[_P.monitor_persistence] * s[_S.monitor_last_peak]
        ):
            s[_S.monitor_count] += 1.0
        else:
            s[_S.monitor_count] = 0.0
        s[_S.monitor_last_peak] = peak
        s[_S.monitor_peak] = 0.0
    s[_S.monitor_peak] = max(s[_S.monitor_peak], abs(hp))
    if s[_S.monitor_count] >= p[_P.monitor_half_cycles]:
        _trip(s, 1.0)
    return 0.0 if s[_S.tripped] != 0.0 else i
