"""The EHV actuator inside MuJoCo: callback ownership, state save/restore, rig physics."""

import math

import mujoco
import numpy as np
import pytest

from ffstwin.errors import SimulationError
from ffstwin.mjcf.rig import ACTUATOR, RigParams, build_rig_spec
from ffstwin.sim import HydraulicCoupling, Simulation
from ffstwin.sim.actuators.hydraulic import STATE, EhvActuatorParams
from ffstwin.sim.coupling import CouplingError
from ffstwin.sim.recording import StateLog, load_log
from ffstwin.sim.scenarios.part_a import EXPERIMENTS, build_rig_model, run_experiment

EHV = {ACTUATOR: EhvActuatorParams()}


@pytest.fixture(scope="module")
def rig():
    return build_rig_model()


def test_callback_installed_only_while_a_simulation_is_entered(rig):
    spec, model = rig
    sim = Simulation(model, EHV, keyframe="mid_stroke")
    assert mujoco.get_mjcb_act_dyn() is None
    with sim:
        assert mujoco.get_mjcb_act_dyn() is not None
        with Simulation(spec.compile(), EHV) as other:  # a second one coexists
            other.step(5)
        assert mujoco.get_mjcb_act_dyn() is not None
    assert mujoco.get_mjcb_act_dyn() is None


def test_rejects_rk4_and_non_ehv_actuators():
    spec = build_rig_spec()
    model = spec.compile()
    with pytest.raises(CouplingError, match="is not an EHV actuator"):
        HydraulicCoupling(model, mujoco.MjData(model), EHV)
    with pytest.raises(CouplingError, match="has no EHV actuator"):
        HydraulicCoupling(model, mujoco.MjData(model))
    with pytest.raises(CouplingError, match="no actuator named"):
        HydraulicCoupling(model, mujoco.MjData(model), {"nope": EhvActuatorParams()})
    _, m = build_rig_model()
    m.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    with pytest.raises(CouplingError, match="RK4"):
        HydraulicCoupling(m, mujoco.MjData(m), EHV)


def test_noisy_controls_one_second_no_warning(rig):
    _, model = rig
    rng = np.random.default_rng(7)
    with Simulation(model, EHV, keyframe="mid_stroke") as sim:
        for _ in range(1000):  # a new random current every 1 ms, 1 s in all
            sim.data.ctrl[0] = rng.uniform(-0.1332, 0.1332)
            sim.step(10)
        assert np.all(sim.data.warning.number == 0)
        s = sim.coupling.state()[0]
        assert np.all(np.isfinite(s)) and 0 < s[STATE["pressure_a"]] < 2e7
        # the 40 mm stop plus < 1 mm into its soft limit (solref)
        assert abs(sim.data.qpos[0]) < 0.041


def test_state_save_restore_is_bit_for_bit(rig):
    _, model = rig
    with Simulation(model, EHV, keyframe="mid_stroke") as sim:
        d = sim.data
        d.ctrl[0] = 0.07
        sim.step(150)
        log = StateLog(model, "", {})
        log.append(d)
        sim.step(200)
        after = (d.qpos.copy(), d.qvel.copy(), d.act.copy())
        mujoco.mj_setState(model, d, log.states[0], mujoco.mjtState.mjSTATE_INTEGRATION)
        sim.step(200)
        np.testing.assert_array_equal(d.qpos, after[0])
        np.testing.assert_array_equal(d.qvel, after[1])
        np.testing.assert_array_equal(d.act, after[2])


def test_hydraulic_natural_frequency_at_mid_stroke(rig):
    # Both chambers hold Vc at mid-stroke: k_h = 2 beta Ap^2 / Vc,
    # w_h = sqrt(k_h / Mp) = 2074 rad/s.
    _, model = rig
    w_h = math.sqrt(2 * 1.5e9 * 645e-6**2 / (32.25e-6 * 9.0))
    with Simulation(model, EHV, keyframe="mid_stroke") as sim:
        sim.data.qvel[0] = 0.01  # kick with the spool at null
        v = []
        for _ in range(300):
            sim.step()
            v.append(sim.data.qvel[0])
    v = np.array(v)
    crossings = np.flatnonzero(np.diff(np.sign(v)) != 0)
    periods = np.diff(crossings[:9]) * model.opt.timestep * 2
    w_sim = 2 * math.pi / np.mean(periods)
    # zero crossings at 0.1 ms steps: +/-1 step in 8 half-periods of 15 (~1 %), zeta ~0.05: 0.1 %
    assert w_sim == pytest.approx(w_h, rel=0.05)


def test_end_stop_holds_and_pressure_stays_physical(rig):
    _, model = rig
    with Simulation(model, EHV, keyframe="mid_stroke") as sim:
        sim.data.ctrl[0] = 0.2
        sim.step(3000)
        # the joint limit at 40 mm, soft (solref): it gives < 1 mm under 2e7 Pa x 645 mm^2
        assert sim.data.qpos[0] == pytest.approx(0.040, abs=1e-3)
        s = sim.coupling.state()[0]
        # stalled: only the leakage flow crosses the open port, its pressure drop is < 0.1 % of P_s
        assert s[STATE["pressure_a"]] == pytest.approx(2e7, rel=1e-3)
        assert 0 <= s[STATE["pressure_b"]] < 0.01 * 2e7


def test_blow_up_names_time_actuator_state_and_keeps_log(tmp_path):
    # A rig whose end stops lie beyond the 50 mm oil column: the piston empties chamber B.
    bad = RigParams(half_stroke=0.06)
    path = tmp_path / "failed.h5"
    with pytest.raises(SimulationError) as info:
        run_experiment(
            EXPERIMENTS["step_200mA"].__class__("overrun", 0.5, current=0.2, kind="open_loop"),
            rig=bad,
            log_path=path,
        )
    err = info.value
    msg = str(err)
    assert "'cylinder'" in msg and "chamber volume collapsed" in msg and "t=0." in msg
    assert "pressure_a=" in msg and err.time is not None and 0.1 < err.time < 0.5
    assert err.recording == str(path)
    log = load_log(path)
    assert log.time[-1] <= err.time + 1e-12 and log.time[-1] > err.time - 1e-3
    assert log.qpos[-1, 0] > 0.04


def test_nan_command_is_reported(rig):
    _, model = rig
    with Simulation(model, EHV, keyframe="mid_stroke") as sim:
        sim.data.ctrl[0] = math.nan
        with pytest.raises(SimulationError, match="non-finite input"):
            sim.step()


def test_mechanical_divergence_is_an_error_not_a_silent_reset():
    model = build_rig_spec(actuator="position").compile()
    with Simulation(model) as sim:
        sim.data.qvel[0] = math.inf
        with pytest.raises(SimulationError, match=r"MuJoCo mjWARN_BAD\w+ at t=0.0001"):
            sim.step()
