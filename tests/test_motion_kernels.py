"""The motion control module's compiled kernels (``ffstwin.controllers.motion_kernels``) on
the compiled code and on its Python source (conftest.kernel_mode), against independent
references: an inverse kinematics written here with scipy's Rotation, the quintic's values
by hand, the documented mode events, park speed and fade; no MuJoCo."""

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from ffstwin.controllers import motion_kernels as mk
from ffstwin.controllers.motion_control import MotionControl, MotionControlParams
from ffstwin.controllers.motion_layout import EVENT_CODES, MC_STATE, MODE_CODES
from ffstwin.mjcf.stewart_geometry import StewartGeometry

G = StewartGeometry()


@pytest.fixture
def motion_kernel(kernel_mode):
    """Each test once on the compiled kernels and once on their Python source."""
    return kernel_mode


def _ik(pose):
    """Leg extensions of a cab pose, written independently: the cab frame (x forward, y right,
    z down) is the world's (z up) turned half a turn about x, so the world position is
    (x, -y, h0 - z) and the world attitude Z-Y-X Euler (yaw, pitch, roll) = (-psi, -theta, phi)
    (a half turn about x flips the y and z rotations); legs |p + R a - b| - L0."""
    x, y, z, roll, pitch, yaw = pose
    r = Rotation.from_euler("ZYX", [-yaw, -pitch, roll]).as_matrix()
    p = np.array([x, -y, G.neutral_height - z])
    legs = p + G.platform_anchors @ r.T - G.base_anchors
    return np.linalg.norm(legs, axis=1) - G.neutral_leg_length


def _legs(pose):
    out = np.zeros(6)
    mk.leg_extensions(
        np.asarray(pose, dtype=float),
        np.ascontiguousarray(G.platform_anchors),
        np.ascontiguousarray(G.base_anchors),
        G.neutral_height,
        np.ascontiguousarray(G.neutral_leg_length),
        out,
    )
    return out


def test_leg_extensions_match_a_rotation_matrix_inverse_kinematics(motion_kernel):
    """Random cab poses (+/-0.3 m, +/-0.3 rad): the kernel's legs equal the scipy-Rotation
    IK; neutral is all zeros; a pure 0.1 m heave down (cab z) shortens every leg."""
    rng = np.random.default_rng(17)
    for pose in rng.uniform(-0.3, 0.3, size=(20, 6)):
        # ~3 m legs through a few dozen flops: 1e-12 m is a few ulps of the length
        np.testing.assert_allclose(_legs(pose), _ik(pose), atol=1e-12)
    np.testing.assert_allclose(_legs(np.zeros(6)), 0.0, atol=1e-12)  # rounding of |L0| only
    assert np.all(_legs([0, 0, 0.1, 0, 0, 0]) < 0.0)
    # +pitch nose up (cab): the front legs (anchors at +x) lengthen, the aft ones shorten
    front = G.platform_anchors[:, 0] > 0.0
    e = _legs([0, 0, 0, 0, 0.1, 0])
    assert np.all(e[front] > 0.0) and np.all(e[~front] < 0.0)


def test_cushion_is_identity_inside_its_knee_and_saturates_smoothly(motion_kernel):
    """The documented cushion: identity within soft - cushion_length, odd, monotone, never
    past ``soft``, with a continuous slope (1) at the knee and approaching ``soft`` far out."""
    soft, length = 0.58, 0.1
    knee = soft - length
    x = np.linspace(-3.0, 3.0, 2001)
    y = x.copy()
    mk.cushion(y, soft, length)
    inside = np.abs(x) <= knee
    np.testing.assert_array_equal(y[inside], x[inside])
    # never past soft (far out tanh rounds to 1: on it), strictly rising where tanh < 1
    assert np.all(np.abs(y) <= soft) and np.all(np.diff(y) >= 0.0)
    near = np.abs(x) < knee + 1.5 * length
    assert np.all(np.abs(y[near]) < soft) and np.all(np.diff(y[near]) > 0.0)
    mirrored = -x
    mk.cushion(mirrored, soft, length)
    np.testing.assert_array_equal(mirrored, -y)  # odd
    h = 1e-7
    z = np.array([knee + h])
    mk.cushion(z, soft, length)
    # just past the knee the slope is 1 - O(h / length): 1e-6 covers h / length = 1e-6
    assert (z[0] - knee) / h == pytest.approx(1.0, abs=1e-6)
    far = np.array([knee + 20 * length])
    mk.cushion(far, soft, length)
    assert far[0] == pytest.approx(soft, abs=1e-15)  # tanh(20) is 1 to 4e-18


def test_mode_events_follow_the_documented_codes(motion_kernel):
    """``EVENT_CODES`` on a state: engage only from settled (remembering where the legs
    are), fade in/out set the fade target, park moves an engaged module to parking (a settled
    one stays), power loss also drops the fade at once and latches power_lost."""
    s = np.zeros(len(MC_STATE))
    e0, f0 = MC_STATE["extension0"], MC_STATE["engage_from0"]
    s[e0 : e0 + 6] = np.arange(6) * -0.1
    s[MC_STATE["mode_time"]] = 3.0
    mk.motion_event(s, EVENT_CODES["engage"])
    assert s[MC_STATE["mode"]] == MODE_CODES["engaging"] and s[MC_STATE["mode_time"]] == 0.0
    np.testing.assert_array_equal(s[f0 : f0 + 6], np.arange(6) * -0.1)
    s[MC_STATE["mode"]] = MODE_CODES["neutral"]
    s[MC_STATE["mode_time"]] = 1.0
    mk.motion_event(s, EVENT_CODES["engage"])  # already engaged: nothing
    assert s[MC_STATE["mode"]] == MODE_CODES["neutral"] and s[MC_STATE["mode_time"]] == 1.0
    mk.motion_event(s, EVENT_CODES["fade_in"])
    assert s[MC_STATE["fade_target"]] == 1.0
    mk.motion_event(s, EVENT_CODES["fade_out"])
    assert s[MC_STATE["fade_target"]] == 0.0
    mk.motion_event(s, EVENT_CODES["fade_in"])
    s[MC_STATE["fade"]] = 0.7
    mk.motion_event(s, EVENT_CODES["park"])
    assert s[MC_STATE["mode"]] == MODE_CODES["parking"] and s[MC_STATE["fade_target"]] == 0.0
    assert s[MC_STATE["fade"]] == 0.7 and s[MC_STATE["power_lost"]] == 0.0  # park fades out
    s[MC_STATE["mode"]] = MODE_CODES["neutral"]
    mk.motion_event(s, EVENT_CODES["power_loss"])
    assert s[MC_STATE["mode"]] == MODE_CODES["parking"]
    assert s[MC_STATE["fade"]] == 0.0 and s[MC_STATE["power_lost"]] == 1.0
    settled = np.zeros(len(MC_STATE))
    mk.motion_event(settled, EVENT_CODES["park"])
    assert settled[MC_STATE["mode"]] == MODE_CODES["settled"]


def test_engage_follows_the_quintic_and_reaches_neutral_at_engage_time(motion_kernel):
    """From the bottom (-0.58 m) over a 1 s engage (peak 1.09 m/s, 3.3 m/s^2: inside the
    limits, so the legs land on the ramp): at t/T = 1/4 and 1/2 the quintic by hand is
    0.25^3 (10 - 3.75 + 0.375) = 0.103515625 and 0.5; neutral at 1 s, the legs at 0."""
    dt, t_engage = 2e-3, 1.0
    mc = MotionControl(G, MotionControlParams(engage_time=t_engage), dt=dt)
    start = mc.extension[0]
    assert start == pytest.approx(-0.58, abs=1e-15)  # 0.6 stroke/2 - 0.02 margin, rounding
    mc.update(np.zeros(6))  # a settled tick: nothing moves
    assert mc.mode == "settled" and np.all(mc.extension == start) and mc.weight == 0.0
    mc.engage()
    got = {}
    for k in range(1, 501):
        e, _ = mc.update(np.zeros(6))
        got[k] = e
        if k < 500:
            assert mc.mode == "engaging"
    assert mc.mode == "neutral"
    # the mode clock sums 2e-3 per tick: the 1/4 and 1/2 marks are the 125th and 250th tick
    # to a few ulps of the quintic's argument; 1e-9 m is far below one tick's 2 mm of travel
    np.testing.assert_allclose(got[125], start * (1 - 0.103515625), atol=1e-9)
    np.testing.assert_allclose(got[250], start * 0.5, atol=1e-9)
    np.testing.assert_allclose(got[500], 0.0, atol=1e-9)  # as above


def test_fade_weight_and_lowpass_reach_the_cue(motion_kernel):
    """In neutral, a 0.5 s fade: half way the fade is 0.5 and the weight quintic(0.5) = 0.5;
    once faded in, the unity-DC-gain low-pass puts the command on the cue; the legs on its
    IK. A fade out returns the weight to 0."""
    dt = 2e-3
    mc = MotionControl(G, MotionControlParams(fade_time=0.5), dt=dt, start_mode="neutral")
    cue = np.array([0.05, -0.03, 0.02, 0.02, -0.03, 0.04])
    mc.update(cue)
    assert mc.weight == 0.0  # not faded in: the cue has no weight
    mc.fade_in()
    for _ in range(125):
        mc.update(cue)
    assert mc.fade == pytest.approx(0.5, abs=1e-12)  # 125 sums of 2e-3 / 0.5, rounding
    assert mc.weight == pytest.approx(0.5, abs=1e-12)  # quintic(0.5) = 0.5, same rounding
    for _ in range(500):
        mc.update(cue)
    assert mc.weight == 1.0
    # the 30 Hz low-pass settles in ~50 ms; 0.75 s later it is on the cue to round-off
    np.testing.assert_allclose(mc.pose_command, cue, atol=1e-12)
    np.testing.assert_allclose(mc.extension, _ik(cue), atol=1e-9)  # deadbeat legs, round-off
    mc.fade_out()
    for _ in range(300):
        mc.update(cue)
    assert mc.weight == 0.0 and mc.fade == 0.0


def test_park_descends_at_park_speed_and_slows_on_the_cushion(motion_kernel):
    """Parking from neutral at 0.5 m/s: each leg's rate turned to it at ``park_acceleration``,
    well above the cushion the legs descend at ``park_speed``; within ``cushion_length`` of
    the stop at height/cushion_length of it, at least 5 %; they settle on the end stop
    (-stroke/2), past the 0.02 m stop margin."""
    dt = 2e-3
    p = MotionControlParams(park_speed=0.5, cushion_length=0.1)
    mc = MotionControl(G, p, dt=dt, start_mode="neutral")
    mc.park()
    assert mc.mode == "parking"
    rates, ext = [], []
    for _ in range(3000):
        e, r = mc.update(np.zeros(6))
        rates.append(r[0])
        ext.append(e[0])
        if mc.mode == "settled":
            break
    assert mc.mode == "settled"
    rates, ext = np.array(rates), np.array(ext)
    floor = -G.jack_stroke / 2
    np.testing.assert_allclose(mc.extension, floor, atol=1e-6)  # the settle test's 1 um
    high = ext - floor > 0.2  # well above the cushion, after the first 0.25 s
    cruise = rates[125:][high[125:]]
    assert cruise.size > 100
    # the rate turns at park_acceleration (2 m/s^2: 0.5 m/s in 125 ticks), then it is the
    # park speed
    assert np.abs(np.diff(np.concatenate([[0.0], rates[:300]]))).max() <= 2.0 * dt + 1e-12
    np.testing.assert_allclose(cruise, -0.5, rtol=1e-9)
    assert np.all(rates >= -0.5 - 1e-12)  # never faster than park_speed (round-off)
    low = (ext - floor < 0.004) & (ext - floor > 1e-4)
    # in the last 5 % of the cushion the target creeps at 5 % of park_speed (0.025 m/s)
    assert low.any() and np.all(np.abs(rates[low]) <= 0.025 + 1e-9)


def test_power_loss_while_engaging_parks_from_where_it_is(motion_kernel):
    """An emergency stop part way up the engage ramp: the fade drops, parking starts at once
    and the legs go back down (never up past where they were)."""
    mc = MotionControl(G, MotionControlParams(engage_time=1.0), dt=2e-3)
    mc.engage()
    for _ in range(200):
        mc.update(np.zeros(6))
    top = mc.extension.copy()
    mc.emergency_stop()
    assert mc.mode == "parking" and mc.power_lost and mc.fade == 0.0
    for _ in range(1600):  # (3.2 s: the turn, and the way back down at 0.1 m/s)
        e, _ = mc.update(np.zeros(6))
        # stopping from 1.0 m/s (the quintic's rate at 0.4 of the ramp, 30 0.4^2 0.6^2 x
        # 0.58 m/s) at the 2 m/s^2 park_acceleration carries it up v^2 / 2a = 0.25 m; 0.26
        # leaves a tick (a park turns the legs gently: 0.2 g, where the 10 m/s^2 leg limit
        # stopped it in 0.05 m at a g)
        assert np.all(e <= top + 0.26)
    assert np.all(mc.extension < top) and np.all(mc.rate < 0.0)


@pytest.mark.parametrize("kernel", ["both"])  # once, not per kernel: it compares the two
def test_the_compiled_tick_is_its_python_source(kernel):
    """A random cue over engage, fade in, cueing and park (with a pressure check): the
    compiled tick and its Python source agree to 1e-12 (libm's sin/cos/tanh may differ by an
    ulp); the helpers called from the Python tick are the compiled ones here."""
    python = getattr(mk.motion_tick, "py_func", mk.motion_tick)
    lp = np.eye(6) * 2e5 + 1e4
    mc_a = MotionControl(
        G, MotionControlParams(engage_time=0.2), dt=2e-3, leg_pressure=lp,
        pressure_available=np.full(6, 1.5e6),
    )  # fmt: skip
    sa, sb = mc_a.state, mc_a.state.copy()
    args = (mc_a.packed, mc_a.platform_anchors, mc_a.base_anchors, mc_a.neutral)
    rng = np.random.default_rng(3)
    events = {0: "engage", 150: "fade_in", 500: "park"}
    for k in range(700):
        if k in events:
            mk.motion_event(sa, EVENT_CODES[events[k]])
            mk.motion_event(sb, EVENT_CODES[events[k]])
        cue = rng.uniform(-0.2, 0.2, 6)
        wa = mk.motion_tick(*args, sa, cue)
        wb = python(*args, sb, cue)
        assert wa == pytest.approx(wb, rel=1e-12, abs=1e-15)  # see the docstring
        np.testing.assert_allclose(sa, sb, rtol=1e-12, atol=1e-12)  # see the docstring
        sb[:] = sa  # each tick from the same state: an ulp does not grow over the run
    assert math.isfinite(wa)
