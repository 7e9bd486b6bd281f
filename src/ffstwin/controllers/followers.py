"""Model followers of the control-loading servo (thesis 10.9-10.10, Figs 46, 50, 56).

Each follower turns the feel model's output (angle, rate, acceleration of the column) and
the measured actuator state into a valve current [A], saturated at ``current_limit``. The
column angle theta maps to the piston through the bell crank: x_p = alpha R_b theta.

* :class:`PositionFollower` (Fig 46, Appendix B): i = K2 K3 (alpha R_b theta_m - x_p).
* :class:`VelocityFollower` (Fig 50): the model *rate* drives the valve directly (flow
  feed-forward 1 / K_qv), a small position term removes drift: no lag from waiting for an
  error to build up.
* :class:`DigitalServo` (Fig 56): velocity drive plus acceleration feed (the flow the
  chamber compressibility and the column inertia need) and a force feed of the model-vs-load
  cell torque; the load cell reaches the model through a compensation (notch) filter at the
  linkage resonance.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.controllers.appendix_b import ColumnLinearParams
from ffstwin.controllers.filters import lowpass2_coefficients, notch_coefficients
from ffstwin.validation import check_range

__all__ = [
    "FollowerGeometry",
    "PositionFollower",
    "VelocityFollower",
    "DigitalServo",
    "LqrFollower",
    "MracFollower",
    "Biquad",
    "NotchFilter",
    "LowPass2",
]


_APPENDIX_B = ColumnLinearParams()  # the Appendix B constants, from their parameter object
RIGID_ACCELERATION_GAIN = 2.5e-5  # A s^2/m, the digital servo's on the rigid linkage


@dataclass(frozen=True)
class FollowerGeometry:
    """The bell crank between column and piston, and the valve's current limit."""

    gear_ratio: float = _APPENDIX_B.gear_ratio  # alpha
    base_lever: float = _APPENDIX_B.base_lever  # R_b [m]
    current_limit: float = 0.020  # A (the column valve's I_sat, 20 mA: see ffstwin.sim.column.run)

    @property
    def piston_per_angle(self) -> float:
        """alpha R_b [m/rad]."""
        return self.gear_ratio * self.base_lever


def _sat(i: float, limit: float) -> float:
    return max(-limit, min(limit, i))


class PositionFollower:
    """Fig 46: i = K2 K3 (x_cmd - x_p), Appendix B gains K2 = 1.56 mA/V, K3 = 3.0047 V/cm."""

    name = "position"

    def __init__(
        self,
        geometry: FollowerGeometry | None = None,
        gain: float = _APPENDIX_B.valve_admittance * _APPENDIX_B.position_gain,
    ):
        self.geometry = geometry or FollowerGeometry()
        self.gain = check_range(type(self).__name__, "gain", gain, "A/m", 0.0, None, low_open=True)

    def reset(self) -> None:
        pass

    def current(
        self,
        angle,
        rate,
        acceleration,
        piston,
        piston_rate,
        loadcell_torque,
        model_torque,
        dt,
        shift=0.0,
        bias=0.0,
    ) -> float:
        g = self.geometry
        return _sat(
            self.gain * (g.piston_per_angle * angle + shift - piston) + bias, g.current_limit
        )


class VelocityFollower:
    """Fig 50: i = (alpha R_b theta_m')/K_qv + K_p (alpha R_b theta_m - x_p) + K_v (rate error).

    ``flow_gain`` K_qv is the piston velocity per ampere [m/s/A] (C_i / A at null load).
    """

    name = "velocity"

    def __init__(
        self,
        geometry: FollowerGeometry | None = None,
        flow_gain: float = _APPENDIX_B.valve_flow_gain / _APPENDIX_B.piston_area,
        position_gain: float = _APPENDIX_B.valve_admittance * _APPENDIX_B.position_gain,
        rate_gain: float = 0.005,
    ):
        self.geometry = geometry or FollowerGeometry()
        self.flow_gain = flow_gain
        self.position_gain = position_gain
        self.rate_gain = rate_gain

    def reset(self) -> None:
        pass

    def current(
        self,
        angle,
        rate,
        acceleration,
        piston,
        piston_rate,
        loadcell_torque,
        model_torque,
        dt,
        shift=0.0,
        bias=0.0,
    ) -> float:
        g = self.geometry
        x_cmd = g.piston_per_angle * angle + shift
        v_cmd = g.piston_per_angle * rate
        i = (
            bias
            + v_cmd / self.flow_gain
            + self.position_gain * (x_cmd - piston)
            + self.rate_gain * (v_cmd - piston_rate)
        )
        return _sat(i, g.current_limit)


class Biquad:
    """A biquad (b0, b1, b2, a1, a2) in direct form II transposed (see ``controllers.filters``)."""

    def __init__(self, coefficients: tuple[float, float, float, float, float]):
        self.b0, self.b1, self.b2, self.a1, self.a2 = (float(c) for c in coefficients)
        self.z1 = self.z2 = 0.0

    def __call__(self, x: float) -> float:
        y = self.b0 * x + self.z1
        self.z1 = self.b1 * x - self.a1 * y + self.z2
        self.z2 = self.b2 * x - self.a2 * y
        return y


class NotchFilter(Biquad):
    """Bilinear (prewarped) notch (s^2 + 2 zz w s + w^2)/(s^2 + 2 zp w s + w^2) [rad/s, s]."""

    def __init__(
        self, frequency: float, dt: float, damping_zero: float = 0.02, damping_pole: float = 0.7
    ):
        super().__init__(notch_coefficients(frequency, dt, damping_zero, damping_pole))


class LowPass2(Biquad):
    """2nd-order low-pass (bilinear, prewarped), unit DC gain [rad/s, s]."""

    def __init__(self, frequency: float, dt: float, damping: float = 0.7):
        super().__init__(lowpass2_coefficients(frequency, dt, damping))


class DigitalServo(VelocityFollower):
    """Fig 56: velocity drive + acceleration feed + force feed; the load cell reaches the
    model through a compensation filter: a notch at the linkage resonance when the link is
    compliant, a 2nd-order low-pass at ``loadcell_lowpass`` against the oil-column ring when
    it is rigid. Defaults: acceleration feed 5e-5 A s^2/m; the force feed is off (0) because
    any positive gain tried lengthened the release response (0.9 -> 0.1 A_d 0.166 s at 5e-6
    A/(N m) against the model's 0.145 s): it needs a tuning study of its own."""

    name = "digital"

    def __init__(
        self,
        geometry: FollowerGeometry | None = None,
        acceleration_gain: float | None = None,
        force_gain: float = 0.0,
        loadcell_lowpass: float | None = None,
        rigid: bool = False,
        **kw,
    ):
        super().__init__(geometry, **kw)
        self.rigid = rigid
        if acceleration_gain is None:
            acceleration_gain = RIGID_ACCELERATION_GAIN if rigid else 5.0e-5
        self.acceleration_gain = acceleration_gain
        self.force_gain = force_gain
        # rad/s; default 20 Hz, as the other followers' rigid load-cell low-pass (column_run)
        self.loadcell_lowpass = 2 * math.pi * 20.0 if loadcell_lowpass is None else loadcell_lowpass

    def compensation(
        self, dt: float, linkage_frequency: float | None
    ) -> tuple[float, float, float, float, float]:
        """The load-cell compensation biquad (b0, b1, b2, a1, a2) for sample period ``dt``:
        a notch at ``linkage_frequency`` [rad/s] (compliant link), else the oil-column
        low-pass at ``loadcell_lowpass`` (rigid link)."""
        if linkage_frequency:
            return notch_coefficients(linkage_frequency, dt, 0.02, 0.2)
        return lowpass2_coefficients(self.loadcell_lowpass, dt)

    def current(
        self,
        angle,
        rate,
        acceleration,
        piston,
        piston_rate,
        loadcell_torque,
        model_torque,
        dt,
        shift=0.0,
        bias=0.0,
    ) -> float:
        g = self.geometry
        base = super().current(
            angle,
            rate,
            acceleration,
            piston,
            piston_rate,
            loadcell_torque,
            model_torque,
            dt,
            shift,
            bias,
        )
        i = (
            base
            + self.acceleration_gain * g.piston_per_angle * acceleration
            + self.force_gain * (model_torque - loadcell_torque)
        )
        return _sat(i, g.current_limit)


class MracFollower(DigitalServo):
    """The model-reference adaptive follower (thesis conclusion, MRAC): the digital servo,
    whose static compensation adapts the linkage compliance from the model-following error
    (:meth:`~ffstwin.controllers.static_compensation.StaticCompensation.adapt`, at
    ``compliance_adaptation`` 1/s) instead of assuming it: a linkage off its nominal stiffness
    by +/-50 % still puts the column on the model under load, with no retuning."""

    name = "mrac"

    def __init__(self, geometry=None, compliance_adaptation: float = 4.0, **kw):
        super().__init__(geometry, **kw)
        self.compliance_adaptation = check_range(
            "MracFollower", "compliance_adaptation", compliance_adaptation, "1/s", 0.0, 1e3,
            low_open=True,
        )  # fmt: skip


class LqrFollower(VelocityFollower):
    """Quadratic-optimal state feedback (the thesis' proposed cure, its reference [30]).

    Design plant: the Appendix B linkage without the model loop, input i (valve 2nd order,
    Eq 26-28, 30, 33), solved with ``control.lqr`` under Bryson weights (``scales``: the
    acceptable excursion of each state; the current's is I_sat). Compliant (default): states
    [x_p, p, q_i, q_i', x_b, x_b']. ``rigid``: x_p = alpha x_b (Eq 31), states
    [p, q_i, q_i', x_b, x_b'] with x_b'' = alpha R_b^2 A p / J; the piston-position gain is 0
    (the column's carries it). The gains of one linkage on the other are not stable margins: on
    the rigid linkage the compliant design's pressure gain let the oil column (100 Hz) ring in a
    limit cycle of 100 % of supply. In the loop the states are deviations from the model reference
    (x_b,ref = R_b theta_m, x_p,ref = alpha x_b,ref, q_i,ref = A x_p,ref', p_ref = the pressure
    that statically balances the load-cell force), the valve flow is measured through the spool
    position, on top of the flow feed-forward.
    """

    name = "lqr"
    needs_state = True

    def __init__(
        self,
        geometry: FollowerGeometry | None = None,
        linear=None,
        scales=None,
        rigid: bool = False,
        **kw,
    ):
        import control as ct
        import numpy as np

        super().__init__(geometry, **kw)
        self.rigid = rigid
        if scales is None:  # rigid: the column's position held 6x tighter (static accuracy)
            scales = (1e-2, 2e6, 1e-3, 1.0, 5e-4 if rigid else 3e-3, 0.5)
        p = linear or ColumnLinearParams()
        k, c, a, beta, ve, cp = (
            p.linkage_stiffness,
            p.linkage_damping,
            p.piston_area,
            p.bulk_modulus,
            p.effective_volume,
            p.valve_pressure_gain,
        )
        ci, wn, xi = p.valve_flow_gain, p.valve_natural_frequency, p.valve_damping_ratio
        al, rb, j = p.gear_ratio, p.base_lever, p.column_inertia
        amat = np.array(
            [
                [-k / c, a / c, 0, 0, al * k / c, al],
                [
                    4 * a * beta * k / (ve * c),
                    -4 * beta * (a * a + cp * c) / (ve * c),
                    4 * beta / ve,
                    0,
                    -4 * a * beta * al * k / (ve * c),
                    -4 * a * beta * al / ve,
                ],
                [0, 0, 0, 1, 0, 0],
                [0, 0, -(wn**2), -2 * xi * wn, 0, 0],
                [0, 0, 0, 0, 0, 1],
                [0, al * rb**2 * a / j, 0, 0, 0, 0],
            ]
        )
        bmat = np.array([[0.0], [0.0], [0.0], [ci * wn**2], [0.0], [0.0]])
        if rigid:  # drop x_p (= alpha x_b): the pressure drives the column through the crank
            amat = np.array(
                [
                    [-4 * beta * cp / ve, 4 * beta / ve, 0, 0, -4 * a * beta * al / ve],
                    [0, 0, 1, 0, 0],
                    [0, -(wn**2), -2 * xi * wn, 0, 0],
                    [0, 0, 0, 0, 1],
                    [al * rb**2 * a / j, 0, 0, 0, 0],
                ]
            )
            bmat = bmat[1:]
            scales = scales[1:]
        q = np.diag([1.0 / s**2 for s in scales])
        r = np.array([[1.0 / self.geometry.current_limit**2]])
        gain, _, poles = ct.lqr(amat, bmat, q, r)
        gain = np.asarray(gain).ravel()
        self.gain = np.concatenate([[0.0], gain]) if rigid else gain
        self.closed_loop_poles = poles
        self.valve_flow_gain = ci
        self.area = a

    def current(
        self,
        angle,
        rate,
        acceleration,
        piston,
        piston_rate,
        loadcell_torque,
        model_torque,
        dt,
        shift=0.0,
        bias=0.0,
        state=None,
    ) -> float:
        """``state``: (p [Pa], q_i [m^3/s], q_i' [m^3/s^2], theta [rad], theta' [rad/s])
        measured; ``shift``/``bias``: the static compensation's (:class:`StaticCompensation`)."""
        g = self.geometry
        p, qi, dqi, theta, dtheta = state
        rb, al = g.base_lever, g.gear_ratio
        xb_ref, vb_ref = rb * angle, rb * rate
        # the pressure that statically carries the link force (the load cell) is not an error
        p_ref = -loadcell_torque / (g.piston_per_angle * self.area)
        e = (
            piston - al * xb_ref - shift,
            p - p_ref,
            qi - self.area * al * vb_ref,
            dqi - self.area * al * rb * acceleration,
            rb * theta - xb_ref,
            rb * dtheta - vb_ref,
        )
        feedback = 0.0
        for k_j, e_j in zip(self.gain, e, strict=True):  # left to right, as the native loop sums
            feedback = feedback + float(k_j) * e_j
        i = g.piston_per_angle * rate / self.flow_gain - feedback + bias
        return _sat(i, g.current_limit)
