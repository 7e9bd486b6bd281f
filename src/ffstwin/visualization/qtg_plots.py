"""The motion-system frequency response plot (Bode, per DOF)."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

from ffstwin.visualization.plots import pyplot, save_figure

if TYPE_CHECKING:
    from ffstwin.qtg.motion_tests import FrequencyResponse

__all__ = ["plot_bode"]


def plot_bode(fr: FrequencyResponse, path: Path) -> Path:
    """Gain and phase of actual vs commanded pose over frequency, per DOF, as PNG."""
    fig, ax = pyplot().subplots(2, 1, figsize=(9, 8), sharex=True)
    for dof, f in fr.frequencies.items():
        ax[0].semilogx(f, fr.gain_db[dof], "o-", label=dof)
        ax[1].semilogx(f, fr.phase_deg[dof], "o-", label=dof)
    ax[0].axhspan(-1, 1, color="g", alpha=0.1, label="+/-1 dB")
    ax[0].set_ylabel("gain [dB]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].axhline(-90, color="k", lw=0.6, ls=":")
    ax[1].set_xlabel("frequency [Hz]")
    ax[0].set_title("motion system frequency response, actual vs commanded pose (Part 60 3.a)")
    for a in ax:
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize=8)
    return save_figure(fig, path)
