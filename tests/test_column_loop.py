"""The native control-loading loop against the same loop in Python, and in rollout."""

import math

import mujoco
import numpy as np
import pytest
from mujoco import rollout

from ffstwin.controllers.feel import FeelParams, ForwardAftFeel, NonlinearForces
from ffstwin.sim import CallbackLease
from ffstwin.sim.column.run import ColumnConfig, ColumnSimulation, _input_profile
from reference_column_loop import python_loop

# The native loop does the Python objects' arithmetic operation for operation; what differs
# is the rigid load cell's cylinder force (A dp from the state vs MuJoCo's A dp + D v - D v),
# a few ulps, so angles agree to 1e-13 rad (of ~0.08 rad) and currents to 1e-13 A.
TOL = 1e-13


@pytest.mark.parametrize("linkage", ["compliant", "rigid"])
@pytest.mark.parametrize("scheme", ["position", "velocity", "digital", "lqr", "mrac"])
def test_native_loop_equals_the_python_loop(scheme, linkage):
    cfg = ColumnConfig(scheme=scheme, linkage=linkage)
    pilot, trim, _ = _input_profile("pilot-step", cfg)
    t, angle, column, current = python_loop(cfg, pilot, trim, 0.4)
    with ColumnSimulation(cfg) as cs:
        rec = cs.run_custom(pilot, trim, 0.4)
    np.testing.assert_array_equal(rec.t, t)
    np.testing.assert_allclose(rec.model_angle, angle, rtol=0, atol=TOL)
    np.testing.assert_allclose(rec.column_position, column, rtol=0, atol=TOL)
    np.testing.assert_allclose(rec.valve_current[1:], current[1:], rtol=0, atol=TOL)
    assert np.abs(column).max() > 0.01  # the pilot moved the column


def test_native_forward_aft_feel_equals_the_python_one():
    forces = NonlinearForces(
        breakout=3.0,
        coulomb=2.0,
        viscous=5.0,
        detent_width=0.02,
        detent_torque=4.0,
        soft_stop_angle=math.radians(5.0),
        soft_stop_stiffness=5e3,
        hard_stop_angle=math.radians(6.0),
        hard_stop_stiffness=5e4,
        hard_stop_damping=20.0,
        shaker_torque=2.0,
    )

    def feel():
        f = ForwardAftFeel(
            FeelParams(), forward_inertia=1.0, backlash=0.002, forces=forces, aft_every=40
        )
        f.shaker_on = True
        return f

    cfg = ColumnConfig(scheme="velocity")
    pilot, trim, duration = _input_profile("release", cfg)
    t, angle, column, current = python_loop(cfg, pilot, trim, 1.5, feel=feel())
    with ColumnSimulation(cfg) as cs:
        rec = cs.run_custom(pilot, trim, 1.5, feel=feel())
    np.testing.assert_allclose(rec.model_angle, angle, rtol=0, atol=TOL)
    np.testing.assert_allclose(rec.valve_current[1:], current[1:], rtol=0, atol=TOL)
    assert angle.max() > math.radians(5.0)  # into the soft stop


def test_rollout_of_four_column_twins_equals_four_sequential_runs():
    full = mujoco.mjtState.mjSTATE_FULLPHYSICS
    nstep = 800
    runs, seq = [], []
    for k, scheme in enumerate(("position", "velocity", "digital", "lqr")):
        cs = ColumnSimulation(ColumnConfig(scheme=scheme))
        with cs:
            m, d = cs.model, cs.sim.data
            x0 = np.empty(mujoco.mj_stateSize(m, full))
            mujoco.mj_getState(m, d, x0, full)
            u = np.zeros((nstep, m.nu))
            u[:, cs._pilot] = 100.0 * (k + 1)  # pilot force [N]
            u[nstep // 2 :, cs._cyl] = 20.0  # a trim torque step [N m]
            rows = []
            for j in range(nstep):
                d.ctrl[:] = u[j]
                mujoco.mj_step(m, d)
                x = np.empty_like(x0)
                mujoco.mj_getState(m, d, x, full)
                rows.append(x)
            cs.sim.check()
        runs.append((cs.model, x0, u))
        seq.append(rows)
    models = [r[0] for r in runs]
    with CallbackLease():
        states, _ = rollout.rollout(
            models,
            [mujoco.MjData(models[0]) for _ in range(4)],
            np.array([r[1] for r in runs]),
            np.array([r[2] for r in runs]),
        )
    np.testing.assert_array_equal(states, np.array(seq))
    assert len({s.tobytes() for s in states[:, -1]}) == 4
