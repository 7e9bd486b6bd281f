"""The end-stop feel study plot: force-position loops per setting."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ffstwin.visualization.plots import pyplot, save_figure

__all__ = ["plot_end_stop_loops"]


def plot_end_stop_loops(name: str, results: list[dict], path: Path) -> Path:
    """Pilot-force and load-cell loops over the column angle, one curve per setting, as PNG."""
    fig, ax = pyplot().subplots(1, 2, figsize=(12, 5))
    for r in results:
        platform = r.get("platform", "none")
        label = f"{name}={r['setting'][name]:g}" + ("" if platform == "none" else f", {platform}")
        style = "--" if platform == "moving" else "-"
        a = np.degrees(np.array(r["loop"]["angle"]))
        ax[0].plot(a, r["loop"]["pilot_force"], style, label=label)
        ax[1].plot(a, r["loop"]["loadcell_force"], style, label=label)
    for a, ylabel in zip(ax, ("pilot force [N]", "load cell [N]"), strict=True):
        a.axvline(math.degrees(results[0]["stop_angle_rad"]), color="k", ls=":", lw=0.8)
        a.set_xlabel("column angle [deg]")
        a.set_ylabel(ylabel)
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    ax[0].set_title(f"end-stop feel ({results[0]['stop']} stop): force-position loops")
    return save_figure(fig, path)
