"""The OMCT Bode plots: each of the 10 responses' gain and phase, the configured filters'
analytic response, the cueing algorithm alone and the whole twin."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ffstwin.visualization.plots import pyplot, save_figure

__all__ = ["plot_omct", "omct_figure"]


def plot_omct(result: dict, path: Path) -> Path:
    """Gain (log, the response's units) over phase per response, from ``omct.json``'s dict,
    as PNG."""
    return save_figure(omct_figure(result), path)


def omct_figure(result: dict):
    """The figure of :func:`plot_omct` (a matplotlib ``Figure``, not yet laid out or saved);
    a result of fewer responses leaves the unused panels blank."""
    w = np.array(result["frequencies_rad_s"])
    names = list(result["mca"])
    fig, ax = pyplot().subplots(4, 5, figsize=(18, 11), sharex=True)
    for k, name in enumerate(names):
        row, col = 2 * (k // 5), k % 5
        g_ax, p_ax = ax[row, col], ax[row + 1, col]
        series = [("analytic", "-", "k"), ("mca", "o", "C0"), ("twin", "s", "C3")]
        for key, style, color in series:
            if key not in result or name not in result[key]:
                continue
            data = result[key][name]
            phase = np.degrees(np.unwrap(np.radians(data["phase_deg"])))
            label = {"analytic": "filters (analytic)", "mca": "algorithm", "twin": "twin"}[key]
            g_ax.loglog(w, data["gain"], style, color=color, ms=4, mfc="none", label=label)
            p_ax.semilogx(w, phase, style, color=color, ms=4, mfc="none")
        g_ax.set_title(f"{name}  [{result['units'][name]}]", fontsize=9)
        p_ax.set_ylabel("phase [deg]", fontsize=8)
        g_ax.grid(alpha=0.3, which="both")
        p_ax.grid(alpha=0.3, which="both")
        if k == 0:
            g_ax.legend(fontsize=7)
    for k in range(len(names), 10):
        ax[2 * (k // 5), k % 5].set_axis_off()
        ax[2 * (k // 5) + 1, k % 5].set_axis_off()
    for col in range(min(5, len(names))):
        ax[3 if col + 5 < len(names) else 1, col].set_xlabel("frequency [rad/s]")
    fig.suptitle("Objective Motion Cueing Test (ICAO 9625 Att. F): responses at the PRP")
    return fig
