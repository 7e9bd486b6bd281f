"""``ffstwin feel-study end-stop``: JSON summary and force-position loops per setting."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.sim.studies.feel_study import end_stop_study, parse_sweep
from ffstwin.visualization.feel_plots import plot_end_stop_loops

__all__ = ["run_end_stop_study"]


def run_end_stop_study(
    sweep: str, out: str | Path, scheme: str = "velocity", plots: bool = True,
    workers: int = 1, cluster: str | None = None, platform: str = "none",
) -> dict:  # fmt: skip
    """Run the end-stop study of a ``NAME=v1,v2,...`` sweep and write its outputs into ``out``.

    Args:
        sweep: the swept parameter and its values (:func:`parse_sweep`).
        out: output directory (created).
        scheme: the follower.
        plots: write the PNG of the force-position loops (False for sweeps).
        workers, cluster: run the settings on local processes or a Dask cluster
            (:mod:`ffstwin.sim.studies.sweep`; the same numbers every way).
        platform: "none" (the column alone), "still", "moving" or "both" (the composed twin:
            :mod:`ffstwin.sim.studies.feel_study`).

    Returns:
        {"sweep": name, "summary": per-setting results without the loops, "files"}.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    name, values = parse_sweep(sweep)
    results = end_stop_study(name, values, scheme=scheme, workers=workers, cluster=cluster,
                             platform=platform)  # fmt: skip
    files = {}
    summary = [{k: v for k, v in r.items() if k != "loop"} for r in results]
    (out / "end_stop_study.json").write_text(
        json.dumps({"sweep": name, "platform": platform, "results": results}, indent=1)
    )
    files["json"] = str(out / "end_stop_study.json")
    if plots:
        files["plot"] = str(plot_end_stop_loops(name, results, out / "end_stop_loops.png"))
    return {"sweep": name, "summary": summary, "files": files}
