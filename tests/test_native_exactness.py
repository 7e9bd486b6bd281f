"""MuJoCo's activation update lands exactly on the kernels' new states (exact rates)."""

import mujoco
import numpy as np

from ffstwin.controllers.pid import TUNED_PID, PidController
from ffstwin.sim import Simulation
from ffstwin.sim.actuators.hydraulic import N_STATE, advance_actuator
from ffstwin.sim.scenarios.part_a import build_rig_model


def test_one_step_equals_the_kernel_called_directly():
    _, model = build_rig_model()
    with Simulation(model, keyframe="mid_stroke") as sim:
        d = sim.data
        c = sim.coupling
        d.ctrl[0] = 0.03
        sim.step(37)  # somewhere in a transient
        start = c.state()[0]
        expected = np.empty(N_STATE)
        mujoco.mj_forward(model, d)  # actuator_length/velocity of the step start
        code = advance_actuator(
            start,
            expected,
            d.ctrl[0],
            d.actuator_length[0],
            d.actuator_velocity[0],
            c.params_row(0),
            model.opt.timestep,
        )
        sim.step()
    assert code == 0
    np.testing.assert_array_equal(c.state()[0], expected)  # bit for bit, not just close


def test_pid_inside_the_step_equals_the_controller_called_directly():
    # the plumbing: states kept as activations (exact rates), mj_forward changing none of them
    _, model = build_rig_model(servo=TUNED_PID)
    pid = PidController(TUNED_PID, model.opt.timestep)
    with Simulation(model, keyframe="mid_stroke") as sim:
        d = sim.data
        block = sim.coupling.blocks[0]
        for k in range(300):
            reference = 0.01 if k >= 5 else 0.0
            mujoco.mj_forward(model, d)
            expected = pid.update(reference, d.actuator_length[0])
            d.ctrl[0] = reference
            sim.step()
            assert d.act[block.controller_adr] == expected  # the held valve command, exactly
