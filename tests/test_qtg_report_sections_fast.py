"""Fast unit tests of the QTG report's sections (no simulation): each section builder run on
synthetic results in place of the twin's runs (the run functions monkeypatched), so what it
judges is known in advance.

- control-dynamics / control-statics: fake column runs and metrics with chosen verdicts;
- motion-frequency-response: the points of an analytic second-order plant (scipy's ``freqs``),
  judged by the real design targets: gain peak 1/(2 zeta sqrt(1 - zeta^2)), the lag at 1 Hz
  atan(2 zeta r / (1 - r^2)), -90 deg at the natural frequency;
- turn-around, repeatability, transport delay: fake measurements on either side of Part 60's
  0.05 g and 100 ms;
- OMCT: gains and phases placed at known offsets from the analytic ones.
"""

from __future__ import annotations

import math
import types

import numpy as np
import pytest
from scipy.signal import freqs

from ffstwin.errors import SimulationError
from ffstwin.qtg import report_control, report_motion, report_omct
from ffstwin.qtg.control_dynamics import ComparisonResult, Criterion
from ffstwin.qtg.report_config import TITLES, ReportConfig

G0 = 9.81

# --- series --------------------------------------------------------------------------------


def test_series_keeps_every_kth_sample_with_the_smallest_k_that_fits():
    a = np.arange(1201)
    (s,) = report_control.series(a)
    # k = 2 would keep 601 > 600 samples, so k = 3: 0, 3, ..., 1200
    assert s == [float(v) for v in range(0, 1201, 3)]
    assert all(type(v) is float for v in s)
    (s,) = report_control.series(np.arange(1200))
    assert s == [float(v) for v in range(0, 1200, 2)]  # exactly 600 fit with k = 2


def test_series_keeps_short_arrays_whole_and_thins_all_arrays_alike():
    assert report_control.series(np.arange(5.0)) == [[0.0, 1.0, 2.0, 3.0, 4.0]]
    t, y = report_control.series(np.arange(10.0), -np.arange(10.0), limit=4)
    assert t == [0.0, 3.0, 6.0, 9.0] and y == [-0.0, -3.0, -6.0, -9.0]
    assert report_control.series([1.0, 2.0], limit=1) == [[1.0]]


# --- control dynamics -----------------------------------------------------------------------


class _Rec:
    def __init__(self):
        self.t = np.linspace(0.0, 2.0, 2001)  # 1 ms
        self.column_position = np.radians(np.where(self.t < 1.0, 4.5, 4.5 * np.exp(-self.t)))


class _FakeColumnSimulation:
    made: list = []

    def __init__(self, cfg):
        self.cfg = cfg
        self.model = types.SimpleNamespace(opt=types.SimpleNamespace(timestep=5e-4))
        self.params = types.SimpleNamespace(supply=types.SimpleNamespace(supply_pressure=2.1e7))
        _FakeColumnSimulation.made.append(cfg)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        return False

    def run(self, name):
        if self.cfg.linkage == "rigid" and self.cfg.deflection_fraction < 0:
            raise SimulationError("chamber A cavitated")
        assert name == "release"
        return _Rec()


def _part60(passed_ring):
    result = ComparisonResult(
        "critically damped",
        [
            Criterion("time 90 -> 10 % A_d [s]", 0.144, 0.150, "+/-10 %", True),
            Criterion("overshoot [A_d]", 0.0, 0.08, "<= 5 % A_d", passed_ring),
            Criterion("first zero [s]", None, 0.3, "", True, judged=False),
        ],
    )
    return result.to_json()


@pytest.fixture
def fake_column(monkeypatch):
    from ffstwin.qtg import column_metrics
    from ffstwin.sim.column import run as column_run

    calls = []

    def metrics(name, rec, cfg, dt, supply):
        assert isinstance(rec, _Rec)  # the run's own record
        calls.append((name, cfg.linkage, cfg.deflection_fraction, dt, supply))
        forward = cfg.deflection_fraction > 0
        return {
            "part60": _part60(passed_ring=forward),
            "limit_cycle": {"ripple_fraction": 0.013 if forward else 0.4, "detected": not forward},
            "oscillation_trip": {"time_s": None if forward else 1.23456, "cause": "oscillation"},
        }

    def reference(name, cfg, dt):
        calls.append(("reference", name, cfg.linkage, cfg.deflection_fraction, dt))
        t = np.linspace(0.0, 2.0, 401)
        return t, np.radians(np.where(t < 1.0, 4.5, 0.0))

    _FakeColumnSimulation.made = []
    monkeypatch.setattr(column_run, "ColumnSimulation", _FakeColumnSimulation)
    monkeypatch.setattr(column_run, "reference_model_response", reference)
    monkeypatch.setattr(column_metrics, "column_metrics", metrics)
    return calls


def test_control_dynamics_judges_each_release_and_lists_a_failed_run(fake_column):
    s = report_control.control_dynamics(ReportConfig(follower_gain_scale=2.5))
    assert s["name"] == "control-dynamics" and s["title"] == TITLES["control-dynamics"]
    # compliant both ways and rigid forward ran; rigid aft cavitated
    metrics = [c for c in fake_column if c[0] != "reference"]
    assert [c[1:3] for c in metrics] == [
        ("compliant", 0.3), ("compliant", -0.3), ("rigid", 0.3)
    ]  # fmt: skip
    assert all(c[0] == "release" and c[3] == 5e-4 and c[4] == 2.1e7 for c in metrics)
    # the model's response to the same release, on the same configuration and step
    assert [c for c in fake_column if c[0] == "reference"] == [
        ("reference", "release", m[1], m[2], 5e-4) for m in metrics
    ]
    assert s["errors"] == ["rigid, release from -30% of the throw: chamber A cavitated"]
    assert s["passed"] is False
    rows = {c["name"]: c for c in s["criteria"]}
    assert len(rows) == len(s["criteria"]) == 3 * 5
    fwd = "compliant, release from +30% of the throw"
    aft = "compliant, release from -30% of the throw"
    r = rows[f"{fwd}: time 90 -> 10 % A_d [s]"]
    assert (r["measured"], r["reference"], r["tolerance"], r["passed"], r["judged"]) == (
        0.150, 0.144, "+/-10 %", True, True
    )  # fmt: skip
    assert r["why"] == (
        "14 CFR Part 60 App. A Att. 2 (critically damped reference): against the exact "
        "Eq 24/25 model under the same release"
    )
    assert rows[f"{aft}: overshoot [A_d]"]["passed"] is False
    info = rows[f"{fwd}: first zero [s]"]
    assert info["judged"] is False and info["why"] == "reported only"
    lc = rows[f"{fwd}: p_A - p_B swing, last 0.5 s [% supply]"]
    assert lc["measured"] == pytest.approx(1.3, abs=1e-12)  # 0.013 of supply in percent
    assert lc["passed"] is True and lc["tolerance"] == "<= 2 % of supply"
    assert lc["why"].startswith("a settled loop leaves a flat p_A - p_B")
    assert rows[f"{aft}: p_A - p_B swing, last 0.5 s [% supply]"]["passed"] is False
    trip = rows[f"{fwd}: control-loading monitors"]
    assert (trip["measured"], trip["passed"], trip["tolerance"]) == (
        "not tripped", True, "never trips"
    )  # fmt: skip
    assert trip["why"].startswith("the monitor latches the channel off")
    trip = rows[f"{aft}: control-loading monitors"]
    assert trip["measured"] == "tripped at 1.235 s (oscillation)" and trip["passed"] is False


def test_control_dynamics_plots_from_0_9_s_in_degrees(fake_column):
    s = report_control.control_dynamics(ReportConfig())
    runs = s["data"]["runs"]
    assert [r["label"] for r in runs] == [
        "compliant, release from +30% of the throw",
        "compliant, release from -30% of the throw",
        "rigid, release from +30% of the throw",
    ]
    r = runs[0]
    # 0.9-2.0 s at 1 ms: 1101 samples, every 2nd kept; the release is 0.1 s before 1 s
    assert r["t"][0] == pytest.approx(0.9, abs=1e-9) and len(r["t"]) == 551
    assert r["column_deg"][0] == pytest.approx(4.5, abs=1e-9)  # degrees, not radians
    assert r["column_deg"][-1] == pytest.approx(4.5 * math.exp(-2.0), abs=1e-9)
    assert r["t_model"][0] == pytest.approx(0.9, abs=1e-9) and r["t_model"][-1] == 2.0
    assert r["model_deg"][0] == pytest.approx(4.5, abs=1e-9) and r["model_deg"][-1] == 0.0
    assert len(r["t_model"]) == len(r["model_deg"]) == 221  # 0.9-2.0 s at 5 ms


def test_control_dynamics_basis_names_the_follower_and_its_gain(fake_column):
    s = report_control.control_dynamics(ReportConfig(scheme="lqr", follower_gain_scale=0.25))
    assert s["basis"].startswith("The lqr follower (position gain x0.25) released from 30 %")
    assert "0.9 -> 0.1 A_d within +/-10 % and no overshoot beyond 5 % A_d." in s["basis"]


def test_control_dynamics_passes_when_every_release_passes(fake_column, monkeypatch):
    from ffstwin.qtg import column_metrics

    def good(name, rec, cfg, dt, supply):
        return {"part60": _part60(True), "limit_cycle": {"ripple_fraction": 0.0, "detected": False},
                "oscillation_trip": {"time_s": None, "cause": None}}  # fmt: skip

    monkeypatch.setattr(column_metrics, "column_metrics", good)
    monkeypatch.setattr(_FakeColumnSimulation, "run", lambda self, name: _Rec())
    s = report_control.control_dynamics(ReportConfig())
    assert s["passed"] is True and s["errors"] == [] and len(s["data"]["runs"]) == 4


# --- control statics ------------------------------------------------------------------------


@pytest.fixture
def fake_statics(monkeypatch):
    from ffstwin.qtg import control_static

    seen = {}
    angle = np.radians(np.linspace(-13.5, 13.5, 11))
    model = control_static.StaticSweep(np.zeros(11), 100.0 * angle, angle, np.zeros(11))

    def model_sweep(config):
        seen["model_scheme"] = config.scheme
        seen["model_gain_scale"] = config.position_gain_scale
        return model

    def static_sweep(cfg):
        seen.setdefault("swept", []).append((cfg.linkage, cfg.position_gain_scale))
        if cfg.linkage == "rigid":
            raise SimulationError("monitor tripped the channel")
        return control_static.StaticSweep(np.zeros(11), 2.0 * angle, angle, np.zeros(11),
                                          tripped_at=12.5, trip_cause="loadcell")  # fmt: skip

    def static_check(sweep, reference, stop):
        seen["stop"] = stop
        seen["reference"] = reference
        seen["sweep_linkage_force"] = sweep.force[-1]
        r = ComparisonResult("static (pitch)")
        r.criteria += [
            Criterion("breakout [N]", 10.0, 30.0, "+/-2 lb (8.9 N)", False),
            Criterion("friction [N]", 1.0, 2.0, "", True, judged=False),
            Criterion("gradient [N/deg]", 1.7, 1.75, "+/-10 %", True),
        ]
        return r

    monkeypatch.setattr(control_static, "model_sweep", model_sweep)
    monkeypatch.setattr(control_static, "static_sweep", static_sweep)
    monkeypatch.setattr(control_static, "static_check", static_check)
    return seen, model


def test_control_statics_judges_each_linkage_against_the_feel_model(fake_statics):
    seen, model = fake_statics
    s = report_control.control_statics(ReportConfig(scheme="digital", follower_gain_scale=4.0))
    # the reference is the untuned feel model of the same scheme
    assert seen["model_scheme"] == "digital" and seen["model_gain_scale"] == 1.0
    assert seen["swept"] == [("compliant", 4.0), ("rigid", 4.0)]
    assert seen["reference"] is model
    assert seen["stop"] == pytest.approx(math.radians(15.0), rel=1e-12)  # the 15 deg stop
    assert s["name"] == "control-statics" and s["title"] == TITLES["control-statics"]
    assert s["errors"] == ["rigid: monitor tripped the channel"] and s["passed"] is False
    rows = {c["name"]: c for c in s["criteria"]}
    assert seen["sweep_linkage_force"] == pytest.approx(2.0 * math.radians(13.5))  # the twin's
    assert list(rows) == [
        "compliant: breakout [N]", "compliant: friction [N]", "compliant: gradient [N/deg]",
        "compliant, sweep: control-loading monitors",
    ]  # fmt: skip
    g = rows["compliant: gradient [N/deg]"]
    assert g["passed"] is True and g["judged"] is True and g["measured"] == 1.75
    b = rows["compliant: breakout [N]"]
    assert (b["measured"], b["reference"], b["passed"], b["tolerance"]) == (
        30.0, 10.0, False, "+/-2 lb (8.9 N)"
    )  # fmt: skip
    assert b["why"].startswith("14 CFR Part 60 Table A2A 2.a.1.a (pitch)")
    f = rows["compliant: friction [N]"]
    assert f["tolerance"] == "-" and f["why"] == "reported only" and f["judged"] is False
    trip = rows["compliant, sweep: control-loading monitors"]
    assert trip["measured"] == "tripped at 12.500 s (loadcell)" and trip["passed"] is False


def test_control_statics_plots_in_degrees_and_states_the_sweep(fake_statics):
    s = report_control.control_statics(ReportConfig())
    (sweep,) = s["data"]["sweeps"]
    assert sweep["label"] == "compliant"
    assert sweep["angle_deg"][0] == pytest.approx(-13.5, abs=1e-9)
    assert sweep["force_n"][-1] == pytest.approx(2.0 * math.radians(13.5), abs=1e-12)
    m = s["data"]["model"]
    assert m["angle_deg"][-1] == pytest.approx(13.5, abs=1e-9)
    assert m["force_n"][0] == pytest.approx(-100.0 * math.radians(13.5), abs=1e-9)
    # 90 % of the 15 deg stop
    assert s["basis"].startswith(
        "The velocity follower (position gain x1) under a 40 s triangle of grip force to "
        "13.5 deg and back"
    )
    assert s["basis"].endswith("breakout within 2 lb, gradient within 10 %.")


# --- motion frequency response ---------------------------------------------------------------


def _second_order(f_hz, fn, zeta):
    w = 2 * np.pi * np.asarray(f_hz)
    wn = 2 * np.pi * fn
    _, h = freqs([wn * wn], [1.0, 2 * zeta * wn, wn * wn], worN=w)
    return 20 * np.log10(np.abs(h)), np.degrees(np.angle(h))


def _points(f_hz, fn, zeta, settled=None, offset_db=0.0):
    from ffstwin.qtg.sine_response import SinePoint

    g, ph = _second_order(f_hz, fn, zeta)
    settled = settled or [True] * len(f_hz)
    return [
        SinePoint(
            float(f),
            float(gi + offset_db),
            float(p),
            s,
            0.0,
            0.0,
            0.01,
            1.0,
            (1.0, 2.0),
            1e-3,
            1e-3,
        )  # fmt: skip
        for f, gi, p, s in zip(f_hz, g, ph, settled, strict=True)
    ]


@pytest.fixture
def fake_fr(monkeypatch):
    from ffstwin.qtg import motion_frequency_response as mfr

    fn = 8.0
    # the resonance of zeta = 0.5 at fn sqrt(1 - 2 zeta^2) and fn itself are on the grid
    grid = [0.5, 1.0, 2.0, fn * math.sqrt(0.5), fn, 20.0]
    calls = {}

    def frequency_response(dofs, frequencies, config, amplitudes, refine):
        calls.update(dofs=dofs, frequencies=frequencies, amplitudes=amplitudes, refine=refine,
                     kp=config.servo.position_gain)  # fmt: skip
        fr = mfr.FrequencyResponse()
        specs = {
            "heave": dict(qtg=_points(grid, fn, 0.5), third=_points(grid, fn, 0.5, offset_db=-0.4)),
            "pitch": dict(qtg=_points(grid, fn, 0.2, settled=[True] * 5 + [False]), third=[]),
            "yaw": dict(qtg=_points([2.5, 5.0, 20.0], fn, 0.5), third=[]),
            "roll": dict(qtg=[], third=[]),
        }
        for dof in dofs:
            fr.points[dof] = specs[dof]
            fr.pressure_min[dof] = {k: [1e5] * len(v) for k, v in specs[dof].items()}
        if "roll" in dofs:
            fr.failures = {"roll": ["roll 3 Hz: chamber cavitated"]}
        return fr

    monkeypatch.setattr(mfr, "frequency_response", frequency_response)
    return calls


def _rows(section):
    return {c["name"]: c for c in section["criteria"]}


def test_frequency_response_of_a_well_damped_plant_passes_its_targets(fake_fr):
    cfg = ReportConfig(motion_dofs=("heave",), frequencies_hz=(1.0, 2.0), refine=False,
                       servo_gain_scale=2.0)  # fmt: skip
    s = report_motion.motion_frequency_response(cfg)
    assert fake_fr["dofs"] == ("heave",) and fake_fr["frequencies"] == (1.0, 2.0)
    assert fake_fr["amplitudes"] == {"qtg": 1.0, "third": 1.0 / 3.0} and fake_fr["refine"] is False
    assert fake_fr["kp"] == pytest.approx(12.0, rel=1e-12)  # KP 6 A/m x2
    assert s["name"] == "motion-frequency-response" and s["passed"] is True
    assert s["errors"] == []
    rows = _rows(s)
    peak = rows["heave: gain peak [dB]"]
    # zeta = 0.5: peak 1/(2 zeta sqrt(1 - zeta^2)) = 2/sqrt(3), at fn/sqrt(2) on the grid
    assert peak["measured"] == pytest.approx(20 * math.log10(2 / math.sqrt(3)), abs=1e-9)
    assert peak["passed"] is True and peak["tolerance"] == "<= +3 dB"
    assert peak["why"].startswith("motion-system design target (Part 60 3.a")
    flat = rows["heave: |gain| to 2 Hz [dB]"]
    r = 2.0 / 8.0  # the largest |gain| below 2 Hz is at 2 Hz, below the resonance
    assert flat["measured"] == pytest.approx(
        -10 * math.log10((1 - r * r) ** 2 + (2 * 0.5 * r) ** 2), abs=1e-9
    )
    assert flat["tolerance"] == "<= 1 dB" and flat["passed"] is True
    assert flat["why"] == report_motion.TARGET_WHY and flat["judged"] is True
    lag = rows["heave: phase lag at 1 Hz [deg]"]
    r = 1.0 / 8.0
    assert lag["measured"] == pytest.approx(math.degrees(math.atan2(r, 1 - r * r)), abs=1e-9)
    assert lag["tolerance"] == "< 10 deg" and lag["passed"] is True
    settled = rows["heave: points settled"]
    assert settled["measured"] == "6 of 6" and settled["passed"] is True
    assert settled["tolerance"] == "all"
    p90 = rows["heave: -90 deg phase at [Hz]"]
    assert p90["measured"] == pytest.approx(8.0, abs=1e-9)  # -90 deg at the natural frequency
    assert p90["judged"] is False and p90["tolerance"] == "-" and p90["passed"] is True
    assert p90["why"] == "reported only (None: not inside the band)"
    spread = rows["heave: gain spread between amplitudes [dB]"]
    assert spread["measured"] == pytest.approx(0.4, abs=1e-9)  # the third offset by -0.4 dB
    assert spread["judged"] is False and spread["why"] == "reported only: a nonlinearity"
    assert spread["passed"] is True and spread["tolerance"] == "-"
    pts = s["data"]["points"]["heave"]
    assert set(pts) == {"qtg", "third"}
    assert pts["qtg"]["f_hz"][1] == 1.0 and pts["qtg"]["settled"] == [True] * 6
    assert pts["third"]["gain_db"][0] == pytest.approx(pts["qtg"]["gain_db"][0] - 0.4, abs=1e-12)
    assert pts["qtg"]["phase_deg"][4] == pytest.approx(-90.0, abs=1e-9)
    # the basis states the grid as configured (heave, 1-2 Hz), both amplitudes
    assert s["basis"].startswith(
        "Each DOF alone (heave), steady-state sines 1-2 Hz at the QTG amplitude and a third of it"
    )
    assert "jack servo position gain KP x2;" in s["basis"]


def test_frequency_response_fails_a_resonant_plant_and_a_failed_run(fake_fr):
    cfg = ReportConfig(motion_dofs=("roll", "pitch", "yaw"), amplitudes=("qtg",))
    s = report_motion.motion_frequency_response(cfg)
    assert s["passed"] is False and s["errors"] == ["roll 3 Hz: chamber cavitated"]
    assert fake_fr["amplitudes"] == {"qtg": 1.0}
    rows = _rows(s)
    peak = rows["pitch: gain peak [dB]"]
    # zeta = 0.2 peaks near 1/(2 zeta) = 8 dB at fn: the grid's largest is at fn itself
    assert peak["measured"] == pytest.approx(20 * math.log10(1 / 0.4), abs=1e-9)
    assert peak["passed"] is False
    assert rows["pitch: points settled"]["measured"] == "5 of 6"
    assert rows["pitch: points settled"]["passed"] is False
    assert "pitch: gain spread between amplitudes [dB]" not in rows  # one amplitude only
    # yaw measured 2.5-20 Hz: neither the flat band nor 1 Hz is reached, so not judged
    flat = rows["yaw: |gain| to 2 Hz [dB]"]
    assert flat["judged"] is False and flat["measured"] is None and flat["passed"] is True
    assert flat["tolerance"] == "not judged: band 2.5-20 Hz"
    assert flat["why"].startswith("motion-system design target")
    lag = rows["yaw: phase lag at 1 Hz [deg]"]
    assert lag["judged"] is False and lag["tolerance"] == "not judged: band 2.5-20 Hz"
    assert rows["yaw: gain peak [dB]"]["passed"] is True
    none = rows["roll: points measured"]
    assert (none["measured"], none["passed"], none["tolerance"]) == (0.0, False, ">= 1")
    assert none["why"].startswith("motion-system design target")
    assert not any(n.startswith("roll: gain") for n in rows)
    assert set(s["data"]["points"]) == {"pitch", "yaw"}
    assert set(s["data"]["points"]["pitch"]) == {"qtg"}


# --- turn-around, repeatability, transport delay ---------------------------------------------


@pytest.fixture
def fake_motion(monkeypatch):
    from ffstwin.qtg import motion_tests

    seen = []
    peaks = {"surge": 0.05, "sway": 0.0501, "heave": None}

    def turn_around(dof, config=None, trace=None):
        seen.append(("turn", dof, config.servo.position_gain))
        t = np.linspace(2.0, 8.0, 3001)
        trace.update(t=t, residual=G0 * 0.02 * np.sin(t), reversals=np.array([2.5, 3.5]))
        peak = peaks[dof]
        out = {"frequency_hz": 0.5, "rms_noise": 0.123, "ideal_peak_acceleration": 3.94784}
        if peak is not None:
            out["turnaround_peak_noise_g"] = peak
        return out

    def repeatability(dof, config=None, trace=None):
        seen.append(("repeat", dof, config.servo.position_gain))
        if dof == "sway":
            raise SimulationError("sway: cavitated")
        f = np.tile(np.sin(np.arange(50.0))[None, :, None], (3, 1, 3))  # the same burst
        f[1, 10, 2] += 0.02 * G0  # the 2nd repetition 0.02 g off at sample 10
        f[2, 20, 0] -= 0.07 * G0  # the 3rd 0.07 g off at sample 20
        trace.update(t=np.arange(50) / 500.0, traces=f)
        return {"frequency_hz": 1.0, "repeats": 3, "max_deviation_g": 0.07,
                "passed": dof != "heave", "tolerance_g": 0.05}  # fmt: skip

    delays = {"heave": 100.0, "yaw": 100.5, "roll": None}

    def transport_delay(dof, config=None, trace=None):
        seen.append(("delay", dof, config.servo.position_gain))
        if dof == "pitch":
            raise SimulationError("no response")
        trace.update(t=np.linspace(-0.05, 0.5, 276), response=np.linspace(0.0, 1.0, 276))
        return {"transport_delay_ms": delays[dof], "half_step_ms": 151.0}

    monkeypatch.setattr(motion_tests, "turn_around", turn_around)
    monkeypatch.setattr(motion_tests, "repeatability", repeatability)
    monkeypatch.setattr(motion_tests, "transport_delay", transport_delay)
    return seen


def test_turn_around_holds_the_reversal_noise_to_0_05_g(fake_motion):
    s = report_motion.turn_around(ReportConfig(servo_gain_scale=0.5))
    # linear DOFs only, each on the configured servo (KP 6 A/m x0.5)
    assert fake_motion == [("turn", d, pytest.approx(3.0)) for d in ("surge", "sway", "heave")]
    assert s["name"] == "turn-around" and s["passed"] is False and s["errors"] == []
    rows = _rows(s)
    name = "{} 0.5 Hz: acceleration noise at the reversals [g]"
    surge, sway, heave = (rows[name.format(d)] for d in ("surge", "sway", "heave"))
    assert surge["passed"] is True and surge["measured"] == 0.05  # on the bound: within
    assert sway["passed"] is False and sway["measured"] == 0.0501
    assert heave["passed"] is False and heave["measured"] is None  # no reversal measured
    assert surge["tolerance"] == "<= 0.05 g"
    assert surge["why"].startswith("Part 60 3.b sets none")
    rms = rows["surge: rms acceleration noise over 3 periods [m/s^2]"]
    assert rms["measured"] == 0.123 and rms["judged"] is False and rms["tolerance"] == "-"
    assert rms["passed"] is True
    assert rms["why"] == "reported only (the sine's peak acceleration: 3.95 m/s^2)"
    tr = s["data"]["traces"]
    assert [x["dof"] for x in tr] == ["surge", "sway", "heave"]
    assert max(tr[0]["residual_g"]) == pytest.approx(0.02, abs=1e-6)  # m/s^2 to g
    assert tr[0]["t"][0] == 2.0 and len(tr[0]["t"]) <= 1500 and len(tr[0]["t"]) > 600
    assert tr[0]["reversals"] == [2.5, 3.5]
    assert s["data"]["tolerance_g"] == 0.05
    assert s["basis"].startswith("A 0.5 Hz sine at the rated amplitude in each linear DOF, "
                                 "jack servo position gain KP x0.5: the platform")  # fmt: skip


def test_turn_around_passes_when_every_dof_is_within(fake_motion, monkeypatch):
    from ffstwin.qtg import motion_tests

    real = motion_tests.turn_around

    def quiet(dof, config=None, trace=None):
        return {**real(dof, config, trace), "turnaround_peak_noise_g": 0.01}

    monkeypatch.setattr(motion_tests, "turn_around", quiet)
    assert report_motion.turn_around(ReportConfig())["passed"] is True


def test_turn_around_lists_a_failed_run(fake_motion, monkeypatch):
    from ffstwin.qtg import motion_tests

    def fails(dof, config=None, trace=None):
        raise SimulationError("cavitated")

    monkeypatch.setattr(motion_tests, "turn_around", fails)
    s = report_motion.turn_around(ReportConfig())
    assert s["errors"] == ["surge: cavitated", "sway: cavitated", "heave: cavitated"]
    assert s["criteria"] == [] and s["passed"] is False and s["data"]["traces"] == []


def test_repeatability_compares_each_repetition_with_the_first(fake_motion):
    s = report_motion.repeatability(ReportConfig(servo_gain_scale=2.0))
    assert fake_motion == [("repeat", d, pytest.approx(12.0)) for d in ("surge", "sway", "heave")]
    assert s["name"] == "repeatability" and s["errors"] == ["sway: sway: cavitated"]
    rows = _rows(s)
    name = "{} 1 Hz x3: PRP specific force, largest difference from the first repetition [g]"
    surge = rows[name.format("surge")]
    assert surge["measured"] == 0.07 and surge["passed"] is True
    assert surge["tolerance"] == "<= 0.05 g"
    assert surge["why"] == "14 CFR Part 60 App. A 3.c: +/-0.05 g of platform linear acceleration"
    assert rows[name.format("heave")]["passed"] is False
    tr = s["data"]["traces"]
    assert [x["dof"] for x in tr] == ["surge", "heave"]
    dev2, dev3 = tr[0]["deviation_g"]
    assert dev2[10] == pytest.approx(0.02, abs=1e-12) and max(dev2) == dev2[10]
    assert dev3[20] == pytest.approx(0.07, abs=1e-12) and dev3[10] == 0.0
    assert tr[0]["t"][1] == pytest.approx(1 / 500, abs=1e-15) and len(tr[0]["t"]) == 50
    assert s["data"]["tolerance_g"] == 0.05 and s["passed"] is False
    assert s["basis"].startswith("A 1 Hz, 3-period burst (raised-cosine edges) three times")
    assert "jack servo position gain KP x2;" in s["basis"]


def test_transport_delay_holds_each_dof_to_the_100_ms_budget(fake_motion):
    cfg = ReportConfig(motion_dofs=("pitch", "heave", "yaw", "roll"), servo_gain_scale=1.5)
    s = report_motion.transport_delay(cfg)
    # every DOF asked for, on the configured servo (KP 6 A/m x1.5), after pitch's run failed
    assert fake_motion == [("delay", d, pytest.approx(9.0)) for d in cfg.motion_dofs]
    assert s["name"] == "transport-delay" and s["errors"] == ["pitch: no response"]
    rows = _rows(s)
    heave, yaw, roll = (rows[f"{d}: step to 5 % of the response [ms]"] for d in
                        ("heave", "yaw", "roll"))  # fmt: skip
    assert heave["passed"] is True and heave["measured"] == 100.0  # on the budget: within
    assert yaw["passed"] is False and yaw["measured"] == 100.5
    assert roll["passed"] is False and roll["measured"] is None
    assert heave["tolerance"] == "<= 100 ms"
    assert heave["why"].startswith("14 CFR Part 60 Level C/D: 100 ms for the whole chain")
    half = rows["heave: step to 50 % [ms]"]
    assert half["measured"] == 151.0 and half["judged"] is False and half["why"] == "reported only"
    assert half["passed"] is True and half["tolerance"] == "-"
    tr = s["data"]["traces"]
    assert [x["dof"] for x in tr] == ["heave", "yaw", "roll"]
    assert tr[1]["delay_ms"] == 100.5 and tr[0]["t"][0] == -0.05 and tr[0]["response"][-1] == 1.0
    assert s["data"]["budget_ms"] == pytest.approx(100.0, abs=1e-12)
    assert s["passed"] is False
    assert s["basis"].startswith("A 3 mm (3 mrad) step at the motion command input from "
                                 "neutral, jack servo position gain KP x1.5;")  # fmt: skip


def test_transport_delay_passes_within_the_budget(fake_motion):
    s = report_motion.transport_delay(ReportConfig(motion_dofs=("heave",)))
    assert s["passed"] is True


# --- OMCT ------------------------------------------------------------------------------------

W = [1.0, 2 * math.pi, 4 * math.pi, 8 * math.pi]  # rad/s: 0.159, 1, 2 and 4 Hz


def _omct_result(alg_db, alg_deg, twin_db, twin_deg, settled=None):
    analytic = {"gain": [2.0, 1.0, 0.5, 0.25], "phase_deg": [-0.5, -10.0, -20.0, -170.0]}

    def off(base, db, deg):
        return {
            "gain": [g * 10 ** (d / 20) for g, d in zip(base["gain"], db, strict=True)],
            "phase_deg": [p + d for p, d in zip(base["phase_deg"], deg, strict=True)],
            "settled": [True] * 4,
        }

    mca = off(analytic, alg_db, alg_deg)
    twin = off(mca, twin_db, twin_deg)
    if settled is not None:
        twin["settled"] = settled
    return {
        "frequencies_rad_s": W,
        "units": {"yaw_yaw": "rad/rad"},
        "analytic": {"yaw_yaw": analytic, "pitch_pitch": analytic},
        "mca": {"yaw_yaw": mca},
        "twin": {"yaw_yaw": twin},
        "inputs": "text",
    }


@pytest.fixture
def fake_omct(monkeypatch):
    from ffstwin.qtg import omct

    box = {}

    def run(params, adaptive, config, frequencies, inputs):
        box.update(params=params, adaptive=adaptive, kp=config.servo.position_gain,
                   frequencies=frequencies, inputs=inputs)  # fmt: skip
        return box["result"]

    monkeypatch.setattr(omct, "omct", run)
    return box


def test_omct_passes_an_algorithm_at_its_filters_and_a_twin_within_the_targets(fake_omct):
    from ffstwin.washout.classical import PRESETS

    # algorithm: 0.5 dB and 2 deg at most (on the bound); twin: the worst use of the allowed
    # gain is 1 dB at 2 Hz (allowed 1) and of the phase -20 deg at 2 Hz (allowed 20 deg/2 Hz)
    fake_omct["result"] = _omct_result(
        [0.1, -0.5, 0.2, 0.0], [0.5, 1.0, -2.0, 359.0 - 360.0], [0.5, 0.9, 1.0, 2.5],
        [1.9, -5.0, -20.0, 39.0],
    )  # fmt: skip
    cfg = ReportConfig(omct_inputs=("yaw",), omct_frequencies_rad_s=tuple(W), preset="jaxa")
    s = report_omct.omct_section(cfg)
    assert fake_omct["params"] is PRESETS["jaxa"] and fake_omct["adaptive"] is None
    assert fake_omct["frequencies"] == tuple(W) and fake_omct["inputs"] == ("yaw",)
    assert s["name"] == "omct" and s["title"] == TITLES["omct"]
    rows = s["criteria"]
    gain, phase = rows[0], rows[1]
    assert gain["name"] == (
        "algorithm alone vs its filters, worst gain difference [dB] (yaw_yaw at 6.28 rad/s)"
    )
    assert gain["measured"] == pytest.approx(-0.5, abs=1e-9) and gain["passed"] is True
    assert gain["tolerance"] == "+/-0.5 dB"
    assert gain["why"].startswith("the washout as run (discrete, 500 Hz)")
    assert phase["name"] == (
        "algorithm alone vs its filters, worst phase difference [deg] (yaw_yaw at 12.6 rad/s)"
    )
    assert phase["measured"] == pytest.approx(-2.0, abs=1e-9) and phase["passed"] is True
    assert phase["tolerance"] == "+/-2 deg"
    tg, tp = rows[2], rows[3]
    assert tg["name"] == "yaw_yaw: twin vs algorithm, gain [dB] (worst at 12.6 rad/s)"
    assert tg["measured"] == pytest.approx(1.0, abs=1e-9) and tg["passed"] is True
    assert tg["tolerance"] == "+/-1 dB there (1 dB to 2 Hz, 3 dB above)"
    assert tg["why"].startswith("the motion system's frequency-response targets")
    assert tp["name"] == "yaw_yaw: twin vs algorithm, phase [deg] (worst at 12.6 rad/s)"
    assert tp["measured"] == pytest.approx(-20.0, abs=1e-9) and tp["passed"] is True
    assert tp["tolerance"] == "+/-20 deg there (10 deg/Hz, at least 2)"
    assert tp["why"].startswith("the motion system's lag target (10 deg at 1 Hz)")
    st = rows[4]
    assert st["name"] == "points settled (algorithm and twin)"
    assert st["measured"] == "8 of 8" and st["passed"] is True and st["tolerance"] == "all"
    assert len(rows) == 5 and s["passed"] is True and s["errors"] == []
    assert set(s["data"]) == {"frequencies_rad_s", "units", "analytic", "mca", "twin"}
    assert s["data"]["twin"] is fake_omct["result"]["twin"]
    # what was measured: the fake's one response at four frequencies, 1 to 8 pi rad/s
    assert s["basis"].startswith(
        "The jaxa classical washout's 1 response at the PRP at 4 frequencies (1-25.1327 rad/s)"
    )
    assert "(jack servo KP x1)" in s["basis"]


def test_omct_fails_past_each_bound_and_names_the_worst_point(fake_omct):
    # algorithm 0.6 dB and 2.5 deg off; twin 3.2 dB at 4 Hz (allowed 3) and 2.5 deg at
    # 0.159 Hz (allowed 2); one twin point not settled
    fake_omct["result"] = _omct_result(
        [0.0, 0.0, 0.0, -0.6], [2.5, 0.0, 0.0, 0.0], [0.0, 0.0, 0.9, 3.2],
        [-2.5, 0.0, 19.0, 0.0], settled=[True, False, True, True],
    )  # fmt: skip
    s = report_omct.omct_section(ReportConfig(servo_gain_scale=3.0))
    assert fake_omct["kp"] == pytest.approx(18.0, rel=1e-12)  # KP 6 A/m x3
    gain, phase, tg, tp, st = s["criteria"]
    assert gain["measured"] == pytest.approx(-0.6, abs=1e-9) and gain["passed"] is False
    assert "(yaw_yaw at 25.1 rad/s)" in gain["name"]
    assert phase["measured"] == pytest.approx(2.5, abs=1e-9) and phase["passed"] is False
    assert "(yaw_yaw at 1 rad/s)" in phase["name"]
    assert tg["measured"] == pytest.approx(3.2, abs=1e-9) and tg["passed"] is False
    assert tg["tolerance"].startswith("+/-3 dB there") and "25.1 rad/s" in tg["name"]
    assert tp["measured"] == pytest.approx(-2.5, abs=1e-9) and tp["passed"] is False
    assert tp["tolerance"].startswith("+/-2 deg there")
    assert st["measured"] == "7 of 8" and st["passed"] is False
    assert s["passed"] is False
    assert "(jack servo KP x3)" in s["basis"]


def test_omct_judges_the_twin_everywhere_not_only_at_its_worst_point(fake_omct):
    # the twin's gain uses 95 % of its allowance at 1 Hz but exceeds 1 dB nowhere else ...
    # and its phase is inside everywhere but 30 deg at 2 Hz (allowed 20): the worst point
    fake_omct["result"] = _omct_result(
        [0.0] * 4, [0.0] * 4, [0.0, 0.95, 0.0, 0.0], [0.0, 0.0, 30.0, 0.0]
    )
    tg, tp = report_omct.omct_section(ReportConfig())["criteria"][2:4]
    assert tg["passed"] is True and tg["measured"] == pytest.approx(0.95, abs=1e-9)
    assert tp["passed"] is False and tp["tolerance"].startswith("+/-20 deg there")


def test_omct_wraps_phase_differences_to_plus_minus_180():
    out = report_omct._wrap(np.array([359.0, -359.0, 180.0, -180.0, 190.0, 0.0]))
    assert out.tolist() == [-1.0, 1.0, -180.0, -180.0, -170.0, 0.0]


def test_omct_worst_is_the_largest_share_of_the_allowance():
    # |values| / allowed = 0.5, 0.9, 0.8: the second, though the third is larger
    assert report_omct._worst(np.array([0.5, -0.9, 2.4]), np.array([1.0, 1.0, 3.0])) == 1


def test_omct_names_the_response_with_the_worst_algorithm_difference(fake_omct):
    # two responses: yaw_yaw first, within; pitch_pitch second, with the worst of both
    r = _omct_result([0.1, 0.0, 0.0, 0.0], [0.3, 0.0, 0.0, 0.0], [0.0] * 4, [0.0] * 4)
    worse = _omct_result([0.0, 0.0, 0.45, 0.0], [0.0, -1.5, 0.0, 0.0], [0.0] * 4, [0.0] * 4)
    for key in ("mca", "twin"):
        r[key]["pitch_pitch"] = worse[key]["yaw_yaw"]
    fake_omct["result"] = r
    gain, phase = report_omct.omct_section(ReportConfig())["criteria"][:2]
    assert gain["name"].endswith("[dB] (pitch_pitch at 12.6 rad/s)")
    assert gain["measured"] == pytest.approx(0.45, abs=1e-9)
    assert phase["name"].endswith("[deg] (pitch_pitch at 6.28 rad/s)")
    assert phase["measured"] == pytest.approx(-1.5, abs=1e-9)


def test_omct_allows_3_db_just_above_2_hz(fake_omct):
    # at 2.5 Hz the twin may differ by 3 dB (above the 2 Hz flat band): 2 dB passes
    w = [1.0, 2 * math.pi, 5 * math.pi, 8 * math.pi]
    fake_omct["result"] = _omct_result([0.0] * 4, [0.0] * 4, [0.0, 0.0, 2.0, 0.0], [0.0] * 4)
    fake_omct["result"]["frequencies_rad_s"] = w
    tg = report_omct.omct_section(ReportConfig())["criteria"][2]
    assert tg["passed"] is True and tg["measured"] == pytest.approx(2.0, abs=1e-9)
    assert tg["tolerance"].startswith("+/-3 dB there") and "15.7 rad/s" in tg["name"]


def test_control_dynamics_goes_on_after_the_first_release_fails(fake_column, monkeypatch):
    def run(self, name):
        if self.cfg.linkage == "compliant" and self.cfg.deflection_fraction > 0:
            raise SimulationError("diverged")
        return _Rec()

    monkeypatch.setattr(_FakeColumnSimulation, "run", run)
    s = report_control.control_dynamics(ReportConfig())
    assert s["errors"] == ["compliant, release from +30% of the throw: diverged"]
    assert len(s["data"]["runs"]) == 3 and len(s["criteria"]) == 15


def test_control_statics_goes_on_after_the_first_linkage_fails(fake_statics, monkeypatch):
    from ffstwin.qtg import control_static

    angle = np.radians(np.linspace(-13.5, 13.5, 11))

    def static_sweep(cfg):
        if cfg.linkage == "compliant":
            raise SimulationError("cavitated")
        return control_static.StaticSweep(np.zeros(11), angle, angle, np.zeros(11))

    monkeypatch.setattr(control_static, "static_sweep", static_sweep)
    s = report_control.control_statics(ReportConfig())
    assert s["errors"] == ["compliant: cavitated"]
    assert [x["label"] for x in s["data"]["sweeps"]] == ["rigid"]
    trip = s["criteria"][-1]
    assert trip["name"] == "rigid, sweep: control-loading monitors"
    assert trip["measured"] == "not tripped" and trip["passed"] is True


# --- the stated grounds: what a reader of the report is told ----------------------------------


def test_the_grounds_count_what_was_measured(fake_fr):
    """The bases say what the configuration measured, in English: the DOFs listed, the
    amplitudes named, one frequency or several."""
    cfg = ReportConfig(motion_dofs=("heave", "pitch"), amplitudes=("qtg",))
    s = report_motion.motion_frequency_response(cfg)
    assert s["basis"].startswith("Each DOF alone (heave, pitch), steady-state sines ")
    assert " Hz at the QTG amplitude, jack servo" in s["basis"]
    assert report_omct._count(1, "frequency", "frequencies") == "1 frequency"
    assert report_omct._count(12, "frequency", "frequencies") == "12 frequencies"
    assert report_omct._count(2, "response") == "2 responses"
    assert report_omct._count(1, "response") == "1 response"


def test_the_omct_grounds_of_a_single_point(fake_omct):
    """An OMCT of one response at one frequency says so (no plural, no range)."""
    point = {"gain": [1.0], "phase_deg": [0.0], "settled": [True]}
    fake_omct["result"] = {
        "frequencies_rad_s": [2.0], "units": {"yaw_yaw": "rad/rad"}, "inputs": "text",
        "analytic": {"yaw_yaw": point}, "mca": {"yaw_yaw": point}, "twin": {"yaw_yaw": point},
    }  # fmt: skip
    s = report_omct.omct_section(ReportConfig())
    assert "washout's 1 response at the PRP at 1 frequency (2 rad/s), the algorithm" in s["basis"]


def test_each_section_states_its_grounds_in_full(fake_fr, fake_motion, fake_omct, fake_column):
    settled_why = "a gain is a steady-state figure only once settled"
    s = report_motion.motion_frequency_response(ReportConfig(motion_dofs=("heave",)))
    rows = _rows(s)
    assert rows["heave: points settled"]["why"] == settled_why
    assert rows["heave: gain peak [dB]"]["why"] == report_motion.TARGET_WHY
    assert report_motion.TARGET_WHY == (
        "motion-system design target (Part 60 3.a: 'based on simulator capability', no "
        "numeric tolerance)"
    )
    assert s["basis"] == (
        "Each DOF alone (heave), steady-state sines 0.1-20 Hz at the QTG amplitude and a third "
        "of it, jack servo position gain KP x1; actual vs commanded pose. Part 60 3.a records the "
        "response; the design targets judge it: peak <= +3 dB, +/-1 dB to 2 Hz, lag at 1 Hz "
        "< 10 deg."
    )
    s = report_motion.turn_around(ReportConfig())
    assert s["criteria"][0]["why"] == (
        "Part 60 3.b sets none ('based on simulator capability'); held to 3.c's +/-0.05 g, the "
        "only acceleration tolerance it gives the motion system"
    )
    assert s["basis"] == (
        "A 0.5 Hz sine at the rated amplitude in each linear DOF, jack servo position gain KP "
        "x1: the platform's acceleration (second difference of its pose) less the ideal sine's, "
        "its peak within 0.1 s of each velocity reversal."
    )
    s = report_motion.transport_delay(ReportConfig(motion_dofs=("heave",)))
    assert s["criteria"][0]["why"] == (
        "14 CFR Part 60 Level C/D: 100 ms for the whole chain; the motion system's part is "
        "measured here (necessary, not sufficient)"
    )
    assert s["basis"] == (
        "A 3 mm (3 mrad) step at the motion command input from neutral, jack servo position "
        "gain KP x1; the delay is the time to 5 % of the step in the platform's pose."
    )
    fake_omct["result"] = _omct_result([0.0] * 4, [0.0] * 4, [0.0] * 4, [0.0] * 4)
    s = report_omct.omct_section(ReportConfig())
    assert [c["why"] for c in s["criteria"]] == [
        "the washout as run (discrete, 500 Hz) must be its configured filters' linear response "
        "(the OMCT issue's tolerance)",
    ] * 2 + [
        "the motion system's frequency-response targets (flat to 2 Hz, peak <= +3 dB)",
        "the motion system's lag target (10 deg at 1 Hz) as a delay, or the algorithm's own 2 deg",
        settled_why,
    ]
    assert s["basis"] == (
        "The simona classical washout's 1 response at the PRP at 4 frequencies "
        "(1-25.1327 rad/s), the algorithm alone and through the twin (jack servo KP x1). "
        "ICAO's fidelity boundaries are not in our material and are not claimed: the verdict "
        "is that the algorithm is its filters and the twin adds only the motion system's own "
        "dynamics, within its design targets."
    )
    s = report_control.control_dynamics(ReportConfig())
    assert s["basis"] == (
        "The velocity follower (position gain x1) released from 30 % of the throw both ways on "
        "both linkages; reference: the exact solution of the feel model (Eq 24/25) under the "
        "same input. Critically damped reference: 0.9 -> 0.1 A_d within +/-10 % and no "
        "overshoot beyond 5 % A_d."
    )


def test_the_statics_section_states_its_grounds_in_full(fake_statics):
    s = report_control.control_statics(ReportConfig())
    assert s["basis"] == (
        "The velocity follower (position gain x1) under a 40 s triangle of grip force to 13.5 "
        "deg and back, both linkages, against the Eq 24/25 feel model alone: force within 10 % "
        "or 5 lb (10-90 % of the throw), breakout within 2 lb, gradient within 10 %."
    )
    assert s["criteria"][0]["why"] == (
        "14 CFR Part 60 Table A2A 2.a.1.a (pitch), against the feel model run alone on the "
        "same grip-force sweep"
    )


def test_omct_holds_2_hz_to_the_flat_band_within_rounding(fake_omct):
    # 2 Hz as a float rad/s rounds to 2 + 1e-9 Hz here: still the flat band's 1 dB, so a
    # 2 dB difference fails
    w = [1.0, 2 * math.pi, 12.566370620642358, 8 * math.pi]
    assert w[2] / (2 * math.pi) == 2.0 + 1e-9
    fake_omct["result"] = _omct_result([0.0] * 4, [0.0] * 4, [0.0, 0.0, 2.0, 0.0], [0.0] * 4)
    fake_omct["result"]["frequencies_rad_s"] = w
    tg = report_omct.omct_section(ReportConfig())["criteria"][2]
    assert tg["passed"] is False and tg["tolerance"].startswith("+/-1 dB there")
