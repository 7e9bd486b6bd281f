"""``ffstwin feel-study end-stop``: JSON summary, the force-position loops per setting (whole
travel and at the stop) and the stop's contact force and penetration against time."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.sim.studies.feel_study import DEFAULT_SWEEP, SWEEPABLE, end_stop_study, parse_sweep
from ffstwin.visualization.feel_plots import plot_end_stop_contact, plot_end_stop_loops

__all__ = ["run_end_stop_study"]


def run_end_stop_study(
    sweep: str | None, out: str | Path, scheme: str = "velocity", plots: bool = True,
    workers: int = 1, cluster: str | None = None, platform: str = "none",
) -> dict:  # fmt: skip
    """Run the end-stop study of a ``NAME=v1,v2,...`` sweep and write its outputs into ``out``.

    Args:
        sweep: the swept parameter and its values (:func:`parse_sweep`); None runs
            ``DEFAULT_SWEEP`` (the stop time constants 0.002, 0.01, 0.03 s).
        out: output directory (created).
        scheme: the follower.
        plots: write the PNGs (False for sweeps): ``end_stop_loops.png`` (the loops, whole
            travel and zoomed at the stop) and, when a setting touched the contact stop,
            ``end_stop_contact.png`` (its force and penetration against time).
        workers, cluster: run the settings on local processes or a Dask cluster
            (:mod:`ffstwin.sim.studies.sweep`; the same numbers every way).
        platform: "none" (the column alone), "still", "moving" or "both" (the composed twin:
            :mod:`ffstwin.sim.studies.feel_study`).

    Returns:
        {"sweep": name, "summary": per-setting results without the loop and contact series,
        "files": {"json", "loops", "contact"} paths written}.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name, values = parse_sweep(DEFAULT_SWEEP if sweep is None else sweep)
    results = end_stop_study(name, values, scheme=scheme, workers=workers, cluster=cluster,
                             platform=platform)  # fmt: skip
    files = {}
    summary = [{k: v for k, v in r.items() if k not in ("loop", "contact")} for r in results]
    (out / "end_stop_study.json").write_text(
        json.dumps({"sweep": name, "platform": platform, "results": results}, indent=1)
    )
    files["json"] = str(out / "end_stop_study.json")
    if plots:
        unit = SWEEPABLE[name]
        files["loops"] = str(plot_end_stop_loops(name, results, out / "end_stop_loops.png", unit))
        if any(r["contact"]["contact_force_n"] for r in results):
            files["contact"] = str(
                plot_end_stop_contact(name, results, out / "end_stop_contact.png", unit)
            )
    return {"sweep": name, "summary": summary, "files": files}
