"""The jack servo sample's arithmetic against references written here, compiled and as
Python (conftest.kernel_mode): the sensor-noise hash against splitmix64 and Box-Muller in
plain Python integers (and splitmix64's published sequence), the notch against
scipy.signal.lfilter, the sensor calibration, the command interpolation and its
acceleration event sample by sample, the output limits, the gain schedule below 1 1/m."""

import math

import numpy as np
import pytest
from scipy import signal

from ffstwin.controllers import jack_servo_kernel
from ffstwin.controllers.jack_servo import SERVO_PARAM, SERVO_STATE, JackServo, JackServoParams

DT = 5e-4
MASK = (1 << 64) - 1
GOLDEN, M1, M2 = 0x9E3779B97F4A7C15, 0xBF58476D1CE4E5B9, 0x94D049BB133111EB
BARE = dict(  # a servo of position feedback only, undelayed, one-step interpolation
    velocity_feedforward=0.0,
    velocity_gain=0.0,
    acceleration_gain=0.0,
    pressure_gain=0.0,
    computation_delay=0,
    interpolation_steps=1,
    current_limit=10.0,
)


@pytest.fixture(autouse=True)
def kernel(kernel_mode):
    return kernel_mode


def mix(z):
    """splitmix64's output function (Steele, Lea & Flood 2014), in Python integers."""
    z = ((z ^ (z >> 30)) * M1) & MASK
    z = ((z ^ (z >> 27)) * M2) & MASK
    return z ^ (z >> 31)


def reference_gaussian(seed, stream, sample, channel):
    """The documented noise: three chained splitmix64 hashes of (seed, stream, sample,
    channel), two 53-bit uniforms, Box-Muller's cosine branch."""
    z = mix((seed * GOLDEN + stream) & MASK)
    z = mix((z + sample * GOLDEN) & MASK)
    z = mix((z + channel) & MASK)
    u1 = ((z >> 11) + 0.5) / 2.0**53
    u2 = (mix((z + GOLDEN) & MASK) >> 11) / 2.0**53
    return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)


def servo(**kw):
    s = JackServo(JackServoParams(**{**BARE, **kw}), 1, DT)
    s.reset(np.zeros(1), np.zeros(1))
    return s


def call(s, target, length=0.0, dp=0.0, velocity=0.0):
    one = np.ones(1)
    return s(target * one, length * one, dp * one, velocity=velocity * one)[0]


def test_the_reference_mix_is_splitmix64():
    """The reference's output function gives splitmix64's published sequence for seed
    1234567 (state += golden gamma, then the output function)."""
    state, got = 1234567, []
    for _ in range(3):
        state = (state + GOLDEN) & MASK
        got.append(mix(state))
    assert got == [6457827717110365317, 3203168211198807973, 9817491932198370423]


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # uint64 wraps
def test_sensor_noise_is_splitmix64_box_muller():
    """Bit for bit (1e-15 relative: libm's log/cos may differ by an ulp when compiled)."""
    for args in [(0, 0, 0, 0), (7, 3, 11, 0), (7, 3, 11, 1), (2**31, 5, 10**9, 1), (1, 6, 3, 0)]:
        assert jack_servo_kernel.gaussian(*args) == pytest.approx(
            reference_gaussian(*args), rel=1e-15, abs=1e-300
        )


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")  # uint64 wraps
def test_noise_enters_each_sensor_on_its_own_channel():
    """Position noise is KP x noise on channel 0 of (seed, actuator, sample), pressure noise
    KDP x its high-pass x noise on channel 1; a noise below 1 Pa still counts."""
    s = servo(position_gain=3.0, position_noise=2e-6, noise_seed=9)
    for k in range(4):
        expected = -3.0 * 2e-6 * reference_gaussian(9, 0, k, 0)
        assert call(s, 0.0) == pytest.approx(expected, rel=1e-12)
    s = servo(position_gain=0.0, pressure_gain=1e-3, pressure_noise=0.5, noise_seed=9)
    gain = JackServoParams(**BARE).packed(DT)[SERVO_PARAM["highpass_gain"]]
    first = call(s, 0.0)
    assert first == pytest.approx(-1e-3 * gain * 0.5 * reference_gaussian(9, 0, 0, 1), rel=1e-9)


def test_the_notch_is_its_biquad():
    """Position feedback through the notch, scaled and offset: the current is
    current_scale x lfilter(b, a, KP x error) + null offset, sample by sample, for a random
    error sequence (1e-12 relative: the same recursion, rounding only)."""
    p = JackServoParams(
        **{**BARE, "position_gain": 5.0},
        notch_frequency=2 * math.pi * 9.0,
        notch_damping_zero=0.1,
        notch_damping_pole=0.6,
        current_scale=1.3,
        valve_null_offset=0.004,
    )
    row = p.packed(DT)
    b, a = row[5:8], np.array([1.0, row[8], row[9]])
    s = JackServo(p, 1, DT)
    s.reset(np.zeros(1), np.zeros(1))
    rng = np.random.default_rng(5)
    errors = rng.uniform(-1e-3, 1e-3, 200)
    currents = [call(s, 0.0, length=-e) for e in errors]
    expected = 1.3 * signal.lfilter(b, a, 5.0 * errors) + 0.004
    np.testing.assert_allclose(currents, expected, rtol=1e-12, atol=1e-15)
    assert s.states[0][SERVO_STATE["valve_command"]] == currents[-1]  # held for the record


def test_sensor_calibration_and_both_limits():
    """measured = raw x position_scale + position_offset, p = raw x pressure_scale +
    pressure_offset (by hand); the output clips at +/- current_limit."""
    s = JackServo(
        JackServoParams(**{**BARE, "position_scale": 1.1, "position_offset": 0.002}), 1, DT
    )
    s.reset(np.zeros(1), np.zeros(1))  # the servo now commands 0.002 m (the reading of 0)
    assert call(s, 0.002, length=0.001) == pytest.approx(6.0 * (0.002 - 0.0031), rel=1e-12)
    p = JackServoParams(
        **{**BARE, "position_gain": 0.0, "pressure_gain": 1e-9},
        pressure_scale=2.0,
        pressure_offset=1e5,
        pressure_highpass=1e-9,  # a high-pass this slow passes the first sample whole
    )
    s = JackServo(p, 1, DT)
    s.reset(np.zeros(1), np.zeros(1))
    gain = p.packed(DT)[SERVO_PARAM["highpass_gain"]]
    # the reset seeded the high-pass with the offset reading of 0 (2 x 0 + 1e5 Pa)
    assert call(s, 0.0, dp=3e6) == pytest.approx(-1e-9 * gain * (2 * 3e6), rel=1e-9)
    s = servo(position_gain=100.0, current_limit=0.05)
    assert call(s, 0.0, length=0.01) == -0.05
    assert call(s, 0.0, length=-0.01) == 0.05


def test_interpolation_and_its_acceleration_event_sample_by_sample():
    """A command interpolates over interpolation_steps to end exactly on the target; a new
    command during a ramp restarts it from where the ramp is; the acceleration feed-forward
    carries (rate change) / tick for exactly interpolation_steps samples."""
    n = 3
    s = servo(position_gain=0.0, velocity_feedforward=1.0, interpolation_steps=n)
    outs = [call(s, 0.007) for _ in range(n + 1)]  # 0.007 / 3, summed 3 times, is not 0.007
    rate = 0.007 / n / DT
    np.testing.assert_allclose(outs, [rate] * n + [0.0], rtol=1e-12)
    assert s.states[0][SERVO_STATE["interpolated_command"]] == 0.007
    s = servo(position_gain=1.0, velocity_feedforward=0.0, interpolation_steps=n)
    call(s, 0.003)  # a third of the way: 0.001
    first = call(s, 0.009)  # restarts from 0.001 toward 0.009: 0.001 + 0.008 / 3
    assert first == pytest.approx(0.001 + 0.008 / n, rel=1e-12)
    s = servo(position_gain=0.0, acceleration_gain=1e-3, interpolation_steps=n)
    outs = [call(s, 0.0006) for _ in range(2 * n + 2)]
    accel = 1e-3 * (0.0006 / n / DT) / (n * DT)  # KA x (0 -> rate) over the tick of n steps
    np.testing.assert_allclose(outs[:n], [accel] * n, rtol=1e-12)
    # the ramp's end: the rate falls back to 0, an event of -accel for another n samples
    np.testing.assert_allclose(outs[n : 2 * n], [-accel] * n, rtol=1e-12)
    assert outs[2 * n :] == [0.0, 0.0]  # and none after it
    s = servo(position_gain=0.0, acceleration_gain=1e-3, interpolation_steps=n)
    call(s, 0.0006)
    call(s, 0.0006)
    out = call(s, 0.0012)  # a new command from a moving ramp: the rate change, not the sum
    new_rate = (0.0012 - 0.0004) / n / DT
    assert out == pytest.approx(1e-3 * (new_rate - 0.0006 / n / DT) / (n * DT), rel=1e-9)


def test_the_gain_schedule_below_one_per_metre():
    """KDP sqrt(1 - (s x)^2) also for a schedule s < 1 1/m (a long oil column): at
    s = 0.5 1/m, x = 1.2 m the factor is 0.8."""
    kw = dict(position_gain=0.0, pressure_gain=1e-9, pressure_highpass=1e-9)
    plain = JackServo(JackServoParams(**{**BARE, **kw}), 1, DT)
    sched = JackServo(JackServoParams(**{**BARE, **kw, "pressure_gain_scheduling": 0.5}), 1, DT)
    for s in (plain, sched):
        s.reset(np.full(1, 1.2), np.zeros(1))
    ratio = call(sched, 1.2, length=1.2, dp=1e6) / call(plain, 1.2, length=1.2, dp=1e6)
    assert ratio == pytest.approx(0.8, rel=1e-12)


def test_the_pressure_highpass_is_its_first_order_filter():
    """Pressure feedback alone: -KDP x lfilter([g, -g], [1, -a], dp) for a random dp, with
    g, a the packed high-pass (1e-12: the same recursion)."""
    p = JackServoParams(**{**BARE, "position_gain": 0.0, "pressure_gain": 2e-9})
    row = p.packed(DT)
    a_hp, g_hp = row[SERVO_PARAM["highpass_pole"]], row[SERVO_PARAM["highpass_gain"]]
    s = JackServo(p, 1, DT)
    s.reset(np.zeros(1), np.zeros(1))
    rng = np.random.default_rng(2)
    dps = rng.uniform(-5e6, 5e6, 100)
    outs = [call(s, 0.0, dp=d) for d in dps]
    hp = signal.lfilter([g_hp, -g_hp], [1.0, -a_hp], dps)
    np.testing.assert_allclose(outs, -2e-9 * hp, rtol=1e-9, atol=1e-18)
