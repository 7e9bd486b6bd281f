"""Benchmark: the motion base on electric jacks (our kernel and servo, native) against the same
MJCF with MuJoCo's built-in ``dcmotor`` actuators (a position-controlled DC motor on each jack:
the motor's constants, current limit and cogging, the screw as the gear,
the rotor as armature; no screw compliance, efficiency, friction, cushions or brake - what
our kernel adds), physics only, interleaved A/B, medians; then the electric base's full closed
loop (native motion control at 500 Hz, every tick logged) and the composed twin on electric
jacks: real-time factors.

    python bench/bench_electric.py [--json out/bench/electric.json] [--seconds 5] [--pairs 5]
"""

from __future__ import annotations

import mujoco
import numpy as np

from ffstwin.mjcf.stewart import JACKS, build_stewart_spec
from ffstwin.sim.actuators.electric import ElectricJackParams
from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation, MotionProfile, sine_cue
from ffstwin.sim.simulation import Simulation
from ffstwin.sim.twin.run import TwinConfig, TwinSimulation
from report import (
    bench_arguments,
    interleave,
    machine,
    print_rows,
    real_time,
    sine_stepper,
    timed_runs,
    write_json,
)

POS_INPUT = 1  # dcmotor's input signature "pos" (ctrlspec bit 0)


def dcmotor_base(jack: ElectricJackParams | None = None) -> mujoco.MjModel:
    """The Stewart MJCF, each jack a MuJoCo ``dcmotor`` with our motor's constants on the
    screw's gear (2 pi / lead rad per m) and its position PID about as stiff as our cascade
    (30 1/s x 1130 A s/m x K_t': 11.7 MN/m at the rod)."""
    jack = jack or ElectricJackParams()
    m, d, s = jack.motor, jack.drive, jack.screw
    gear = s.force_per_torque  # rad per m
    stiffness, damping = 30.0 * 1130.0 * jack.force_per_current, 1130.0 * jack.force_per_current
    spec = build_stewart_spec(actuator="motor")
    for name in JACKS:
        a = spec.actuator(name)
        a.gear[0] = gear
        a.armature = m.rotor_inertia
        a.set_to_dcmotor(
            motorconst=[m.torque_constant, m.torque_constant],
            resistance=m.winding_resistance,
            # (no inductance: its current follows the voltage with L / R = 20 ms, no current
            # loop - our drive closes one at 1 kHz; with it the PID base diverged in 3 s)
            saturation=[0.0, d.current_limit, 0.0],
            cogging=[m.cogging_torque, float(m.cogging_cycles), m.cogging_phase],
            # torque-space gains: the rod's over gear^2; an integral holding the static load
            # (at 10 1/s: at 30 1/s the cogging's negative stiffness, 108 N m/rad against the
            # 475 of kp, let a slow mode grow and the base fell in 7 s)
            controller=[stiffness / gear**2, 10.0 * stiffness / gear**2, damping / gear**2,
                        0.0, 0.0, d.voltage_limit],
            ctrlspec=POS_INPUT,
        )  # fmt: skip
    return spec.compile()


def run(sim_seconds: float = 5.0, pairs: int = 5) -> dict:
    builtin = dcmotor_base()
    gear = ElectricJackParams().screw.force_per_torque
    config = MotionBaseConfig(actuators="electric")
    with Simulation(builtin, keyframe="neutral") as sim, MotionBaseSimulation(config) as mb:
        ids = [builtin.actuator(n).id for n in JACKS]

        jq = [builtin.jnt_qposadr[builtin.joint(n).id] for n in JACKS]

        def dcmotor_check() -> None:  # it follows its command (0.02 m) and has not fallen
            sim.check()
            if not np.all(np.abs(sim.data.qpos[jq]) < 0.05):
                raise SystemExit("the dcmotor base diverged")

        physics = interleave(
            {
                "builtin_dcmotor": sine_stepper(sim_seconds, sim.reset, sim.model, sim.data,
                                                ids, dcmotor_check, scale=gear),
                "electric_jacks_native_servo": sine_stepper(
                    sim_seconds, lambda: mb.start("neutral"), mb.model, mb.data,
                    mb.sim.coupling.actuator_ids, mb.sim.check),
            },
            pairs,
        )  # fmt: skip
        profile = MotionProfile("bench", 10.0, sine_cue("heave", 0.05, 0.5),
                                events=((0.0, "fade_in"),))  # fmt: skip
        base_walls = timed_runs(lambda: mb.run(profile), pairs)
    with TwinSimulation(TwinConfig(motion=config)) as tw:
        twin_walls = timed_runs(lambda: tw.run(profile, pilot_force=20.0), pairs)
    return {
        "model": "motion_base_electric",
        "timestep_s": builtin.opt.timestep,
        "sim_seconds": sim_seconds,
        "physics": physics,
        "closed_loop_base": real_time(profile.duration, base_walls),
        "closed_loop_twin": real_time(profile.duration, twin_walls),
        "machine": machine(),
    }


def main() -> None:
    a = bench_arguments(__doc__)
    r = run(a.seconds, a.pairs)
    print(f"electric motion base, physics step {r['timestep_s'] * 1e3:.2f} ms")
    print_rows(r["physics"], r["timestep_s"])
    print(f"full closed loop, electric base: {r['closed_loop_base']['real_time_factor']:.1f}x "
          f"real time; the composed twin on electric jacks: "
          f"{r['closed_loop_twin']['real_time_factor']:.1f}x")  # fmt: skip
    write_json(a.json, r)


if __name__ == "__main__":
    main()
