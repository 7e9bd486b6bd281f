"""Figures of merit of control-loading runs: Part 60 free-response check, load-cell ring."""

from __future__ import annotations

import numpy as np

from ffstwin.qtg.control_dynamics import analyse_free_response, compare_free_responses
from ffstwin.sim.column_run import ColumnConfig, ColumnRecord, reference_model_response

__all__ = ["ring_frequency", "column_metrics", "RELEASE_TIME"]

RELEASE_TIME = 1.0  # s, the pilot lets go in the "release" input


def ring_frequency(
    t: np.ndarray, y: np.ndarray, start: float, stop: float, band=(5.0, 200.0)
) -> tuple[float, float]:
    """Dominant oscillation [Hz] of ``y`` in [start, stop] after removing a smooth trend, and its
    peak-to-peak amplitude; the trend is a degree-7 polynomial fit (the response itself)."""
    from scipy.signal import (
        periodogram,  # here, not at module top: scipy.signal takes ~1 s to import
    )

    sel = (t >= start) & (t <= stop)
    tt, yy = t[sel], y[sel]
    resid = yy - np.polyval(np.polyfit(tt - tt[0], yy, 7), tt - tt[0])
    fs = 1.0 / float(np.median(np.diff(tt)))
    f, p = periodogram(resid, fs=fs, nfft=1 << 16)
    m = (f >= band[0]) & (f <= band[1])
    return float(f[m][np.argmax(p[m])]), float(np.ptp(resid))


def column_metrics(input_name: str, record: ColumnRecord, config: ColumnConfig, dt: float) -> dict:
    out = {
        "input": input_name,
        "scheme": config.scheme,
        "linkage": config.linkage,
        "valve_current_max_a": float(np.abs(record.valve_current).max()),
        "pressure_difference_range_pa": [
            float(record.pressure_difference.min()),
            float(record.pressure_difference.max()),
        ],
        "model_tracking_error_max_rad": float(
            np.abs(record.column_position - record.model_angle).max()
        ),
    }
    if input_name in ("pilot-step", "trim-step"):
        f, amp = ring_frequency(record.t, record.loadcell_force, 0.1, 0.7)
        out["loadcell_ring_hz"], out["loadcell_ring_peak_to_peak_n"] = f, amp
    if input_name == "release":
        t_ref, ref = reference_model_response(input_name, config, dt)
        a = analyse_free_response(t_ref[t_ref >= RELEASE_TIME], ref[t_ref >= RELEASE_TIME])
        sel = record.t >= RELEASE_TIME
        b = analyse_free_response(record.t[sel], record.column_position[sel])
        result = compare_free_responses(a, b)
        out["part60"] = result.to_json()
        out["time_to_first_zero_model_s"] = a.time_to_first_zero
        out["time_to_first_zero_column_s"] = b.time_to_first_zero
    return out
