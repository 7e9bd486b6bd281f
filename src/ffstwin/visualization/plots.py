"""Matplotlib figures of the Part A reproduction (thesis Figs 12-16), written as PNG.

matplotlib is imported on the first plot (:func:`pyplot`), not with the module, so runs
that write no plots (``--no-plots``, the tests) do not pay for it.
"""

from __future__ import annotations

import sys
from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = ["pyplot", "save_figure", "plot_open_loop", "plot_comparison", "plot_ehv_step_response"]

Table = Mapping[str, np.ndarray]
MS = 1e3
MPA = 1e-6
LPM = 6e4  # m^3/s -> L/min


def pyplot():
    """``matplotlib.pyplot``, imported on first use on the headless Agg backend.

    A pyplot the caller imported before (with its own backend) is used as it is.
    """
    if "matplotlib.pyplot" not in sys.modules:
        import matplotlib

        matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: Path, dpi: int = 110) -> Path:
    """Lay out ``fig``, write it to ``path`` (directory created) and close it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def plot_open_loop(name: str, tab: Table, path: Path) -> Path:
    """Current, spool, flows, pressures and piston motion of one open-loop step."""
    t = tab["t"] * MS
    fig, ax = pyplot().subplots(2, 2, figsize=(11, 7), sharex=True)
    a = ax[0, 0]
    a.plot(t, tab["spool_position"] * MS, label="spool position [mm]")
    a.plot(t, tab["current"] * MS / 100, "--", label="coil current [100 mA]")
    a.set_title(f"{name}: spool (Eq 2)")
    a.legend()
    a = ax[0, 1]
    a.plot(t, tab["flow_a"] * LPM, label="Q_A")
    a.plot(t, tab["flow_b"] * LPM, "--", label="Q_B")
    a.set_title("valve flows [L/min] (Eq 4-5)")
    a.legend()
    a = ax[1, 0]
    a.plot(t, tab["pressure_a"] * MPA, label="p_A")
    a.plot(t, tab["pressure_b"] * MPA, label="p_B")
    a.set_title("chamber pressures [MPa] (Eq 8-9)")
    a.set_xlabel("t [ms]")
    a.legend()
    a = ax[1, 1]
    a.plot(t, tab["piston_position"] * MS, label="X_p [mm]")
    a.plot(t, tab["piston_velocity"] * 10, "--", label="dX_p/dt [0.1 m/s]")
    a.set_title("piston (Eq 11)")
    a.set_xlabel("t [ms]")
    a.legend()
    for x in ax.flat:
        x.grid(alpha=0.3)
    return save_figure(fig, path)


def plot_comparison(title: str, runs: Mapping[str, Table], path: Path,
                    reference: tuple[np.ndarray, np.ndarray] | None = None) -> Path:
    """Piston position of several closed-loop runs (Figs 14-16), with the reference."""
    fig, ax = pyplot().subplots(2, 1, figsize=(9, 6.5), sharex=True)
    if reference is not None:
        ax[0].plot(reference[0] * MS, reference[1] * MS, "k:", label="reference")
    for name, tab in runs.items():
        ax[0].plot(tab["t"] * MS, tab["piston_position"] * MS, label=name)
        ax[1].plot(tab["t"] * MS, tab["current"] * MS, label=name)
    ax[0].set_ylabel("piston position [mm]")
    ax[0].set_title(title)
    ax[1].set_ylabel("valve current [mA]")
    ax[1].set_xlabel("t [ms]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend()
    return save_figure(fig, path)


def plot_ehv_step_response(runs: Mapping[str, Table], path: Path) -> Path:
    """Spool, flow (Fig 12) and chamber pressures (Fig 13) in the closed-loop step."""
    fig, ax = pyplot().subplots(3, 1, figsize=(9, 9), sharex=True)
    for name, tab in runs.items():
        t = tab["t"] * MS
        ax[0].plot(t, tab["spool_position"] * MS, label=name)
        ax[1].plot(t, tab["flow_a"] * LPM, label=f"{name} Q_A")
        ax[2].plot(t, tab["pressure_a"] * MPA, label=f"{name} p_A")
        ax[2].plot(t, tab["pressure_b"] * MPA, "--", label=f"{name} p_B")
    ax[0].set_ylabel("spool [mm]")
    ax[0].set_title("EHV in the position loop: spool and flow (Fig 12), pressures (Fig 13)")
    ax[1].set_ylabel("flow [L/min]")
    ax[2].set_ylabel("pressure [MPa]")
    ax[2].set_xlabel("t [ms]")
    for a in ax:
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return save_figure(fig, path)
