"""Contracts every model the builders make keeps (as mujoco_menagerie and dm_control test their
models): it compiles, every body, joint, actuator and sensor is named, it steps 1 s under seeded
noisy commands without a MuJoCo warning or a SimulationError, and the same seed gives the same
run to the last bit (a different seed, a different run).

The models: the Part A rig (EHV + native PID; and with MuJoCo's built-in position servo), the
motion base (six EHV jacks under their native servos; and built-in position servos), the
column alone (compliant and rigid linkage, its native loop), and the composed twin. The
commands: each actuator's neutral command plus Gaussian noise held for 10 ms (jack extension
5 mm, Part A position reference 2 mm, pilot force 30 N, trim torque 5 N m), sized to move
every loop well inside its rating.
"""

from __future__ import annotations

import mujoco
import numpy as np
import pytest

from ffstwin.sim.recording import STATE_SPEC
from ffstwin.sim.simulation import Simulation

SECONDS = 1.0
HOLD = 20  # steps a noise sample is held (10 ms at 0.5 ms)
NOISE = {"jack": 0.005, "cylinder_pid": 0.002, "pilot": 30.0, "cylinder_trim": 5.0,
         "position": 0.005}  # fmt: skip


def _rig(builtin: bool):
    from ffstwin.controllers.pid import TUNED_PID
    from ffstwin.mjcf.rig import build_rig_spec
    from ffstwin.sim.scenarios.part_a import build_rig_model

    if builtin:
        model = build_rig_spec(actuator="position").compile()
        return Simulation(model), lambda sim: np.zeros(model.nu), {0: NOISE["position"]}
    _, model = build_rig_model(servo=TUNED_PID)
    return Simulation(model), lambda sim: np.zeros(model.nu), {0: NOISE["cylinder_pid"]}


def _motion_base(builtin: bool):
    if builtin:
        from ffstwin.mjcf.stewart import build_stewart_spec

        model = build_stewart_spec(actuator="position").compile()
        jacks = {model.actuator(f"jack{i}").id: NOISE["position"] for i in range(6)}
        return Simulation(model, keyframe="neutral"), lambda sim: np.zeros(model.nu), jacks
    from ffstwin.sim.motion.run import MotionBaseSimulation

    mb = MotionBaseSimulation()
    jacks = {int(a): NOISE["jack"] for a in mb._jack_u}

    def neutral(sim):
        ctrl = np.zeros(mb.model.nu)
        ctrl[mb._jack_u] = mb.start("neutral").extension
        return ctrl

    return mb.sim, neutral, jacks


def _column(linkage: str):
    from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation

    cs = ColumnSimulation(ColumnConfig(linkage=linkage))
    m = cs.model
    noise = {
        m.actuator("pilot").id: NOISE["pilot"],
        m.actuator("cylinder").id: NOISE["cylinder_trim"],
    }
    return cs.sim, lambda sim: np.zeros(m.nu), noise


def _twin():
    from ffstwin.sim.twin.run import TwinSimulation

    tw = TwinSimulation()
    mb = tw.motion
    noise = {int(a): NOISE["jack"] for a in mb._jack_u}
    noise[tw.channel.pilot] = NOISE["pilot"]
    noise[tw.channel.cylinder] = NOISE["cylinder_trim"]

    def neutral(sim):
        ctrl = np.zeros(tw.model.nu)
        ctrl[mb._jack_u] = mb.start("neutral").extension
        return ctrl

    return mb.sim, neutral, noise


MODELS = {
    "rig-ehv-pid": lambda: _rig(False),
    "rig-builtin": lambda: _rig(True),
    "motion-base-ehv": lambda: _motion_base(False),
    "motion-base-builtin": lambda: _motion_base(True),
    "column-compliant": lambda: _column("compliant"),
    "column-rigid": lambda: _column("rigid"),
    "twin": _twin,
}


def _run(sim: Simulation, neutral, noise: dict, seed: int) -> np.ndarray:
    """1 s of noisy commands from the model's start; the final full state."""
    sim.reset()
    base = neutral(sim)
    m, d = sim.model, sim.data
    steps = int(round(SECONDS / m.opt.timestep))
    rng = np.random.default_rng(seed)
    ids = np.array(sorted(noise), dtype=int)
    scale = np.array([noise[i] for i in ids])
    for k in range(steps):
        if k % HOLD == 0:
            d.ctrl[:] = base
            d.ctrl[ids] += scale * rng.standard_normal(ids.size)
        sim.step()
    sim.check()  # no hydraulic or mechanical failure (raises SimulationError)
    state = np.empty(mujoco.mj_stateSize(m, STATE_SPEC))
    mujoco.mj_getState(m, d, state, STATE_SPEC)
    return state


@pytest.fixture(params=sorted(MODELS), scope="module")
def model_case(request):
    sim, neutral, noise = MODELS[request.param]()
    with sim:
        yield request.param, sim, neutral, noise


def test_every_element_is_named(model_case):
    name, sim, _, _ = model_case
    m = sim.model
    for kind, count in ((mujoco.mjtObj.mjOBJ_BODY, m.nbody), (mujoco.mjtObj.mjOBJ_JOINT, m.njnt),
                        (mujoco.mjtObj.mjOBJ_ACTUATOR, m.nu),
                        (mujoco.mjtObj.mjOBJ_SENSOR, m.nsensor)):  # fmt: skip
        first = 1 if kind == mujoco.mjtObj.mjOBJ_BODY else 0  # the world body
        unnamed = [i for i in range(first, count) if not mujoco.mj_id2name(m, kind, i)]
        assert not unnamed, f"{name}: unnamed {kind.name} {unnamed}"


def test_noisy_commands_run_a_second_without_a_warning(model_case):
    name, sim, neutral, noise = model_case
    state = _run(sim, neutral, noise, seed=1)
    assert np.all(np.isfinite(state)), name
    warnings = {mujoco.mjtWarning(i).name: int(w.number) for i, w in enumerate(sim.data.warning)
                if w.number}  # fmt: skip
    assert not warnings, f"{name}: MuJoCo warnings {warnings}"


def test_a_seed_gives_the_same_run_to_the_bit(model_case):
    name, sim, neutral, noise = model_case
    a = _run(sim, neutral, noise, seed=3)
    b = _run(sim, neutral, noise, seed=3)
    c = _run(sim, neutral, noise, seed=4)
    assert np.array_equal(a, b), name
    assert not np.array_equal(a, c), name  # the noise reached the model
