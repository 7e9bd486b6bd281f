"""``ffstwin tune``: the washout's parameters chosen by optimisation over flight profiles,
against the hand presets, written as ``tuned.json`` (usable as ``--preset DIR/tuned.json``)."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import numpy as np

__all__ = ["run_tune"]


def _twin_score(params, flight, preset_name: str) -> dict:
    """The profile flown by the twin: the score from its PRP accelerometer and gyro (the
    tuning's measure on the cab as measured) and the legs' measured use."""
    from ffstwin.mjcf.stewart_geometry import StewartGeometry
    from ffstwin.sim.motion.cueing import cueing_profile
    from ffstwin.sim.motion.run import MotionBaseSimulation
    from ffstwin.sim.motion.washout_engine import usable_extension
    from ffstwin.washout.perception import MODELS, score

    profile = cueing_profile(flight, "classical", preset_name, params=params)
    with MotionBaseSimulation() as mb:
        rec = mb.run(profile)
    f_ac, w_ac = flight.sample(rec.t)
    axes = score(MODELS["telban"], rec.t, w_ac, f_ac, rec.cab_angular_velocity(),
                 rec.cab_specific_force())  # fmt: skip
    ext = np.abs(rec.leg_length - StewartGeometry().neutral_leg_length).max()
    return {
        "score": float(np.mean([a["perceived_error_rms"] / a["threshold"] for a in axes.values()])),
        "leg_use": float(ext / usable_extension(StewartGeometry())),
    }


def run_tune(out, profiles, start: str | None = None, iterations: int = 12,
             population: int = 5, workers: int = 1, twin: bool = True) -> dict:  # fmt: skip
    """Tune over the built-in ``profiles`` from the hand preset ``start`` (default: the one
    that scores best) and compare; writes ``out/tuned.json``."""
    from ffstwin.sim.motion.washout_tuning import USE_LIMIT, from_params, profile_score, score, tune
    from ffstwin.washout.classical import PRESETS
    from ffstwin.washout.maneuvers import maneuver

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    flights = tuple(maneuver(n) for n in profiles)
    hand = {name: score(from_params(p), p, flights) for name, p in PRESETS.items()}
    start = start or min(hand, key=hand.get)
    tuned, objective, evaluations = tune(flights, PRESETS[start], iterations, population, workers)
    candidates = {**PRESETS, "tuned": tuned}
    result = {
        "profiles": list(profiles),
        "started_from": start,
        "evaluations": evaluations,
        "objective": {**hand, "tuned": objective},
        "leg_use_limit": USE_LIMIT,
        "parameters": {
            k: list(v) if isinstance(v, tuple) else v for k, v in dataclasses.asdict(tuned).items()
        },  # fmt: skip
        "algorithm": {
            name: {f.name: profile_score(p, f) for f in flights} for name, p in candidates.items()
        },
    }
    for per_preset in result["algorithm"].values():
        for s in per_preset.values():
            s.pop("axes")
    if twin:
        result["twin"] = {
            name: {
                f.name: _twin_score(p, f, name if name in PRESETS else start) for f in flights
            }  # fmt: skip
            for name, p in candidates.items()
        }
    result["files"] = {"json": str(out / "tuned.json")}
    (out / "tuned.json").write_text(json.dumps(result, indent=2))
    return result
