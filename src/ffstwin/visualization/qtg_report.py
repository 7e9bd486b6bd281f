"""``ffstwin qtg motion``: frequency response (Bode), turn-around and repeatability, as JSON + PNG."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.qtg.motion_tests import FREQUENCIES, FrequencyResponse, frequency_response, repeatability, turn_around
from ffstwin.visualization.plots import pyplot, save_figure

__all__ = ["plot_bode", "run_motion_qtg"]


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


def run_motion_qtg(out: str | Path, dofs=None, frequencies=None) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    from ffstwin.mjcf.stewart_kinematics import DOF_NAMES

    fr = frequency_response(dofs or DOF_NAMES, frequencies or FREQUENCIES)
    result = {"frequency_response": fr.to_json(), "turn_around": turn_around(), "repeatability": repeatability()}
    (out / "motion_qtg.json").write_text(json.dumps(result, indent=2))
    plot_bode(fr, out / "motion_frequency_response.png")
    return result
