"""``ffstwin qtg omct``: the Objective Motion Cueing Test as ``omct.json`` and Bode plots."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.qtg.omct import RESPONSES, omct
from ffstwin.visualization.omct_plots import plot_omct

__all__ = ["run_omct"]


def run_omct(out: str | Path, preset: str = "simona", washout: str = "classical",
             twin: bool = True) -> dict:  # fmt: skip
    """Run the OMCT of ``preset`` (and ``washout``) and write ``out/omct.json`` and
    ``out/omct.png``; returns the result with ``files``."""
    from ffstwin.sim.motion.washout_tuning import load_preset
    from ffstwin.washout.adaptive import ADAPTIVE
    from ffstwin.washout.classical import PRESETS

    params = PRESETS[preset] if preset in PRESETS else load_preset(preset)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result = omct(params, ADAPTIVE if washout == "adaptive" else None, twin=twin)
    result["preset"], result["washout"] = preset, washout
    result["files"] = {"json": str(out / "omct.json"), "plot": str(out / "omct.png")}
    (out / "omct.json").write_text(json.dumps(result, indent=2))
    plot_omct(result, out / "omct.png")
    return result


def summary_lines(result: dict) -> list[str]:
    """One line per response: gain at the lowest, 1 rad/s and highest frequency."""
    w = result["frequencies_rad_s"]
    k1 = min(range(len(w)), key=lambda i: abs(w[i] - 1.0))
    lines = []
    for name in RESPONSES:
        parts = []
        for key in ("mca", "twin"):
            if key in result:
                d = result[key][name]
                parts.append(
                    f"{key} "
                    + " ".join(
                        f"{d['gain'][i]:.3g}/{d['phase_deg'][i]:+.0f}" for i in (0, k1, len(w) - 1)
                    )  # fmt: skip
                )
        lines.append(f"  {name:12s} " + "   ".join(parts))
    return lines
