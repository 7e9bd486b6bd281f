"""Motion-system tests (Part 60 Appendix A, tests 3.b-3.c): turn-around check and
repeatability of the hydraulic motion base twin (3.a, the frequency response, is
:mod:`ffstwin.qtg.motion_frequency_response`).

Part 60 sets no numeric tolerance on 3.a/3.b ("based on simulator capability", recorded);
repeatability (3.c) is +/-0.05 g of platform linear acceleration. Amplitudes are 10 % of
each DOF's excursion, reduced to the base's rated acceleration (0.6 g, 300 deg/s^2) where
10 % would exceed it, and above 2 Hz to a sixth of it (0.1 g, 50 deg/s^2): a vibration-level
input that measures the servo without driving the jacks into their force limits at the
oil-column resonances (6.9-19 Hz), where 0.6 g would need more than A * P_S.
"""

from __future__ import annotations

import math

import numpy as np

from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_frequency_response import qtg_config
from ffstwin.qtg.response_metrics import sine_fit
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile, sine_cue
from ffstwin.sim.scenarios.motion_profiles import rated_amplitude

__all__ = [
    "turn_around",
    "repeatability",
    "transport_delay",
    "leg_balance",
    "REPEATABILITY_TOLERANCE",
]

REPEATABILITY_TOLERANCE = 0.05 * 9.81  # m/s^2 (Part 60 3.c: +/-0.05 g)
G0 = 9.81


def _sine_profile(dof: str, amplitude: float, frequency: float, fade: float, fit_periods: int):
    """A sine after the fade and a one-period ramp; fit window after a further half period."""
    fit_start = fade + 1.5 / frequency
    return MotionProfile(
        f"sine-{dof}-{frequency:g}",
        fit_start + fit_periods / frequency,
        sine_cue(dof, amplitude, frequency, start=fade),
        events=((0.0, "fade_in"),),
    ), fit_start


def turn_around(
    dof: str = "surge",
    frequency: float = 0.5,
    config: MotionBaseConfig | None = None,
    trace: dict | None = None,
) -> dict:
    """Part 60 3.b: acceleration noise at the reversals of a low-frequency sine.

    The DOF's acceleration (second difference of the recorded pose at the motion rate)
    minus the ideal sine acceleration: peak within +/-0.1 s of each velocity reversal and RMS
    over the fit window; linear DOFs in m/s^2 (and g), angular in rad/s^2. ``trace``, if
    given, is filled with the fit window's ``t`` [s], ``residual`` (that difference) and the
    ``reversals`` [s].
    """
    cfg = qtg_config(config)
    a = rated_amplitude(dof, frequency)
    profile, fit_start = _sine_profile(dof, a, frequency, cfg.control.fade_time, fit_periods=3)
    with MotionBaseSimulation(cfg) as mb:
        rec = mb.run(profile)
    k = DOF_NAMES.index(dof)
    t, y = rec.t, rec.pose[:, k]
    dt = t[1] - t[0]
    acc = np.gradient(np.gradient(y, dt), dt)
    amp, ph = sine_fit(t, y, frequency, fit_start)
    w = 2 * math.pi * frequency
    ideal = -w * w * amp * np.sin(w * t + ph)
    sel = t >= fit_start
    sel[-2:] = False  # the one-sided differences at the end
    resid = (acc - ideal)[sel]
    ts = t[sel]
    # the velocity reversals w t + ph = pi / 2 + k pi in the window, at any frequency (a fixed
    # range of k missed those past k = 39: above 30 Hz, after the 0.5 s fade)
    m = np.arange(
        math.ceil((w * ts[0] + ph - np.pi / 2) / np.pi),
        math.floor((w * ts[-1] + ph - np.pi / 2) / np.pi) + 1,
    )
    reversals = (np.pi / 2 - ph + np.pi * m) / w
    near = np.zeros_like(ts, dtype=bool)
    for tr in reversals:
        near |= np.abs(ts - tr) <= 0.1
    peak = float(np.abs(resid[near]).max()) if near.any() else None
    if trace is not None:
        trace.update(t=ts, residual=resid, reversals=reversals)
    out = {
        "dof": dof,
        "frequency_hz": frequency,
        "amplitude": a,
        "unit": "m/s^2" if k < 3 else "rad/s^2",
        "turnaround_peak_noise": peak,
        "rms_noise": float(np.sqrt(np.mean(resid**2))),
        "reversals": int(len(reversals)),
        "ideal_peak_acceleration": float(w * w * amp),
    }
    if k < 3 and peak is not None:
        out["turnaround_peak_noise_g"] = peak / G0
    return out


def repeatability(
    dof: str = "surge",
    frequency: float = 1.0,
    repeats: int = 3,
    rest: float = 1.5,
    config: MotionBaseConfig | None = None,
    trace: dict | None = None,
) -> dict:
    """Part 60 3.c: the same input ``repeats`` times in one run (each after a different
    history); the largest difference of PRP specific force between repetitions [m/s^2, g].
    ``trace``, if given, is filled with ``t`` [s] from each burst's start and ``traces``, the
    PRP specific force of every repetition, shape (repeats, n, 3) [m/s^2]."""
    cfg = qtg_config(config)
    a = rated_amplitude(dof, frequency)
    burst = 3.0 / frequency
    period = burst + rest
    start = cfg.control.fade_time + 0.5
    k = DOF_NAMES.index(dof)

    def cue(t: float) -> np.ndarray:
        pose = np.zeros(6)
        tau = t - start
        if 0 < tau < repeats * period and (tau % period) < burst:
            s = tau % period
            # a sine burst under a raised-cosine window over its first and last period, so
            # displacement, velocity and acceleration all start and end at zero
            edge = min(s, burst - s) * frequency
            window = 0.5 * (1.0 - math.cos(math.pi * edge)) if edge < 1.0 else 1.0
            pose[k] = a * window * math.sin(2 * math.pi * frequency * s)
        return pose

    profile = MotionProfile(
        f"repeat-{dof}", start + repeats * period, cue, events=((0.0, "fade_in"),)
    )
    with MotionBaseSimulation(cfg) as mb:
        rec = mb.run(profile)
    n_period = int(round(period * cfg.motion_rate))
    n_burst = int(round(burst * cfg.motion_rate))
    i0 = int(round(start * cfg.motion_rate))
    traces = [
        rec.prp_specific_force[i0 + r * n_period : i0 + r * n_period + n_burst]
        for r in range(repeats)
    ]
    dev = max(float(np.abs(traces[r] - traces[0]).max()) for r in range(1, repeats))
    if trace is not None:
        trace.update(t=np.arange(n_burst) / cfg.motion_rate, traces=np.array(traces))
    return {
        "dof": dof,
        "frequency_hz": frequency,
        "amplitude": a,
        "repeats": repeats,
        "max_deviation": dev,
        "max_deviation_g": dev / G0,
        "tolerance_g": 0.05,
        "passed": bool(dev <= REPEATABILITY_TOLERANCE),
    }


TRANSPORT_DELAY_BUDGET = 0.100  # s: Part 60 Level C/D, the whole chain (host to motion)


def transport_delay(
    dof: str = "heave",
    step: float = 0.003,
    onset: float = 0.05,
    config: MotionBaseConfig | None = None,
    trace: dict | None = None,
) -> dict:
    """Transport delay of the motion system: a ``step`` [m or rad] at the motion command input
    (the cue, from neutral), to the onset of platform motion, the time the platform's pose in
    ``dof`` first passes ``onset`` of the step (linear interpolation between motion ticks;
    also the time to half the step; None if the platform never gets there in 0.5 s).
    Reported in ms and as a share of the Part 60 Level C/D budget of 100 ms for the whole
    chain (the motion system's part of it). ``trace``, if given, is filled with ``t`` [s] from
    the step and ``response``, the pose's change over the step [-], from 50 ms before it."""
    cfg = qtg_config(config)
    k = DOF_NAMES.index(dof)
    start = cfg.control.fade_time + 0.5

    def cue(t: float) -> np.ndarray:
        pose = np.zeros(6)
        if t >= start:
            pose[k] = step
        return pose

    profile = MotionProfile(f"delay-{dof}", start + 0.5, cue, events=((0.0, "fade_in"),))
    with MotionBaseSimulation(cfg) as mb:
        rec = mb.run(profile)
    i0 = int(np.searchsorted(rec.t, start))
    t, y = rec.t, (rec.pose[:, k] - rec.pose[i0, k]) / step  # from where the step found it

    def after_step(level: float) -> float | None:
        """Seconds from the step until y first reaches ``level`` (None: within the run, never)."""
        hits = np.flatnonzero((t > t[i0]) & (y >= level))
        if hits.size == 0:
            return None
        i = int(hits[0])
        return float(t[i - 1] + (level - y[i - 1]) / (y[i] - y[i - 1]) * (t[i] - t[i - 1])) - start

    delay, half = after_step(onset), after_step(0.5)
    if trace is not None:
        shown = t >= start - 0.05
        trace.update(t=t[shown] - start, response=y[shown])
    return {
        "dof": dof,
        "step": step,
        "onset_fraction": onset,
        "transport_delay_ms": None if delay is None else 1e3 * delay,
        "half_step_ms": None if half is None else 1e3 * half,
        "share_of_budget": None if delay is None else delay / TRANSPORT_DELAY_BUDGET,
    }


def leg_balance(
    dof: str = "heave", frequency: float = 0.5, config: MotionBaseConfig | None = None
) -> dict:
    """Leg balance: a symmetric motion (heave by default) at the QTG amplitude should move
    and load every jack alike. Per jack the steady-state extension and p_A - p_B (electric
    jacks: the jack force) sines (whole periods after 1.5 periods in); reported: each one's
    largest deviation from the six jacks' mean amplitude [%], and the spread of their phases
    [deg]."""
    from ffstwin.qtg.motion_frequency_response import qtg_amplitude

    cfg = qtg_config(config)
    a = qtg_amplitude(dof, frequency)
    profile, fit_start = _sine_profile(dof, a, frequency, cfg.control.fade_time, fit_periods=4)
    with MotionBaseSimulation(cfg) as mb:
        rec = mb.run(profile)
    out = {"dof": dof, "frequency_hz": frequency, "amplitude": a}
    signals = {"extension": rec.leg_length}
    if cfg.electric:  # the jack's force where it has no chambers
        signals["jack_force"] = rec.jack_force
    else:
        signals["pressure_difference"] = rec.pressure_a - rec.pressure_b
    for name, x in signals.items():
        fits = [sine_fit(rec.t, x[:, k], frequency, fit_start) for k in range(6)]
        amp = np.array([f[0] for f in fits])
        phase = np.degrees(np.unwrap([f[1] for f in fits]))
        out[f"{name}_amplitude_spread_percent"] = float(
            100 * np.max(np.abs(amp - amp.mean())) / amp.mean()
        )
        out[f"{name}_phase_spread_deg"] = float(phase.max() - phase.min())
    return out
