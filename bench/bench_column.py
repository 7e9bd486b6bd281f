"""Benchmark: the control-loading column twin (EHV, compliant linkage, native load cell, feel
model and follower) vs the same MJCF with a built-in position actuator: physics only,
interleaved A/B, median of the pairs; the full Part 60 release run; the time from launching
``ffstwin column`` to its first physics step.

    python bench/bench_column.py [--json out/bench/column.json] [--seconds 5] [--pairs 5]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import mujoco

from ffstwin.mjcf.column import build_column_spec
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation
from ffstwin.sim.simulation import Simulation
from report import ffstwin_command, first_step_seconds, interleave, machine, print_rows, write_json


def _stepper(sim: Simulation, actuator: int, amplitude: float, seconds: float):
    n = int(round(seconds / sim.model.opt.timestep)) // 10

    def run() -> float:
        sim.reset()
        d = sim.data
        start = time.perf_counter()
        for k in range(n):
            d.ctrl[actuator] = amplitude * math.sin(
                2 * math.pi * 1.0 * k * 10 * sim.model.opt.timestep
            )
            mujoco.mj_step(sim.model, d, 10)
        elapsed = time.perf_counter() - start
        sim.check()
        return elapsed / (n * 10)

    return run


def run(seconds: float = 5.0, pairs: int = 5) -> dict:
    spec = build_column_spec()
    spec.actuator("cylinder").set_to_position(kp=2e5, kv=2e3)
    builtin = spec.compile()
    dt = builtin.opt.timestep
    with Simulation(builtin, keyframe="neutral") as sim, ColumnSimulation(ColumnConfig()) as cs:
        # the twin's cylinder ctrl is the trim torque [N m]: a 1 Hz trim sine drives the loop
        physics = interleave(
            {
                "builtin_position": _stepper(sim, builtin.actuator("cylinder").id, 0.005, seconds),
                "ehv_native_loop": _stepper(
                    cs.sim, cs.model.actuator("cylinder").id, 60.0, seconds
                ),
            },
            pairs,
        )
        cs.run("release")
        walls = []
        for _ in range(pairs):
            start = time.perf_counter()
            cs.run("release")
            walls.append(time.perf_counter() - start)
    first = first_step_seconds(ffstwin_command("column", "--out", "{tmp}"))
    return {
        "model": "elevator_column",
        "timestep_s": dt,
        "physics": physics,
        "machine": machine(),
        "full_loop_release": {
            "sim_seconds": 3.0,
            "wall_s": statistics.median(walls),
            "real_time_factor": 3.0 / statistics.median(walls),
        },
        "time_to_first_step": first,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--pairs", type=int, default=5)
    a = ap.parse_args()
    r = run(a.seconds, a.pairs)
    print(f"elevator column, physics step {r['timestep_s'] * 1e3:.2f} ms")
    print_rows(r["physics"], r["timestep_s"])
    print(
        "full loop, release (load cell, feel model, follower natively at 2 kHz, "
        "every step logged): "
        f"{r['full_loop_release']['real_time_factor']:.1f}x real time"
    )
    f = r["time_to_first_step"]
    print(
        f"time to first physics step, `{f['command']}`: {f['first_step_s']:.3f} s "
        f"(run {f['total_s']:.2f} s)"
    )
    write_json(a.json, r)


if __name__ == "__main__":
    main()
