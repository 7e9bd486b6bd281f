"""Classical washout (thesis Fig 26): exact discretisation against the continuous filters,
zero-DC high-passes, tilt coordination of a sustained cue, the coordinated turn's frames."""

import math

import numpy as np
import pytest

from ffstwin.washout.classical import (
    PRESETS,
    ClassicalWashout,
    ClassicalWashoutParams,
    rotational_tf,
    tilt_tf,
    translational_tf,
)
from ffstwin.washout.frames import GRAVITY, body_to_earth, euler_rates, specific_force_at
from ffstwin.washout.lti import DiscreteLti

DT = 2e-3  # the motion rate, 500 Hz


def _channels(p: ClassicalWashoutParams):
    for w, z, b in zip(p.translational_frequency, p.translational_damping,
                       p.translational_break, strict=True):  # fmt: skip
        yield translational_tf(w, z, b)
    for w, z in zip(p.rotational_frequency, p.rotational_damping, strict=True):
        yield rotational_tf(w, z)
    yield tilt_tf(p.tilt_frequency, p.tilt_damping)


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_the_discrete_channels_match_their_continuous_transfer_functions(preset):
    # the bound: 0.1 dB / 1 deg to 10 rad/s (the hold's half tick is 0.57 deg there)
    from scipy.signal import freqs

    w = np.logspace(-2, 1, 40)
    for num, den in _channels(PRESETS[preset]):
        _, h = freqs(num, den, worN=w)
        hd = DiscreteLti(num, den, DT).frequency_response(w)
        assert np.abs(20 * np.log10(np.abs(hd) / np.abs(h))).max() < 0.1
        assert np.degrees(np.abs(np.angle(hd / h))).max() < 1.0


def test_the_high_pass_channels_have_no_dc_gain():
    # position over acceleration s / ((s + w_b)(s^2 + ...)), angle over rate s / (s^2 + ...)
    p = PRESETS["simona"]
    for num, den in list(_channels(p))[:6]:
        assert np.polyval(num, 0.0) == 0.0 and np.polyval(den, 0.0) != 0.0
    # and a held input is washed out: 1 m/s^2 for 60 s leaves the position at zero
    ch = DiscreteLti(*translational_tf(0.8, 1.0, 0.2), DT)
    out = [ch(1.0) for _ in range(int(60 / DT))]
    # the 0.2 rad/s break pole's residue 1 / 0.6^2 leaves 2.78 e^-12 = 1.7e-5 m at 60 s
    assert max(out) > 0.1 and abs(out[-1]) < 5e-5


def _cab_specific_force(poses, dt):
    """What the cab would sense, from its commanded motion: f = R^T (a - g_earth)."""
    a = np.gradient(np.gradient(poses[:, :3], dt, axis=0), dt, axis=0)
    out = []
    for pose, acc in zip(poses, a, strict=True):
        r = body_to_earth(*pose[3:])
        out.append(r.T @ (acc - np.array([0.0, 0.0, GRAVITY])))
    return np.array(out)


def test_a_sustained_forward_specific_force_is_held_by_tilt():
    # 1 m/s^2 forward from t = 1 s: washed out in position (< 5 mm at 30 s), held by a nose-up
    # tilt of asin(0.6 / g) = 3.51 deg (the 0.6 gain) reached at <= 3 deg/s, and the cab's
    # specific force keeps >= 90 % of the scaled cue (measured 99 % at the end)
    w = ClassicalWashout(PRESETS["simona"], DT)
    n = int(30 / DT)
    poses = np.array([w([1.0 if k * DT > 1.0 else 0.0, 0.0, -GRAVITY], [0, 0, 0])
                      for k in range(n)])  # fmt: skip
    assert abs(poses[-1, 0]) < 5e-3
    assert poses[-1, 4] == pytest.approx(math.asin(0.6 / GRAVITY), rel=0.01)
    assert np.abs(np.diff(poses[:, 4])).max() / DT <= math.radians(3.0) * (1 + 1e-9)
    f_sim = _cab_specific_force(poses, DT)
    assert f_sim[-100, 0] > 0.9 * 0.6


def test_a_steady_coordinated_turn_gives_no_surge_and_no_false_roll():
    # 25 deg bank at 120 m/s: turn rate g tan(phi) / V, body rates (0, w sin phi, w cos phi),
    # specific force (0, 0, -g / cos phi) - no lateral or longitudinal component. Fed specific
    # force in body axes the washout makes no sway and no roll (< 0.1 deg); the turn's body
    # pitch rate pitches the cab 0.25 deg for a few seconds, gravity's share of which the x
    # channel compensates: the sensed surge peaks at 0.048 m/s^2, under the otolith's 0.17
    # (Telban & Cardullo), and is gone once the pitch is (< 0.005 m/s^2 after 20 s)
    phi = math.radians(25.0)
    turn = GRAVITY * math.tan(phi) / 120.0
    rates = [0.0, turn * math.sin(phi), turn * math.cos(phi)]
    f = [0.0, 0.0, -GRAVITY / math.cos(phi)]
    w = ClassicalWashout(PRESETS["simona"], DT)
    poses = np.array([w(f, rates) for _ in range(int(30 / DT))])
    sensed = _cab_specific_force(poses, DT)[5:-5]
    t = np.arange(len(poses))[5:-5] * DT
    assert np.abs(sensed[:, 0]).max() < 0.17 and np.abs(sensed[t > 20, 0]).max() < 0.005
    # sway: second-order pitch x yaw terms only, measured 8e-5 m; a first-order leak would be
    # of the 32 mm surge's size, 1 mm is 3 % of it
    assert np.abs(poses[:, 1]).max() < 1e-3 and np.abs(sensed[:, 1]).max() < 0.005
    assert np.degrees(np.abs(poses[:, 3])).max() < 0.1
    # measured 0.38 mm of the 31.6 mm peak: the 0.2 rad/s break's tail; 1 mm = 3 % = e^-3.5
    assert abs(poses[-1, 0]) < 1e-3


def test_frames_by_hand():
    # the PRP 1 m ahead of the CG in a 0.5 rad/s yaw: centripetal -0.25 m/s^2 along x
    f = specific_force_at([0, 0, -GRAVITY], [0, 0, 0.5], [0, 0, 0], [1.0, 0, 0])
    np.testing.assert_allclose(f, [-0.25, 0, -GRAVITY], atol=1e-12)
    # a pitch acceleration of 2 rad/s^2 at a PRP 1 m ahead: w' x r = (0, 2, 0) x (1, 0, 0)
    f = specific_force_at([0, 0, -GRAVITY], [0, 0, 0], [0, 2.0, 0], [1.0, 0, 0])
    np.testing.assert_allclose(f, [0, 0, -GRAVITY - 2.0], atol=1e-12)
    # level: Euler rates are the body rates; a nose-up 30 deg pitch turns body x up
    np.testing.assert_allclose(euler_rates(0, 0, [0.1, 0.2, 0.3]), [0.1, 0.2, 0.3])
    r = body_to_earth(0, math.radians(30), 0)
    assert (r @ [1, 0, 0])[2] == pytest.approx(-0.5)


def test_bad_inputs_are_refused():
    w = ClassicalWashout()
    with pytest.raises(ValueError, match="finite"):
        w([0, math.nan, -GRAVITY], [0, 0, 0])
    with pytest.raises(Exception, match="tilt_rate_limit"):
        ClassicalWashoutParams(tilt_rate_limit=-1.0)
    with pytest.raises(ValueError, match="3 values"):
        ClassicalWashoutParams(translational_gain=(1.0, 1.0))
