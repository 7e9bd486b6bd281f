"""Matplotlib figures of the Part A reproduction (thesis Figs 12-16), written as PNG.

matplotlib is imported on the first plot (:func:`pyplot`), not with the module, so runs
that write no plots (``--no-plots``, the tests) do not pay for it; and only its object API
(``Figure`` on an Agg canvas), not ``matplotlib.pyplot``, whose import alone costs about as
much as a short run. Lines are drawn from at most ``MAX_POINTS`` samples each.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path

import numpy as np

__all__ = [
    "pyplot",
    "save_figure",
    "decimate",
    "plot_open_loop",
    "plot_comparison",
    "plot_ehv_step_response",
]

Table = Mapping[str, np.ndarray]
MS = 1e3
MPA = 1e-6
LPM = 6e4  # m^3/s -> L/min


MAX_POINTS = 2000  # per line: a PNG a few hundred pixels wide shows no more


class _Figures:
    """The two pyplot calls the plots make (``subplots``, ``close``), on matplotlib's object
    API: a ``Figure`` on a headless Agg canvas, no global figure registry."""

    @staticmethod
    def subplots(nrows: int = 1, ncols: int = 1, figsize=None, **kw):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        fig = Figure(figsize=figsize)
        FigureCanvasAgg(fig)
        return fig, fig.subplots(nrows, ncols, **kw)

    @staticmethod
    def close(fig) -> None:
        fig.clear()


def pyplot() -> _Figures:
    """The figure factory the plots use (``subplots``/``close``, as pyplot's)."""
    return _Figures()


def decimate(*arrays: np.ndarray, limit: int = MAX_POINTS) -> tuple[np.ndarray, ...]:
    """Every k-th sample of each array (same k), so that at most ``limit`` are drawn."""
    n = len(arrays[0])
    step = max(1, -(-n // limit))
    return tuple(np.asarray(a)[::step] for a in arrays)


def save_figure(fig, path: Path, dpi: int = 110, tight: bool = True) -> Path:
    """Lay out ``fig`` (``tight``: by matplotlib's tight layout, which draws it once more),
    write it to ``path`` (directory created) and release it."""
    path.parent.mkdir(parents=True, exist_ok=True)
    if tight:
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


def plot_comparison(
    title: str,
    runs: Mapping[str, Table],
    path: Path,
    reference: tuple[np.ndarray, np.ndarray] | None = None,
) -> Path:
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
