"""``ffstwin part-a``: run the experiments (sim), judge them (qtg), write CSV per experiment,
metrics.json, PNG plots, .rrd, .mp4 (visualization)."""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from ffstwin.qtg.part_a_metrics import experiment_metrics
from ffstwin.sim.recording import LoadedLog
from ffstwin.sim.scenarios.part_a import CSV_COLUMNS, EXPERIMENTS, experiment_table, run_experiment
from ffstwin.sim.tables import write_csv
from ffstwin.visualization.plots import plot_comparison, plot_ehv_step_response, plot_open_loop

__all__ = ["reproduce_part_a", "SERIES_GROUPS"]

SERIES_GROUPS = {
    "pressures [Pa]": ("pressure_a", "pressure_b"),
    "flows [m^3/s]": ("flow_a", "flow_b"),
    "spool [m]": ("spool_position",),
    "current [A]": ("current",),
    "piston [m, m/s]": ("piston_position", "piston_velocity", "reference"),
}
# the rerun recording of a 50 ms - 1 s transient at 10 kHz: every signal at every sample, the
# rig's poses at 2 kHz (100 of a 50 ms step)
POSE_RATE_HZ = 2000.0


def _write_figures(out: Path, tables: dict[str, dict[str, np.ndarray]]) -> dict[str, str]:
    """The open-loop step plots and the Fig 12-16 comparisons of the runs in ``tables``."""
    files = {}
    for name, tab in tables.items():
        if EXPERIMENTS[name].kind == "open_loop":
            files[f"{name}.png"] = str(plot_open_loop(name, tab, out / f"{name}.png"))
    figures = (
        (
            "fig14_position_step.png",
            "Cylinder position step, 10 mm (Fig 14)",
            ("position_step_simple", "position_step_pid"),
        ),
        (
            "fig15_pulse.png",
            "Pulse response, 10 mm for 100 ms (Fig 15)",
            ("pulse_simple", "pulse_pid"),
        ),
        (
            "fig16_sine.png",
            "Sinusoidal response, 5 mm at 5 Hz (Fig 16)",
            ("sine_simple", "sine_pid"),
        ),
    )
    for fname, title, pair in figures:
        have = [n for n in pair if n in tables]
        if have:
            exp = EXPERIMENTS[have[0]]
            t = tables[have[0]]["t"]
            ref = (t, np.array([exp.reference(s) for s in t]))
            files[fname] = str(
                plot_comparison(title, {n: tables[n] for n in have}, out / fname, ref)
            )
    steps = [n for n in ("position_step_simple", "position_step_pid") if n in tables]
    if steps:
        files["fig12_13_ehv_step.png"] = str(
            plot_ehv_step_response({n: tables[n] for n in steps}, out / "fig12_13_ehv_step.png")
        )
    return files


def reproduce_part_a(
    out: str | Path,
    names: Sequence[str] | None = None,
    rerun_path: str | Path | None = None,
    video_path: str | Path | None = None,
    video_experiment: str = "position_step_pid",
    video_slowdown: float = 10.0,
    plots: bool = True,
) -> dict:
    """Run the Part A experiments and write everything into ``out``.

    Args:
        out: output directory (created).
        names: experiments to run (default: all of ``EXPERIMENTS``).
        rerun_path, video_path: also write a rerun recording / an MP4 replay there.
        video_experiment: the experiment the MP4 shows (the first one run if it was not run).
        video_slowdown: video seconds per simulated second.
        plots: write the PNG figures (False for sweeps: CSV, metrics and logs only).

    Returns:
        {"metrics": per-experiment metrics, "files": written paths}.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(names or EXPERIMENTS)
    logs: dict[str, LoadedLog] = {}
    tables: dict[str, dict[str, np.ndarray]] = {}
    metrics: dict[str, dict] = {}
    files: dict[str, str] = {}
    for name in names:
        exp = EXPERIMENTS[name]
        log = run_experiment(exp, log_path=out / "logs" / f"{name}.h5")
        logs[name] = log
        tab = experiment_table(log)
        tables[name] = tab
        metrics[name] = experiment_metrics(exp, tab)
        files[f"{name}.csv"] = str(write_csv(out / f"{name}.csv", tab, CSV_COLUMNS))
        files[f"logs/{name}.h5"] = str(out / "logs" / f"{name}.h5")
    (out / "metrics.json").write_text(json.dumps(metrics, indent=2, sort_keys=True))
    files["metrics.json"] = str(out / "metrics.json")
    if plots:
        files.update(_write_figures(out, tables))
    if rerun_path is not None:
        from ffstwin.visualization.rerun_stream import write_rrd

        runs = {}
        for n in names:
            sig = dict(tables[n])
            if EXPERIMENTS[n].reference is not None:
                sig["reference"] = np.array([EXPERIMENTS[n].reference(s) for s in sig["t"]])
            runs[n] = (logs[n], sig)
        files["rrd"] = str(write_rrd(rerun_path, runs, series_groups=SERIES_GROUPS,
                                     full_rate=CSV_COLUMNS + ("reference",),
                                     view_rate=POSE_RATE_HZ))  # fmt: skip
    if video_path is not None:
        from ffstwin.visualization.video import render_mp4

        chosen = video_experiment if video_experiment in logs else names[0]
        files["mp4"] = str(
            render_mp4(
                out / "logs" / f"{chosen}.h5",
                video_path,
                "side",
                slowdown=video_slowdown,
                log=logs[chosen],
            )
        )
    return {"metrics": metrics, "files": files}
