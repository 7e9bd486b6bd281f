"""Compiled electric-jack kernel (thesis section 11): servo drive, brushless motor, ball screw,
friction, cushions and brake, advanced over one physics step.

State of one jack (``ELECTRIC_STATE``, SI), the layout MuJoCo keeps in ``mjData.act``:

====  ===================  =====  ==========================================================
 idx  name                 unit   what
====  ===================  =====  ==========================================================
  0   motor_current        A      the torque (q-axis) current
  1   rotor_position       m      the rotor's angle as rod extension, theta L / (2 pi)
  2   rotor_velocity       m/s    its rate
  3   brake                -      the holding brake's engagement, 0 released .. 1 applied
  4   electrical_energy    J      int v i dt into the winding (+ motoring, - regenerating)
  5   copper_energy        J      int R i^2 dt
  6   rod_force            N      the screw's force on the rod (+ extending) with the
                                  cushions'; MuJoCo applies it (the last activation)
====  ===================  =====  ==========================================================

The equations, all at the rod (see :mod:`~ffstwin.sim.actuators.electric.params`):

* drive: a closed current loop, di/dt = w_c (i_ref - i), i_ref the command clipped to the
  current limit (0 with the drive disabled; a disabled drive that shorts its winding gives
  L di/dt = -R i - K_e' v_m instead: dynamic braking), and the winding voltage
  v = R i + L di/dt + K_e' v_m held within the voltage limit (scaled by the bus voltage over
  its nominal): the achievable current bounds what the loop asks;
* rotor: m_r v_m' = K_t' i - F_cog sin(k x_m + phi) - e(F_s v_m) F_s - (f_v + b') v_m - F_d,
  with F_s = k_s (x_m - x) + c_s (v_m - v) the screw's force on the rod; e = 1/eta_f while the
  motor drives the load (F_s v_m > 0) and eta_b while the load drives the motor, blended by
  tanh(F_s v_m / P_eps) (no jump at a power reversal); F_d the dry friction, set-valued:
  sticking within F_brk + beta F_b, slipping against F_C + (F_brk - F_C) exp(-(v/v_s)^2) +
  beta F_b (the brake's engagement beta, its slip force F_b);
* cushions: beyond ``cushion_start`` the rod meets F = k d^1.5 (1 + 1.5 alpha d'), d the
  penetration (Hunt-Crossley), against it;
* brake: beta' = (command - beta) / tau.

Within a step the rod moves with the step's initial velocity (MuJoCo's state), as the EHV's
piston does. The step is split into ``substeps``: the current is propagated exactly (then
limited), the brake exactly, the rotor by the trapezoidal rule (second order; the screw's spring and
damper and the viscous drag implicit, linear in the mid-step velocity), and the dry friction
solved exactly for that step (the rotor stops within it if the friction can hold it:
no creep, no chatter at rest): stable with the 270 N/um screw.

The kernels know nothing of MuJoCo: they take arrays and return codes (``ELECTRIC_STATUS``).
"""

from __future__ import annotations

import math

from numba import njit

from ffstwin.sim.actuators.electric.params import ELECTRIC_PARAM as P
from ffstwin.sim.actuators.electric.states import ELECTRIC_STATE as S

__all__ = ["advance_electric", "dry_friction"]

_KF, _KE, _R, _L = (P["force_per_current"], P["back_emf_per_velocity"], P["resistance"],
                    P["inductance"])  # fmt: skip
_WC, _ILIM, _VLIM = P["current_bandwidth"], P["current_limit"], P["voltage_limit"]
_MR, _BR = P["rotor_mass"], P["rotor_damping"]
_FCOG, _KCOG, _PHCOG = P["cogging_force"], P["cogging_wavenumber"], P["cogging_phase"]
_EF, _EB = P["forward_efficiency"], P["backdrive_efficiency"]
_KS, _CS = P["axial_stiffness"], P["axial_damping"]
_FC, _FBRK, _VS, _FV = (P["coulomb_friction"], P["breakaway_friction"],
                        P["stribeck_velocity"], P["viscous_friction"])  # fmt: skip
_CSTART, _CK, _CA = P["cushion_start"], P["cushion_stiffness"], P["cushion_damping"]
_FB, _BRATE, _BCMD = P["brake_force"], P["brake_rate"], P["brake_command"]
_ON, _NSUB, _BUS, _BUS0 = P["drive_enabled"], P["substeps"], P["bus_voltage"], P[
    "nominal_bus_voltage"]  # fmt: skip
_SHORT = P["short_circuit"]
_I, _XM, _VM, _B, _EE, _ECU, _F = (S["motor_current"], S["rotor_position"],
                                   S["rotor_velocity"], S["brake"], S["electrical_energy"],
                                   S["copper_energy"], S["rod_force"])  # fmt: skip

POWER_BLEND = 500.0  # W


@njit(inline="always")
def dry_friction(p, v, brake):
    """(the most the dry friction holds at rest, its level slipping at ``v`` [m/s]) [N], the
    brake's ``brake`` engagement included."""
    r = v / p[_VS]
    held = brake * p[_FB]
    return p[_FBRK] + held, p[_FC] + (p[_FBRK] - p[_FC]) * math.exp(-r * r) + held


@njit(inline="always")
def _cushion(p, x, v):
    """The cushions' force on the rod [N] at extension ``x`` and velocity ``v``."""
    d = abs(x) - p[_CSTART]
    if d <= 0.0:
        return 0.0
    side = 1.0 if x > 0.0 else -1.0
    f = p[_CK] * d * math.sqrt(d) * (1.0 + 1.5 * p[_CA] * side * v)
    return -side * f if f > 0.0 else 0.0


@njit(error_model="numpy")
def advance_electric(state, new, command, length, velocity, p, dt):
    """Advance one jack over a physics step of ``dt`` [s]; writes ``new`` (the state after).

    Args:
        state: ``ELECTRIC_STATE`` now (read only). new: written.
        command: the current command [A] (the servo's, or the ctrl itself).
        length, velocity: the rod's extension from mid-stroke [m] and velocity [m/s] (MuJoCo's
            slide joint at the step's start).
        p: the packed row (``ELECTRIC_PARAM``).

    Returns:
        0, or a status code (``ELECTRIC_STATUS``).
    """
    if not (math.isfinite(command) and math.isfinite(length) and math.isfinite(velocity)):
        return 1
    n = max(1, int(p[_NSUB]))
    h = dt / n
    i, xm, vm, beta = state[_I], state[_XM], state[_VM], state[_B]
    ee, ecu = state[_EE], state[_ECU]
    kf, ke, res, ind = p[_KF], p[_KE], p[_R], p[_L]
    enabled = p[_ON] > 0.5
    shorted = not enabled and p[_SHORT] > 0.5
    i_ref = min(max(command, -p[_ILIM]), p[_ILIM]) if enabled else 0.0
    decay = math.exp(-p[_WC] * h)
    short_decay = math.exp(-res / ind * h) if shorted else 0.0
    vlim = p[_VLIM] * min(1.0, max(0.0, p[_BUS] / p[_BUS0]))
    brake_to = 1.0 if p[_BCMD] > 0.5 else 0.0
    brake_decay = math.exp(-p[_BRATE] * h)
    ks, cs, mr = p[_KS], p[_CS], p[_MR]
    force = 0.0
    for j in range(n):
        x = length + velocity * (j + 1) * h  # the rod at the sub-step's end
        # drive and winding
        emf = ke * vm
        i_new = i_ref + (i - i_ref) * decay
        if shorted:  # v = 0: L i' = -R i - e, exact for the sub-step's back-EMF
            i_new = -emf / res + (i + emf / res) * short_decay
        elif enabled:
            g = res + ind / h
            hi = (vlim - emf + ind * i / h) / g
            lo = (-vlim - emf + ind * i / h) / g
            i_new = min(max(i_new, lo), hi)
        i_mid = 0.5 * (i + i_new)
        # v i over the sub-step: copper, the inductance's store (exact), the back-EMF's work
        ecu += res * i_mid * i_mid * h
        ee += res * i_mid * i_mid * h + 0.5 * ind * (i_new * i_new - i * i) + emf * i_mid * h
        i = i_new
        beta = brake_to + (beta - brake_to) * brake_decay
        # rotor: trapezoidal (the screw's spring and damper and the viscous drag implicit,
        # linear in the mid-step velocity), the dry friction exact for the step: it stops the
        # rotor if it can
        x_mid = length + velocity * (j + 0.5) * h
        cog = p[_FCOG] * math.sin(p[_KCOG] * (xm + 0.5 * h * vm) + p[_PHCOG])
        viscous = p[_FV] + p[_BR]
        spring = ks * 0.5 * h + cs
        fixed = ks * (xm - x_mid) - cs * velocity  # the screw's force at v_mid = 0
        stick, slip = dry_friction(p, vm, beta)
        power = (fixed + spring * vm) * vm  # predictor: the efficiency at the step's start
        v_new = vm
        for _ in range(2):  # ... corrected at the trapezoid's midpoint
            blend = 0.5 * (1.0 + math.tanh(power / POWER_BLEND))
            eff = p[_EB] + (1.0 / p[_EF] - p[_EB]) * blend
            # m (v' - v) / h = a - b (v + v') / 2 - f, with a the forces at v_mid = 0
            a = kf * i_mid - cog - eff * fixed
            b = eff * spring + viscous
            needed = mr * vm / h + a - 0.5 * b * vm  # the friction that stops it this step
            if abs(needed) <= stick:
                v_new = 0.0
            else:
                v_new = (needed - (slip if needed > 0.0 else -slip)) / (mr / h + 0.5 * b)
            v_mid = 0.5 * (vm + v_new)
            power = (fixed + spring * v_mid) * v_mid
        xm = xm + 0.5 * h * (vm + v_new)
        vm = v_new
        force = ks * (xm - x) + cs * (vm - velocity)
    force += _cushion(p, length + velocity * dt, velocity)
    new[_I], new[_XM], new[_VM], new[_B] = i, xm, vm, beta
    new[_EE], new[_ECU], new[_F] = ee, ecu, force
    for k in range(new.shape[0]):
        if not math.isfinite(new[k]):
            return 5
    return 0
