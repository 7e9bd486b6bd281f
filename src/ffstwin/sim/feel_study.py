"""End-stop feel study: the pilot pushes the column into its stop and lets go.

Two stops can be studied: the **contact** end stop (the column's stop pad meeting the
fixed block: MuJoCo contact with ``stop_timeconst``, ``stop_dampratio``, ``stop_width``
(solimp width)) and the **model** end stop (the forward/aft-mass feel model's hard stop:
``hard_stop_stiffness``, ``hard_stop_damping``, ``hard_stop_angle``). The pilot force ramps to
``push_force`` over 0.6 s, holds 0.4 s and is released; per setting the study reports the
peak load-cell and pilot forces, the penetration beyond the stop angle, the rebound after
release, and keeps the force-position loop.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from ffstwin.controllers.feel import FeelParams, ForwardAftFeel, NonlinearForces
from ffstwin.errors import FfstwinError
from ffstwin.mjcf.column import ColumnGeometry
from ffstwin.sim.column_run import ColumnConfig, ColumnSimulation

__all__ = ["SWEEPABLE", "parse_sweep", "end_stop_study"]

CONTACT = {"stop_timeconst": "s", "stop_dampratio": "-", "stop_width": "m"}
MODEL = {"hard_stop_stiffness": "N m/rad", "hard_stop_damping": "N m s/rad", "hard_stop_angle": "rad"}
SWEEPABLE = {**CONTACT, **MODEL}
PUSH_FORCE = 700.0  # N at the grip: 1.3x the spring torque at the 15 deg stop


def parse_sweep(text: str) -> tuple[str, list[float]]:
    """``NAME=v1,v2,...`` -> (name, values); raises FfstwinError naming what is wrong."""
    if "=" not in text:
        raise FfstwinError(f"--sweep must be NAME=v1,v2,... with NAME in {sorted(SWEEPABLE)}, got {text!r}")
    name, _, values = text.partition("=")
    name = name.strip()
    if name not in SWEEPABLE:
        raise FfstwinError(f"--sweep: {name!r} is not sweepable; use one of {sorted(SWEEPABLE)}")
    try:
        vals = [float(v) for v in values.split(",") if v.strip()]
    except ValueError:
        raise FfstwinError(f"--sweep {name}: values must be numbers [{SWEEPABLE[name]}], got {values!r}") from None
    if not vals or any(not math.isfinite(v) or v <= 0 for v in vals):
        raise FfstwinError(f"--sweep {name}: give positive values [{SWEEPABLE[name]}], got {values!r}")
    return name, vals


def _pilot(push: float):
    return lambda t: push * min(1.0, t / 0.6) if t < 1.0 else 0.0


def end_stop_study(name: str, values: list[float], scheme: str = "velocity", push_force: float = PUSH_FORCE) -> list[dict]:
    """One run per value of ``name``; returns per-setting results (with the loop arrays)."""
    results = []
    for v in values:
        geometry = ColumnGeometry()
        feel = None
        stop_angle = geometry.stop_angle
        if name in CONTACT:
            if name == "stop_width":
                geometry = dataclasses.replace(geometry, stop_solimp=(*geometry.stop_solimp[:2], v))
            else:
                geometry = dataclasses.replace(geometry, **{name: v})
            kind = "contact"
        else:
            kw = {"hard_stop_stiffness": 2e4, "hard_stop_damping": 50.0, "hard_stop_angle": math.radians(12.0),
                  "soft_stop_angle": math.radians(11.0), name: v}
            forces = NonlinearForces(**kw)
            feel = ForwardAftFeel(FeelParams(), forward_inertia=1.0, forces=forces, aft_every=40)
            stop_angle = forces.hard_stop_angle
            kind = "model"
        cfg = ColumnConfig(geometry=geometry, scheme=scheme)
        with ColumnSimulation(cfg) as cs:
            rec = cs.run_custom(_pilot(push_force), lambda t: 0.0, 2.0, feel=feel)
        theta = rec.column_position
        k_peak = int(np.argmax(theta))
        release = int(np.flatnonzero(rec.t >= 1.0)[0])
        # rebound: how far the column bounces back off the stop while the pilot still pushes
        hit = np.flatnonzero(theta[:release] >= stop_angle - 1e-4)
        rebound = 0.0
        if hit.size:
            k_hit = int(hit[0])
            first = k_hit + int(np.argmax(theta[k_hit:min(release, k_hit + 200)]))
            rebound = float(theta[first] - theta[first:release].min())
        results.append({
            "setting": {name: v}, "stop": kind, "stop_angle_rad": stop_angle,
            "peak_loadcell_n": float(np.abs(rec.loadcell_force).max()),
            "peak_pilot_n": float(np.abs(rec.pilot_force).max()),
            "peak_angle_rad": float(theta[k_peak]),
            "penetration_rad": float(max(0.0, theta[k_peak] - stop_angle)),
            "rebound_rad": rebound,
            "loop": {"angle": theta.tolist()[::4], "pilot_force": rec.pilot_force.tolist()[::4],
                     "loadcell_force": rec.loadcell_force.tolist()[::4]},
        })
    return results
