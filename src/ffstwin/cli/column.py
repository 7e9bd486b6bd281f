"""``ffstwin column``: run a follower scheme on an input; CSV, metrics.json, plot, log, .rrd,
.mp4."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.errors import SimulationError
from ffstwin.qtg.column_metrics import column_metrics
from ffstwin.sim.column.host import HOST_SCENARIOS, host_scenario
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation
from ffstwin.sim.recording import LoadedLog, StateLog
from ffstwin.sim.tables import write_csv
from ffstwin.visualization.column_plots import plot_column

__all__ = ["run_column"]

COLUMN_SERIES = {
    "model vs column [rad]": ("model_angle", "column_position"),
    "load cell and pilot [N]": ("loadcell_force", "pilot_force"),
    "pressure difference [Pa]": ("pressure_difference",),
    "valve current [A]": ("valve_current",),
}


def run_column(
    scheme: str,
    input_name: str,
    linkage: str,
    out: str | Path,
    rerun_path=None,
    video_path=None,
    feel: str = "eq24",
    plots: bool = True,
    position_gain_scale: float = 1.0,
) -> dict:
    """Run a follower ``scheme`` on an input with a linkage and write its outputs into ``out``.

    Args:
        scheme: follower (``SCHEMES``). input_name: ``trim-step``, ``pilot-step`` or ``release``.
        linkage: ``compliant`` or ``rigid``. feel: ``eq24`` or ``forward-aft``.
        out: output directory (created).
        rerun_path, video_path: also write a rerun recording / an MP4 replay there.
        plots: write the PNG plot (False for sweeps).
        position_gain_scale: the follower's position gain times this (a mistuned loop).

    Returns:
        {"metrics", "files"}. On a failure the CSV, log and metrics up to it are still written
        and the :class:`SimulationError` is re-raised with ``recording`` set.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = ColumnConfig(scheme=scheme, linkage=linkage, position_gain_scale=position_gain_scale)
    name = f"{scheme}_{input_name}_{linkage}" + ("" if feel == "eq24" else f"_{feel}")
    files = {}
    with ColumnSimulation(cfg) as cs:
        log = StateLog(cs.model, cs.spec.to_xml(), {"run": name, "ehv_actuators": ["cylinder"]})
        failure, host_metrics = None, None
        try:
            if feel == "forward-aft":
                from ffstwin.controllers.feel import forward_aft_default
                from ffstwin.sim.column.run import _input_profile

                pilot, trim, duration = _input_profile(input_name, cfg)
                model = forward_aft_default(cfg.feel)
                rec = cs.run_custom(pilot, trim, duration, feel=model, log=log)
            elif input_name in HOST_SCENARIOS:
                rec, host_metrics = host_scenario(input_name, cs, log=log)
            else:
                rec = cs.run(input_name, log=log)
        except SimulationError as err:
            failure, rec = err, err.partial
        metrics = (
            column_metrics(
                input_name, rec, cfg, cs.model.opt.timestep, cs.params.supply.supply_pressure
            )
            if failure is None
            else failure.as_summary()
        )
        metrics["feel"] = feel
        if host_metrics is not None:
            metrics["host"] = host_metrics
        cols = rec.columns()
        files["csv"] = str(write_csv(out / f"{name}.csv", cols))
        files["log"] = str(log.save(out / f"{name}.h5"))
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float))
        files["metrics"] = str(out / "metrics.json")
        if plots:
            files["plot"] = str(
                plot_column(
                    rec, f"{scheme} follower, {input_name}, {linkage} linkage", out / f"{name}.png"
                )
            )
        loaded = LoadedLog(
            model=cs.model, model_xml=log.model_xml, states=log.states.copy(), meta=log.meta
        )
    if failure is not None:
        failure.recording = files["log"]
        raise failure
    if rerun_path is not None:
        from ffstwin.visualization.rerun_stream import write_rrd

        files["rrd"] = str(
            write_rrd(
                rerun_path, {name: (loaded, cols)}, series_groups=COLUMN_SERIES, full_rate=cols
            )
        )
    if video_path is not None:
        from ffstwin.visualization.video import render_mp4

        files["mp4"] = str(render_mp4(files["log"], video_path, "side", slowdown=2.0, log=loaded))
    return {"metrics": metrics, "files": files}
