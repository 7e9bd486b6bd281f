"""The QTG report's motion-system sections (Part 60 Appendix A, tests 3.a-3.c and 4.a).

Part 60 sets numbers for two of them (3.c repeatability +/-0.05 g, 4.a transport delay 100 ms
for Level C/D); 3.a and 3.b are "based on simulator capability", so the report holds them to
the motion system's design targets, each named with its reason:

* **motion-frequency-response** (3.a): per DOF at the QTG amplitude, gain peak <= +3 dB over
  0.1-20 Hz, |gain| <= 1 dB to 2 Hz, lag at 1 Hz < 10 deg, every point settled, no run failed
  (:data:`ffstwin.qtg.motion_frequency_response.TARGETS`);
* **turn-around** (3.b): the acceleration noise at the velocity reversals of a 0.5 Hz sine in
  each linear DOF at most 0.05 g, the only acceleration tolerance Part 60 gives the motion
  system (3.c's), applied to the bump a reversal leaves;
* **repeatability** (3.c): the PRP specific force of three repetitions of a 1 Hz burst in each
  linear DOF within +/-0.05 g of the first;
* **transport-delay** (4.a): a 3 mm / 3 mrad step at the motion command input to 5 % of the
  platform's response, per DOF, within the 100 ms Level C/D budget; that budget is the whole
  chain's (host to motion), so a pass is necessary, not sufficient, and the share is reported.

A run that leaves the model's domain (a chamber cavitating under a mistuned servo) fails its
section and is listed; the others still run.
"""

from __future__ import annotations

import numpy as np

from ffstwin.errors import RunInterrupted, SimulationError
from ffstwin.qtg.report_config import ReportConfig, criterion, section_result
from ffstwin.qtg.report_control import series

__all__ = ["motion_frequency_response", "turn_around", "repeatability", "transport_delay"]

LINEAR_DOFS = ("surge", "sway", "heave")
G0 = 9.81
TURN_AROUND_TOLERANCE_G = 0.05
TARGET_WHY = (
    "motion-system design target (Part 60 3.a: 'based on simulator capability', no "
    "numeric tolerance)"
)


def _scale_text(config: ReportConfig) -> str:
    if config.actuators == "electric":
        return f"electric jacks, their servos' position gain x{config.servo_gain_scale:g}"
    return f"jack servo position gain KP x{config.servo_gain_scale:g}"


def motion_frequency_response(config: ReportConfig) -> dict:
    """The frequency-response section (module doc) of ``config``'s motion base, as JSON."""
    from ffstwin.qtg.motion_frequency_response import (
        AMPLITUDES,
        TARGETS,
        design_targets,
        frequency_response,
    )

    fr = frequency_response(
        config.motion_dofs,
        config.frequencies_hz,
        config.motion(),
        amplitudes={k: AMPLITUDES[k] for k in config.amplitudes},
        refine=config.refine,
    )
    targets, summary = design_targets(fr), fr.summary()
    criteria, points = [], {}
    for dof in config.motion_dofs:
        tg, pts = targets[dof], fr.points[dof]["qtg"]
        if not pts:
            criteria.append(criterion(f"{dof}: points measured", 0, False, ">= 1", TARGET_WHY))
            continue
        criteria += [
            criterion(f"{dof}: gain peak [dB]", tg["peak_gain_db"], tg["peak"],
                      f"<= +{TARGETS['peak_gain_db']:g} dB", TARGET_WHY),
            _banded(f"{dof}: |gain| to {TARGETS['flat_to_hz']:g} Hz [dB]", tg["flat_max_abs_db"],
                    tg["flat"], f"<= {TARGETS['flat_db']:g} dB", tg["band_hz"]),
            _banded(f"{dof}: phase lag at 1 Hz [deg]", tg["lag_at_1hz_deg"], tg["lag_at_1hz"],
                    f"< {TARGETS['lag_at_1hz_deg']:g} deg", tg["band_hz"]),
            criterion(f"{dof}: points settled", f"{sum(p.settled for p in pts)} of {len(pts)}",
                      tg["settled"], "all", "a gain is a steady-state figure only once settled"),
        ]  # fmt: skip
        s = summary[dof]
        criteria.append(
            criterion(
                f"{dof}: -90 deg phase at [Hz]",
                s["qtg"]["phase_90_frequency_hz"],
                True,
                "-",
                "reported only (None: not inside the band)",
                judged=False,
            )
        )
        if s.get("amplitude_spread_db") is not None:
            criteria.append(
                criterion(
                    f"{dof}: gain spread between amplitudes [dB]",
                    s["amplitude_spread_db"],
                    True,
                    "-",
                    "reported only: a nonlinearity",
                    judged=False,
                )
            )
        points[dof] = {}
        for label in config.amplitudes:
            if fr.points[dof][label]:
                f, g, ph = fr.series(dof, label)
                settled = [bool(p.settled) for p in fr.points[dof][label]]
                points[dof][label] = {"f_hz": f.tolist(), "gain_db": g.tolist(),
                                      "phase_deg": ph.tolist(), "settled": settled}  # fmt: skip
    errors = [m for messages in fr.failures.values() for m in messages]
    basis = (
        f"Each DOF alone ({', '.join(config.motion_dofs)}), steady-state sines "
        f"{min(config.frequencies_hz):g}-{max(config.frequencies_hz):g} Hz at "
        f"{_amplitude_text(config.amplitudes)}, {_scale_text(config)}; actual vs commanded "
        "pose. Part 60 3.a records the response; "
        "the design targets judge it: peak <= +3 dB, +/-1 dB to 2 Hz, lag at 1 Hz < 10 deg."
    )
    return section_result("motion-frequency-response", criteria, {"points": points}, basis,
                          errors)  # fmt: skip


def _amplitude_text(labels) -> str:
    """The measured amplitudes in words (``AMPLITUDES`` labels: qtg, third)."""
    words = {"qtg": "the QTG amplitude", "third": "a third of it"}  # ReportConfig checks them
    return " and ".join(words[label] for label in labels)


def _banded(name: str, measured, passed, tolerance: str, band) -> dict:
    """A target judged where the measured band reaches it, else reported as not measured."""
    if passed is None:
        return criterion(name, None, True, f"not judged: band {band[0]:g}-{band[1]:g} Hz",
                         TARGET_WHY, judged=False)  # fmt: skip
    return criterion(name, measured, passed, tolerance, TARGET_WHY)


def turn_around(config: ReportConfig) -> dict:
    """The turn-around section (module doc) of ``config``'s motion base, as JSON."""
    from ffstwin.qtg import motion_tests

    cfg = config.motion()
    criteria, traces, errors = [], [], []
    for dof in LINEAR_DOFS:
        trace: dict = {}
        try:
            r = motion_tests.turn_around(dof, config=cfg, trace=trace)
        except RunInterrupted:  # a Ctrl-C stops the report, it is no failed run
            raise
        except SimulationError as err:
            errors.append(f"{dof}: {err}")
            continue
        peak = r.get("turnaround_peak_noise_g")
        criteria.append(
            criterion(
                f"{dof} {r['frequency_hz']:g} Hz: acceleration noise at the reversals [g]",
                peak,
                peak is not None and peak <= TURN_AROUND_TOLERANCE_G,
                f"<= {TURN_AROUND_TOLERANCE_G:g} g",
                "Part 60 3.b sets none ('based on simulator capability'); held to 3.c's "
                "+/-0.05 g, the only acceleration tolerance it gives the motion system",
            )
        )
        criteria.append(
            criterion(
                f"{dof}: rms acceleration noise over 3 periods [m/s^2]",
                r["rms_noise"],
                True,
                "-",
                f"reported only (the sine's peak acceleration: "
                f"{r['ideal_peak_acceleration']:.3g} m/s^2)",
                judged=False,
            )
        )
        t, residual = series(trace["t"], trace["residual"] / G0, limit=1500)
        traces.append({"dof": dof, "t": t, "residual_g": residual,
                       "reversals": [float(x) for x in trace["reversals"]]})  # fmt: skip
    basis = (
        f"A 0.5 Hz sine at the rated amplitude in each linear DOF, {_scale_text(config)}: the "
        "platform's acceleration (second difference of its pose) less the ideal sine's, its "
        "peak within 0.1 s of each velocity reversal."
    )
    data = {"traces": traces, "tolerance_g": TURN_AROUND_TOLERANCE_G}
    return section_result("turn-around", criteria, data, basis, errors)


def repeatability(config: ReportConfig) -> dict:
    """The repeatability section (module doc) of ``config``'s motion base, as JSON."""
    from ffstwin.qtg import motion_tests

    cfg = config.motion()
    criteria, traces, errors = [], [], []
    for dof in LINEAR_DOFS:
        trace: dict = {}
        try:
            r = motion_tests.repeatability(dof, config=cfg, trace=trace)
        except RunInterrupted:  # a Ctrl-C stops the report, it is no failed run
            raise
        except SimulationError as err:
            errors.append(f"{dof}: {err}")
            continue
        criteria.append(
            criterion(
                f"{dof} {r['frequency_hz']:g} Hz x{r['repeats']}: PRP specific force, largest "
                "difference from the first repetition [g]",
                r["max_deviation_g"],
                r["passed"],
                f"<= {r['tolerance_g']:g} g",
                "14 CFR Part 60 App. A 3.c: +/-0.05 g of platform linear acceleration",
            )
        )
        f = trace["traces"]
        deviation = [np.abs(f[k] - f[0]).max(axis=1) / G0 for k in range(1, len(f))]
        t, *dev = series(trace["t"], *deviation)
        traces.append({"dof": dof, "t": t, "deviation_g": dev})
    basis = (
        f"A 1 Hz, 3-period burst (raised-cosine edges) three times in one run in each linear "
        f"DOF, {_scale_text(config)}; the PRP accelerometer's repetitions compared."
    )
    data = {"traces": traces, "tolerance_g": 0.05}
    return section_result("repeatability", criteria, data, basis, errors)


def transport_delay(config: ReportConfig) -> dict:
    """The transport-delay section (module doc) of ``config``'s motion base, as JSON."""
    from ffstwin.qtg import motion_tests

    cfg = config.motion()
    budget_ms = 1e3 * motion_tests.TRANSPORT_DELAY_BUDGET
    criteria, traces, errors = [], [], []
    for dof in config.motion_dofs:
        trace: dict = {}
        try:
            r = motion_tests.transport_delay(dof, config=cfg, trace=trace)
        except RunInterrupted:  # a Ctrl-C stops the report, it is no failed run
            raise
        except SimulationError as err:
            errors.append(f"{dof}: {err}")
            continue
        delay = r["transport_delay_ms"]
        criteria.append(
            criterion(
                f"{dof}: step to 5 % of the response [ms]",
                delay,
                delay is not None and delay <= budget_ms,
                f"<= {budget_ms:g} ms",
                "14 CFR Part 60 Level C/D: 100 ms for the whole chain; the motion system's part "
                "is measured here (necessary, not sufficient)",
            )
        )
        criteria.append(
            criterion(
                f"{dof}: step to 50 % [ms]",
                r["half_step_ms"],
                True,
                "-",
                "reported only",
                judged=False,
            )
        )
        t, y = series(trace["t"], trace["response"])
        traces.append({"dof": dof, "t": t, "response": y, "delay_ms": delay})
    basis = (
        f"A 3 mm (3 mrad) step at the motion command input from neutral, {_scale_text(config)}; "
        "the delay is the time to 5 % of the step in the platform's pose."
    )
    data = {"traces": traces, "budget_ms": budget_ms}
    return section_result("transport-delay", criteria, data, basis, errors)
