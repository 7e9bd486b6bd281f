"""The QTG report's figures, one set per section, drawn from the section's JSON ``data`` alone
(:func:`ffstwin.qtg.report.qtg_report`), so the page shows what ``report.json`` holds.

Each ``*_figures`` function returns (caption, matplotlib ``Figure``) pairs; the HTML writer
encodes them. A section without data (its runs failed) has no figures.
"""

from __future__ import annotations

import numpy as np

from ffstwin.visualization.plots import pyplot

__all__ = ["section_figures"]


def _control_dynamics(data: dict):
    runs = [r for r in data.get("runs", []) if "+" in r["label"]] or data.get("runs", [])
    if not runs:
        return []
    fig, ax = pyplot().subplots(1, len(runs), figsize=(5.5 * len(runs), 3.8), squeeze=False)
    for a, run in zip(ax[0], runs, strict=True):
        a.plot(run["t_model"], run["model_deg"], "k-", lw=1.2, label="feel model (Eq 24/25)")
        a.plot(run["t"], run["column_deg"], "C3--", lw=1.2, label="column twin")
        a.set_title(run["label"], fontsize=9)
        a.set_xlabel("time [s]")
        a.set_ylabel("column angle [deg]")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return [("Free response after the release (the -30 % releases mirror these).", fig)]


def _control_statics(data: dict):
    sweeps = data.get("sweeps", [])
    if not sweeps:
        return []
    model = data["model"]
    fig, ax = pyplot().subplots(1, len(sweeps), figsize=(5.5 * len(sweeps), 3.8), squeeze=False)
    for a, sweep in zip(ax[0], sweeps, strict=True):
        a.plot(model["angle_deg"], model["force_n"], "k-", lw=1.2, label="feel model alone")
        a.plot(sweep["angle_deg"], sweep["force_n"], "C0--", lw=1.2, label="column twin")
        a.set_title(f"{sweep['label']} linkage", fontsize=9)
        a.set_xlabel("column angle [deg]")
        a.set_ylabel("grip force [N]")
        a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return [("Grip force against column angle over the 40 s sweep.", fig)]


def _frequency_response(data: dict):
    points = data.get("points", {})
    if not points:
        return []
    fig, ax = pyplot().subplots(2, 1, figsize=(9, 7), sharex=True)
    for i, (dof, by_label) in enumerate(points.items()):
        for label, p in by_label.items():
            style = "-" if label == "qtg" else "--"
            f, g = np.array(p["f_hz"]), np.array(p["gain_db"])
            ax[0].semilogx(f, g, style, color=f"C{i}", label=f"{dof} ({label})")
            ax[1].semilogx(f, p["phase_deg"], style, color=f"C{i}")
            bad = ~np.array(p["settled"], dtype=bool)
            ax[0].plot(f[bad], g[bad], "o", mfc="none", color=f"C{i}")
    ax[0].axhspan(-1, 1, color="g", alpha=0.1, label="+/-1 dB")
    ax[0].axhline(3, color="r", lw=0.8, ls=":", label="+3 dB")
    ax[0].axvline(2, color="g", lw=0.6, ls=":")
    ax[1].axhline(-90, color="k", lw=0.6, ls=":")
    ax[0].set_ylabel("gain [dB]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel("frequency [Hz]")
    for a in ax:
        a.grid(alpha=0.3, which="both")
    ax[0].legend(fontsize=7, ncol=3)
    return [("Actual over commanded pose (solid: QTG amplitude, dashed: a third of it; open "
             "circles: points that did not settle).", fig)]  # fmt: skip


def _turn_around(data: dict):
    traces = data.get("traces", [])
    if not traces:
        return []
    tol = data["tolerance_g"]
    fig, ax = pyplot().subplots(len(traces), 1, figsize=(9, 2.2 * len(traces) + 0.6),
                                sharex=True, squeeze=False)  # fmt: skip
    for a, tr in zip(ax[:, 0], traces, strict=True):
        t0 = tr["t"][0]
        a.plot(np.subtract(tr["t"], t0), tr["residual_g"], "C0-", lw=0.7)
        for x in tr["reversals"]:
            a.axvspan(x - t0 - 0.1, x - t0 + 0.1, color="0.85", lw=0)
        a.axhline(tol, color="r", ls=":", lw=0.8)
        a.axhline(-tol, color="r", ls=":", lw=0.8)
        a.set_ylabel(f"{tr['dof']} [g]")
        a.grid(alpha=0.3)
    ax[-1, 0].set_xlabel("time in the fit window [s]")
    return [("Acceleration less the ideal sine's; grey: +/-0.1 s around each velocity reversal, "
             "red: the tolerance.", fig)]  # fmt: skip


def _repeatability(data: dict):
    traces = data.get("traces", [])
    if not traces:
        return []
    fig, ax = pyplot().subplots(1, 1, figsize=(9, 3.5))
    for i, tr in enumerate(traces):
        for k, dev in enumerate(tr["deviation_g"], start=2):
            ax.plot(tr["t"], dev, color=f"C{i}", ls="-" if k == 2 else "--", lw=0.9,
                    label=f"{tr['dof']}: repetition {k} vs 1")  # fmt: skip
    ax.axhline(data["tolerance_g"], color="r", ls=":", label="tolerance")
    ax.set_xlabel("time in the burst [s]")
    ax.set_ylabel("largest PRP specific-force difference [g]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=2)
    return [("Each repetition's PRP specific force against the first's (largest of 3 axes).",
             fig)]  # fmt: skip


def _transport_delay(data: dict):
    traces = data.get("traces", [])
    if not traces:
        return []
    fig, ax = pyplot().subplots(1, 1, figsize=(9, 3.5))
    for i, tr in enumerate(traces):
        ax.plot(np.multiply(tr["t"], 1e3), tr["response"], color=f"C{i}", lw=1.0,
                label=tr["dof"])  # fmt: skip
        if tr["delay_ms"] is not None:
            ax.plot([tr["delay_ms"]], [0.05], "o", color=f"C{i}", ms=4)
    ax.axhline(0.05, color="k", ls=":", lw=0.6)
    ax.axvline(data["budget_ms"], color="r", ls=":", label="Level C/D budget")
    ax.set_xlim(-20, 1.5 * data["budget_ms"])
    ax.set_xlabel("time from the command step [ms]")
    ax.set_ylabel("pose change / step [-]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, ncol=4)
    return [("The platform's response to the command step; dots: 5 % onset.", fig)]


def _omct(data: dict):
    if not data.get("mca"):
        return []
    from ffstwin.visualization.omct_plots import omct_figure

    return [("Gain and phase per response: the filters' analytic response, the algorithm alone "
             "and the twin.", omct_figure(data))]  # fmt: skip


_FIGURES = {
    "control-dynamics": _control_dynamics,
    "control-statics": _control_statics,
    "motion-frequency-response": _frequency_response,
    "turn-around": _turn_around,
    "repeatability": _repeatability,
    "transport-delay": _transport_delay,
    "omct": _omct,
}


def section_figures(section: dict) -> list[tuple[str, object]]:
    """(caption, ``Figure``) pairs of one report section (from its ``name`` and ``data``)."""
    return _FIGURES[section["name"]](section["data"])
