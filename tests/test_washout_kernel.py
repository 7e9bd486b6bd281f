"""The washout kernel (:mod:`ffstwin.washout.kernel`) against independent references, each
check run on the compiled kernel (the native library, what :class:`Washout` calls) and on its
Python source (conftest.kernel_mode: what coverage and mutation testing can see): every
channel's discretisation against scipy's zero-order hold of the transfer function written out
by hand, single-channel steps against scipy's discrete simulation of that transfer function,
tilt coordination's asin(f / g) within its rate limit, and the adaptation's documented
onset and exponential release."""

import math

import numpy as np
import pytest
from scipy.signal import cont2discrete, dlsim, tf2ss

from ffstwin.sim.motion.washout_engine import Washout
from ffstwin.washout import kernel as wk
from ffstwin.washout.adaptive import AdaptiveParams
from ffstwin.washout.classical import PRESETS, ClassicalWashoutParams
from ffstwin.washout.frames import GRAVITY
from ffstwin.washout.layout import WO_OUT

SIMONA = PRESETS["simona"]


@pytest.fixture
def mode(kernel_mode):
    """The test once on the compiled kernel (the native library), once on its Python source."""
    return kernel_mode


def _kernel(engine: Washout, f, w, mode: str):
    """(ticks done, out (n, len(WO_OUT))) of ``engine``'s kernel over inputs f, w: the native
    library's entry (compiled) or ``wk.washout_run`` looked up now (the Python source under
    kernel_mode; the plain function under NUMBA_DISABLE_JIT=1)."""
    from ffstwin.sim import native

    f = np.ascontiguousarray(f, dtype=float)
    w = np.ascontiguousarray(w, dtype=float)
    out = np.zeros((f.shape[0], len(WO_OUT)))
    args = (engine.packed, engine.state, engine._cache, engine._work, f, w, *engine._anchors, out)
    if mode == "python":
        done = wk.washout_run(*args)
    else:
        done = native.call("washout_run", *args)
    return int(done), out


def _run(engine, f, w, mode):
    done, out = _kernel(engine, f, w, mode)
    assert done == len(f)
    return out


def _steady(n, f=(0.0, 0.0, -GRAVITY), w=(0.0, 0.0, 0.0)):
    return np.tile(np.asarray(f, dtype=float), (n, 1)), np.tile(np.asarray(w, dtype=float), (n, 1))


def _zoh(num, den, dt):
    """scipy's exact zero-order hold of num(s) / den(s) (via its controllable realisation)."""
    a, b, c, d = tf2ss(num, den)
    return cont2discrete((a, b, c, d), dt, method="zoh")[:4]


def _soft(x, gain, limit):
    """The documented soft limit of the scaled input: limit tanh(gain x / limit)."""
    return limit * math.tanh(gain * x / limit)


# (kind, w, zeta, w_b) -> the channel's transfer function written out by hand (module doc)
CHANNELS = [
    (0, 0.8, 1.0, 0.2, [1.0, 0.0], np.polymul([1.0, 0.2], [1.0, 1.6, 0.64])),
    (0, 2.5, 0.7, 0.0, [1.0], [1.0, 3.5, 6.25]),  # w_b = 0: the 2nd-order high-pass alone
    (1, 1.0, 1.0, 0.0, [1.0, 0.0], [1.0, 2.0, 1.0]),
    (2, 5.0, 0.8, 0.0, [25.0], [1.0, 8.0, 25.0]),
    (0, 12.0, 0.5, 3.0, [1.0, 0.0], np.polymul([1.0, 3.0], [1.0, 12.0, 144.0])),
]
OUTPUT_STATE = {0: 1, 1: 1, 2: 0}  # the kernel's module doc: x, the angle b, the tilt y


@pytest.mark.parametrize("dt", [2e-3, 0.05])
@pytest.mark.parametrize("kind, w_n, zeta, w_b, num, den", CHANNELS)
def test_each_channel_is_the_zero_order_hold_of_its_transfer_function(
    python_kernels, kind, w_n, zeta, w_b, num, den, dt
):
    """(Python source; the compiled one is held to scipy's expm in test_washout_adaptive.py)
    The kernel's (Phi, Gamma) and output state of each channel kind, as a discrete
    transfer function C (zI - Phi)^-1 Gamma on the unit circle, against scipy's ZOH of the
    continuous transfer function of the module doc (at 500 Hz and at 20 Hz, where the
    12-term Taylor series needs scaling and squaring)."""
    a, b = np.zeros((3, 3)), np.zeros(3)
    wk.channel_matrices(kind, w_n, zeta, w_b, a, b)
    row, work = np.zeros(16), np.zeros((4, 16))
    wk.discretise(a, b, dt, row, work)
    phi, gamma = row[:9].reshape(3, 3), row[9:12]
    c = np.zeros(3)
    c[OUTPUT_STATE[kind]] = 1.0
    ad, bd, cd, dd = _zoh(num, den, dt)
    for omega in np.geomspace(0.05, 0.5 * math.pi / dt, 25):
        z = np.exp(1j * omega * dt)
        got = c @ np.linalg.solve(z * np.eye(3) - phi, gamma)
        n = ad.shape[0]
        want = (cd @ np.linalg.solve(z * np.eye(n) - ad, bd) + dd)[0, 0]
        # two exact ZOH realisations of one transfer function: round-off only, amplified by
        # the resolvent near the poles (at most ~1e4 here)
        assert got == pytest.approx(want, rel=1e-9, abs=1e-12)


def test_a_heave_step_is_the_discrete_response_of_the_translational_channel(mode):
    """An upward 1 m/s^2 step (f_z = -g - 1) from rest, classical SIMONA, 20 Hz ticks: the
    cab's z is scipy's discrete simulation of s / ((s + w_b)(s^2 + 2 zeta w s + w^2)) on the
    scaled, soft-limited input; every other pose axis stays at zero (no attitude: no
    cross-coupling)."""
    dt, n = 0.05, 300
    f, w = _steady(n, (0.0, 0.0, -GRAVITY - 1.0))
    out = _run(Washout(SIMONA, None, dt), f, w, mode)
    wn, zeta, wb = SIMONA.translational_frequency[2], SIMONA.translational_damping[2], 0.2
    a_z = _soft(-1.0, SIMONA.translational_gain[2], SIMONA.specific_force_limit[2])
    den = np.polymul([1.0, wb], [1.0, 2 * zeta * wn, wn * wn])
    _, y, _ = dlsim((*_zoh([1.0, 0.0], den, dt), dt), np.full(n, a_z))
    # the same exact discretisation in two realisations: round-off
    np.testing.assert_allclose(out[:, 2], y[:, 0], rtol=0, atol=1e-12)
    assert np.abs(out[:, [0, 1, 3, 4, 5]]).max() == 0.0
    # z down: an upward cue lifts the cab (z < 0) first, then the high-pass brings it back
    assert out[:, 2].min() < -0.05 and abs(out[-1, 2]) < 0.2 * abs(out[:, 2].min())


def test_a_roll_rate_step_is_the_discrete_response_of_the_rotational_channel(mode):
    """A held 5 deg/s roll rate, level (the Euler rate is the body rate): the cab's roll is
    scipy's discrete simulation of s / (s^2 + 2 zeta w s + w^2) on the scaled rate - a
    tilt that comes back to level (zero DC gain) - and no pitch or yaw."""
    dt, n = 0.05, 300
    p = math.radians(5.0)
    f, w = _steady(n, w=(p, 0.0, 0.0))
    out = _run(Washout(SIMONA, None, dt), f, w, mode)
    wn, zeta = SIMONA.rotational_frequency[0], SIMONA.rotational_damping[0]
    rate = _soft(p, SIMONA.rotational_gain[0], SIMONA.rate_limit[0])
    _, y, _ = dlsim((*_zoh([1.0, 0.0], [1.0, 2 * zeta * wn, wn * wn], dt), dt), np.full(n, rate))
    np.testing.assert_allclose(out[:, 3], y[:, 0], rtol=0, atol=1e-12)  # round-off
    assert np.abs(out[:, [4, 5]]).max() == 0.0
    # the peak of rate t e^{-w t} (zeta = 1) is rate / (w e) at t = 1 / w, by hand; the
    # 50 ms hold shifts it by half a tick (0.2 % here)
    assert out[:, 3].max() == pytest.approx(rate / (wn * math.e), rel=0.01)


def test_a_sustained_surge_is_held_by_tilt_within_the_rate_limit(mode):
    """3 m/s^2 forward for 30 s: the cab ends pitched up by asin(f_s / g) (the scaled,
    soft-limited cue: tilt coordination), got to at no more than the 3 deg/s limit (which
    holds it, flagged, at first and no longer at the end), and the surge washed out."""
    dt, n = 0.05, 600
    f, w = _steady(n, (3.0, 0.0, -GRAVITY))
    out = _run(Washout(SIMONA, None, dt), f, w, mode)
    fs = _soft(3.0, SIMONA.translational_gain[0], SIMONA.specific_force_limit[0])
    tilt = out[:, WO_OUT["tilt_pitch"]]
    # the 2 rad/s critically damped low-pass is settled to 1e-9 after 30 s
    assert tilt[-1] == pytest.approx(math.asin(fs / GRAVITY), rel=1e-6)
    step = SIMONA.tilt_rate_limit * dt
    assert np.abs(np.diff(tilt)).max() <= step * (1 + 1e-12)  # the limit, to round-off
    limited = out[:, WO_OUT["tilt_rate_limited"]] > 0.5
    # while flagged the tilt moves at the limit exactly (to round-off); not at the end
    assert limited.sum() > 10 and not limited[-100:].any()
    np.testing.assert_allclose(np.diff(tilt)[limited[1:]], step, rtol=1e-12)
    np.testing.assert_array_equal(out[:, 4], tilt)  # no pitch rate: the channel stays idle
    assert np.abs(out[:, WO_OUT["tilt_roll"]]).max() == 0.0
    # the surge washed out: its slowest mode, the 0.2 rad/s break, leaves under
    # e^{-0.2 x 20} = 2 % of the peak 20 s after it
    peak = out[:, 0].max()
    assert peak > 0.1 and np.argmax(out[:, 0]) * dt < 10.0 and abs(out[-1, 0]) < 0.02 * peak


def test_a_lateral_cue_rolls_the_cab_the_other_way(mode):
    """A sustained rightward specific force (f_y > 0) is held by a left roll, phi =
    -asin(f_y / g) (the classical module doc's sign): the cab's gravity share along its y
    then reads +f_y."""
    dt, n = 0.05, 400
    f, w = _steady(n, (0.0, 0.5, -GRAVITY))
    out = _run(Washout(SIMONA, None, dt), f, w, mode)
    fs = _soft(0.5, SIMONA.translational_gain[1], SIMONA.specific_force_limit[1])
    assert out[-1, WO_OUT["tilt_roll"]] == pytest.approx(-math.asin(fs / GRAVITY), rel=1e-6)
    # standing tilted by phi, the body y specific force is -g sin(phi) (by hand)
    assert -GRAVITY * math.sin(out[-1, WO_OUT["tilt_roll"]]) == pytest.approx(fs, rel=1e-6)


def test_the_soft_limit_bounds_a_huge_cue(mode):
    """A 100 m/s^2 forward cue: the scaled input saturates at the 6 m/s^2 limit (tanh), so
    the tilt tends to asin(6 / g) and never further."""
    dt, n = 0.05, 600
    f, w = _steady(n, (100.0, 0.0, -GRAVITY))
    out = _run(Washout(SIMONA, None, dt), f, w, mode)
    tilt = out[:, WO_OUT["tilt_pitch"]]
    limit = math.asin(SIMONA.specific_force_limit[0] / GRAVITY)
    assert tilt.max() <= limit
    # tanh(10) is 1 - 4e-9: the limit to that, the low-pass settled
    assert tilt[-1] == pytest.approx(limit, rel=1e-6)


def test_adaptation_starts_at_its_onset_and_releases_exponentially(mode):
    """Adaptive washout (Fig 28) on a 4 m/s^2 surge held 2 s, then released: no adaptation
    while the legs' use stays below the onset, adaptation within [0, 1] once it is passed,
    a smaller peak use than the classical washout's on the same cue, and, while the legs are
    back under the onset, a relaxation by e^{-dt / T_release} a tick (the documented
    ``release_time``)."""
    dt, n = 0.02, 400
    t = np.arange(n) * dt
    f, w = _steady(n)
    f[:, 0] = np.where(t < 2.0, 4.0 * np.clip(t / 0.5, 0.0, 1.0), 0.0)
    params = AdaptiveParams(input_lowpass=0.0, release_time=1.0)
    out = _run(Washout(SIMONA, params, dt), f, w, mode)
    classical = _run(Washout(SIMONA, None, dt), f, w, mode)
    use, adaptation = out[:, WO_OUT["leg_use"]], out[:, WO_OUT["adaptation"]]
    first = int(np.argmax(use > params.use_onset))
    assert first > 0 and np.all(adaptation[:first] == 0.0)
    assert 0.0 < adaptation.max() <= 1.0
    assert use.max() < classical[:, WO_OUT["leg_use"]].max()
    assert np.all(classical[:, WO_OUT["adaptation"]] == 0.0)
    quiet = np.flatnonzero((use[1:] < params.use_onset) & (adaptation[:-1] > 1e-6))
    quiet = quiet[quiet > first]
    assert quiet.size > 20
    ratio = adaptation[quiet + 1] / adaptation[quiet]
    # the release is exact per tick (one exp per run): round-off
    np.testing.assert_allclose(ratio, math.exp(-dt / params.release_time), rtol=1e-12)


def test_a_constant_input_passes_the_input_lowpass_unchanged(mode):
    """The host-rate low-pass starts at the first input (no start transient): a constant
    cue below the onset gives the classical washout's pose bit for bit; a step after the
    start is lagged by it (1 / 60 s: less lift on the first ticks of an upward step)."""
    dt, n = 0.02, 200
    f, w = _steady(n, (0.2, -0.1, -GRAVITY + 0.3), (0.01, -0.02, 0.015))
    adaptive = _run(Washout(SIMONA, AdaptiveParams(), dt), f, w, mode)
    classical = _run(Washout(SIMONA, None, dt), f, w, mode)
    assert adaptive[:, WO_OUT["leg_use"]].max() < AdaptiveParams().use_onset
    assert np.array_equal(adaptive[:, :6], classical[:, :6])
    f, w = _steady(n)
    f[100:, 2] -= 1.0  # an upward 1 m/s^2 step at tick 100, from level flight
    adaptive = _run(Washout(SIMONA, AdaptiveParams(), dt), f, w, mode)
    classical = _run(Washout(SIMONA, None, dt), f, w, mode)
    assert np.all(adaptive[:101, 2] == 0.0) and np.all(classical[:101, 2] == 0.0)
    lift_a, lift_c = -adaptive[102:110, 2], -classical[102:110, 2]  # z is down
    assert np.all(lift_a < lift_c) and np.all(lift_a > 0.0)
    # the lag is short against the 1 rad/s channel: a few percent of the lift after 2 s
    assert -adaptive[-1, 2] == pytest.approx(-classical[-1, 2], rel=0.05)


def test_a_non_finite_input_stops_the_kernel_at_its_tick(mode):
    """The kernel's contract: -(k + 1) for tick k's non-finite input, nothing after it."""
    f, w = _steady(50)
    w[17, 2] = math.inf
    engine = Washout(SIMONA, None, 2e-3)
    done, out = _kernel(engine, f, w, mode)
    assert done == -18
    assert np.all(out[17:] == 0.0)


def test_the_compiled_and_python_kernels_agree(python_kernels):
    """Adaptive JAXA on a random cue in two blocks: the native library and the Python source
    to 1e-12 (the same arithmetic; libm's last bits may differ)."""
    rng = np.random.default_rng(7)
    n = 300
    surge = 4.0 * np.clip(np.arange(n) / 50, 0.0, 1.0)  # a large cue: the adaptation acts
    f = np.column_stack([surge + rng.standard_normal(n), 2.0 * rng.standard_normal(n),
                         -GRAVITY + 2.0 * rng.standard_normal(n)])  # fmt: skip
    w = 0.3 * rng.standard_normal((n, 3))
    params = ClassicalWashoutParams(translational_frequency=(2.5, 2.5, 2.5), tilt_frequency=5.0)
    compiled = Washout(params, AdaptiveParams(), 1e-2)
    python = Washout(params, AdaptiveParams(), 1e-2)
    for block in (slice(0, 120), slice(120, n)):
        got = _run(python, f[block], w[block], "python")
        want = _run(compiled, f[block], w[block], "compiled")
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(python.state, compiled.state, rtol=0, atol=1e-12)
    assert want[:, WO_OUT["adaptation"]].max() > 0.0  # the adaptation was exercised
