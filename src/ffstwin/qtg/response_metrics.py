"""Time-response figures of merit: step (rise, settling, overshoot), sine (gain, phase), peaks."""

from __future__ import annotations

import numpy as np

__all__ = ["step_metrics", "sine_fit", "time_to_peak"]


def step_metrics(
    t: np.ndarray,
    y: np.ndarray,
    target: float,
    start: float = 0.0,
    t_step: float = 0.0,
    settle_band: float = 0.02,
) -> dict:
    """Rise time (10-90 %), settling time (``settle_band``), overshoot of a step response.

    Args:
        t, y: samples, shape (n,). target: commanded final value. start: initial value.
        t_step: time of the step [s]. settle_band: settling band, fraction of the step.

    Returns:
        dict with rise_time, settling_time, peak_time [s] (relative to t_step, None if not
        reached), overshoot_percent, final_value, steady_state_error.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    amp = target - start
    rel = (y - start) / amp
    after = t >= t_step

    def first(mask):
        idx = np.flatnonzero(mask & after)
        return None if idx.size == 0 else float(t[idx[0]] - t_step)

    t10, t90 = first(rel >= 0.1), first(rel >= 0.9)
    outside = np.flatnonzero(after & (np.abs(rel - 1.0) > settle_band))
    if outside.size and outside[-1] == len(t) - 1:
        settling = None
    elif outside.size:
        settling = float(t[outside[-1] + 1] - t_step)
    else:
        settling = 0.0
    k_peak = int(np.argmax(np.where(after, rel, -np.inf)))
    return {
        "rise_time": None if t10 is None or t90 is None else t90 - t10,
        "settling_time": settling,
        "peak_time": float(t[k_peak] - t_step),
        "overshoot_percent": float(max(0.0, rel[k_peak] - 1.0) * 100.0),
        "final_value": float(y[-1]),
        "steady_state_error": float(target - y[-1]),
    }


def sine_fit(t: np.ndarray, y: np.ndarray, frequency: float, t_start: float) -> tuple[float, float]:
    """Least-squares amplitude and phase [rad] of y ~ a sin(2 pi f t + phi) + c after t_start.

    Uses whole periods only, so a constant offset does not leak into the fit.
    """
    t = np.asarray(t, float)
    y = np.asarray(y, float)
    periods = np.floor((t[-1] - t_start) * frequency + 1e-9)
    if periods < 1:
        raise ValueError("sine_fit needs at least one whole period after t_start")
    sel = (t >= t_start) & (t <= t_start + periods / frequency)
    w = 2 * np.pi * frequency * t[sel]
    basis = np.column_stack([np.sin(w), np.cos(w), np.ones_like(w)])
    (a, b, _), *_ = np.linalg.lstsq(basis, y[sel], rcond=None)
    return float(np.hypot(a, b)), float(np.arctan2(b, a))


def time_to_peak(t: np.ndarray, y: np.ndarray, fraction: float = 0.999) -> float:
    """First time |y| reaches ``fraction`` of its maximum [s]."""
    a = np.abs(np.asarray(y, float))
    return float(np.asarray(t)[np.flatnonzero(a >= fraction * a.max())[0]])
