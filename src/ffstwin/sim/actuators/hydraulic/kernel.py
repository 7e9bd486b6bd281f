"""Compiled EHV + cylinder kernel: thesis Eq (1)-(10), advanced over one physics step.

State of one actuator (6 numbers, SI), the layout MuJoCo keeps in ``mjData.act``:

====  ==================  ======  =========================================
 idx  name                unit    equation
====  ==================  ======  =========================================
  0   coil_current        A       Eq 1 (voltage drive) or the command itself
  1   spool_position      m       Eq 2, limited to +/- X_lim
  2   spool_velocity      m/s     Eq 2
  3   pressure_a          Pa      Eq 8
  4   pressure_b          Pa      Eq 9
  5   piston_force        N       Eq 10, A_p (p_A - p_B) (+ D v, cancelled by MuJoCo's
                                      affine bias -D v when implicit_damping D > 0)
====  ==================  ======  =========================================

Within a step the piston moves with the step's initial velocity (the MuJoCo state); the
step is split into ``substeps``: the coil (Eq 1) and the spool (Eq 2, underdamped) are
propagated exactly for a constant input, the chamber pressures (Eq 4-9) by one linearly
implicit (Rosenbrock-Euler) step of the 2x2 pressure system, which is L-stable however
stiff the orifices get. The orifice law is regularised near zero pressure drop,
q = C_d A sqrt(2/rho) dp / (dp^2 + p_cr^2)^(1/4) (laminar below p_cr, Eq 3 above).

The kernels know nothing of MuJoCo: they take arrays and return codes (see ``STATUS``).
"""

from __future__ import annotations

import math

from numba import njit

from ffstwin.sim.actuators.hydraulic.params import PARAM
from ffstwin.sim.actuators.hydraulic.states import N_STATE, STATE, STATUS  # noqa: F401

__all__ = ["advance_actuator", "advance", "valve_flows_kernel", "orifice_flows_kernel"]

_PS = PARAM["supply_pressure"]
_PR = PARAM["return_pressure"]
_BETA = PARAM["bulk_modulus"]
_KQ = PARAM["flow_coefficient"]
_PCR = PARAM["transition_pressure"]
_W = PARAM["port_width"]
_C = PARAM["radial_clearance"]
_XLIM = PARAM["spool_travel_limit"]
_KX = PARAM["spool_gain"]
_AP = PARAM["piston_area"]
_VC = PARAM["chamber_volume"]
_GI = PARAM["internal_conductance"]
_GE = PARAM["external_conductance"]
_L = PARAM["coil_inductance"]
_R = PARAM["coil_resistance"]
_VDRIVE = PARAM["voltage_drive"]
_WN = PARAM["spool_natural_frequency"]
_ZETA = PARAM["spool_damping_ratio"]
_NSUB = PARAM["substeps"]
_PLO = PARAM["pressure_low"]
_PHI = PARAM["pressure_high"]
_DIMP = PARAM["implicit_damping"]
_ACV = PARAM["anti_cavitation"]
_PH, _PEX, _PCOS, _PSIN, _PCOIL = (
    PARAM[k] for k in ("propagator_step", "spool_exp", "spool_cos", "spool_sin", "coil_decay")
)


@njit(inline="always")
def _orifice(k_area, dp, p_cr):
    """Regularised orifice flow and its derivative d q / d dp (units of k_area * Pa^0.5)."""
    r = dp * dp + p_cr * p_cr
    r4 = math.sqrt(math.sqrt(r))
    q = k_area * dp / r4
    dq = k_area * (dp * dp + 2.0 * p_cr * p_cr) / (2.0 * r * r4)
    return q, dq


@njit
def advance_actuator(state, out, command, position, velocity, p, dt):
    """Advance one actuator's hydraulic state over ``dt``.

    Args:
        state: shape (6,), the state at the step start (see module doc).
        out: shape (6,), receives the state at the step end (also on failure: the
            offending state, for the report).
        command: coil current [A] (current drive) or coil voltage [V] (voltage drive).
        position: piston displacement from mid-stroke X_p [m] (extends chamber A).
        velocity: piston velocity dX_p/dt [m/s], held over the step.
        p: packed parameters, shape (N_PARAM,), see ``EhvActuatorParams.packed``.
        dt: step [s].

    Returns:
        status code, 0 when the step is valid (``STATUS``).
    """
    for j in range(6):
        out[j] = state[j]
    if not (math.isfinite(command) and math.isfinite(position) and math.isfinite(velocity)):
        return 1
    ps = p[_PS]
    pr = p[_PR]
    beta = p[_BETA]
    kq = p[_KQ]
    pcr = p[_PCR]
    w = p[_W]
    c = p[_C]
    xlim = p[_XLIM]
    kx = p[_KX]
    ap = p[_AP]
    vc = p[_VC]
    gi = p[_GI]
    ge = p[_GE]
    n = int(p[_NSUB])
    h = dt / n

    current = state[0]
    xv = state[1]
    vv = state[2]
    pa = state[3]
    pb = state[4]

    wn = p[_WN]
    sigma = p[_ZETA] * wn
    wd = wn * math.sqrt(1.0 - p[_ZETA] * p[_ZETA])
    if p[_PH] == h:  # the row's propagators are those of this sub-step
        ex, cs, sn, coil_decay = p[_PEX], p[_PCOS], p[_PSIN], p[_PCOIL]
    else:
        ex = math.exp(-sigma * h)
        cs = math.cos(wd * h)
        sn = math.sin(wd * h)
        coil_decay = math.exp(-p[_R] * h / p[_L])

    voltage_drive = p[_VDRIVE] != 0.0
    if voltage_drive:
        i_inf = command / p[_R]
        decay = coil_decay
    else:
        i_inf = command
        decay = 0.0
        current = command
    closed = w * c
    status = 0
    for k in range(n):
        # Eq 1: coil current, exact for a constant voltage over the sub-step.
        if voltage_drive:
            current_new = i_inf + (current - i_inf) * decay
            i_mid = 0.5 * (current + current_new)
        else:
            current_new = current
            i_mid = current
        # Eq 2: spool, exact for a constant input X_lim * I / I_sat over the sub-step.
        u = kx * i_mid
        e0 = xv - u
        xv_new = u + ex * (e0 * cs + (vv + sigma * e0) / wd * sn)
        vv_new = ex * (vv * cs - (wn * wn * e0 + sigma * vv) / wd * sn)
        if xv_new > xlim:
            xv_new = xlim
            if vv_new > 0.0:
                vv_new = 0.0
        elif xv_new < -xlim:
            xv_new = -xlim
            if vv_new < 0.0:
                vv_new = 0.0
        xs = 0.5 * (xv + xv_new)
        # Eq 8-9 volumes at the sub-step midpoint.
        xp = position + velocity * (k + 0.5) * h
        va = vc + ap * xp
        vb = vc - ap * xp
        if va <= 0.0 or vb <= 0.0:
            status = 2
            break
        # Eq 6-7 metering areas (clearance c keeps the closed edges leaking).
        opened = w * math.sqrt(xs * xs + c * c)
        if xs >= 0.0:
            a_a = opened
            a_b = closed
        else:
            a_a = closed
            a_b = opened
        # Eq 4: P->A, A->T, B->T, P->B (a_c = a_a, a_d = a_b).
        qa, dqa = _orifice(kq * a_a, ps - pa, pcr)
        qb, dqb = _orifice(kq * a_b, pa - pr, pcr)
        qc, dqc = _orifice(kq * a_a, pb - pr, pcr)
        qd, dqd = _orifice(kq * a_b, ps - pb, pcr)
        qli = gi * (pa - pb)
        # Eq 5, 8, 9: QA = Qa - Qb into A, QB = Qc - Qd out of B.
        ka = beta / va
        kb = beta / vb
        fa = ka * (qa - qb - ap * velocity - qli - ge * pa)
        fb = kb * (-(qc - qd) + ap * velocity + qli - ge * pb)
        jaa = ka * (-dqa - dqb - gi - ge)
        jab = ka * gi
        jba = kb * gi
        jbb = kb * (-dqc - dqd - gi - ge)
        m11 = 1.0 - h * jaa
        m12 = -h * jab
        m21 = -h * jba
        m22 = 1.0 - h * jbb
        det = m11 * m22 - m12 * m21
        pa += h * (fa * m22 - m12 * fb) / det
        pb += h * (m11 * fb - m21 * fa) / det
        if p[_ACV] != 0.0:  # the return line's check valves refill a chamber drawn below P_r
            pa = max(pa, pr)
            pb = max(pb, pr)
        current = current_new
        xv = xv_new
        vv = vv_new

    out[0] = current
    out[1] = xv
    out[2] = vv
    out[3] = pa
    out[4] = pb
    out[5] = ap * (pa - pb) + p[_DIMP] * velocity
    if status != 0:
        return status
    if not (
        math.isfinite(pa)
        and math.isfinite(pb)
        and math.isfinite(xv)
        and math.isfinite(vv)
        and math.isfinite(current)
    ):
        return 5
    if pa < p[_PLO] or pb < p[_PLO]:
        return 3
    if pa > p[_PHI] or pb > p[_PHI]:
        return 4
    return 0


@njit
def advance(states, out, commands, positions, velocities, params, dt, codes):
    """Vectorised :func:`advance_actuator` over N actuators.

    Args:
        states, out: shape (N, 6). commands, positions, velocities: shape (N,).
        params: shape (N, N_PARAM). dt: step [s]. codes: shape (N,) int, receives status.

    Returns:
        index of the first failing actuator, or -1.
    """
    first = -1
    for i in range(states.shape[0]):
        codes[i] = advance_actuator(
            states[i], out[i], commands[i], positions[i], velocities[i], params[i], dt
        )
        if codes[i] != 0 and first < 0:
            first = i
    return first


@njit
def valve_flows_kernel(spool_position, pressure_a, pressure_b, p, flow_a, flow_b):
    """Eq 4-7 over arrays with the kernel's own orifice law (:func:`_orifice`)."""
    kq, pcr, w, c = p[_KQ], p[_PCR], p[_W], p[_C]
    closed = w * c
    for i in range(spool_position.shape[0]):
        xs = spool_position[i]
        opened = w * math.sqrt(xs * xs + c * c)
        a_a, a_b = (opened, closed) if xs >= 0.0 else (closed, opened)
        pa, pb = pressure_a[i], pressure_b[i]
        flow_a[i] = (
            _orifice(kq * a_a, p[_PS] - pa, pcr)[0] - _orifice(kq * a_b, pa - p[_PR], pcr)[0]
        )
        flow_b[i] = (
            _orifice(kq * a_a, pb - p[_PR], pcr)[0] - _orifice(kq * a_b, p[_PS] - pb, pcr)[0]
        )


@njit
def orifice_flows_kernel(spool_position, pressure_a, pressure_b, supply_pressure, p, flows):
    """The four metering flows of Eq 4 over arrays, with the kernel's own orifice law.

    ``flows`` (N, 4) receives P->A, A->T, B->T, P->B [m^3/s] (each positive in that
    direction) at the sample's ``supply_pressure`` [Pa] (the row's P_S replaced: an
    accumulator's falling supply); the areas as the step kernel's (Eq 6-7, clearance c).
    """
    kq, pcr, w, c, pr = p[_KQ], p[_PCR], p[_W], p[_C], p[_PR]
    closed = w * c
    for i in range(spool_position.shape[0]):
        xs = spool_position[i]
        opened = w * math.sqrt(xs * xs + c * c)
        a_a, a_b = (opened, closed) if xs >= 0.0 else (closed, opened)
        pa, pb, ps = pressure_a[i], pressure_b[i], supply_pressure[i]
        flows[i, 0] = _orifice(kq * a_a, ps - pa, pcr)[0]
        flows[i, 1] = _orifice(kq * a_b, pa - pr, pcr)[0]
        flows[i, 2] = _orifice(kq * a_a, pb - pr, pcr)[0]
        flows[i, 3] = _orifice(kq * a_b, ps - pb, pcr)[0]
