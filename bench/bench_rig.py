"""Benchmark: Part A rig with the EHV actuator vs the same MJCF with MuJoCo's position actuator.

Physics only, interleaved A/B, median of the pairs (a 2 Hz command updated every 10 ms);
then the Part A closed loop (native PID at 10 kHz, every step logged) and the time from
launching ``ffstwin part-a`` to its first physics step (warm caches).

    python bench/bench_rig.py [--json out/bench/rig.json] [--seconds 5] [--pairs 5]
"""

from __future__ import annotations

import argparse
import math
import statistics
import time
from pathlib import Path

import mujoco

from ffstwin.mjcf.rig import build_rig_spec
from ffstwin.sim import Simulation
from ffstwin.sim.actuators.hydraulic import EhvActuatorParams
from ffstwin.sim.scenarios.part_a import EXPERIMENTS, build_rig_model, run_experiment
from report import ffstwin_command, first_step_seconds, interleave, machine, print_rows, write_json


def _stepper(sim: Simulation, amplitude: float, sim_seconds: float):
    m, d = sim.model, sim.data
    chunk = max(1, int(round(0.01 / m.opt.timestep)))
    n_chunks = int(round(sim_seconds / (chunk * m.opt.timestep)))

    def run() -> float:
        sim.reset()
        start = time.perf_counter()
        for k in range(n_chunks):
            d.ctrl[0] = amplitude * math.sin(2 * math.pi * 2.0 * k * chunk * m.opt.timestep)
            mujoco.mj_step(m, d, chunk)
        elapsed = time.perf_counter() - start
        sim.check()
        return elapsed / (n_chunks * chunk)

    return run


def run(sim_seconds: float = 5.0, pairs: int = 5) -> dict:
    _, ehv_model = build_rig_model()
    builtin_model = build_rig_spec(actuator="position").compile()
    dt = ehv_model.opt.timestep
    with (
        Simulation(builtin_model, keyframe="mid_stroke") as b,
        Simulation(ehv_model, keyframe="mid_stroke") as e,
    ):
        physics = interleave(
            {
                "builtin_position": _stepper(b, 0.005, sim_seconds),
                "ehv": _stepper(e, 0.02, sim_seconds),
            },
            pairs,
        )
    exp = EXPERIMENTS["sine_pid"]
    run_experiment(exp)
    walls = []
    for _ in range(pairs):
        start = time.perf_counter()
        run_experiment(exp)
        walls.append(time.perf_counter() - start)
    first = first_step_seconds(
        ffstwin_command("part-a", "--experiments", "step_10mA", "--out", "{tmp}")
    )
    return {
        "model": "part_a_rig",
        "timestep_s": dt,
        "substeps": EhvActuatorParams().substeps,
        "sim_seconds": sim_seconds,
        "physics": physics,
        "closed_loop_sine_pid": {
            "sim_seconds": exp.duration,
            "wall_s": statistics.median(walls),
            "real_time_factor": exp.duration / statistics.median(walls),
            "what": "native PID at 10 kHz, every step logged (model build included)",
        },
        "time_to_first_step": first,
        "machine": machine(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--pairs", type=int, default=5)
    a = ap.parse_args()
    r = run(a.seconds, a.pairs)
    print(
        f"Part A rig, physics step {r['timestep_s'] * 1e3:.2f} ms, "
        f"{r['substeps']} hydraulic sub-steps"
    )
    print_rows(r["physics"], r["timestep_s"])
    c = r["closed_loop_sine_pid"]
    print(f"closed loop sine_pid ({c['what']}): {c['real_time_factor']:.1f}x real time")
    f = r["time_to_first_step"]
    print(
        f"time to first physics step, `{f['command']}`: {f['first_step_s']:.3f} s "
        f"(run {f['total_s']:.2f} s)"
    )
    write_json(a.json, r)


if __name__ == "__main__":
    main()
