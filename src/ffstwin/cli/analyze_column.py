"""``ffstwin analyze column``: modes, Bode/margins, step responses and root locus of the
Appendix B control-loading models (thesis Figs 38, 41-44)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import control as ct
import numpy as np

from ffstwin.controllers.linear import MODELS, ColumnLinearParams, linkage_frequency, modes
from ffstwin.visualization.column_analysis_plots import plot_column_analysis

__all__ = ["analyze_column"]


def analyze_column(out: str | Path, params: ColumnLinearParams | None = None) -> dict:
    """Write modes.json, margins.json and the plots into ``out``; returns the JSON content."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    p = params or ColumnLinearParams()
    systems = {name: build(p) for name, build in MODELS.items()}
    mode_table = {name: modes(s) for name, s in systems.items()}
    (out / "modes.json").write_text(json.dumps(mode_table, indent=2))
    margins = {}
    for name in ("rigid_open", "compliant_open"):
        # python-control: (gm, pm, sm, w at phase crossover, w at gain crossover, w of sm)
        gm, pm, _, w_180, w_0db, _ = ct.stability_margins(systems[name])
        margins[name] = {
            "gain_margin_db": float(20 * math.log10(gm)) if np.isfinite(gm) else None,
            "phase_crossover_hz": float(w_180 / (2 * math.pi)) if np.isfinite(w_180) else None,
            "phase_margin_deg": float(pm) if np.isfinite(pm) else None,
            "gain_crossover_hz": float(w_0db / (2 * math.pi)) if np.isfinite(w_0db) else None,
        }
    margins["linkage_frequency_hz"] = linkage_frequency(p) / (2 * math.pi)
    (out / "margins.json").write_text(json.dumps(margins, indent=2))
    files = {"modes": str(out / "modes.json"), "margins": str(out / "margins.json")}

    files.update(plot_column_analysis(systems, p, out))
    return {"modes": mode_table, "margins": margins, "files": files}
