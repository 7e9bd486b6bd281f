"""The figures of ``ffstwin analyze column``: open-loop Bode (Fig 38), step responses (Figs
41-44) and the root locus over the spring rate G, of the Appendix B models it is handed."""

from __future__ import annotations

import math
from pathlib import Path

import control as ct
import numpy as np

from ffstwin.controllers.linear import ColumnLinearParams, model_only, root_locus_over_spring_rate
from ffstwin.visualization.plots import pyplot, save_figure

__all__ = ["plot_column_analysis"]


def plot_column_analysis(systems: dict, p: ColumnLinearParams, out: Path) -> dict[str, str]:
    """Write bode_open_loop.png, step_responses.png and root_locus_G.png into ``out``.

    Args:
        systems: the models of :data:`ffstwin.controllers.linear.MODELS`, built.
        p: their parameters (the spring rate swept for the root locus is about theirs).

    Returns:
        figure name -> path written.
    """
    files: dict[str, str] = {}
    plt = pyplot()
    w = np.logspace(0, math.log10(2 * math.pi * 200), 600)
    fig, ax = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    for name in ("rigid_open", "compliant_open"):
        resp = ct.frequency_response(systems[name], w)
        ax[0].semilogx(w / (2 * math.pi), 20 * np.log10(np.abs(resp.magnitude.ravel())), label=name)
        ax[1].semilogx(w / (2 * math.pi), np.degrees(np.unwrap(resp.phase.ravel())), label=name)
    ax[0].axhline(0, color="k", lw=0.6)
    ax[1].axhline(-180, color="k", lw=0.6, ls=":")
    ax[0].set_ylabel("|delta / e_T| [dB]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel("frequency [Hz]")
    ax[0].set_title("open outer loop, e_T -> delta (Fig 38)")
    for a in ax:
        a.grid(alpha=0.3, which="both")
        a.legend()
    files["bode"] = str(save_figure(fig, out / "bode_open_loop.png"))

    t = np.linspace(0, 1.0, 4001)
    model = model_only(p)
    fig, ax = plt.subplots(2, 2, figsize=(12, 7), sharex=True)
    for col, (inp, title) in enumerate(
        ((0, "trim force step (Figs 41-42)"), (1, "pilot force step (Figs 43-44)"))
    ):
        for name in ("rigid_closed", "compliant_closed"):
            r = ct.step_response(systems[name], t, input=inp)
            y = r.outputs
            xb = y[0] if y.ndim == 2 else y[0, 0]
            ax[0, col].plot(t, xb / np.max(np.abs(xb)), label=f"{name} x_b (normalised)")
            ax[1, col].plot(t, (y[1] if y.ndim == 2 else y[1, 0]), label=f"{name} A p")
            ax[1, col].plot(t, (y[2] if y.ndim == 2 else y[2, 0]), "--", label=f"{name} load cell")
        rm = ct.step_response(model, t)
        ax[0, col].plot(t, rm.outputs.ravel() / np.max(np.abs(rm.outputs)), "k:", label="model")
        ax[0, col].set_title(title)
        ax[1, col].set_xlabel("t [s]")
        ax[1, col].set_ylabel("force [N] per unit step")
        for a in ax[:, col]:
            a.grid(alpha=0.3)
            a.legend(fontsize=7)
    files["steps"] = str(save_figure(fig, out / "step_responses.png"))

    rates = np.linspace(0.05, 2.0, 60) * p.max_spring_rate
    fig, ax = plt.subplots(1, 2, figsize=(12, 5))
    for a, compliant in zip(ax, (False, True), strict=True):
        loc = root_locus_over_spring_rate(p, rates, compliant=compliant)
        sc = a.scatter(
            loc.real.ravel(),
            loc.imag.ravel() / (2 * math.pi),
            c=np.repeat(rates, loc.shape[1]),
            s=6,
            cmap="viridis",
        )
        a.axvline(0, color="k", lw=0.6)
        a.set_xlim(-400, 50)
        a.set_ylim(0, 120)
        a.set_xlabel("Re [1/s]")
        a.set_ylabel("Im [Hz]")
        a.set_title(f"closed-loop poles over G, {'compliant' if compliant else 'rigid'} linkage")
        fig.colorbar(sc, ax=a, label="G [N m/rad]")
    files["root_locus"] = str(save_figure(fig, out / "root_locus_G.png"))
    return files
