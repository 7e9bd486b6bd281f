"""The control-loading run plot: model and column angle, forces, pressure difference."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from ffstwin.visualization.plots import pyplot, save_figure

if TYPE_CHECKING:
    from ffstwin.sim.column.run import ColumnRecord

__all__ = ["plot_column"]


def plot_column(rec: ColumnRecord, title: str, path: Path) -> Path:
    """Model and column angle, load cell and pilot force, pressure difference of a run, as PNG."""
    fig, ax = pyplot().subplots(3, 1, figsize=(9, 8), sharex=True)
    ax[0].plot(rec.t, np.degrees(rec.model_angle), "k:", label="feel model")
    ax[0].plot(rec.t, np.degrees(rec.column_position), label="column")
    ax[0].set_ylabel("angle [deg]")
    ax[0].set_title(f"control loading: {title}")
    ax[1].plot(rec.t, rec.loadcell_force, label="load cell")
    ax[1].plot(rec.t, rec.pilot_force, label="pilot force")
    ax[1].set_ylabel("force [N]")
    ax[2].plot(rec.t, rec.pressure_difference * 1e-6, label="p_A - p_B")
    ax[2].set_ylabel("[MPa]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend()
    return save_figure(fig, path, dpi=100)
