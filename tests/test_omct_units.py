"""Fast unit tests of the OMCT computations (``ffstwin.qtg.omct``) without the washout kernel
or the twin: the linear analytic responses at their frequency limits (a classical washout
reproduces the scaled specific force at both ends: the high-passes at high frequency, the tilt
coordination at low), the rigid cab's lever arm, the test amplitudes' limits by hand, and the
measurement chain with the washout and the motion base replaced by known gains and delays."""

import math
from types import SimpleNamespace

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

import ffstwin.qtg.motion_frequency_response as mfr
import ffstwin.sim.motion.run as motion_run
import ffstwin.sim.motion.washout_engine as engine
import ffstwin.sim.scenarios.motion_profiles as profiles
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.qtg import omct as om
from ffstwin.washout.classical import ClassicalWashoutParams
from ffstwin.washout.frames import GRAVITY, prp_specific_force

G = GRAVITY
# distinct gains and filters per axis, so that an axis mixed up shows
P = ClassicalWashoutParams(
    translational_gain=(0.5, 0.7, 0.4),
    translational_frequency=(0.8, 1.2, 1.5),
    translational_damping=(0.9, 1.0, 0.7),
    translational_break=(0.2, 0.3, 0.25),
    rotational_gain=(0.3, 0.8, 0.9),
    rotational_frequency=(1.1, 0.7, 1.3),
    rotational_damping=(0.8, 1.0, 0.9),
    tilt_frequency=2.5,
    tilt_damping=0.9,
)
KT, KR = P.translational_gain, P.rotational_gain


def hp2(w, wn, zeta):
    """The second-order high-pass s^2 / (s^2 + 2 zeta wn s + wn^2) at s = j w."""
    s = 1j * w
    return s * s / (s * s + 2 * zeta * wn * s + wn * wn)


def heave_position(w, k=2, p=P):
    """Cab position per unit specific force of translational channel k (no tilt): scaled,
    2nd-order high-passed with a 1st-order washout, integrated twice:
    kt s / ((s + w_b)(s^2 + 2 zeta wn s + wn^2))."""
    s = 1j * w
    wn, z, wb = (p.translational_frequency[k], p.translational_damping[k],
                 p.translational_break[k])  # fmt: skip
    return p.translational_gain[k] * s / ((s + wb) * (s * s + 2 * z * wn * s + wn * wn))


def test_analytic_holds_every_response():
    out = om.analytic(P, 1.0, np.zeros(3))
    assert set(out) == set(om.RESPONSES) and len(om.RESPONSES) == 10
    assert all(isinstance(v, complex) for v in out.values())


@pytest.mark.parametrize(
    "name, low, high",
    [
        # aircraft pitch theta: sustained, the cab tilts by kt_x theta (tilt coordination of
        # the g theta it feels); fast, the rotational channel passes kr_y theta
        ("pitch_pitch", KT[0], KR[1]),
        ("roll_roll", KT[1], KR[0]),
        ("yaw_yaw", 0.0, KR[2]),  # no sustained yaw: a pure high-pass
        # the cab's specific force is the aircraft's g theta scaled by kt_x at both ends
        ("pitch_fx", G * KT[0], G * KT[0]),
        ("roll_fy", -G * KT[1], -G * KT[1]),  # rolling right by phi: f_y = -g phi
        ("fx_fx", KT[0], KT[0]),
        ("fy_fy", KT[1], KT[1]),
        ("fz_fz", 0.0, KT[2]),  # no tilt for heave: washed out
        # sustained surge f_x is tilt: theta = f_x / g (f_x = g sin theta); none when fast
        ("fx_pitch", KT[0] / G, 0.0),
        ("fy_roll", -KT[1] / G, 0.0),  # f_y = -g sin phi: roll left for a right force
    ],
)
def test_analytic_limits(name, low, high):
    # w = 1e-4 and 1e4 rad/s, 4 decades from every break: the filters' residue is below 1e-3
    lo = om.analytic(P, 1e-4, np.zeros(3))[name]
    hi = om.analytic(P, 1e4, np.zeros(3))[name]
    assert lo.real == pytest.approx(low, abs=2e-3 * max(abs(low), 1.0 / G))
    assert abs(lo.imag) < 2e-3 * max(abs(low), 1.0 / G)
    assert hi.real == pytest.approx(high, abs=2e-3 * max(abs(high), 1.0 / G))
    assert abs(hi.imag) < 2e-3 * max(abs(high), 1.0 / G)


@pytest.mark.parametrize("w", [0.3, 1.0, 4.0])
def test_analytic_single_channels_are_their_filters(w):
    out = om.analytic(P, w, np.zeros(3))
    # yaw: the rate high-passed (2nd order) and integrated, of the rate of the attitude
    assert out["yaw_yaw"] == pytest.approx(KR[2] * hp2(w, 1.3, 0.9), rel=1e-9)
    # heave: the cab's acceleration (s^2 position) per unit specific force
    assert out["fz_fz"] == pytest.approx(-(w**2) * heave_position(w), rel=1e-9)


@pytest.mark.parametrize("w", [0.5, 2.0, 8.0])
def test_analytic_lever_arm_is_the_rigid_cab(w):
    # the PRP at r from the rotation's centre adds alpha x r = s^2 (att x r): for pitch,
    # f_x += s^2 theta r_z; for roll, f_y -= s^2 phi r_z; r_x, r_y do not reach f_x, f_y
    r = np.array([0.3, 0.1, -1.2])
    a0, a1 = om.analytic(P, w, np.zeros(3)), om.analytic(P, w, r)
    s2 = -(w**2)
    for name in ("pitch_pitch", "roll_roll", "yaw_yaw", "fx_pitch", "fy_roll"):
        assert a1[name] == pytest.approx(a0[name], rel=1e-12)  # attitudes: no lever arm
    assert a1["pitch_fx"] - a0["pitch_fx"] == pytest.approx(s2 * a0["pitch_pitch"] * r[2])
    assert a1["fx_fx"] - a0["fx_fx"] == pytest.approx(s2 * a0["fx_pitch"] * r[2])
    assert a1["roll_fy"] - a0["roll_fy"] == pytest.approx(-s2 * a0["roll_roll"] * r[2])
    assert a1["fy_fy"] - a0["fy_fy"] == pytest.approx(-s2 * a0["fy_roll"] * r[2])
    assert a1["fz_fz"] == pytest.approx(a0["fz_fz"])


def test_aircraft_inputs_of_each_test():
    t = np.arange(500) * 1e-2
    a, w = 0.05, 1.5
    s, c = np.sin(w * t), np.cos(w * t)
    # roll right by phi: gravity seen from the body, f = (0, -g sin phi, -g cos phi)
    f, rates, u = om.aircraft_inputs("roll", a, w, t)
    assert u == pytest.approx(a * s)
    assert f == pytest.approx(np.column_stack([0 * t, -G * np.sin(u), -G * np.cos(u)]))
    assert rates == pytest.approx(np.column_stack([a * w * c, 0 * t, 0 * t]))
    f, rates, u = om.aircraft_inputs("pitch", a, w, t)
    assert f == pytest.approx(np.column_stack([G * np.sin(u), 0 * t, -G * np.cos(u)]))
    assert rates == pytest.approx(np.column_stack([0 * t, a * w * c, 0 * t]))
    # yaw does not change gravity's direction in the body
    f, rates, u = om.aircraft_inputs("yaw", a, w, t)
    assert f == pytest.approx(np.column_stack([0 * t, 0 * t, -G + 0 * t]))
    assert rates == pytest.approx(np.column_stack([0 * t, 0 * t, a * w * c]))
    assert u == pytest.approx(a * s)
    for k, name in enumerate(("fx", "fy", "fz")):
        f, rates, u = om.aircraft_inputs(name, 0.5, w, t)
        level = np.array([0.0, 0.0, -G])
        expect = np.tile(level, (t.size, 1))
        expect[:, k] += 0.5 * s
        assert f == pytest.approx(expect) and not rates.any()
        assert u == pytest.approx(0.5 * s)


# --- amplitudes: the nominal, less where a limit binds (by hand for the binding one) ----------


def test_amplitude_nominal_where_nothing_binds():
    # slow yaw: 3 deg; the attitude gain kr |hp2| ~ 0.005 is far from every limit
    assert om.amplitude("yaw", 0.1, P) == pytest.approx(math.radians(3.0), rel=1e-12)
    # slow surge: the 0.5 m/s^2 nominal (the position is 0.2 m / (m/s^2) of 0.8 m rated)
    assert om.amplitude("fx", 0.63, ClassicalWashoutParams()) == pytest.approx(0.5, rel=1e-12)


def test_amplitude_rate_soft_limit():
    # fast yaw: a tenth of the 30 deg/s rate limit, over w kr (the scaled input's rate)
    w = 10.0
    expect = 0.1 * math.radians(30.0) / (w * KR[2])
    assert om.amplitude("yaw", w, P) == pytest.approx(expect, rel=1e-12)


def test_amplitude_specific_force_soft_limit():
    # a tenth of a 1 m/s^2 soft limit over kt: 0.1 / 0.4 = 0.25 < 0.5 (heave at 3 rad/s: the
    # position 0.05 m per m/s^2, far from 0.5 m)
    p = ClassicalWashoutParams(**{**P.__dict__, "specific_force_limit": (6.0, 6.0, 1.0)})
    assert om.amplitude("fz", 3.0, p) == pytest.approx(0.1 * 1.0 / KT[2], rel=1e-12)
    # and x's limit for surge, with tilt slow enough not to bind (0.5 tilt-rate limit)
    p = ClassicalWashoutParams(**{**P.__dict__, "specific_force_limit": (0.5, 6.0, 6.0)})
    assert om.amplitude("fx", 0.2, p) == pytest.approx(0.1 * 0.5 / KT[0], rel=1e-12)


def test_amplitude_heave_excursion():
    # slow heave (default washout): a fifth of the 0.5 m excursion over the position gain
    w, p = 0.1, ClassicalWashoutParams()
    expect = 0.2 * 0.5 / abs(heave_position(w, p=p))
    assert expect < 0.5
    assert om.amplitude("fz", w, p) == pytest.approx(expect, rel=1e-9)


def test_amplitude_tilt_rate():
    # surge at 2 rad/s: half the 3 deg/s tilt-rate limit over w |tilt| = w kt_x |LP| / g
    w = 2.0
    s = 1j * w
    lp = 2.5**2 / (s * s + 2 * 0.9 * 2.5 * s + 2.5**2)
    expect = 0.5 * math.radians(3.0) / (w * KT[0] * abs(lp) / G)
    assert expect < 0.5
    assert om.amplitude("fx", w, P) == pytest.approx(expect, rel=1e-9)
    # sway's tilt is roll (kt_y)
    expect = 0.5 * math.radians(3.0) / (w * KT[1] * abs(lp) / G)
    assert om.amplitude("fy", w, P) == pytest.approx(expect, rel=1e-9)


@pytest.mark.parametrize("w", [0.5, 3.0])
def test_amplitude_rated_envelope_per_dof(monkeypatch, w):
    # one rated limit made tiny at a time: a fifth of it over the gain (x w, x w^2) binds
    att = abs(KR[2] * hp2(w, 1.3, 0.9))  # yaw attitude per unit aircraft yaw
    pos = abs(heave_position(w))  # heave position per unit f_z
    monkeypatch.setitem(profiles.EXCURSIONS, "yaw", 1e-5)
    assert om.amplitude("yaw", w, P) == pytest.approx(0.2 * 1e-5 / att, rel=1e-9)
    monkeypatch.undo()
    monkeypatch.setitem(profiles.VELOCITY_LIMITS, "yaw", 1e-5)
    assert om.amplitude("yaw", w, P) == pytest.approx(0.2 * 1e-5 / (w * att), rel=1e-9)
    monkeypatch.undo()
    monkeypatch.setattr(profiles, "ANGULAR_ACCELERATION_LIMIT", 1e-5)
    assert om.amplitude("yaw", w, P) == pytest.approx(0.2 * 1e-5 / (w * w * att), rel=1e-9)
    # the angular limit is not the heave's
    nominal_fz = om.amplitude("fz", w, ClassicalWashoutParams())
    monkeypatch.undo()
    assert om.amplitude("fz", w, ClassicalWashoutParams()) == nominal_fz
    monkeypatch.setitem(profiles.EXCURSIONS, "heave", 1e-5)
    assert om.amplitude("fz", w, P) == pytest.approx(0.2 * 1e-5 / pos, rel=1e-9)
    monkeypatch.undo()
    monkeypatch.setitem(profiles.VELOCITY_LIMITS, "heave", 1e-5)
    assert om.amplitude("fz", w, P) == pytest.approx(0.2 * 1e-5 / (w * pos), rel=1e-9)
    monkeypatch.undo()
    monkeypatch.setattr(profiles, "ACCELERATION_LIMIT", 1e-5)
    assert om.amplitude("fz", w, P) == pytest.approx(0.2 * 1e-5 / (w * w * pos), rel=1e-9)
    # the linear limit is not the yaw's
    assert om.amplitude("yaw", 0.1, P) == pytest.approx(math.radians(3.0), rel=1e-12)


@pytest.mark.parametrize("name", list(om.INPUTS))
@pytest.mark.parametrize("params", [P, ClassicalWashoutParams()], ids=["distinct", "default"])
def test_amplitude_respects_every_limit(name, params):
    # the docstring's contract at every OMCT frequency: within the nominal and every limit
    r = np.zeros(3)
    for w in om.FREQUENCIES:
        a = om.amplitude(name, w, params)
        pos, att, tilt, _ = om._chain(params, w, name, r)
        nominal = math.radians(3.0) if name in ("pitch", "roll", "yaw") else 0.5
        assert 0 < a <= nominal * (1 + 1e-12)
        for k, dof in enumerate(("surge", "sway", "heave", "roll", "pitch", "yaw")):
            g = abs(pos[k] if k < 3 else att[k - 3])
            acc = profiles.ACCELERATION_LIMIT if k < 3 else profiles.ANGULAR_ACCELERATION_LIMIT
            assert a * g <= 0.2 * profiles.EXCURSIONS[dof] * (1 + 1e-9)
            assert a * g * w <= 0.2 * profiles.VELOCITY_LIMITS[dof] * (1 + 1e-9)
            assert a * g * w * w <= 0.2 * acc * (1 + 1e-9)
        assert a * w * np.abs(tilt).max() <= 0.5 * params.tilt_rate_limit * (1 + 1e-9)


# --- the measurement chain with a known washout and base ------------------------------------

R_PRP = np.array([1.2, 0.5, -1.4])  # prp_in_cab(StewartGeometry()): (x, -y, -z) of (1.2, -0.5, 1.4)
# the fake washout's cab per test: dof -> (gain on the aircraft input, delay in ticks)
CAB = {
    "pitch": {4: (0.8, 25)},
    "roll": {3: (0.7, 40)},
    "yaw": {5: (0.9, 10)},
    "fx": {0: (0.3, 0), 4: (0.05, 60)},
    "fy": {1: (0.4, 20), 3: (-0.04, 35)},
    "fz": {2: (0.5, 15)},
}


class FakeWashout:
    """Cab pose = gain x the aircraft input delayed (per ``CAB``); the input read back from the
    specific force and rates it is handed (attitude: the rate integrated)."""

    made: list = []
    lengths: list = []

    def __init__(self, params, adaptive, dt, geometry):
        self.dt = dt
        FakeWashout.made.append((params, adaptive, dt, geometry))

    def run(self, f, rates):
        n = f.shape[0]
        FakeWashout.lengths.append(n)
        rot = np.flatnonzero(np.abs(rates).max(axis=0) > 0)
        if rot.size:
            k = int(rot[0])
            name = ("roll", "pitch", "yaw")[k]
            u = cumulative_trapezoid(rates[:, k], dx=self.dt, initial=0.0)
        else:
            dev = f - np.array([0.0, 0.0, -G])
            k = int(np.argmax(np.abs(dev).max(axis=0)))
            name = ("fx", "fy", "fz")[k]
            u = dev[:, k]
        pose = np.zeros((n, 6))
        for dof, (gain, d) in CAB[name].items():
            pose[d:, dof] = gain * u[: n - d]
        return SimpleNamespace(pose=pose)


def expected(name: str, w: float, dt: float, extra_delay: int = 0) -> dict[str, complex]:
    """The responses of the fake cab, by rigid-body kinematics (small angles): attitude as
    set; f_x = x'' + g theta + r_z theta'', f_y = y'' - g phi - r_z phi'', f_z = z''."""
    cab = {dof: gain * np.exp(-1j * w * (d + extra_delay) * dt)
           for dof, (gain, d) in CAB[name].items()}  # fmt: skip
    x, y, z, phi, theta, psi = (cab.get(k, 0.0) for k in range(6))
    s2, rz = -(w**2), R_PRP[2]
    f = {
        "fx": s2 * x + G * theta + rz * s2 * theta,
        "fy": s2 * y - G * phi - rz * s2 * phi,
        "fz": s2 * z,
    }
    att = {"roll": phi, "pitch": theta, "yaw": psi}
    out = {}
    for resp in om.INPUTS[name]:
        o = resp.split("_")[1]
        out[resp] = att[o] if o in att else f[o]
    return out


def check_points(points, names, w, dt, params, extra_delay=0):
    assert [p.response for p in points] == [r for n in names for r in om.INPUTS[n]]
    for p in points:
        name = next(n for n in names if p.response in om.INPUTS[n])
        h = expected(name, w, dt, extra_delay)[p.response]
        assert p.frequency == w
        assert p.settled
        assert p.amplitude == pytest.approx(om.amplitude(name, w, params), rel=1e-12)
        # small-angle kinematics: sin of <= 3 deg x 0.9 is 2e-4 off on the fundamental;
        # the second differences (w dt)^2 / 12 ~ 1e-6
        assert p.gain == pytest.approx(abs(h), rel=2e-3), p.response
        dph = (p.phase_deg - math.degrees(np.angle(h)) + 180.0) % 360.0 - 180.0
        assert abs(dph) < 0.1, (p.response, p.phase_deg)  # the same kinematics: 1e-3 rad
        # the kinematics' second-order terms (theta^2, theta theta'' of <= 0.05 rad), of a
        # response whose first-order terms partly cancel (fx_fx: x'' against g theta): < 3 %
        assert 0.0 <= p.distortion < 3e-2


@pytest.fixture
def fake_washout(monkeypatch):
    FakeWashout.made = []
    FakeWashout.lengths = []
    monkeypatch.setattr(engine, "Washout", FakeWashout)
    return FakeWashout


def test_mca_response_measures_each_response(fake_washout):
    adaptive = object()
    geometry = StewartGeometry()
    w = 1.585
    points = om.mca_response(P, adaptive, geometry, 2e-3, frequencies=(w,))
    check_points(points, list(om.INPUTS), w, 2e-3, P)
    assert len(points) == 10
    # the washout is built with what it was given (one per measured run)
    assert all(m[0] is P and m[1] is adaptive and m[2] == 2e-3 and m[3] is geometry
               for m in fake_washout.made)  # fmt: skip


def test_mca_response_defaults_and_other_tick(fake_washout):
    w = 2.512
    points = om.mca_response(inputs=("fz", "pitch"), frequencies=(w,), dt=4e-3)
    check_points(points, ["fz", "pitch"], w, 4e-3, ClassicalWashoutParams())
    params, adaptive, dt, geometry = fake_washout.made[0]
    assert params == ClassicalWashoutParams() and adaptive is None and dt == 4e-3
    assert geometry == StewartGeometry()
    # each run covers the 20 s of settling and the 4 periods fitted, both ends included
    assert min(fake_washout.lengths) >= (20.0 + 4 * 2 * math.pi / w) / 4e-3 + 1
    # the default tick is 2 ms
    om.mca_response(inputs=("yaw",), frequencies=(w,))
    assert fake_washout.made[-1][2] == 2e-3


class FakeBase:
    """The motion base flying its cue with a pure delay of ``DELAY`` ticks, its PRP
    accelerometer the rigid cab's."""

    DELAY = 5
    profiles: list = []

    def __init__(self, cfg):
        self.dt = 1.0 / cfg.motion_rate
        self.r = om.prp_in_cab(cfg.geometry)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def run(self, profile):
        FakeBase.profiles.append(profile)
        n = int(round(profile.duration / self.dt)) + 1
        t = np.arange(n) * self.dt
        cue = np.array([profile.cue(x) for x in t])
        pose = np.zeros_like(cue)
        pose[self.DELAY :] = cue[: n - self.DELAY]
        force = prp_specific_force(pose, self.dt, self.r)
        return SimpleNamespace(t=t, pose=pose, cab_specific_force=lambda: force)


@pytest.fixture
def fake_base(monkeypatch, fake_washout):
    cfg = SimpleNamespace(motion_rate=500.0, geometry=StewartGeometry())
    seen = []

    def qtg_config(config):
        seen.append(config)
        return cfg

    FakeBase.profiles = []
    monkeypatch.setattr(mfr, "qtg_config", qtg_config)
    monkeypatch.setattr(motion_run, "MotionBaseSimulation", FakeBase)
    return SimpleNamespace(cfg=cfg, seen=seen)


def test_twin_response_through_a_delaying_base(fake_base):
    config, adaptive = object(), object()
    w = 1.0
    points = om.twin_response(P, adaptive, config, inputs=("fx", "fy"), frequencies=(w,))
    assert fake_base.seen == [config]
    check_points(points, ["fx", "fy"], w, 2e-3, P, extra_delay=FakeBase.DELAY)
    assert all(m[0] is P and m[1] is adaptive and m[2] == 2e-3 and m[3] is fake_base.cfg.geometry
               for m in FakeWashout.made)  # fmt: skip
    prof = next(p for p in FakeBase.profiles if p.name.startswith("omct-fx"))
    assert prof.name == "omct-fx-1"
    assert prof.events == ((0.0, "fade_in"),)
    # 20 s of settling, 4 periods, 2 ticks
    assert prof.duration == pytest.approx(20.0 + 4 * 2 * math.pi / w + 2 * 2e-3)
    # the cue is the washout's pose at the tick nearest its time (the fake's x = 0.3 u, no
    # delay), and holds the first and last ticks of the washout's run outside it
    a, dt = om.amplitude("fx", w, P), 2e-3
    n_end = int(round(prof.duration / dt)) + 1  # the run's last tick: 2 past the duration

    def x(k):
        return 0.3 * a * math.sin(w * k * dt)

    assert prof.cue(0.0)[0] == 0.0 and prof.cue(-1.0)[0] == 0.0
    assert prof.cue(dt)[0] == pytest.approx(x(1), rel=1e-9)
    assert prof.cue(prof.duration)[0] == pytest.approx(x(n_end - 1), rel=1e-6)
    assert prof.cue(prof.duration + 10.0)[0] == pytest.approx(x(n_end), rel=1e-6)


def test_omct_json_content(fake_base):
    w = (0.631, 2.512)
    adaptive = object()
    d = om.omct(P, adaptive, fake_base.cfg, frequencies=w, inputs=("roll",), threads=1)
    assert fake_base.seen == [fake_base.cfg]  # the twin is run (by default) on the config
    assert all(m[1] is adaptive and m[3] is fake_base.cfg.geometry for m in FakeWashout.made)
    assert d["frequencies_rad_s"] == [0.631, 2.512]
    assert d["units"] == {
        "pitch_pitch": "rad/rad", "roll_roll": "rad/rad", "yaw_yaw": "rad/rad",
        "fx_fx": "(m/s^2)/(m/s^2)", "fy_fy": "(m/s^2)/(m/s^2)", "fz_fz": "(m/s^2)/(m/s^2)",
        "pitch_fx": "(m/s^2)/rad", "roll_fy": "(m/s^2)/rad",
        "fx_pitch": "rad/(m/s^2)", "fy_roll": "rad/(m/s^2)",
    }  # fmt: skip
    assert d["inputs"].startswith("rotational: aircraft attitude A sin(wt) about the PRP")
    assert d["inputs"].endswith("no rotation (amplitude per point)")
    assert "translational: A sin(wt) added to one axis" in d["inputs"]
    # analytic: all 10 responses at the PRP of the configured geometry
    assert set(d["analytic"]) == set(om.RESPONSES)
    for name in om.RESPONSES:
        for k, wk in enumerate(w):
            h = om.analytic(P, wk, R_PRP)[name]
            assert d["analytic"][name]["gain"][k] == pytest.approx(abs(h), rel=1e-12)
            assert d["analytic"][name]["phase_deg"][k] == pytest.approx(
                math.degrees(np.angle(h)), abs=1e-9
            )
    for table, delay in (("mca", 0), ("twin", FakeBase.DELAY)):
        assert set(d[table]) == {"roll_roll", "roll_fy"}
        for name in ("roll_roll", "roll_fy"):
            row = d[table][name]
            assert set(row) == {"gain", "phase_deg", "amplitude", "settled"}
            assert row["settled"] == [True, True]
            for k, wk in enumerate(w):
                h = expected("roll", wk, 2e-3, delay)[name]
                assert row["gain"][k] == pytest.approx(abs(h), rel=2e-3)  # as check_points
                assert row["phase_deg"][k] == pytest.approx(math.degrees(np.angle(h)), abs=0.1)
                assert row["amplitude"][k] == pytest.approx(om.amplitude("roll", wk, P))
    # the tick is the configuration's
    assert {m[2] for m in FakeWashout.made} == {2e-3}


def test_omct_without_the_twin_and_table_order(fake_base):
    fake_base.cfg.motion_rate = 250.0
    d = om.omct(P, None, fake_base.cfg, twin=False, frequencies=(1.0,), inputs=("fx", "yaw"))
    assert "twin" not in d
    assert list(d["mca"]) == ["yaw_yaw", "fx_fx", "fx_pitch"]  # the RESPONSES order
    assert {m[2] for m in FakeWashout.made} == {4e-3}
    # the table of points sorts by response, then frequency
    pts = [om.OmctPoint("fx_fx", 2.0, 1.0, 0.0, 0.1, True, 0.0),
           om.OmctPoint("pitch_pitch", 1.0, 3.0, 0.0, 0.3, False, 0.0),
           om.OmctPoint("fx_fx", 1.0, 2.0, -5.0, 0.2, True, 0.0)]  # fmt: skip
    table = om._table(pts)
    assert list(table) == ["pitch_pitch", "fx_fx"]
    assert table["fx_fx"] == {"gain": [2.0, 1.0], "phase_deg": [-5.0, 0.0],
                              "amplitude": [0.2, 0.1], "settled": [True, True]}  # fmt: skip
    assert table["pitch_pitch"]["settled"] == [False]


def test_points_fit_the_cross_response_over_the_direct_ones_window():
    w, a = 2 * math.pi, 0.3  # 1 Hz
    calls = []

    def run(settle, periods, halves=(0.5, 0.5)):
        calls.append(settle)
        # a settle loop that never ends fails here, not by hanging (nor by filling the memory)
        if len(calls) > 10 or settle > 1e3:
            raise RuntimeError(f"measure called run {len(calls)} times, settle {settle:g} s")
        t = np.arange(0, round((settle + periods) * 200) + 1) / 200.0
        x = w * t
        u = a * np.sin(x - math.radians(30.0))
        second = t > settle + periods / 2 + 1e-9
        direct = np.where(second, halves[1], halves[0]) * a * np.sin(x - math.radians(50.0))
        # the cross response: 0.4 of the input at 170 - (-30) = 200 deg (wraps to -160), a 3rd
        # harmonic of 0.1 of it on top (residual 0.1 / sqrt 2 of its amplitude)
        cross = 0.4 * a * (np.sin(x + math.radians(170.0)) + 0.1 * np.sin(3 * x))
        return t, u, {"pitch_pitch": direct, "pitch_fx": cross}

    direct, cross = om._points("pitch", w, a, run)
    assert calls == [om.SETTLE]  # settled at the first, 20 s
    assert (direct.response, cross.response) == ("pitch_pitch", "pitch_fx")
    # exact sines over whole periods (the harmonic orthogonal): rounding, the window's
    # double-counted end sample (1 of 801) for the distortion
    assert direct.gain == pytest.approx(0.5, rel=1e-9)
    assert direct.phase_deg == pytest.approx(-20.0, abs=1e-9)
    assert cross.gain == pytest.approx(0.4, rel=1e-3)
    assert cross.phase_deg == pytest.approx(-160.0, abs=0.05)
    assert cross.distortion == pytest.approx(0.1 / math.sqrt(2), rel=3e-3)
    assert direct.distortion == pytest.approx(0.0, abs=1e-9)
    assert cross.frequency == w and cross.amplitude == a and cross.settled
    # a direct response that never settles: 20 s doubled up to the 160 s maximum
    calls.clear()
    direct, cross = om._points("pitch", w, a, lambda s, p: run(s, p, halves=(0.5, 0.6)))
    assert calls == [20.0, 40.0, 80.0, 160.0]
    assert not direct.settled and not cross.settled


def test_amplitude_roll_is_an_angular_dof(monkeypatch):
    # roll's attitude is bound by the angular acceleration limit, not the linear one
    w = 3.0
    att = abs(om.analytic(P, w, np.zeros(3))["roll_roll"])
    monkeypatch.setattr(profiles, "ANGULAR_ACCELERATION_LIMIT", 1e-5)
    assert om.amplitude("roll", w, P) == pytest.approx(0.2 * 1e-5 / (w * w * att), rel=1e-9)
