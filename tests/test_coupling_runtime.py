"""The runtime core: many simulations per process, threads, rollout, lifetimes, fail-loud."""

import gc
import math
import re
import threading
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from ffstwin.controllers.pid import TUNED_PID
from ffstwin.errors import SimulationError
from ffstwin.mjcf.rig import ACTUATOR, build_rig_spec
from ffstwin.sim import CallbackLease, Simulation
from ffstwin.sim.actuators.hydraulic import EhvActuatorParams
from ffstwin.sim.coupling import CouplingError, HydraulicCoupling, make_ehv_actuator
from ffstwin.sim.motion.run import MotionBaseSimulation
from ffstwin.sim.scenarios.part_a import build_rig_model

FULL = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _state(model, data, spec=FULL):
    out = np.empty(mujoco.mj_stateSize(model, spec))
    mujoco.mj_getState(model, data, out, spec)
    return out


def test_readme_model_example_runs_as_printed():
    text = (Path(__file__).parents[1] / "README.md").read_text()
    block = re.search(r"## Using the model\s+```python\n(.*?)```", text, re.S).group(1)
    namespace: dict = {}
    exec(compile(block, "README.md", "exec"), namespace)  # noqa: S102 - our own README
    sim = namespace["sim"]
    assert 0.0 < sim.data.qpos[0] < 0.04 and mujoco.get_mjcb_act_dyn() is None


def _rig_run(sim, currents):
    out = []
    for c in currents:
        sim.data.ctrl[0] = c
        sim.step(7)
        out.append(_state(sim.model, sim.data))
    return np.array(out)


def test_two_rigs_interleaved_equal_each_alone_bit_for_bit():
    rng = np.random.default_rng(3)
    a_in, b_in = rng.uniform(-0.1, 0.1, 60), rng.uniform(-0.05, 0.15, 60)
    _, ma = build_rig_model()
    _, mb = build_rig_model(ehv=EhvActuatorParams(substeps=3))
    with Simulation(ma, keyframe="mid_stroke") as sa:
        alone_a = _rig_run(sa, a_in)
    with Simulation(mb, keyframe="mid_stroke") as sb:
        alone_b = _rig_run(sb, b_in)
    with Simulation(ma, keyframe="mid_stroke") as sa, Simulation(mb, keyframe="mid_stroke") as sb:
        inter_a, inter_b = [], []
        for ca, cb in zip(a_in, b_in, strict=True):
            inter_a.append(_rig_run(sa, [ca])[0])
            inter_b.append(_rig_run(sb, [cb])[0])
    np.testing.assert_array_equal(np.array(inter_a), alone_a)
    np.testing.assert_array_equal(np.array(inter_b), alone_b)
    assert not np.array_equal(alone_a, alone_b)


def test_nested_sequential_dropped_and_failed_simulations_block_nothing():
    spec, model = build_rig_model()
    with Simulation(model, keyframe="mid_stroke") as outer:
        with Simulation(spec.compile(), keyframe="mid_stroke") as inner:
            inner.step(3)
        outer.step(3)  # still hydraulic after the inner one closed
    dropped = Simulation(model, keyframe="mid_stroke").__enter__()
    assert mujoco.get_mjcb_act_dyn() is not None
    del dropped
    gc.collect()
    assert mujoco.get_mjcb_act_dyn() is None  # its finalizer released the callback
    bad = Simulation(model, keyframe="mid_stroke")
    bad.keyframe = "no_such_key"
    with pytest.raises(SimulationError, match="no keyframe named 'no_such_key'"):
        bad.__enter__()
    assert mujoco.get_mjcb_act_dyn() is None
    with Simulation(model, keyframe="mid_stroke") as sim:
        sim.data.ctrl[0] = 0.05
        sim.step(100)
        assert sim.data.qpos[0] > 1e-4  # the hydraulics push: the callback is there


def test_stepping_outside_the_with_block_is_an_error():
    _, model = build_rig_model()
    sim = Simulation(model, keyframe="mid_stroke")
    with pytest.raises(SimulationError, match="outside its 'with' block"):
        sim.step()
    with sim:
        sim.step()
    with pytest.raises(SimulationError, match="outside its 'with' block"):
        sim.step()


def test_install_and_close_in_one_thread_while_another_steps():
    spec, model = build_rig_model()
    _, other = build_rig_model()
    errors: list[BaseException] = []
    stop = threading.Event()

    def stepper():
        try:
            with Simulation(model, keyframe="mid_stroke") as sim:
                while not stop.is_set():
                    sim.data.ctrl[0] = 0.02
                    mujoco.mj_step(sim.model, sim.data, 20)
                    sim.check()
                    if abs(sim.data.qpos[0]) > 0.03:
                        sim.reset()
        except BaseException as exc:  # noqa: BLE001 - reported below
            errors.append(exc)

    def raw_stepper():  # no lease: the callback comes and goes under it
        d = mujoco.MjData(other)
        while not stop.is_set():
            mujoco.mj_step(other, d, 20)

    threads = [threading.Thread(target=stepper), threading.Thread(target=raw_stepper)]
    for t in threads:
        t.start()
    try:
        for _ in range(2_000):  # (10 000 took 37 s of the suite; 2 000 still interleave)
            sim = Simulation(other, keyframe="mid_stroke")
            with sim:
                pass
    finally:
        stop.set()
        for t in threads:
            t.join()
    assert not errors


def test_a_nan_valve_command_raises_with_time_and_actuator():
    _, model = build_rig_model()
    with Simulation(model, keyframe="mid_stroke") as sim:
        sim.step(10)
        sim.data.ctrl[0] = math.nan
        with pytest.raises(SimulationError, match=r"'cylinder'.*t=0\.001"):
            sim.step()


def test_bad_ctrl_is_fatal_on_builtin_actuators_too():
    model = build_rig_spec(actuator="position").compile()
    with Simulation(model, keyframe="mid_stroke") as sim:
        sim.data.ctrl[0] = math.inf
        with pytest.raises(SimulationError, match=r"mjWARN_BADCTRL at t=.*actuator 'cylinder'"):
            sim.step()


def test_mj_forward_changes_no_controller_state():
    with MotionBaseSimulation() as mb:
        mb.start("neutral")
        d, m = mb.data, mb.model
        d.ctrl[mb.sim.coupling.actuator_ids] += 0.01
        mb.sim.step(3)
        before = _state(m, d, mujoco.mjtState.mjSTATE_INTEGRATION)
        mujoco.mj_forward(m, d)
        mujoco.mj_forward(m, d)
        np.testing.assert_array_equal(_state(m, d, mujoco.mjtState.mjSTATE_INTEGRATION), before)


def test_rollout_of_four_motion_bases_equals_four_sequential_runs():
    nstep = 60
    with MotionBaseSimulation() as mb:
        m, d = mb.model, mb.data
        jacks = mb.sim.coupling.actuator_ids
        starts, controls = [], []
        for k in range(4):
            mb.start("neutral")
            d.ctrl[jacks] = 0.01 * (k + 1) * np.array([1, -1, 1, -1, 1, -1])
            mb.sim.step(4 * k + 1)  # four different servo and filter states
            starts.append(_state(m, d))
            u = np.tile(d.ctrl, (nstep, 1))
            u[nstep // 2 :, jacks] -= 0.02 * (k + 1)  # a new command half-way
            controls.append(u)
        sequential = []
        for x0, u in zip(starts, controls, strict=True):
            mujoco.mj_resetData(m, d)
            mujoco.mj_setState(m, d, x0, FULL)
            rows = []
            for k in range(nstep):
                d.ctrl[:] = u[k]
                mujoco.mj_step(m, d)
                rows.append(_state(m, d))
            sequential.append(rows)
        datas = [mujoco.MjData(m) for _ in range(4)]
        states, _ = rollout.rollout(m, datas, np.array(starts), np.array(controls))
    np.testing.assert_array_equal(states, np.array(sequential))
    assert len({s.tobytes() for s in states[:, -1]}) == 4  # four different runs


def test_pid_servo_runs_in_rollout_like_in_the_simulation():
    _, model = build_rig_model(servo=TUNED_PID)
    with Simulation(model, keyframe="mid_stroke") as sim:
        x0 = _state(model, sim.data)
        refs = np.full((200, 1), 0.005)
        seq = []
        for r in refs:
            sim.data.ctrl[0] = r[0]
            sim.step()
            seq.append(_state(model, sim.data))
    with CallbackLease():
        states, _ = rollout.rollout(
            model,
            [mujoco.MjData(model), mujoco.MjData(model)],
            np.array([x0, x0]),
            np.array([refs, refs]),
        )
    np.testing.assert_array_equal(states[0], np.array(seq))
    np.testing.assert_array_equal(states[1], np.array(seq))
    assert seq[-1][1] > 0.004  # qpos: the servo moved the piston to the reference


def test_binding_refuses_misbuilt_models():
    spec = build_rig_spec()
    make_ehv_actuator(spec.actuator(ACTUATOR), controller=TUNED_PID, timestep=spec.option.timestep)
    model = spec.compile()
    model.opt.timestep = 2e-4
    with pytest.raises(CouplingError, match="discretised for a 0.0001 s step"):
        Simulation(model)
    spec = build_rig_spec()
    make_ehv_actuator(spec.actuator(ACTUATOR), controller=TUNED_PID, timestep=spec.option.timestep)
    spec.actuator(ACTUATOR).actdim = 8
    with pytest.raises(CouplingError, match="laid out for a pid controller"):
        Simulation(spec.compile())
    with pytest.raises(CouplingError, match="parameters must be EhvActuatorParams"):
        HydraulicCoupling(
            build_rig_model()[1], mujoco.MjData(build_rig_model()[1]), {ACTUATOR: "oil"}
        )


def test_a_foreign_callback_is_not_overwritten():
    def foreign(m, d, i):
        return 0.0

    _, model = build_rig_model()
    mujoco.set_mjcb_act_dyn(foreign)  # (after compiling: a Python callback breaks the compiler)
    try:
        with pytest.raises(CouplingError, match="already installed by someone else"):
            Simulation(model, keyframe="mid_stroke").__enter__()
    finally:
        mujoco.set_mjcb_act_dyn(None)
