"""The QTG report's control-loading sections: the column twin's free response (control
dynamics) and its static sweep (control statics), judged by Part 60 on both linkages.

* **control-dynamics**: the release from 30 % of the throw, in both directions, on the
  compliant and the rigid linkage, against the exact Eq 24/25 model under the same input
  (:func:`ffstwin.qtg.column_metrics.column_metrics`): the Attachment 2 criteria, and the loop
  must neither settle into a limit cycle (p_A - p_B within 2 % of supply over the last 0.5 s)
  nor trip its oscillation monitor.
* **control-statics**: the 40 s force sweep stop to stop on both linkages against the feel model
  run alone (:mod:`ffstwin.qtg.control_static`): force, breakout and gradient tolerances, and
  no oscillation-monitor trip during the sweep.
"""

from __future__ import annotations

import math

import numpy as np

from ffstwin.errors import RunInterrupted, SimulationError
from ffstwin.qtg.report_config import ReportConfig, criterion, section_result

__all__ = ["control_dynamics", "control_statics", "series", "LINKAGES"]

LINKAGES = ("compliant", "rigid")
PLOT_POINTS = 600  # samples per plotted line kept in the report (a 900 px plot shows no more)
ATTACHMENT_2 = (
    "14 CFR Part 60 App. A Att. 2 ({kind} reference): against the exact Eq 24/25 model "
    "under the same release"
)
LIMIT_CYCLE_WHY = (
    "a settled loop leaves a flat p_A - p_B; the digital and LQR followers' limit cycles on "
    "the rigid linkage swung 70-100 % of supply (issue 9's bound: 2 %)"
)
TRIP_WHY = (
    "the monitor latches the channel off on three non-decaying cycles above 1 % of supply; "
    "a QTG input must not provoke it"
)
STATIC_WHY = (
    "14 CFR Part 60 Table A2A 2.a.1.a (pitch), against the feel model run alone on the "
    "same grip-force sweep"
)


def series(*arrays, limit: int = PLOT_POINTS) -> list[list[float]]:
    """Every k-th sample of each array (the same k), at most ``limit``, as JSON lists."""
    n = len(arrays[0])
    step = max(1, -(-n // limit))
    return [[float(v) for v in np.asarray(a)[::step]] for a in arrays]


def _trip(label: str, tripped_at: float | None, cause: str | None = None) -> dict:
    return criterion(
        f"{label}: control-loading monitors",
        "not tripped" if tripped_at is None else f"tripped at {tripped_at:.3f} s ({cause})",
        tripped_at is None,
        "never trips",
        TRIP_WHY,
    )


def control_dynamics(config: ReportConfig) -> dict:
    """The control-dynamics section (module doc) of ``config``'s column, as JSON."""
    from ffstwin.qtg.column_metrics import RELEASE_TIME, column_metrics
    from ffstwin.sim.column.run import ColumnSimulation, reference_model_response

    criteria, runs, errors = [], [], []
    for linkage in LINKAGES:
        for direction in (1.0, -1.0):
            cfg = config.column(linkage, direction)
            label = f"{linkage}, release from {cfg.deflection_fraction:+.0%} of the throw"
            try:
                with ColumnSimulation(cfg) as cs:
                    rec = cs.run("release")
                    dt, supply = cs.model.opt.timestep, cs.params.supply.supply_pressure
                m = column_metrics("release", rec, cfg, dt, supply)
            except RunInterrupted:  # a Ctrl-C stops the report, it is no failed run
                raise
            except SimulationError as err:
                errors.append(f"{label}: {err}")
                continue
            kind = m["part60"]["kind"]
            for c in m["part60"]["criteria"]:
                criteria.append(
                    criterion(
                        f"{label}: {c['name']}",
                        c["response"],
                        c["passed"],
                        c["tolerance"],
                        ATTACHMENT_2.format(kind=kind) if c["judged"] else "reported only",
                        reference=c["reference"],
                        judged=c["judged"],
                    )
                )
            lc = m["limit_cycle"]
            criteria.append(
                criterion(
                    f"{label}: p_A - p_B swing, last 0.5 s [% supply]",
                    100 * lc["ripple_fraction"],
                    not lc["detected"],
                    "<= 2 % of supply",
                    LIMIT_CYCLE_WHY,
                )
            )
            trip = m["oscillation_trip"]
            criteria.append(_trip(label, trip["time_s"], trip["cause"]))
            t_ref, ref = reference_model_response("release", cfg, dt)
            shown = rec.t >= RELEASE_TIME - 0.1
            keep = t_ref >= RELEASE_TIME - 0.1
            t, column = series(rec.t[shown], np.degrees(rec.column_position[shown]))
            t_model, model = series(t_ref[keep], np.degrees(ref[keep]))
            runs.append({"label": label, "t": t, "column_deg": column,
                         "t_model": t_model, "model_deg": model})  # fmt: skip
    basis = (
        f"The {config.scheme} follower (position gain x{config.follower_gain_scale:g}) released "
        "from 30 % of the throw both ways on both linkages; reference: the exact solution of "
        "the feel model (Eq 24/25) under the same input. Critically damped reference: 0.9 -> "
        "0.1 A_d within +/-10 % and no overshoot beyond 5 % A_d."
    )
    return section_result("control-dynamics", criteria, {"runs": runs}, basis, errors)


def control_statics(config: ReportConfig) -> dict:
    """The control-statics section (module doc) of ``config``'s column, as JSON."""
    from ffstwin.qtg.control_static import model_sweep, static_check, static_sweep
    from ffstwin.sim.column.run import ColumnConfig

    reference = ColumnConfig(scheme=config.scheme)
    model = model_sweep(reference)
    criteria, sweeps, errors = [], [], []
    for linkage in LINKAGES:
        cfg = config.column(linkage)
        try:
            sweep = static_sweep(cfg)
        except RunInterrupted:  # a Ctrl-C stops the report, it is no failed run
            raise
        except SimulationError as err:
            errors.append(f"{linkage}: {err}")
            continue
        result = static_check(sweep, model, reference.geometry.stop_angle)
        for c in result.criteria:
            criteria.append(
                criterion(
                    f"{linkage}: {c.name}",
                    c.response,
                    c.passed,
                    c.tolerance or "-",
                    STATIC_WHY if c.judged else "reported only",
                    reference=c.reference,
                    judged=c.judged,
                )
            )
        criteria.append(_trip(f"{linkage}, sweep", sweep.tripped_at, sweep.trip_cause))
        angle, force = series(np.degrees(sweep.angle), sweep.force)
        sweeps.append({"label": linkage, "angle_deg": angle, "force_n": force})
    model_angle, model_force = series(np.degrees(model.angle), model.force)
    basis = (
        f"The {config.scheme} follower (position gain x{config.follower_gain_scale:g}) under a "
        f"40 s triangle of grip force to {math.degrees(0.9 * reference.geometry.stop_angle):.1f}"
        " deg and back, both linkages, against the Eq 24/25 feel model alone: force within "
        "10 % or 5 lb (10-90 % of the throw), breakout within 2 lb, gradient within 10 %."
    )
    data = {"sweeps": sweeps, "model": {"angle_deg": model_angle, "force_n": model_force}}
    return section_result("control-statics", criteria, data, basis, errors)
