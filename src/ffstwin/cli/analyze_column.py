"""``ffstwin analyze column``: modes, Bode/margins, step responses and root locus of the
Appendix B control-loading models (thesis Figs 38, 41-44), and the closed-loop modes of the
twin itself, linearised, for every follower on both linkages.

**Gmax.** Appendix B reads it two ways: its parameter listing sets Gmax = 3253.96 N m/rad and
G = Gmax/2, so the open-loop load-cell path K1 Gmax A / I (Eq 41-42) carries 2G; its
state-space listing reassigns ``Gmax = Gmax/2; G = Gmax``, so the same term carries G. The
margins are reported for both; the verdicts use 2G - the largest spring rate the feel is
scheduled to, the higher open-loop gain, so the conservative reading (and the one whose
margins the thesis' Figs 42-44 show).
"""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import control as ct
import numpy as np

from ffstwin.controllers.linear import MODELS, ColumnLinearParams, linkage_frequency, modes
from ffstwin.visualization.column_analysis_plots import plot_column_analysis

__all__ = ["analyze_column"]


def analyze_column(
    out: str | Path, params: ColumnLinearParams | None = None, twin_modes: bool = True
) -> dict:
    """Write modes.json, margins.json, twin_modes.json and the plots into ``out``; returns the
    JSON content (``twin_modes``: also linearise the twin, ~2 s)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    p = params or ColumnLinearParams()
    systems = {name: build(p) for name, build in MODELS.items()}
    mode_table = {name: modes(s) for name, s in systems.items()}
    (out / "modes.json").write_text(json.dumps(mode_table, indent=2))
    margins = {}
    for name in ("rigid_open", "compliant_open"):
        margins[name] = _margins(systems[name])
    margins["gmax_used"] = "2G (Appendix B parameter listing)"
    # the state-space listing's reading, Gmax = G: the same margins with the smaller gain
    as_g = dataclasses.replace(p, max_spring_rate=p.spring_rate)
    margins["with_gmax_equal_g"] = {
        name: _margins(MODELS[name](as_g)) for name in ("rigid_open", "compliant_open")
    }
    margins["linkage_frequency_hz"] = linkage_frequency(p) / (2 * math.pi)
    (out / "margins.json").write_text(json.dumps(margins, indent=2))
    files = {"modes": str(out / "modes.json"), "margins": str(out / "margins.json")}

    files.update(plot_column_analysis(systems, p, out))
    twin = {}
    if twin_modes:
        from ffstwin.sim.column.linear import twin_modes as linearised
        from ffstwin.sim.column.run import SCHEMES

        for scheme in SCHEMES:
            for linkage in ("compliant", "rigid"):
                twin[f"{scheme}/{linkage}"] = [
                    [m.frequency, m.damping] for m in linearised(scheme, linkage)
                ]
        (out / "twin_modes.json").write_text(json.dumps(twin, indent=2))
        files["twin_modes"] = str(out / "twin_modes.json")
    return {"modes": mode_table, "margins": margins, "twin_modes": twin, "files": files}


def _margins(system) -> dict:
    # python-control: (gm, pm, sm, w at phase crossover, w at gain crossover, w of sm)
    gm, pm, _, w_180, w_0db, _ = ct.stability_margins(system)
    return {
        "gain_margin_db": float(20 * math.log10(gm)) if np.isfinite(gm) else None,
        "phase_crossover_hz": float(w_180 / (2 * math.pi)) if np.isfinite(w_180) else None,
        "phase_margin_deg": float(pm) if np.isfinite(pm) else None,
        "gain_crossover_hz": float(w_0db / (2 * math.pi)) if np.isfinite(w_0db) else None,
    }
