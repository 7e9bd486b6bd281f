"""Benchmark: sweeps on 1 process against N local processes (the CPU count), interleaved,
medians; the results checked identical. Four studies: 8 contact-stop settings of the column
alone (2 s each), the same 8 on the composed twin with the platform still and moving (16
settings of 4.5 s of the whole twin), a reduced washout tuning (``ffstwin tune``'s job over the
turn and the landing, 3 generations of 36: 144 evaluations, then 6 flights on the twin) and the
QTG report on the tests' short grid (every section; the frequency response on heave and yaw at
6 frequencies, the OMCT on two inputs at two).

    python bench/bench_sweep.py [--json out/bench/sweep.json] [--pairs 3]
"""

from __future__ import annotations

import json
import os
import statistics
import tempfile
import time

from ffstwin.cli.tune import run_tune
from ffstwin.qtg.report import ReportConfig, qtg_report
from ffstwin.sim.studies.feel_study import end_stop_study
from report import bench_arguments, machine, write_json

VALUES = [0.002, 0.003, 0.005, 0.007, 0.01, 0.015, 0.02, 0.03]
SHORT_REPORT = dict(  # tests/test_qtg_report.py's grid
    motion_dofs=("heave", "yaw"),
    frequencies_hz=(0.5, 1.0, 2.0, 5.0, 10.0, 20.0),
    amplitudes=("qtg",),
    refine=False,
    omct_inputs=("pitch", "fx"),
    omct_frequencies_rad_s=(1.0, 15.85),
)


def _end_stop(platform: str):
    return lambda workers: end_stop_study("stop_timeconst", VALUES, workers=workers,
                                          platform=platform)  # fmt: skip


def _tune(workers: int) -> list:
    with tempfile.TemporaryDirectory() as out:
        r = run_tune(out, ("turn", "landing"), None, 3, 3, workers)
    r.pop("files")
    return [r]


def _report(workers: int) -> list:
    r = qtg_report(ReportConfig(**SHORT_REPORT), workers=workers)
    return [{k: v for k, v in r.items() if k not in ("wall_s", "generated_utc", "summary")}
            | {"sections": {n: {k: v for k, v in s.items() if k != "wall_s"}
                            for n, s in r["sections"].items()}}]  # fmt: skip


def _study(job, pairs: int, workers: int) -> dict:
    walls: dict[str, list[float]] = {"1_process": [], f"{workers}_processes": []}
    results = {}
    for _ in range(pairs):
        for key, n in (("1_process", 1), (f"{workers}_processes", workers)):
            start = time.perf_counter()
            results[key] = job(n)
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
        "column_alone": _study(_end_stop("none"), pairs, workers),
        "twin_still_and_moving": _study(_end_stop("both"), pairs, workers),
        "tune_reduced": _study(_tune, pairs, workers),
        "report_short_grid": _study(_report, pairs, workers),
        "machine": machine(),
    }


def main() -> None:
    a = bench_arguments(__doc__)
    r = run(a.pairs)
    for study in ("column_alone", "twin_still_and_moving", "tune_reduced", "report_short_grid"):
        s = r[study]
        for key, wall in s["wall_s"].items():
            print(f"{study}, {s['settings']} setting(s), {key:12s}: {wall:6.2f} s")
        print(f"  speed-up {s['speedup']:.2f}x, results identical: {s['identical_results']}")
    write_json(a.json, r)


if __name__ == "__main__":
    main()
