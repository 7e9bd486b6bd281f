"""Benchmark: Part A rig with the EHV callback vs the same MJCF with MuJoCo's position actuator.

Both models are stepped in one process, one after the other, with a 2 Hz command updated
every 10 ms, best of several repeats. Prints a table and writes JSON.

    python bench/bench_rig.py [--json out/bench/rig.json] [--seconds 20] [--repeats 5]
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import mujoco

from report import machine, print_rows, write_json

from ffstwin.mjcf.rig import ACTUATOR, build_rig_spec
from ffstwin.sim import Simulation
from ffstwin.sim.hydraulics import EhvActuatorParams
from ffstwin.sim.scenarios.part_a import EXPERIMENTS, build_rig_model, run_experiment


def _time_stepping(sim: Simulation, amplitude: float, sim_seconds: float, repeats: int) -> float:
    """Best wall time per physics step [s]."""
    m, d = sim.model, sim.data
    chunk = max(1, int(round(0.01 / m.opt.timestep)))
    n_chunks = int(round(sim_seconds / (chunk * m.opt.timestep)))
    best = math.inf
    for _ in range(repeats):
        sim.reset()
        start = time.perf_counter()
        for k in range(n_chunks):
            d.ctrl[0] = amplitude * math.sin(2 * math.pi * 2.0 * k * chunk * m.opt.timestep)
            mujoco.mj_step(m, d, chunk)
        best = min(best, (time.perf_counter() - start) / (n_chunks * chunk))
        sim.check()
    return best


def run(sim_seconds: float = 20.0, repeats: int = 5) -> dict:
    _, ehv_model = build_rig_model()
    builtin_model = build_rig_spec(actuator="position").compile()
    dt = ehv_model.opt.timestep
    results = {}
    with Simulation(builtin_model, keyframe="mid_stroke") as sim:
        _time_stepping(sim, 0.005, 0.5, 1)  # warm-up
        results["builtin_position"] = _time_stepping(sim, 0.005, sim_seconds, repeats)
    with Simulation(ehv_model, {ACTUATOR: EhvActuatorParams()}, keyframe="mid_stroke") as sim:
        _time_stepping(sim, 0.02, 0.5, 1)  # warm-up (and numba cache load)
        results["ehv_callback"] = _time_stepping(sim, 0.02, sim_seconds, repeats)
    # The closed-loop servo run of the Part A reproduction (Python PID at 10 kHz, logging every step).
    exp = EXPERIMENTS["sine_pid"]
    run_experiment(exp)
    start = time.perf_counter()
    run_experiment(exp)
    closed_loop = time.perf_counter() - start
    rows = {}
    for name, per_step in results.items():
        rows[name] = {"us_per_step": per_step * 1e6, "steps_per_s": 1.0 / per_step,
                      "real_time_factor": dt / per_step}
    overhead = (results["ehv_callback"] - results["builtin_position"]) * 1e6
    return {
        "model": "part_a_rig", "timestep_s": dt, "substeps": EhvActuatorParams().substeps,
        "sim_seconds": sim_seconds, "repeats": repeats, "rows": rows,
        "ehv_overhead_us_per_step": overhead,
        "ehv_cost_ratio": results["ehv_callback"] / results["builtin_position"],
        "closed_loop_sine_pid": {"sim_seconds": exp.duration, "wall_s": closed_loop,
                                 "real_time_factor": exp.duration / closed_loop},
        "machine": machine(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--seconds", type=float, default=20.0)
    ap.add_argument("--repeats", type=int, default=5)
    a = ap.parse_args()
    r = run(a.seconds, a.repeats)
    print(f"Part A rig, physics step {r['timestep_s'] * 1e3:.2f} ms, {r['substeps']} hydraulic sub-steps")
    print_rows(r["rows"])
    print(f"EHV coupling overhead: {r['ehv_overhead_us_per_step']:.3f} us/step "
          f"(cost ratio {r['ehv_cost_ratio']:.2f}x the built-in actuator)")
    c = r["closed_loop_sine_pid"]
    print(f"closed-loop sine_pid (Python PID at 10 kHz, every step logged): {c['real_time_factor']:.1f}x real time")
    write_json(a.json, r)


if __name__ == "__main__":
    main()
