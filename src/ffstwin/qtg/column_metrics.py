"""Figures of merit of control-loading runs: Part 60 free-response check, load-cell ring."""

from __future__ import annotations

import numpy as np

from ffstwin.qtg.control_dynamics import analyse_free_response, compare_free_responses
from ffstwin.sim.column.run import ColumnConfig, ColumnRecord, reference_model_response

__all__ = ["ring_frequency", "limit_cycle", "column_metrics", "RELEASE_TIME"]

RELEASE_TIME = 1.0  # s, the pilot lets go in the "release" input
LIMIT_CYCLE_FRACTION = 0.02  # of supply, p_A - p_B peak to peak at the end of a run
RING_FLOOR_FRACTION = 0.01  # of the load-cell step: a smaller ring is not reported


def ring_frequency(
    t: np.ndarray,
    y: np.ndarray,
    start: float,
    stop: float,
    band=(5.0, 200.0),
    floor: float = 0.0,
) -> tuple[float | None, float]:
    """Dominant oscillation of ``y`` in [start, stop] after removing a smooth trend (a degree-7
    polynomial: the response itself): (frequency [Hz], peak-to-peak [units of y]).

    The frequency is the periodogram's peak inside ``band``, refined and confirmed by a
    least-squares sinusoid there; it is None - nothing rings - when the peak sits on the band's
    edge (a trend leaking in, not a ring: it read 5.19 and 20.05 Hz where nothing rang) or the
    sinusoid's peak-to-peak is under ``floor``. The peak-to-peak is the sinusoid's.
    """
    from scipy.signal import (
        periodogram,  # here, not at module top: scipy.signal takes ~1 s to import
    )

    sel = (t >= start) & (t <= stop)
    tt, yy = t[sel] - t[sel][0], y[sel]
    resid = yy - np.polyval(np.polyfit(tt, yy, 7), tt)
    fs = 1.0 / float(np.median(np.diff(tt)))
    f, p = periodogram(resid, fs=fs, nfft=1 << 16)
    m = np.flatnonzero((f >= band[0]) & (f <= band[1]))
    k = m[np.argmax(p[m])]
    peak = float(f[k])
    w = 2 * np.pi * peak
    basis = np.column_stack([np.sin(w * tt), np.cos(w * tt)])
    (a, b), *_ = np.linalg.lstsq(basis, resid, rcond=None)
    amplitude = 2.0 * float(np.hypot(a, b))
    edge = 1.0 / (tt[-1] if tt[-1] > 0 else 1.0)  # a periodogram bin of the window
    on_edge = peak - band[0] < edge or band[1] - peak < edge
    return (None if on_edge or amplitude < floor else peak), amplitude


def limit_cycle(
    t: np.ndarray, pressure_difference: np.ndarray, supply: float, window: float = 0.5
) -> dict:
    """What oscillates at the end of a run: the peak-to-peak of p_A - p_B over the last
    ``window`` seconds as a share of the supply, and the frequency it rings at. A settled
    loop leaves a flat pressure; a limit cycle (the digital and LQR followers on the rigid
    linkage rang at 55 and 115 Hz with 70-100 % of supply) shows here whatever the response
    did before. Detected at 2 % of supply (issue 9's bound)."""
    sel = t >= t[-1] - window
    ripple = float(np.ptp(pressure_difference[sel])) / supply
    detected = ripple > LIMIT_CYCLE_FRACTION
    frequency = None
    if detected:
        frequency, _ = ring_frequency(t, pressure_difference, t[-1] - window, t[-1], (1.0, 900.0))
    return {"detected": detected, "ripple_fraction": ripple, "frequency_hz": frequency}


def column_metrics(
    input_name: str,
    record: ColumnRecord,
    config: ColumnConfig,
    dt: float,
    supply_pressure: float | None = None,
) -> dict:
    """The run's figures; ``supply_pressure`` [Pa] (default the column actuator's) scales the
    limit-cycle check."""
    if supply_pressure is None:
        from ffstwin.sim.column.run import column_actuator_params

        supply_pressure = column_actuator_params().supply.supply_pressure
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
    out["limit_cycle"] = limit_cycle(record.t, record.pressure_difference, supply_pressure)
    tripped = record.tripped is not None and bool(np.any(record.tripped > 0))
    out["oscillation_trip"] = {
        "tripped": tripped,
        "time_s": float(record.t[np.argmax(record.tripped > 0)]) if tripped else None,
        # which monitor (the oscillation or the load-cell monitor's checks)
        "cause": trip_cause(record),
    }
    if input_name in ("pilot-step", "trim-step"):
        step = abs(float(np.mean(record.loadcell_force[record.t >= record.t[-1] - 0.2])))
        f, amp = ring_frequency(
            record.t, record.loadcell_force, 0.1, 0.7, floor=RING_FLOOR_FRACTION * step
        )
        out["loadcell_ring_hz"], out["loadcell_ring_peak_to_peak_n"] = f, amp
    if input_name == "release":
        t_ref, ref = reference_model_response(input_name, config, dt)
        a = analyse_free_response(t_ref[t_ref >= RELEASE_TIME], ref[t_ref >= RELEASE_TIME])
        sel = record.t >= RELEASE_TIME
        b = analyse_free_response(record.t[sel], record.column_position[sel])
        result = compare_free_responses(a, b)
        out["part60"] = result.to_json()
        out["free_response"] = {
            "kind": result.kind,
            **{
                f"{what}_{who}_s": getattr(r, what)
                for what in (
                    "time_to_first_zero",
                    "time_90_to_10",
                    "release_to_first_zero",
                    "release_to_10",
                )
                for who, r in (("model", a), ("column", b))
            },
            "overshoot_model_fraction": a.peak_overshoot / abs(a.initial_displacement),
            "overshoot_column_fraction": b.peak_overshoot / abs(b.initial_displacement),
        }
    return out


def trip_cause(record) -> str | None:
    """The control-loading trip's cause in ``record`` (a ``TRIP_CAUSES`` name), None if none."""
    return record.trip_cause_name
