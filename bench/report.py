"""Shared machinery of the benchmarks: interleaved A/B timing, time to first step, output.

Variants are timed interleaved (A, B, A, B, ... in one process) and reported as medians
with the spread of the per-pair ratios, so a ratio that does not reproduce shows as a wide
spread instead of hiding in a best-of.
"""

from __future__ import annotations

import json
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import mujoco
import numpy as np

__all__ = [
    "machine",
    "interleave",
    "sine_stepper",
    "first_step_seconds",
    "ffstwin_command",
    "print_rows",
    "write_json",
]


def machine() -> dict:
    return {
        "python": platform.python_version(),
        "mujoco": mujoco.__version__,
        "numpy": np.__version__,
        "processor": platform.processor() or platform.machine(),
        "cpus": os.cpu_count(),
    }


def interleave(variants: dict[str, Callable[[], float]], pairs: int = 5) -> dict:
    """Run each variant once per round, ``pairs`` rounds, after one warm-up round.

    Each callable returns seconds per physics step. Returns per variant the median and all
    samples, and for the second variant against the first the per-round cost ratios.
    """
    for fn in variants.values():
        fn()  # warm-up: caches, page faults
    samples: dict[str, list[float]] = {name: [] for name in variants}
    for _ in range(pairs):
        for name, fn in variants.items():
            samples[name].append(fn())
    names = list(variants)
    out = {"pairs": pairs, "variants": {}}
    for name in names:
        med = statistics.median(samples[name])
        out["variants"][name] = {
            "us_per_step": med * 1e6,
            "samples_us": [s * 1e6 for s in samples[name]],
        }
    if len(names) >= 2:
        ratios = [b / a for a, b in zip(samples[names[0]], samples[names[1]], strict=True)]
        out["ratio"] = {
            "of": f"{names[1]} / {names[0]}",
            "median": statistics.median(ratios),
            "min": min(ratios),
            "max": max(ratios),
        }
    return out


def sine_stepper(sim_seconds, reset, model, data, ids, check, scale: float = 1.0,
                 chunk: int = 4):  # fmt: skip
    """A timed run for :func:`interleave`: ``reset()``, then ``sim_seconds`` of a 0.5 Hz sine of
    ``scale`` x 0.02 into ``data.ctrl[ids]``, a new command every ``chunk`` physics steps (4: every
    2 ms, as the motion control sends them), then ``check()``; returns seconds per step."""
    dt = model.opt.timestep
    n = int(round(sim_seconds / dt)) // chunk

    def run() -> float:
        reset()
        start = time.perf_counter()
        for k in range(n):
            data.ctrl[ids] = scale * 0.02 * math.sin(2 * math.pi * 0.5 * k * chunk * dt)
            mujoco.mj_step(model, data, chunk)
        elapsed = time.perf_counter() - start
        check()
        return elapsed / (n * chunk)

    return run


def first_step_seconds(argv: list[str], repeats: int = 3) -> dict:
    """Seconds from launching ``argv`` to its first physics step (median of ``repeats``),
    and its total wall time; the run's caches are warm after the first launch."""
    from ffstwin.sim.simulation import FIRST_STEP_ENV

    firsts, totals = [], []
    for k in range(repeats + 1):
        with tempfile.TemporaryDirectory(prefix="ffstwin-bench-") as folder:
            mark = Path(folder) / "first_step"
            env = dict(os.environ, **{FIRST_STEP_ENV: str(mark)})
            args = [a.replace("{tmp}", folder) for a in argv]
            start = time.time()
            subprocess.run(args, env=env, check=True, stdout=subprocess.DEVNULL)
            total = time.time() - start
            if k:  # the first launch fills the caches
                firsts.append(float(mark.read_text()) - start)
                totals.append(total)
    return {
        "command": " ".join(argv),
        "first_step_s": statistics.median(firsts),
        "samples_s": firsts,
        "total_s": statistics.median(totals),
    }


def ffstwin_command(*args: str) -> list[str]:
    """The installed ``ffstwin`` command (beside this interpreter) with ``args``."""
    return [str(Path(sys.executable).with_name("ffstwin")), *args]


def print_rows(result: dict, dt: float) -> None:
    """One line per variant: median us/step, steps/s, real-time factor; then the ratio."""
    rows = result["variants"]
    width = max(len(n) for n in rows) + 2
    print(
        f"{'variant':{width}s} {'us/step':>9s} {'steps/s':>10s} {'x real time':>12s}   "
        f"(median of {result['pairs']})"
    )
    for name, row in rows.items():
        us = row["us_per_step"]
        print(f"{name:{width}s} {us:9.3f} {1e6 / us:10.0f} {dt / (us * 1e-6):12.1f}")
    if "ratio" in result:
        r = result["ratio"]
        print(
            f"cost ratio {r['of']}: median {r['median']:.3f} (pairs {r['min']:.3f}..{r['max']:.3f})"
        )


def write_json(path: Path | None, result: dict) -> None:
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(result, indent=2))
        print(f"json: {path}")


def timed_runs(run: Callable[[], object], pairs: int) -> list[float]:
    """Wall seconds of ``pairs`` calls of ``run`` after one untimed warm-up call."""
    run()
    walls = []
    for _ in range(pairs):
        start = time.perf_counter()
        run()
        walls.append(time.perf_counter() - start)
    return walls


def bench_arguments(doc: str, json_default: str | None = None):
    """The benchmarks' common options: ``--json``, ``--seconds``, ``--pairs``."""
    import argparse

    ap = argparse.ArgumentParser(description=doc)
    ap.add_argument("--json", type=Path, default=json_default)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--pairs", type=int, default=5)
    return ap.parse_args()


def real_time(sim_seconds: float, walls: list[float]) -> dict:
    """A timed run's entry: simulated seconds, median wall seconds, real-time factor."""
    wall = statistics.median(walls)
    return {"sim_seconds": sim_seconds, "wall_s": wall, "real_time_factor": sim_seconds / wall}
