"""Benchmark: six-jack hydraulic motion base (EHV callback + native jack servos) vs the same
MJCF with MuJoCo's built-in position actuators, in one run; plus the full closed loop
(motion control in Python at 500 Hz, everything recorded).

    python bench/bench_motion_base.py [--json out/bench/motion_base.json] [--seconds 10]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import mujoco

from report import machine, print_rows, write_json

from ffstwin.mjcf.stewart import build_stewart_spec
from ffstwin.sim.motion_run import MotionBaseSimulation, MotionProfile, sine_cue
from ffstwin.sim.simulation import Simulation


def _best(fn, repeats):
    best = math.inf
    for _ in range(repeats):
        best = min(best, fn())
    return best


def run(sim_seconds: float = 10.0, repeats: int = 3) -> dict:
    builtin = build_stewart_spec(actuator="position").compile()
    dt = builtin.opt.timestep
    n = int(round(sim_seconds / dt))
    chunk = 4  # a new command every 2 ms, as the motion control does
    with Simulation(builtin, keyframe="neutral") as sim:
        d = sim.data

        def step_builtin():
            sim.reset()
            start = time.perf_counter()
            for k in range(n // chunk):
                d.ctrl[:] = 0.02 * math.sin(2 * math.pi * 0.5 * k * chunk * dt)
                mujoco.mj_step(builtin, d, chunk)
            sim.check()
            return (time.perf_counter() - start) / n

        step_builtin()
        builtin_step = _best(step_builtin, repeats)
    with MotionBaseSimulation() as mb:
        m, d = mb.model, mb.data
        jacks = mb.sim.coupling.actuator_ids

        def step_ehv():
            mb.start("neutral")
            start = time.perf_counter()
            for k in range(n // chunk):
                d.ctrl[jacks] = 0.02 * math.sin(2 * math.pi * 0.5 * k * chunk * dt)
                mujoco.mj_step(m, d, chunk)
            mb.sim.check()
            return (time.perf_counter() - start) / n

        step_ehv()
        ehv_step = _best(step_ehv, repeats)
        profile = MotionProfile("bench", sim_seconds, sine_cue("heave", 0.05, 0.5), events=((0.0, "fade_in"),))
        mb.run(profile)
        start = time.perf_counter()
        mb.run(profile)
        closed = time.perf_counter() - start
    rows = {name: {"us_per_step": s * 1e6, "steps_per_s": 1 / s, "real_time_factor": dt / s}
            for name, s in (("builtin_position", builtin_step), ("ehv_jacks_native_servo", ehv_step))}
    return {"model": "motion_base", "timestep_s": dt, "sim_seconds": sim_seconds, "rows": rows,
            "ehv_cost_ratio": ehv_step / builtin_step,
            "closed_loop": {"wall_s": closed, "real_time_factor": sim_seconds / closed},
            "machine": machine()}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--seconds", type=float, default=10.0)
    ap.add_argument("--repeats", type=int, default=3)
    a = ap.parse_args()
    r = run(a.seconds, a.repeats)
    print(f"motion base, physics step {r['timestep_s'] * 1e3:.2f} ms")
    print_rows(r["rows"])
    print(f"full closed loop (motion control at 500 Hz, recorded): {r['closed_loop']['real_time_factor']:.1f}x real time")
    write_json(a.json, r)


if __name__ == "__main__":
    main()
