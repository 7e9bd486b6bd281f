"""``ffstwin qtg control-static`` and ``ffstwin qtg control-free``: the Part 60 control checks
of the column twin (static sweep; free response of every scheme on both linkages)."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.sim.tables import write_csv

__all__ = ["run_control_static", "run_control_free"]


def run_control_static(
    out: str | Path,
    scheme: str,
    linkage: str,
    spring_rate_scale: float = 1.0,
    feel: str = "eq24",
) -> dict:
    """The static sweep of the twin (its feel's spring rate times ``spring_rate_scale``; Eq 24
    or the forward/aft model) against the unscaled feel model; writes ``static_sweep.csv`` and
    ``control_static.json``."""
    from ffstwin.controllers.feel import forward_aft_default
    from ffstwin.qtg.control_static import model_sweep, scaled_feel, static_check, static_sweep
    from ffstwin.sim.column.run import ColumnConfig

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    reference = ColumnConfig(scheme=scheme, linkage=linkage)
    twin = scaled_feel(reference, spring_rate_scale)
    aft = feel == "forward-aft"
    sweep = static_sweep(twin, feel=forward_aft_default(twin.feel) if aft else None)
    model = model_sweep(reference, feel=forward_aft_default(reference.feel) if aft else None)
    result = static_check(sweep, model, reference.geometry.stop_angle)
    files = {
        "csv": str(
            write_csv(
                out / "static_sweep.csv",
                {"t": sweep.t, "force": sweep.force, "angle": sweep.angle, "rate": sweep.rate},
            )
        )
    }
    doc = {
        "scheme": scheme,
        "linkage": linkage,
        "feel": feel,
        "spring_rate_scale": spring_rate_scale,
    }
    doc.update(result.to_json())
    (out / "control_static.json").write_text(json.dumps(doc, indent=2))
    files["json"] = str(out / "control_static.json")
    return {"result": result, "files": files}


def run_control_free(out: str | Path, schemes=None) -> dict:
    """The release of every follower (or of ``schemes``) on both linkages against the exact
    Eq 24 model: the Part 60 free-response table; writes ``control_free.json``."""
    from ffstwin.qtg.column_metrics import column_metrics
    from ffstwin.sim.column.run import SCHEMES, ColumnConfig, ColumnSimulation

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    rows = []
    for scheme in schemes or SCHEMES:
        for linkage in ("compliant", "rigid"):
            cfg = ColumnConfig(scheme=scheme, linkage=linkage)
            with ColumnSimulation(cfg) as cs:
                rec = cs.run("release")
                m = column_metrics(
                    "release", rec, cfg, cs.model.opt.timestep, cs.params.supply.supply_pressure
                )
            rows.append(
                {
                    "scheme": scheme,
                    "linkage": linkage,
                    **m["free_response"],
                    "passed": m["part60"]["passed"] and not m["limit_cycle"]["detected"],
                    "criteria": m["part60"]["criteria"],
                    "oscillation_trip": m["oscillation_trip"]["tripped"],
                }
            )
    (out / "control_free.json").write_text(json.dumps(rows, indent=2, default=float))
    return {"rows": rows, "files": {"json": str(out / "control_free.json")}}
