"""Benchmark: six-jack hydraulic motion base (EHV jacks, native jack servos) vs the same MJCF
with MuJoCo's built-in position actuators: physics only, interleaved A/B, median of the
pairs; the full closed loop (native motion control at 500 Hz, every tick logged, record
derived); ``ffstwin motion --profile sine-heave --frequency 1`` end to end and its time to
first physics step.

    python bench/bench_motion_base.py [--json out/bench/motion_base.json] [--seconds 5] [--pairs 5]
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from ffstwin.mjcf.stewart import build_stewart_spec
from ffstwin.sim.motion.cueing import cueing_profile
from ffstwin.sim.motion.run import MotionBaseSimulation, MotionProfile, sine_cue
from ffstwin.sim.simulation import Simulation
from report import (
    ffstwin_command,
    first_step_seconds,
    interleave,
    machine,
    print_rows,
    real_time,
    sine_stepper,
    timed_runs,
    write_json,
)


def physics_against_builtin(sim_seconds, pairs, sim, builtin_ids, mb, ehv_ids, name) -> dict:
    """The built-in-actuator model (``sim``) against the EHV one (``mb``, a
    MotionBaseSimulation), physics only, interleaved: :func:`report.interleave`'s result."""
    return interleave(
        {
            "builtin_position": sine_stepper(
                sim_seconds, sim.reset, sim.model, sim.data, builtin_ids, sim.check
            ),
            name: sine_stepper(
                sim_seconds, lambda: mb.start("neutral"), mb.model, mb.data, ehv_ids, mb.sim.check
            ),
        },
        pairs,
    )


def _step_flight_profile():
    """12 s of flight: level, 1 m/s^2 forward for 6 s, a 5 deg/s roll-rate pulse, level."""
    from ffstwin.host.flight_profile import FlightProfile

    t = np.arange(0.0, 12.0, 0.02)
    f = np.zeros((t.size, 3))
    f[:, 2] = -9.80665
    f[(t > 2.0) & (t < 8.0), 0] = 1.0
    w = np.zeros((t.size, 3))
    w[(t > 3.0) & (t < 4.0), 0] = np.radians(5.0)
    return FlightProfile("bench", t, f, w)


def run(sim_seconds: float = 5.0, pairs: int = 5) -> dict:
    builtin = build_stewart_spec(actuator="position").compile()
    dt = builtin.opt.timestep
    with Simulation(builtin, keyframe="neutral") as sim, MotionBaseSimulation() as mb:
        jacks = mb.sim.coupling.actuator_ids
        physics = physics_against_builtin(
            sim_seconds, pairs, sim, slice(None), mb, jacks, "ehv_jacks_native_servo"
        )
        profile = MotionProfile(
            "bench", 10.0, sine_cue("heave", 0.05, 0.5), events=((0.0, "fade_in"),)
        )
        walls = timed_runs(lambda: mb.run(profile), pairs)
        # the cueing chain: a flight profile through the washout (classical and adaptive,
        # interleaved), then the base; the washout's own time is inside the timing
        flight = _step_flight_profile()
        cueing_profile(flight)  # scipy's first import outside the timing
        cueing_walls = {"classical": [], "adaptive": []}
        for _ in range(pairs):
            for kind, walls_k in cueing_walls.items():
                start = time.perf_counter()
                mb.run(cueing_profile(flight, kind))
                walls_k.append(time.perf_counter() - start)
        cueing_seconds = cueing_profile(flight).duration
    cli = first_step_seconds(
        ffstwin_command("motion", "--profile", "sine-heave", "--frequency", "1", "--out", "{tmp}")
    )
    from ffstwin.sim.scenarios.motion_profiles import make_profile

    cli_seconds = make_profile("sine-heave", None, 1.0).duration
    return {
        "model": "motion_base",
        "timestep_s": dt,
        "sim_seconds": sim_seconds,
        "physics": physics,
        "closed_loop": real_time(profile.duration, walls),
        "cueing_chain": {
            kind: {
                "sim_seconds": cueing_seconds,
                "wall_s": statistics.median(w),
                "real_time_factor": cueing_seconds / statistics.median(w),
            }
            for kind, w in cueing_walls.items()
        },
        "cli_sine_heave_1hz": {
            **cli,
            "sim_seconds": cli_seconds,
            "end_to_end_real_time_factor": cli_seconds / cli["total_s"],
        },
        "machine": machine(),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--json", type=Path)
    ap.add_argument("--seconds", type=float, default=5.0)
    ap.add_argument("--pairs", type=int, default=5)
    a = ap.parse_args()
    r = run(a.seconds, a.pairs)
    print(f"motion base, physics step {r['timestep_s'] * 1e3:.2f} ms")
    print_rows(r["physics"], r["timestep_s"])
    print(
        f"full closed loop (native motion control at 500 Hz, every tick logged): "
        f"{r['closed_loop']['real_time_factor']:.1f}x real time"
    )
    for kind, c in r["cueing_chain"].items():
        print(
            f"cueing chain (flight profile -> {kind} washout -> motion control -> servos -> "
            f"hydraulics -> platform): {c['real_time_factor']:.1f}x real time"
        )
    c = r["cli_sine_heave_1hz"]
    print(
        f"`{c['command']}`: first physics step after {c['first_step_s']:.3f} s, "
        f"{c['sim_seconds']:g} s simulated in "
        f"{c['total_s']:.2f} s end to end ({c['end_to_end_real_time_factor']:.1f}x real time)"
    )
    write_json(a.json, r)


if __name__ == "__main__":
    main()
