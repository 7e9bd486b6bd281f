"""Motion control module and jack servo as units (no MuJoCo)."""

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

from ffstwin.controllers.jack_servo import SERVO_PARAM, JackServo, JackServoParams
from ffstwin.controllers.motion_control import MotionControl, MotionControlParams, quintic
from ffstwin.errors import FfstwinError
from ffstwin.mjcf.stewart_geometry import StewartGeometry

G = StewartGeometry()


@pytest.fixture
def servo_kernel(kernel_mode):
    """The servo tests once on the compiled kernels and once on their Python source
    (conftest.kernel_mode; JackServo imports the sample at each call)."""
    return kernel_mode


@pytest.fixture
def motion_kernel(kernel_mode):
    """The motion control tests once on the compiled kernels and once on their Python source
    (conftest.kernel_mode; MotionControl and these tests import the kernels at each call)."""
    return kernel_mode


def test_quintic_is_smooth_step():
    assert quintic(0.0) == 0.0 and quintic(1.0) == 1.0 and quintic(0.5) == pytest.approx(0.5)
    h = 1e-6
    assert (quintic(h) - quintic(0)) / h < 1e-9  # zero slope at the ends: 10 h^2 = 1e-11
    assert (quintic(1) - quintic(1 - h)) / h < 1e-9


def test_engage_reaches_neutral_smoothly_within_limits(motion_kernel):
    p = MotionControlParams(engage_time=2.0)
    mc = MotionControl(G, p, dt=2e-3, start_mode="settled")
    mc.engage()
    ext, rates = [], []
    for _ in range(1500):
        e, r = mc.update(np.zeros(6))
        ext.append(e)
        rates.append(r)
    ext, rates = np.array(ext), np.array(rates)
    assert mc.mode == "neutral"
    np.testing.assert_allclose(ext[-1], 0.0, atol=1e-9)  # the quintic ends on 0: clock rounding
    assert np.abs(rates).max() <= p.leg_velocity_limit + 1e-12  # a clamp: rounding only
    assert np.abs(np.diff(rates, axis=0)).max() / 2e-3 <= p.leg_acceleration_limit + 1e-9


def test_cushion_never_passes_the_soft_limit_and_is_identity_inside(motion_kernel):
    p = MotionControlParams()
    mc = MotionControl(G, p, dt=2e-3, start_mode="neutral")
    soft = G.jack_stroke / 2 - p.stop_margin
    out = mc._cushion(np.array([-5.0, -0.5, -0.1, 0.1, 0.3, 5.0]))
    assert np.all(np.abs(out) <= soft)
    np.testing.assert_array_equal(
        mc._cushion(np.array([0.1, -0.2, 0.3, 0.0, 0.05, -0.4])), [0.1, -0.2, 0.3, 0.0, 0.05, -0.4]
    )


def test_fade_in_and_power_loss_park(motion_kernel):
    mc = MotionControl(G, MotionControlParams(fade_time=1.0), dt=2e-3, start_mode="neutral")
    mc.fade_in()
    for _ in range(600):
        mc.update(np.array([0, 0, 0.1, 0, 0, 0]))
    assert mc.fade == pytest.approx(1.0)
    mc.power_loss()
    assert mc.fade == 0.0 and mc.mode == "parking"
    for _ in range(10000):
        mc.update(np.array([0, 0, 0.1, 0, 0, 0]))
    assert mc.mode == "settled"
    # parked on the end stops (past the stop margin the command keeps in neutral)
    np.testing.assert_allclose(mc.extension, -G.jack_stroke / 2, atol=1e-9)


def test_non_finite_cue_is_rejected_with_the_dof():
    mc = MotionControl(G, dt=2e-3, start_mode="neutral")
    with pytest.raises(FfstwinError, match=r"bad: \['pitch'\]"):
        mc.update([0, 0, 0, 0, math.nan, 0])
    with pytest.raises(FfstwinError, match="start_mode"):
        MotionControl(G, start_mode="flying")


def test_servo_notch_and_pressure_highpass_frequency_response(servo_kernel):
    dt = 5e-4
    w0 = 2 * math.pi * 8.0
    row = JackServoParams(
        notch_frequency=w0, notch_damping_zero=0.0, notch_damping_pole=0.5
    ).packed(dt)
    b, a = row[5:8], np.array([1.0, row[8], row[9]])
    w, h = signal.freqz(b, a, worN=[w0 * dt, 2 * math.pi * 0.5 * dt, 2 * math.pi * 80 * dt])
    assert abs(h[0]) < 1e-9  # a zero-damping notch nulls its frequency (prewarped): rounding
    # the pole damping's droop (analog, zeta_p 0.5): 1 - |H| = 2.0e-3 at 0.5 Hz, 5.1e-3 at 80 Hz
    assert abs(h[1]) == pytest.approx(1.0, abs=3e-3) and abs(h[2]) == pytest.approx(1.0, abs=0.01)
    hp = JackServoParams(pressure_highpass=2 * math.pi * 0.5).packed(dt)
    w, h = signal.freqz(
        [hp[4], -hp[4]], [1.0, -hp[3]], worN=[0.0, 2 * math.pi * 0.5 * dt, 2 * math.pi * 20 * dt]
    )
    assert (
        abs(h[0]) < 1e-12
        # a = e^(-wc dt), g = (1 + a) / 2: off the analog corner by O((wc dt)^2), measured 1e-7
        and abs(h[1]) == pytest.approx(1 / math.sqrt(2), rel=1e-5)
        and abs(h[2]) > 0.99
    )


def test_servo_terms_and_saturation(servo_kernel):
    p = JackServoParams(
        position_gain=4.0,
        velocity_feedforward=0.1,
        pressure_gain=0.0,
        current_limit=0.1,
        valve_null_offset=0.002,
        position_offset=0.001,
        velocity_gain=0.0,
        acceleration_gain=0.0,
        computation_delay=0,  # the terms of one sample; the delay is tested below
    )
    dt = 5e-4
    s = JackServo(dataclasses.replace(p, interpolation_steps=2), 2, dt)
    raw = np.full(2, -0.001)  # reads 0 m once calibrated (position_offset 1 mm)
    s.reset(raw, np.zeros(2))
    # a new command ramps over 2 steps: half of it in the first, at its rate target / 2 / dt
    out = s(np.array([0.01, 1.0]), raw, np.zeros(2))
    # 4 * 0.005 + 0.1 * 0.005 / 5e-4 + 0.002 = 1.022 -> saturates at 0.1 A; the second too
    assert out[0] == pytest.approx(0.1) and out[1] == pytest.approx(0.1)
    s.reset(raw, np.zeros(2))
    out = s(np.array([1e-4, -1e-4]), raw, np.zeros(2))
    # 4 * 5e-5 + 0.1 * 0.1 + 0.002 = 0.0122; -4 * 5e-5 - 0.01 + 0.002 = -0.0082
    assert out[0] == pytest.approx(0.0122) and out[1] == pytest.approx(-0.0082)
    out = s(np.array([1e-4, -1e-4]), raw, np.zeros(2))  # the ramp ends on the target
    assert out[0] == pytest.approx(4 * 1e-4 + 0.01 + 0.002)
    out = s(np.array([1e-4, -1e-4]), raw, np.zeros(2))  # held: no feed-forward any more
    assert out[0] == pytest.approx(4 * 1e-4 + 0.002)


def test_servo_velocity_acceleration_and_load_pressure_terms(servo_kernel):
    # hand calculation of Fig 29 + the added terms: KV (rate - v), KA (a_cmd - a_meas), the
    # pressure feedback on p_A - p_B less the load-pressure reference
    dt = 5e-4
    p = JackServoParams(
        position_gain=4.0,
        velocity_feedforward=0.1,
        velocity_gain=0.05,
        acceleration_gain=5e-4,
        pressure_gain=0.0,
        interpolation_steps=2,
        computation_delay=0,
    )
    s = JackServo(p, 1, dt)
    s.reset(np.zeros(1), np.zeros(1))
    # a 1e-4 m command over 2 steps: rate 0.1 m/s, its change 0 -> 0.1 m/s over the tick's
    # 1 ms is 100 m/s^2; the jack measured at 0.02 m/s, up from 0 (40 m/s^2 measured)
    out = s(np.array([1e-4]), np.zeros(1), np.zeros(1), velocity=np.array([0.02]))
    expected = 4 * 5e-5 + 0.1 * 0.1 + 0.05 * (0.1 - 0.02) + 5e-4 * (100.0 - 40.0)
    assert out[0] == pytest.approx(expected, rel=1e-12)
    # the second step: the same rate (no new acceleration event, the tick's one still
    # applies), velocity steady at 0.02 m/s (0 measured acceleration)
    out = s(np.array([1e-4]), np.full(1, 5e-5), np.zeros(1), velocity=np.array([0.02]))
    expected = 4 * (1e-4 - 5e-5) + 0.1 * 0.1 + 0.05 * 0.08 + 5e-4 * 100.0
    assert out[0] == pytest.approx(expected, rel=1e-12)
    # pressure feedback on the deviation from the reference: equal ones cancel
    q = dataclasses.replace(p, pressure_gain=1e-9, velocity_gain=0.0, acceleration_gain=0.0)
    s = JackServo(q, 1, dt)
    s.reset(np.zeros(1), np.zeros(1))
    held = s(np.zeros(1), np.zeros(1), np.full(1, 2e6), pressure_reference=np.full(1, 2e6))
    assert held[0] == 0.0
    felt = s(np.zeros(1), np.zeros(1), np.full(1, 3e6), pressure_reference=np.full(1, 2e6))
    hp = JackServoParams(pressure_highpass=q.pressure_highpass).packed(dt)
    # the high-pass of a 1e6 Pa step of the deviation: gain * 1e6 (its first sample)
    assert felt[0] == pytest.approx(-1e-9 * hp[SERVO_PARAM["highpass_gain"]] * 1e6, rel=1e-12)


def test_compiled_leg_extensions_match_the_kinematics(motion_kernel):
    from ffstwin.controllers.motion_kernels import leg_extensions
    from ffstwin.mjcf.stewart_kinematics import leg_lengths, world_pose

    rng = np.random.default_rng(5)
    out = np.zeros(6)
    for pose in rng.uniform(-0.3, 0.3, size=(50, 6)):
        leg_extensions(
            pose,
            np.ascontiguousarray(G.platform_anchors),
            np.ascontiguousarray(G.base_anchors),
            G.neutral_height,
            np.ascontiguousarray(G.neutral_leg_length),
            out,
        )
        # the compiled legs take a cab pose; the kinematics a world pose
        world = world_pose(pose)
        np.testing.assert_allclose(out, leg_lengths(G, world) - G.neutral_leg_length, atol=1e-12)


def test_leg_accelerations_scale_down_together_to_the_pressure_available(motion_kernel):
    # two legs asking 4 and -2 m/s^2; leg 0 needs 1e6 Pa per m/s^2 of its own and 5e5 per
    # m/s^2 of leg 1's: 4e6 - 1e6 = 3e6 Pa against 1.5e6 available -> both scale by 0.5
    from ffstwin.controllers.motion_kernels import limit_legs

    dt = 1e-3
    target = np.array([4.0 * dt * dt, -2.0 * dt * dt])  # from rest: a = target / dt^2
    ext, rate = np.zeros(2), np.zeros(2)
    p = np.zeros(4 + 2)
    p[:4] = [1e6, 5e5, 0.0, 0.0]  # leg_pressure, row-major (leg 1 unchecked: 0 available)
    p[4:] = [1.5e6, 0.0]
    limits = (10.0, 10.0, 10.0)  # acceleration, velocity, braking
    acc = np.zeros(2)
    limit_legs(target, target.copy(), ext, rate, acc, dt, limits, -1.0, 1.0, p, 0)
    np.testing.assert_allclose(rate, [0.5 * 4.0 * dt, 0.5 * -2.0 * dt], rtol=1e-12)
    np.testing.assert_allclose(acc, [0.5 * 4.0, 0.5 * -2.0], rtol=1e-9)
    # within the margin: untouched
    ext, rate = np.zeros(2), np.zeros(2)
    p[4] = 4e6
    limit_legs(target, target.copy(), ext, rate, acc, dt, limits, -1.0, 1.0, p, 0)
    np.testing.assert_allclose(rate, [4.0 * dt, -2.0 * dt], rtol=1e-12)  # as above: rounding


def _follow(targets, dt, limits):
    """One leg following ``targets`` through limit_legs (no pressure check): its extensions."""
    from ffstwin.controllers.motion_kernels import limit_legs

    ext, rate, prev, acc = np.zeros(1), np.zeros(1), np.zeros(1), np.zeros(1)
    p = np.zeros(2)
    out = []
    for x in targets:
        tgt = np.array([x])
        limit_legs(tgt, prev, ext, rate, acc, dt, limits, -10.0, 10.0, p, 0)
        prev[:] = tgt
        out.append(ext[0])
    return np.array(out)


def test_a_feasible_leg_command_passes_the_limits_unchanged(motion_kernel):
    # a 0.1 m, 1 Hz sine ramped in from rest by a quintic over a period: its peaks (0.63 m/s,
    # 4.4 m/s^2) inside 1 m/s and 8 m/s^2, the leg lands on it every tick (to round-off)
    dt = 2e-3
    t = np.arange(0, 3.0, dt)
    ramp = np.clip(t, 0, 1) ** 3 * (10 - 15 * np.clip(t, 0, 1) + 6 * np.clip(t, 0, 1) ** 2)
    x = 0.1 * ramp * np.sin(2 * np.pi * t)
    np.testing.assert_allclose(_follow(x, dt, (8.0, 1.0, 4.0)), x, atol=1e-12)  # round-off


def test_a_leg_far_behind_closes_its_gap_on_the_braking_curve_without_overshoot(motion_kernel):
    # a 0.5 m step: the leg accelerates, cruises at 1 m/s, brakes at 4 m/s^2 and lands within
    # the deadbeat band (2 braking dt^2 = 32 um) of the target, never past it by more
    dt = 2e-3
    e = _follow(np.full(1000, 0.5), dt, (8.0, 1.0, 4.0))
    v = np.diff(e) / dt
    assert e.max() <= 0.5 + 2 * 4.0 * dt * dt  # the deadbeat band above
    assert abs(e[-1] - 0.5) < 1e-9
    assert np.abs(v).max() <= 1.0 + 1e-12 and np.abs(np.diff(v)).max() / dt <= 8.0 + 1e-9
    # a sine beyond the velocity limit (0.3 m at 1 Hz: 1.9 m/s) is cut, never overshot: the
    # leg stays inside the target's range and reverses no harder than its limit
    t = np.arange(0, 6.0, dt)
    e = _follow(0.3 * np.sin(2 * np.pi * t), dt, (8.0, 1.0, 4.0))
    assert np.abs(e).max() <= 0.3
    assert np.abs(np.diff(e, 2)).max() / dt**2 <= 8.0 + 1e-9  # rounding of diff / dt^2


def test_the_computation_delay_applies_each_sample_one_later(servo_kernel):
    dt = 5e-4
    p = JackServoParams(
        position_gain=4.0,
        velocity_feedforward=0.0,
        velocity_gain=0.0,
        acceleration_gain=0.0,
        pressure_gain=0.0,
        interpolation_steps=1,
    )
    now = JackServo(dataclasses.replace(p, computation_delay=0), 1, dt)
    late = JackServo(dataclasses.replace(p, computation_delay=1), 1, dt)
    for s in (now, late):
        s.reset(np.zeros(1), np.zeros(1))
    outs = []
    for x in (0.0, 1e-3, -2e-3, 0.5e-3):
        outs.append((now(np.zeros(1), np.full(1, x), np.zeros(1))[0],
                     late(np.zeros(1), np.full(1, x), np.zeros(1))[0]))  # fmt: skip
    direct = [a for a, _ in outs]
    assert [b for _, b in outs] == [0.0, *direct[:-1]]


# the hash is uint64 arithmetic modulo 2**64 by design; numpy warns of the wrap in Python mode
@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
def test_sensor_noise_is_a_reproducible_hash_with_the_stated_statistics(servo_kernel):
    from ffstwin.controllers.jack_servo_kernel import gaussian

    draws = np.array([gaussian(7, 3, k, 0) for k in range(20000)])
    # 20 000 standard normals: the mean within 4 sigma/sqrt(n) = 0.028, the std within 2 %
    # (4 x its sigma/sqrt(2 n) = 0.005)
    assert abs(draws.mean()) < 0.028 and abs(draws.std() - 1.0) < 0.02
    assert gaussian(7, 3, 11, 0) == draws[11]  # a pure function of its arguments
    other = np.array([gaussian(7, 4, k, 0) for k in range(20000)])
    # streams (actuators) independent: 4 x 1/sqrt(n) = 0.028
    assert abs(np.corrcoef(draws, other)[0, 1]) < 0.03
    # through the servo: position noise and quantisation at the stated size
    dt = 5e-4
    p = JackServoParams(position_gain=1.0, velocity_feedforward=0.0, velocity_gain=0.0,
                        acceleration_gain=0.0, pressure_gain=0.0, computation_delay=0,
                        position_noise=1e-6, interpolation_steps=1)  # fmt: skip
    s = JackServo(p, 1, dt)
    s.reset(np.zeros(1), np.zeros(1))
    currents = np.array([s(np.zeros(1), np.zeros(1), np.zeros(1))[0] for _ in range(5000)])
    # KP times the noise: 5000 draws, the std's sigma 1/sqrt(2 n) = 1 %: 5 sigma
    assert np.std(currents) == pytest.approx(1.0 * 1e-6, rel=0.05)
    q = dataclasses.replace(p, position_noise=0.0, position_resolution=1e-3)
    s = JackServo(q, 1, dt)
    s.reset(np.zeros(1), np.zeros(1))
    assert s(np.zeros(1), np.full(1, 0.0004), np.zeros(1))[0] == 0.0  # reads 0 mm
    assert s(np.zeros(1), np.full(1, 0.0006), np.zeros(1))[0] == pytest.approx(-1e-3)


def test_pressure_gain_falls_toward_the_stroke_ends(servo_kernel):
    # KDP * sqrt(1 - (A x / V_c)^2): with A / V_c = 1.6 1/m, at x = 0.5 m the factor is 0.6;
    # the first high-pass sample of a 1e6 Pa step is its gain times 1e6
    dt = 5e-4
    p = JackServoParams(position_gain=0.0, velocity_feedforward=0.0, velocity_gain=0.0,
                        acceleration_gain=0.0, pressure_gain=1e-9, computation_delay=0,
                        pressure_gain_scheduling=1.6, interpolation_steps=1)  # fmt: skip
    hp = p.packed(dt)[SERVO_PARAM["highpass_gain"]]
    for x, factor in ((0.0, 1.0), (0.5, 0.6), (-0.5, 0.6)):
        s = JackServo(p, 1, dt)
        s.reset(np.full(1, x), np.zeros(1))
        s(np.full(1, x), np.full(1, x), np.zeros(1))  # the high-pass seeded at 0 Pa
        out = s(np.full(1, x), np.full(1, x), np.full(1, 1e6))[0]
        assert out == pytest.approx(-1e-9 * factor * hp * 1e6, rel=1e-9)
