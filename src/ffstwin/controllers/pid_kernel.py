"""The compiled PID sample (:class:`~ffstwin.controllers.pid.PidController`, and natively
inside the MuJoCo step of a PID-servoed EHV actuator). Imported by the native build and by
the Python controller on its first sample; nothing at run time needs numba."""

from __future__ import annotations

from numba import njit

from ffstwin.controllers.pid import _D, _H, _I, _KD, _KI, _KP, _L, _LIM, _T, _TF, _U

__all__ = ["pid_sample"]


@njit
def pid_sample(p, s, reference, measurement):
    """One PID sample (``PID_PARAM`` row ``p``, ``PID_STATE`` states ``s`` updated in place).

    Output saturation at ``output_limit`` with conditional-integration anti-windup: the
    integrator holds while the output is saturated and the error would drive it further.

    Returns:
        the saturated output [A]; NaN propagates.
    """
    error = reference - measurement
    period = p[_T]
    if p[_KD] > 0.0:
        if s[_H] != 0.0:
            raw = -(measurement - s[_L]) / period
            a = period / (p[_TF] + period)
            s[_D] += a * (raw - s[_D])
        s[_L] = measurement
        s[_H] = 1.0
    unsat = p[_KP] * error + p[_KI] * s[_I] + p[_KD] * s[_D]
    candidate = s[_I] + error * period
    unsat_next = p[_KP] * error + p[_KI] * candidate + p[_KD] * s[_D]
    limit = p[_LIM]
    if (
        -limit <= unsat_next <= limit
        or (unsat_next > limit and error < 0)
        or (unsat_next < -limit and error > 0)
    ):
        s[_I] = candidate
        unsat = unsat_next
    output = min(max(unsat, -limit), limit)
    s[_U] = output
    return output
