"""Benchmark: the composed twin (the column in the cab of the motion base; six EHV jacks under
their native servos and the column's EHV under its native loop) vs the same MJCF with MuJoCo's
built-in position actuators on the jacks and the column's cylinder a plain motor: physics
only, interleaved A/B, median of the pairs; and the full closed loop (native motion control at
500 Hz, the column loop in every step, every tick logged, both records derived).

    python bench/bench_twin.py [--json out/bench/twin.json] [--seconds 5] [--pairs 5]
"""

from __future__ import annotations

from bench_motion_base import physics_against_builtin
from ffstwin.mjcf.stewart import build_stewart_spec
from ffstwin.mjcf.twin import attach_column
from ffstwin.sim.motion.run import MotionProfile, sine_cue
from ffstwin.sim.simulation import Simulation
from ffstwin.sim.twin.run import TwinSimulation
from report import bench_arguments, machine, print_rows, real_time, timed_runs, write_json


def run(sim_seconds: float = 5.0, pairs: int = 5) -> dict:
    spec = build_stewart_spec(actuator="position")
    attach_column(spec)
    builtin = spec.compile()
    jacks = [builtin.actuator(f"jack{i}").id for i in range(6)]
    dt = builtin.opt.timestep
    with Simulation(builtin, keyframe="neutral") as sim, TwinSimulation() as tw:
        mb = tw.motion
        ehv = [mb.model.actuator(f"jack{i}").id for i in range(6)]
        physics = physics_against_builtin(
            sim_seconds, pairs, sim, jacks, mb, ehv, "twin_ehv_native"
        )
        profile = MotionProfile(
            "bench", 10.0, sine_cue("pitch", 0.05, 0.5), events=((0.0, "fade_in"),)
        )
        walls = timed_runs(lambda: tw.run(profile), pairs)
    return {
        "model": "twin",
        "timestep_s": dt,
        "sim_seconds": sim_seconds,
        "physics": physics,
        "closed_loop": real_time(profile.duration, walls),
        "machine": machine(),
    }


def main() -> None:
    a = bench_arguments(__doc__)
    r = run(a.seconds, a.pairs)
    print(f"composed twin, physics step {r['timestep_s'] * 1e3:.2f} ms")
    print_rows(r["physics"], r["timestep_s"])
    print(
        "full closed loop (motion control at 500 Hz, jack servos and the column loop in every "
        f"step, every tick logged): {r['closed_loop']['real_time_factor']:.1f}x real time"
    )
    write_json(a.json, r)


if __name__ == "__main__":
    main()
