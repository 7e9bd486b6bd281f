"""Benchmark: end-stop feel-study sweeps on 1 process against N local processes (the CPU count),
interleaved, medians; the results checked identical. Two studies: 8 contact-stop settings of
the column alone (2 s each), and the same 8 on the composed twin with the platform still and
moving (16 settings of 4.5 s of the whole twin).

    python bench/bench_sweep.py [--json out/bench/sweep.json] [--pairs 3]
"""

from __future__ import annotations

import json
import os
import statistics
import time

from ffstwin.sim.studies.feel_study import end_stop_study
from report import bench_arguments, machine, write_json

VALUES = [0.002, 0.003, 0.005, 0.007, 0.01, 0.015, 0.02, 0.03]


def _study(platform: str, pairs: int, workers: int) -> dict:
    walls: dict[str, list[float]] = {"1_process": [], f"{workers}_processes": []}
    results = {}
    for _ in range(pairs):
        for key, n in (("1_process", 1), (f"{workers}_processes", workers)):
            start = time.perf_counter()
            results[key] = end_stop_study("stop_timeconst", VALUES, workers=n, platform=platform)
            walls[key].append(time.perf_counter() - start)
    med = {k: statistics.median(v) for k, v in walls.items()}
    return {
        "settings": len(results["1_process"]),
        "wall_s": med,
        "speedup": med["1_process"] / med[f"{workers}_processes"],
        "identical_results": len({json.dumps(r) for r in results.values()}) == 1,
    }


def run(pairs: int = 3) -> dict:
    workers = max(2, os.cpu_count() or 1)
    return {
        "column_alone": _study("none", pairs, workers),
        "twin_still_and_moving": _study("both", pairs, workers),
        "machine": machine(),
    }


def main() -> None:
    a = bench_arguments(__doc__)
    r = run(a.pairs)
    for study in ("column_alone", "twin_still_and_moving"):
        s = r[study]
        for key, wall in s["wall_s"].items():
            print(f"end-stop sweep ({study}), {s['settings']} settings, {key:12s}: {wall:6.2f} s")
        print(f"  speed-up {s['speedup']:.2f}x, results identical: {s['identical_results']}")
    write_json(a.json, r)


if __name__ == "__main__":
    main()
