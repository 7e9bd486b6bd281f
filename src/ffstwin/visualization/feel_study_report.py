"""``ffstwin feel-study end-stop``: JSON summary and force-position loops per setting."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from ffstwin.sim.feel_study import end_stop_study, parse_sweep
from ffstwin.visualization.plots import pyplot, save_figure

__all__ = ["run_end_stop_study", "plot_end_stop_loops"]


def plot_end_stop_loops(name: str, results: list[dict], path: Path) -> Path:
    """Pilot-force and load-cell loops over the column angle, one curve per setting, as PNG."""
    fig, ax = pyplot().subplots(1, 2, figsize=(12, 5))
    for r in results:
        label = f"{name}={r['setting'][name]:g}"
        a = np.degrees(np.array(r["loop"]["angle"]))
        ax[0].plot(a, r["loop"]["pilot_force"], label=label)
        ax[1].plot(a, r["loop"]["loadcell_force"], label=label)
    for a, ylabel in zip(ax, ("pilot force [N]", "load cell [N]")):
        a.axvline(math.degrees(results[0]["stop_angle_rad"]), color="k", ls=":", lw=0.8)
        a.set_xlabel("column angle [deg]")
        a.set_ylabel(ylabel)
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    ax[0].set_title(f"end-stop feel ({results[0]['stop']} stop): force-position loops")
    return save_figure(fig, path)


def run_end_stop_study(sweep: str, out: str | Path, scheme: str = "velocity", plots: bool = True) -> dict:
    """Run the end-stop study of a ``NAME=v1,v2,...`` sweep and write its outputs into ``out``.

    Args:
        sweep: the swept parameter and its values (:func:`parse_sweep`).
        out: output directory (created).
        scheme: the follower.
        plots: write the PNG of the force-position loops (False for sweeps).

    Returns:
        {"sweep": name, "summary": per-setting results without the loops, "files"}.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name, values = parse_sweep(sweep)
    results = end_stop_study(name, values, scheme=scheme)
    files = {}
    summary = [{k: v for k, v in r.items() if k != "loop"} for r in results]
    (out / "end_stop_study.json").write_text(json.dumps({"sweep": name, "results": results}, indent=1))
    files["json"] = str(out / "end_stop_study.json")
    if plots:
        files["plot"] = str(plot_end_stop_loops(name, results, out / "end_stop_loops.png"))
    return {"sweep": name, "summary": summary, "files": files}
