"""Linear state-space models of the elevator control-loading channel (thesis 10.5-10.8,
Eq 26-42, Appendix B), their modes, frequency responses and stability margins.

Inner loop: the EHV position servo (valve as 2nd-order flow source, Eq 26-28); outer loop:
the column follows the analog model I delta'' + B delta' + G delta = T + loadcell (Eq 34),
the load cell seeing the pilot force and the inertial force of the mass above it (Eq 35,
modelled as -K A p). Two linkages: rigid (Eq 31) and compliant with spring k and damper c
between piston and column base (Eq 32-33). "Closed" closes the outer (model) loop; "open"
opens it at the model output and drives the servo with e_T (Eq 40-42), G = Gmax in the
load-cell path as in Appendix B.

States (SI): rigid [x_p, dx_p, p, q_i, dq_i, delta, ddelta]; compliant [x_p, p, q_i, dq_i,
delta, ddelta, x_b, dx_b]. x_p [m], p load pressure [Pa], q_i valve flow [m^3/s], delta the
model output [V] (the analog computer's voltage, which the servo takes as its position
command through K2), x_b column-base displacement [m].
"""

from __future__ import annotations

import math

import control as ct
import numpy as np

from ffstwin.controllers.appendix_b import ColumnLinearParams

__all__ = [
    "ColumnLinearParams",
    "rigid_closed",
    "rigid_open",
    "compliant_closed",
    "compliant_open",
    "model_only",
    "modes",
    "linkage_frequency",
    "root_locus_over_spring_rate",
    "MODELS",
]


def linkage_frequency(p: ColumnLinearParams) -> float:
    """Compliant-linkage resonance sqrt(k alpha^2 R_b^2 / J) [rad/s] (column on the link spring)."""
    return math.sqrt(p.linkage_stiffness * p.gear_ratio**2 * p.base_lever**2 / p.column_inertia)


def _common(p: ColumnLinearParams):
    return (
        p.piston_area,
        p.bulk_modulus,
        p.effective_volume,
        p.valve_pressure_gain,
        p.valve_flow_gain,
        p.valve_natural_frequency,
        p.valve_damping_ratio,
        p.valve_admittance,
        p.position_gain,
        p.loadcell_gain,
        p.spring_rate,
        p.model_inertia,
        p.model_damping,
        p.loadcell_inertia_factor,
        p.gear_ratio,
        p.base_lever,
        p.pilot_lever,
        p.column_inertia,
    )


def _rigid_a(p: ColumnLinearParams, closed: bool) -> np.ndarray:
    a, beta, ve, cp, ci, wn, xi, k2, k3, k1, g, inertia, b, kk, al, rb, rp, j = _common(p)
    m = np.zeros((7, 7))
    m[0, 1] = 1.0
    m[1, 2] = al**2 * rb**2 * a / j  # Eq 31
    m[2, 1] = -4 * a * beta / ve  # Eq 27-28
    m[2, 2] = -4 * beta * cp / ve
    m[2, 3] = 4 * beta / ve
    m[3, 4] = 1.0
    m[4, 0] = -ci * wn**2 * k2 * k3  # Eq 26 with i = K2 (delta - K3 x_p)
    m[4, 3] = -(wn**2)
    m[4, 4] = -2 * xi * wn
    m[5, 6] = 1.0
    m[6, 5] = -g / inertia  # Eq 34
    m[6, 6] = -b / inertia
    if closed:
        m[4, 5] = ci * wn**2 * k2
        m[6, 2] = -kk * k1 * g * a / inertia  # load-cell inertial term, Eq 35
    else:
        m[6, 2] = k1 * p.max_spring_rate * a / inertia  # Eq 41 as listed in Appendix B
    return m


def _compliant_a(p: ColumnLinearParams, closed: bool) -> np.ndarray:
    a, beta, ve, cp, ci, wn, xi, k2, k3, k1, g, inertia, b, kk, al, rb, rp, j = _common(p)
    k, c = p.linkage_stiffness, p.linkage_damping
    m = np.zeros((8, 8))
    m[0] = [-k / c, a / c, 0, 0, 0, 0, al * k / c, al]  # Eq 33
    m[1] = [
        4 * a * beta * k / (ve * c),
        -4 * beta * (a * a + cp * c) / (ve * c),
        4 * beta / ve,
        0,
        0,
        0,
        -4 * a * beta * al * k / (ve * c),
        -4 * a * beta * al / ve,
    ]  # Eq 28 with Eq 33
    m[2, 3] = 1.0
    m[3, 0] = -ci * wn**2 * k2 * k3
    m[3, 2] = -(wn**2)
    m[3, 3] = -2 * xi * wn
    m[4, 5] = 1.0
    m[5, 4] = -g / inertia
    m[5, 5] = -b / inertia
    m[6, 7] = 1.0
    m[7, 1] = al * rb**2 * a / j  # Eq 30
    if closed:
        m[3, 4] = ci * wn**2 * k2
        m[5, 1] = -kk * k1 * g * a / inertia
    else:
        m[5, 1] = k1 * p.max_spring_rate * a / inertia
    return m


def rigid_closed(p: ColumnLinearParams | None = None) -> ct.StateSpace:
    """Eq 36/38: inputs [T (model units, V), F_p (N)]; outputs [x_b (m), A p (N), loadcell (N)]."""
    p = p or ColumnLinearParams()
    a, _, _, _, _, _, _, _, _, k1, g, inertia, _, kk, al, rb, rp, j = _common(p)
    gear = rp / (rb * al)
    bm = np.zeros((7, 2))
    bm[6, 0] = g / inertia
    bm[1, 1] = al * rb * rp / j
    bm[6, 1] = (1 - kk) * gear * k1 * g / inertia
    cm = np.zeros((3, 7))
    cm[0, 0] = 1 / al  # x_b = x_p / alpha for a rigid link
    cm[1, 2] = a
    cm[2, 2] = -kk * a
    dm = np.zeros((3, 2))
    dm[2, 1] = (1 - kk) * gear
    return ct.ss(
        _rigid_a(p, True),
        bm,
        cm,
        dm,
        inputs=["T", "Fp"],
        outputs=["xb", "Ap", "loadcell"],
        states=["xp", "dxp", "p", "qi", "dqi", "delta", "ddelta"],
        name="rigid_closed",
    )


def compliant_closed(p: ColumnLinearParams | None = None) -> ct.StateSpace:
    """Eq 37/39, same inputs and outputs as :func:`rigid_closed`."""
    p = p or ColumnLinearParams()
    a, _, _, _, _, _, _, _, _, k1, g, inertia, _, kk, al, rb, rp, j = _common(p)
    gear = rp / (rb * al)
    bm = np.zeros((8, 2))
    bm[5, 0] = g / inertia
    bm[5, 1] = (1 - kk) * gear * k1 * g / inertia
    bm[7, 1] = rb * rp / j
    cm = np.zeros((3, 8))
    cm[0, 6] = 1.0
    cm[1, 1] = a
    cm[2, 1] = -kk * a
    dm = np.zeros((3, 2))
    dm[2, 1] = (1 - kk) * gear
    return ct.ss(
        _compliant_a(p, True),
        bm,
        cm,
        dm,
        inputs=["T", "Fp"],
        outputs=["xb", "Ap", "loadcell"],
        states=["xp", "p", "qi", "dqi", "delta", "ddelta", "xb", "dxb"],
        name="compliant_closed",
    )


def rigid_open(p: ColumnLinearParams | None = None) -> ct.StateSpace:
    """Eq 41: e_T [V] -> delta [V], outer loop opened at the model output."""
    p = p or ColumnLinearParams()
    bm = np.zeros((7, 1))
    bm[4, 0] = p.valve_flow_gain * p.valve_natural_frequency**2 * p.valve_admittance
    cm = np.zeros((1, 7))
    cm[0, 5] = 1.0
    return ct.ss(
        _rigid_a(p, False), bm, cm, 0.0, inputs=["eT"], outputs=["delta"], name="rigid_open"
    )


def compliant_open(p: ColumnLinearParams | None = None) -> ct.StateSpace:
    """Eq 42: e_T [V] -> delta [V]."""
    p = p or ColumnLinearParams()
    bm = np.zeros((8, 1))
    bm[3, 0] = p.valve_flow_gain * p.valve_natural_frequency**2 * p.valve_admittance
    cm = np.zeros((1, 8))
    cm[0, 4] = 1.0
    return ct.ss(
        _compliant_a(p, False), bm, cm, 0.0, inputs=["eT"], outputs=["delta"], name="compliant_open"
    )


def model_only(p: ColumnLinearParams | None = None) -> ct.StateSpace:
    """The stand-alone analog model I delta'' + B delta' + G delta = G u: u -> delta."""
    p = p or ColumnLinearParams()
    g, i, b = p.spring_rate, p.model_inertia, p.model_damping
    return ct.ss([[0, 1], [-g / i, -b / i]], [[0], [g / i]], [[1, 0]], 0.0, name="model")


MODELS = {
    "rigid_closed": rigid_closed,
    "rigid_open": rigid_open,
    "compliant_closed": compliant_closed,
    "compliant_open": compliant_open,
}


def modes(sys: ct.StateSpace) -> list[list[float]]:
    """Complex modes as [frequency_hz, damping_ratio], one per conjugate pair, by frequency.

    frequency = |lambda| / (2 pi), damping = -Re(lambda) / |lambda|.
    """
    eig = np.linalg.eigvals(sys.A)
    out = [
        [float(abs(e) / (2 * math.pi)), float(-e.real / abs(e))]
        for e in eig
        if e.imag > 1e-9 * max(1.0, abs(e))
    ]
    return sorted(out)


def root_locus_over_spring_rate(p: ColumnLinearParams, rates, compliant: bool = True) -> np.ndarray:
    """Closed-loop eigenvalues as the model spring rate G varies, shape (len(rates), n)."""
    build = _compliant_a if compliant else _rigid_a
    return np.array(
        [
            np.sort_complex(np.linalg.eigvals(build(p.with_spring_rate(float(g)), True)))
            for g in rates
        ]
    )
