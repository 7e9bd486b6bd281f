"""The motion servo's damping, from three independent readings: the poles of the linearised
twin, the ring-down of a force pulse on the nonlinear twin, and steady-state sines on it."""

import math

import mujoco
import numpy as np
import pytest
from scipy.optimize import curve_fit

from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_frequency_response import frequency_response
from ffstwin.sim.motion.linear import MotionLinearModel
from ffstwin.sim.motion.run import MotionBaseSimulation
from ffstwin.sim.motion.servo_design import OPERATING_POINTS, evaluate


@pytest.fixture(scope="module")
def points():
    return evaluate()


def test_every_closed_loop_mode_is_damped(points):
    # the requirement: damping ratio >= 0.2 of every mode to 40 Hz (oil columns, servo loop)
    # at every operating point; above 40 Hz (valves) a decay of at least 50 1/s (20 ms)
    for p in points:
        assert p.min_damping >= 0.2, (p.heave_velocity, p.modes)
        assert p.min_decay >= 50.0, (p.heave_velocity, p.min_decay)
    assert [p.heave_velocity for p in points] == list(OPERATING_POINTS)


def test_the_linear_response_meets_the_targets(points):
    # at the moving points (the flow gain a moving jack sees): peak <= +3 dB, +/-1 dB to
    # 2 Hz, lag < 10 deg at 1 Hz, every DOF
    for p in points[1:]:
        for dof in DOF_NAMES:
            assert p.peak_db[dof][0] <= 3.0, (p.heave_velocity, dof, p.peak_db[dof])
            assert p.flat_db[dof] <= 1.0 and p.lag_deg[dof] < 10.0


def _pulse_response(dof: str, size: float = 2e4, steps: int = 10):
    """The platform's displacement in ``dof`` (world tangent coordinates) after a force (N) or
    torque (N m) pulse of ``steps`` physics steps, held at neutral, 1 s."""
    k = DOF_NAMES.index(dof)
    with MotionBaseSimulation() as mb:
        mb.start("neutral")
        m, d = mb.model, mb.data
        for _ in range(2000):
            mujoco.mj_step(m, d)
        body = m.body("platform").id
        dof0 = int(m.jnt_dofadr[m.joint("platform").id])
        q0 = d.qpos.copy()
        d.xfrc_applied[body, k] = size
        for _ in range(steps):
            mujoco.mj_step(m, d)
        d.xfrc_applied[body] = 0.0
        y = np.empty(2000)
        dq = np.zeros(m.nv)
        for i in range(y.size):
            mujoco.mj_step(m, d)
            mujoco.mj_differentiatePos(m, dq, 1.0, q0, d.qpos)
            y[i] = dq[dof0 + k]
        return np.arange(y.size) * m.opt.timestep, y


def _damped_sine(t, a, sigma, w, phase, c):
    return a * np.exp(-sigma * t) * np.sin(w * t + phase) + c


def test_a_force_pulse_rings_down_as_the_poles_say():
    # surge: the slowest, least damped mode. Fit a damped sinusoid to the ring-down; its
    # frequency must lie among the linear model's surge modes (hold to moving: 3.8-4.5 Hz,
    # +/-15 % for the amplitude between them) and its damping >= 0.2
    t, y = _pulse_response("surge")
    best = None
    for f0 in (3.0, 4.5, 6.0, 10.0):
        try:
            p, _ = curve_fit(
                _damped_sine, t, y, p0=[np.abs(y).max(), 10.0, 2 * math.pi * f0, 0.0, 0.0],
                maxfev=20000,
            )  # fmt: skip
        except RuntimeError:
            continue
        r = float(np.sum((_damped_sine(t, *p) - y) ** 2))
        if best is None or r < best[0]:
            best = (r, p)
    r, (a, sigma, w, _, _) = best
    assert math.sqrt(r / t.size) < 0.1 * np.abs(y).max()  # a damped sine describes it
    frequency, zeta = abs(w) / (2 * math.pi), sigma / math.hypot(sigma, w)
    hold = [m for m in MotionLinearModel().modes(1.0, 40.0) if m.dof == "surge"][0]
    assert 0.85 * 3.8 <= frequency <= 1.15 * hold.frequency, frequency
    assert zeta >= 0.2, zeta


def test_a_heave_pulse_does_not_ring():
    # heave's modes are the best damped (>= 0.28 at hold): the pulse response has no second
    # swing of more than 5 % of the first
    t, y = _pulse_response("heave")
    first = y[np.argmax(np.abs(y))]
    after = y[np.argmax(np.abs(y)) :]
    opposite = -np.sign(first) * after
    assert opposite.max() < 0.05 * abs(first)


@pytest.mark.slow
def test_the_twin_qtg_peaks_stay_within_3_db():
    # steady-state sines at the QTG amplitudes around each DOF's old resonance (surge 6.2 Hz,
    # yaw 10.5 Hz, heave/pitch 15-19 Hz) and its new loop mode (surge 4 Hz): <= +3 dB, all
    # settled, no run failing, chamber pressures above 10 % of supply
    freqs = {"surge": (3.0, 4.0, 5.0, 6.2), "yaw": (6.5, 8.0, 10.5), "heave": (15.0, 20.0)}
    for dof, fs in freqs.items():
        fr = frequency_response((dof,), fs, amplitudes={"qtg": 1.0}, refine=False)
        assert not fr.failures
        pts = fr.points[dof]["qtg"]
        assert all(p.settled for p in pts)
        assert max(p.gain_db for p in pts) <= 3.0, [(p.frequency, p.gain_db) for p in pts]
        assert min(fr.pressure_min[dof]["qtg"]) >= 0.1 * 20.7e6


def test_the_linear_model_predicts_the_twins_steady_state_response():
    # two independent methods: the Jacobian of the step (heaving at 0.03 m/s) and nonlinear
    # steady-state sine fits at the QTG amplitudes. Tolerance 1 dB / 10 deg: the twin's gain
    # moves by up to 0.9 dB between its QTG amplitude and a third of it (the valves' flow
    # gain near null), which one linearisation cannot follow
    lm = MotionLinearModel(heave_velocity=0.03)
    cases = {"surge": (1.0, 4.0, 8.0), "heave": (2.0, 10.0, 20.0), "yaw": (5.0, 10.0)}
    for dof, fs in cases.items():
        fr = frequency_response((dof,), fs, amplitudes={"qtg": 1.0}, refine=False)
        for p, h in zip(fr.points[dof]["qtg"], lm.frequency_response(dof, fs), strict=True):
            assert p.gain_db == pytest.approx(20 * math.log10(abs(h)), abs=1.0), (dof, p)
            assert p.phase_deg == pytest.approx(math.degrees(np.angle(h)), abs=10.0), (dof, p)


def test_a_long_sine_at_the_old_surge_peak_agrees_with_the_report():
    # independent of the QTG code: 20 s of surge sine at the old 6.2 Hz peak through the
    # plain profile runner, gain fitted on its last 3 s (whole periods), against the report's
    # steady-state point: within 0.5 dB (the report runs with sensor noise, this run without)
    from ffstwin.qtg.motion_frequency_response import qtg_amplitude
    from ffstwin.qtg.response_metrics import sine_fit
    from ffstwin.sim.scenarios.motion_profiles import make_profile

    f = 6.2
    a = qtg_amplitude("surge", f)
    profile = make_profile("sine-surge", a, f, duration=20.0)
    with MotionBaseSimulation() as mb:
        rec = mb.run(profile)
    t0 = rec.t[-1] - 3.0
    cmd, _ = sine_fit(rec.t, rec.pose_cmd[:, 0], f, t0)
    out, _ = sine_fit(rec.t, rec.pose[:, 0], f, t0)
    long_gain = 20 * math.log10(out / cmd)
    fr = frequency_response(("surge",), (f,), amplitudes={"qtg": 1.0}, refine=False)
    assert fr.points["surge"]["qtg"][0].gain_db == pytest.approx(long_gain, abs=0.5)
