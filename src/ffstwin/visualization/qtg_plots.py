"""The motion-system frequency response plot (Bode, per DOF and amplitude)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ffstwin.visualization.plots import pyplot, save_figure

if TYPE_CHECKING:
    from ffstwin.qtg.motion_frequency_response import FrequencyResponse

__all__ = ["plot_bode"]


def plot_bode(fr: FrequencyResponse, path: Path) -> Path:
    """Gain and unwrapped phase of actual vs commanded pose, per DOF (solid: QTG amplitude,
    dashed: a third of it; open markers: points that did not settle), as PNG."""
    fig, ax = pyplot().subplots(2, 1, figsize=(9, 8), sharex=True)
    for i, (dof, by_label) in enumerate(fr.points.items()):
        color = f"C{i}"
        for label, pts in by_label.items():
            if not pts:
                continue
            f, g, ph = fr.series(dof, label)
            style = "-" if label == "qtg" else "--"
            ax[0].semilogx(f, g, style, color=color, label=f"{dof} ({label})")
            ax[1].semilogx(f, ph, style, color=color)
            bad = [k for k, p in enumerate(pts) if not p.settled]
            ax[0].plot(f[bad], g[bad], "o", mfc="none", color=color)
    ax[0].axhspan(-1, 1, color="g", alpha=0.1, label="+/-1 dB")
    ax[0].axhline(3, color="r", lw=0.6, ls=":", label="+3 dB")
    ax[0].set_ylabel("gain [dB]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].axhline(-90, color="k", lw=0.6, ls=":")
    ax[1].set_xlabel("frequency [Hz]")
    ax[0].set_title("motion system frequency response, actual vs commanded pose (Part 60 3.a)")
    for a in ax:
        a.grid(alpha=0.3, which="both")
    ax[0].legend(fontsize=7, ncol=2)
    return save_figure(fig, path)
