"""Steady-state sine response: the measurement behind a frequency-response QTG.

A gain read while the start transient still rings is the resonance's transient, not the
system's response (near a lightly damped mode the two differ by several dB). So a point is
measured in three steps:

1. run the sine for a settling time, then ``fit_periods`` (>= 4) whole periods;
2. fit ``a sin(wt) + b cos(wt) + c`` (least squares over whole periods, so an offset cannot
   leak in) to the command and to the response over those periods, and separately over the
   first and the second half of them;
3. the point is *settled* when the two halves agree (gain within ``tolerance_db``, phase
   within ``tolerance_deg``, or within three standard deviations of what the fit's residual
   alone would make them differ by, if that is more: noisy sensors read as noise, not as a
   transient); if they do not, the settling time doubles and the point is run again, up to
   ``max_settle``; a point that never settles is reported as such.

The residual of the fit (RMS over the response amplitude) is reported as the distortion: a
limit cycle, a cavitating jack or a ring at another frequency shows there.

:func:`measure` is independent of what it measures: it calls ``run(settle, periods)`` for the
time histories, so the same procedure is tested on an analytic second-order system
(``tests/test_sine_response.py``) and used on the twin (:mod:`ffstwin.qtg.motion_tests`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

__all__ = ["SineFit", "SinePoint", "fit_sine", "measure", "log_grid", "unwrap_deg"]


@dataclass(frozen=True)
class SineFit:
    """y ~ amplitude sin(w t + phase) + offset over a window of whole periods."""

    amplitude: float
    phase: float  # rad
    offset: float
    residual_rms: float


def fit_sine(t: np.ndarray, y: np.ndarray, frequency: float, t0: float, t1: float) -> SineFit:
    """Least-squares sine of ``frequency`` [Hz] over [t0, t1] (whole periods are the caller's
    choice; samples at both ends are included)."""
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    if np.count_nonzero(sel) < 8:
        raise ValueError(f"fit_sine: {np.count_nonzero(sel)} samples in [{t0:g}, {t1:g}] s")
    w = 2 * math.pi * frequency * t[sel]
    basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
    coef, *_ = np.linalg.lstsq(basis, y[sel], rcond=None)
    resid = y[sel] - basis @ coef
    return SineFit(
        float(np.hypot(coef[0], coef[1])),
        float(np.arctan2(coef[1], coef[0])),
        float(coef[2]),
        float(np.sqrt(np.mean(resid**2))),
    )


@dataclass(frozen=True)
class SinePoint:
    """One measured frequency: response vs command, and how far it can be trusted."""

    frequency: float  # Hz
    gain_db: float
    phase_deg: float  # response minus command, wrapped to (-180, 180]; negative = lag
    settled: bool  # the two halves of the window agree within the tolerances
    drift_db: float  # gain, second half minus first half
    drift_deg: float  # phase, second half minus first half
    distortion: float  # RMS residual of the response fit / response amplitude
    settle_time: float  # s of sine before the fit window
    window: tuple[float, float]  # s, the fit window
    amplitude_cmd: float
    amplitude: float


def _relative(cmd: SineFit, out: SineFit) -> tuple[float, float]:
    gain = 20 * math.log10(out.amplitude / cmd.amplitude)
    phase = (out.phase - cmd.phase + math.pi) % (2 * math.pi) - math.pi
    return gain, math.degrees(phase)


def measure(
    run: Callable[[float, int], tuple[np.ndarray, np.ndarray, np.ndarray, float]],
    frequency: float,
    fit_periods: int = 4,
    settle: float | None = None,
    max_settle: float = 40.0,
    tolerance_db: float = 0.05,
    tolerance_deg: float = 0.5,
) -> tuple[SinePoint, tuple[np.ndarray, np.ndarray, np.ndarray]]:
    """Measure one frequency; returns the point and the fit window's (t, command, response).

    Args:
        run: ``run(settle, periods) -> (t, command, response, t_fit)``: the time histories
            of a sine whose fit window of ``periods`` whole periods starts at ``t_fit``.
        frequency: Hz. fit_periods: whole periods fitted (>= 4; even, so halves are whole).
        settle: first settling time [s] (default: 3 periods, at least 1 s); doubled until the
            halves agree or it would exceed ``max_settle`` (then the point is unsettled).
    """
    if fit_periods < 4 or fit_periods % 2:
        raise ValueError(f"fit_periods must be an even number >= 4, got {fit_periods}")
    period = 1.0 / frequency
    settle = max(3 * period, 1.0) if settle is None else settle
    while True:
        t, cmd, y, t0 = run(settle, fit_periods)
        t1 = t0 + fit_periods * period
        tm = t0 + fit_periods // 2 * period
        whole_c, whole_y = fit_sine(t, cmd, frequency, t0, t1), fit_sine(t, y, frequency, t0, t1)
        g1, p1 = _relative(fit_sine(t, cmd, frequency, t0, tm), fit_sine(t, y, frequency, t0, tm))
        g2, p2 = _relative(fit_sine(t, cmd, frequency, tm, t1), fit_sine(t, y, frequency, tm, t1))
        drift_db = g2 - g1
        drift_deg = (p2 - p1 + 180.0) % 360.0 - 180.0
        # the halves' difference white residual alone would give: each half's amplitude and
        # phase scatter by (r / a) sqrt(2 / n_half) (relative, rad), their difference sqrt 2
        n_half = max(1, int(np.count_nonzero((t >= t0 - 1e-12) & (t <= tm + 1e-12))))
        scatter = 2.0 * whole_y.residual_rms / max(whole_y.amplitude, 1e-300) / math.sqrt(n_half)
        tol_db = max(tolerance_db, 3.0 * 20.0 / math.log(10.0) * scatter)
        tol_deg = max(tolerance_deg, 3.0 * math.degrees(scatter))
        settled = abs(drift_db) <= tol_db and abs(drift_deg) <= tol_deg
        if settled or 2 * settle > max_settle:
            break
        settle *= 2
    gain, phase = _relative(whole_c, whole_y)
    sel = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    point = SinePoint(
        frequency=frequency,
        gain_db=gain,
        phase_deg=phase,
        settled=settled,
        drift_db=drift_db,
        drift_deg=drift_deg,
        distortion=whole_y.residual_rms / whole_y.amplitude if whole_y.amplitude > 0 else math.inf,
        settle_time=settle,
        window=(t0, t1),
        amplitude_cmd=whole_c.amplitude,
        amplitude=whole_y.amplitude,
    )
    return point, (t[sel], cmd[sel], y[sel])


def log_grid(f_min: float, f_max: float, points: int) -> list[float]:
    """``points`` log-spaced frequencies from f_min to f_max [Hz], rounded to 4 digits."""
    return [float(f"{f:.4g}") for f in np.geomspace(f_min, f_max, points)]


def unwrap_deg(phase_deg) -> np.ndarray:
    """Phase over ascending frequency, unwrapped (no 360 deg jumps) and anchored so that the
    first point lies in (-180, 180]."""
    return np.degrees(np.unwrap(np.radians(np.asarray(phase_deg, dtype=float))))
