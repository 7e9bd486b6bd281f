"""Benchmark: the control-loading column twin (EHV + compliant linkage) vs the same MJCF with a
built-in position actuator, physics only, in one run; plus the full loop (feel model and
follower in Python every 0.5 ms step).

    python bench/bench_column.py [--json out/bench/column.json] [--seconds 20]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import mujoco

from report import machine, print_rows, write_json

from ffstwin.mjcf.column import build_column_spec
from ffstwin.sim.column_run import ColumnConfig, ColumnSimulation
from ffstwin.sim.simulation import Simulation


def _time(sim: Simulation, actuator: int, amplitude: float, n: int) -> float:
    sim.reset()
    d = sim.data
    start = time.perf_counter()
    for k in range(n // 10):
        d.ctrl[actuator] = amplitude * math.sin(2 * math.pi * 1.0 * k * 10 * sim.model.opt.timestep)
        mujoco.mj_step(sim.model, d, 10)
    sim.check()
    return (time.perf_counter() - start) / n


def run(seconds: float = 20.0, repeats: int = 3) -> dict:
    spec = build_column_spec()
    spec.actuator("cylinder").set_to_position(kp=2e5, kv=2e3)
    builtin = spec.compile()
    dt = builtin.opt.timestep
    n = int(round(seconds / dt))
    with Simulation(builtin, keyframe="neutral") as sim:
        a = builtin.actuator("cylinder").id
        _time(sim, a, 0.005, n // 10)
        t_builtin = min(_time(sim, a, 0.005, n) for _ in range(repeats))
    with ColumnSimulation(ColumnConfig()) as cs:
        a = cs.model.actuator("cylinder").id
        _time(cs.sim, a, 0.002, n // 10)
        t_ehv = min(_time(cs.sim, a, 0.002, n) for _ in range(repeats))
        cs.run("release")
        full = math.inf
        for _ in range(repeats):  # best of, like the physics rows
            start = time.perf_counter()
            cs.run("release")
            full = min(full, time.perf_counter() - start)
    return {"model": "elevator_column", "timestep_s": dt, "machine": machine(),
            "rows": {"builtin_position": {"us_per_step": t_builtin * 1e6, "real_time_factor": dt / t_builtin},
                     "ehv": {"us_per_step": t_ehv * 1e6, "real_time_factor": dt / t_ehv}},
            "ehv_overhead_us_per_step": (t_ehv - t_builtin) * 1e6,
            "full_loop_release": {"sim_seconds": 3.0, "wall_s": full, "real_time_factor": 3.0 / full}}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--seconds", type=float, default=20.0)
    a = ap.parse_args()
    r = run(a.seconds)
    print(f"elevator column, physics step {r['timestep_s'] * 1e3:.2f} ms")
    print_rows(r["rows"])
    print(f"EHV overhead {r['ehv_overhead_us_per_step']:.2f} us/step; full loop (feel + follower in Python at 2 kHz): "
          f"{r['full_loop_release']['real_time_factor']:.1f}x real time")
    write_json(a.json, r)


if __name__ == "__main__":
    main()
