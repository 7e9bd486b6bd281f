"""Figures of merit of the Part A experiments (rise/settling time, overshoot, sine gain and
lag, spool time to peak, pressure extremes), from their tables."""

from __future__ import annotations

import math

import numpy as np

from ffstwin.qtg.response_metrics import sine_fit, step_metrics, time_to_peak
from ffstwin.sim.scenarios.part_a import Experiment

__all__ = ["experiment_metrics"]


def experiment_metrics(exp: Experiment, table: dict[str, np.ndarray]) -> dict:
    """Figures of merit of one experiment (SI; times in s, phase in deg)."""
    t, x = table["t"], table["piston_position"]
    spool = table["spool_position"]
    out = {
        "figure": exp.figure,
        "spool_time_to_peak": time_to_peak(t, spool),
        "spool_peak": float(spool[np.argmax(np.abs(spool))]),
        "peak_pressure_a": float(table["pressure_a"].max()),
        "min_pressure_a": float(table["pressure_a"].min()),
        "peak_pressure_b": float(table["pressure_b"].max()),
        "min_pressure_b": float(table["pressure_b"].min()),
    }
    if exp.kind == "open_loop":
        out.update(
            current=exp.current,
            final_piston_position=float(x[-1]),
            final_piston_velocity=float(table["piston_velocity"][-1]),
            peak_flow_a=float(table["flow_a"][np.argmax(np.abs(table["flow_a"]))]),
        )
    elif exp.kind == "step":
        out.update(step_metrics(t, x, exp.amplitude))
    elif exp.kind == "pulse":
        out.update(
            {
                f"rise_{k}": v
                for k, v in step_metrics(t, x, exp.amplitude).items()
                if k in ("rise_time", "overshoot_percent", "peak_time")
            }
        )
        fall = step_metrics(t, x, 0.0, start=exp.amplitude, t_step=exp.pulse_width)
        out.update({f"fall_{k}": v for k, v in fall.items() if k in ("rise_time", "settling_time")})
    elif exp.kind == "sine":
        t_fit = 2.0 / exp.frequency
        amp_ref, ph_ref = sine_fit(t, np.array([exp.reference(s) for s in t]), exp.frequency, t_fit)
        amp, ph = sine_fit(t, x, exp.frequency, t_fit)
        lag = math.degrees((ph_ref - ph + math.pi) % (2 * math.pi) - math.pi)
        out.update(
            frequency=exp.frequency,
            amplitude_ratio=amp / amp_ref,
            gain_db=20 * math.log10(amp / amp_ref),
            phase_lag_deg=lag,
            time_delay=lag / 360.0 / exp.frequency,
        )
    return out
