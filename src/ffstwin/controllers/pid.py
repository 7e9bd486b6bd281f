"""Part A position servos: simple feedback and tuned PID (thesis sections 6.2-6.3, Figs 14-16).

The servo controller outputs the valve coil current (thesis section 2.3: "the servo
controller outputs electrical current"), saturated at the torque motor's I_sat, with
anti-windup by conditional integration (the integrator holds while the output is
saturated and the error would drive it further into saturation).

Gains are in SI: position error [m] -> current [A]. The thesis gives no numbers, only
that the tuned controller is proportional-dominant with zero derivative gain ("an
adequate response could be obtained by tuning the proportional gain alone"); the presets
below are sized from the rig's velocity gain K_v = (X_lim/I_sat) * w * C_d sqrt(Ps/rho) / A_p
= 2.15 m/s per A at no load:

* ``SIMPLE_FEEDBACK``: kp = 20 A/m, loop gain 43 1/s, a 23 ms first-order lag.
* ``TUNED_PID``: kp = 120 A/m (loop gain 259 1/s; the linear loop with the spool's second
  order crosses over at 298 rad/s, below the spool's 534 rad/s, with 49 deg of phase margin),
  ki = 2000 A/(m s) to remove the spring-load offset, kd = 0.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ffstwin.validation import check_range

__all__ = [
    "PidGains",
    "PidController",
    "SIMPLE_FEEDBACK",
    "TUNED_PID",
    "PID_STATE",
    "PID_PARAM",
]

# Activations of the PID servo (ahead of the EHV's status and hydraulic states in the twin).
PID_STATE = {
    name: i
    for i, name in enumerate(
        ("valve_command", "integral", "derivative", "last_measurement", "has_last")
    )
}
PID_PARAM = {
    name: i
    for i, name in enumerate(("kp", "ki", "kd", "output_limit", "derivative_filter_time", "period"))
}
_U, _I, _D, _L, _H = (
    PID_STATE[k]
    for k in ("valve_command", "integral", "derivative", "last_measurement", "has_last")
)
_KP, _KI, _KD, _LIM, _TF, _T = (PID_PARAM[k] for k in PID_PARAM)


@dataclass(frozen=True)
class PidGains:
    """PID position-servo gains.

    Attributes:
        kp: proportional gain [A/m].
        ki: integral gain [A/(m s)].
        kd: derivative gain [A s/m], on the measurement (no derivative kick).
        output_limit: symmetric output saturation [A] (I_sat = 133.2 mA by default).
        derivative_filter_time: first-order filter time constant of the derivative [s].
    """

    kp: float
    ki: float = 0.0
    kd: float = 0.0
    output_limit: float = 6.66 * 20e-3  # A, I_sat (App B)
    derivative_filter_time: float = 5e-4  # s

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "kp", self.kp, "A/m", 0.0, 1e9)
        check_range(o, "ki", self.ki, "A/(m s)", 0.0, 1e12)
        check_range(o, "kd", self.kd, "A s/m", 0.0, 1e6)
        check_range(o, "output_limit", self.output_limit, "A", 0.0, 100.0, low_open=True)
        check_range(
            o, "derivative_filter_time", self.derivative_filter_time, "s", 0.0, 1.0, low_open=True
        )

    def packed(self, period: float) -> np.ndarray:
        """Parameter row (``PID_PARAM``) for sample period ``period`` [s]."""
        return np.array(
            [self.kp, self.ki, self.kd, self.output_limit, self.derivative_filter_time, period]
        )


SIMPLE_FEEDBACK = PidGains(kp=20.0)
TUNED_PID = PidGains(kp=120.0, ki=2000.0, kd=0.0)


class PidController:
    """Discrete PID with output saturation and conditional-integration anti-windup.

    The same compiled :func:`~ffstwin.controllers.pid_kernel.pid_sample` runs natively inside
    the twin's MuJoCo step.

    Args:
        gains: the gains.
        period: sample period [s].
    """

    def __init__(self, gains: PidGains, period: float):
        self.gains = gains
        self.period = check_range(
            type(self).__name__, "period", period, "s", 0.0, 1.0, low_open=True
        )
        self._params = gains.packed(self.period)
        self.state = np.zeros(len(PID_STATE))
        self.saturated = False

    def reset(self) -> None:
        self.state[:] = 0.0
        self.saturated = False

    @property
    def integral(self) -> float:
        return float(self.state[_I])

    def update(self, reference: float, measurement: float) -> float:
        """One sample: returns the saturated output current [A]."""
        from ffstwin.controllers.pid_kernel import pid_sample

        out = pid_sample(self._params, self.state, float(reference), float(measurement))
        g = self.gains
        unsat = g.kp * (reference - measurement) + g.ki * self.state[_I] + g.kd * self.state[_D]
        self.saturated = abs(out) >= g.output_limit and abs(unsat) > g.output_limit
        return out
