"""Fast unit tests of the QTG report's frame (no simulation): :class:`ReportConfig`'s checks and
the twin configurations it derives, the JSON rows (``criterion``, ``section_result``), the
report assembly (:func:`qtg_report` with every section runner replaced by a fake) and the lazy
``ffstwin.qtg`` namespace.

What is expected comes from the documented contracts: the ranges in the module docs (gain
scales 0.01-100, frequencies in (0, 1000]), Part 60's section titles, strict JSON (no NaN).
"""

from __future__ import annotations

import json
import math
import re
import types

import numpy as np
import pytest

import ffstwin
from ffstwin.errors import ParameterError, SimulationError
from ffstwin.qtg import report
from ffstwin.qtg.report_config import (
    SECTIONS,
    TITLES,
    ReportConfig,
    _number,
    criterion,
    section_result,
)

# --- ReportConfig: accepted and refused arguments ---------------------------------------------


@pytest.mark.parametrize("field", ["follower_gain_scale", "servo_gain_scale"])
@pytest.mark.parametrize("value", [0.01, 1.0, 100.0])
def test_gain_scales_inside_two_decades_are_accepted(field, value):
    assert getattr(ReportConfig(**{field: value}), field) == value


@pytest.mark.parametrize("field", ["follower_gain_scale", "servo_gain_scale"])
@pytest.mark.parametrize("value", [0.0099, 100.01, float("nan"), "2"])
def test_gain_scales_outside_two_decades_are_refused_by_name(field, value):
    with pytest.raises(ParameterError, match=rf"ReportConfig\.{field} must be"):
        ReportConfig(**{field: value})


def test_the_gain_scale_error_states_the_range():
    with pytest.raises(ParameterError) as err:
        ReportConfig(servo_gain_scale=200.0)
    # the range is the module's documented two decades either way, unit "-"
    assert ">= 0.01 - and <= 100 -" in str(err.value)
    assert "got 200" in str(err.value)


@pytest.mark.parametrize(
    "field, values",
    [
        ("sections", ()),
        ("sections", ("omct", "omct")),
        ("sections", ("omct", "nope")),
        ("motion_dofs", ()),
        ("motion_dofs", ("heave", "heave")),
        ("motion_dofs", ("lift",)),
        ("amplitudes", ()),
        ("amplitudes", ("qtg", "qtg")),
        ("amplitudes", ("qtg", "half")),
        ("omct_inputs", ()),
        ("omct_inputs", ("pitch", "pitch")),
        ("omct_inputs", ("pitch", "fw")),
    ],
)
def test_name_lists_must_be_distinct_known_names(field, values):
    with pytest.raises(ParameterError) as err:
        ReportConfig(**{field: values})
    text = str(err.value)
    assert text.startswith(f"ReportConfig.{field} must be distinct names of ")
    assert text.endswith(f"got {values!r}")


def test_the_name_list_error_lists_the_known_names():
    with pytest.raises(ParameterError) as err:
        ReportConfig(sections=("x",))
    assert "of " + ", ".join(SECTIONS) + ", got" in str(err.value)
    with pytest.raises(ParameterError) as err:
        ReportConfig(motion_dofs=("x",))
    assert "surge, sway, heave, roll, pitch, yaw, got ('x',)" in str(err.value)


def test_subsets_in_any_order_are_accepted():
    c = ReportConfig(
        sections=("omct", "turn-around"),
        motion_dofs=("yaw", "heave"),
        amplitudes=("qtg",),
        omct_inputs=("fz",),
    )
    assert c.sections == ("omct", "turn-around") and c.motion_dofs == ("yaw", "heave")


def test_the_judged_amplitude_must_be_measured():
    with pytest.raises(ParameterError) as err:
        ReportConfig(amplitudes=("third",))
    assert str(err.value) == (
        "ReportConfig.amplitudes must hold 'qtg' (the one judged), got ('third',)"
    )


@pytest.mark.parametrize("field", ["frequencies_hz", "omct_frequencies_rad_s"])
def test_a_frequency_grid_must_not_be_empty(field):
    with pytest.raises(ParameterError) as err:
        ReportConfig(**{field: ()})
    assert str(err.value) == f"ReportConfig.{field} must hold at least one frequency, got ()"


@pytest.mark.parametrize(
    "field, unit", [("frequencies_hz", "Hz"), ("omct_frequencies_rad_s", "rad/s")]
)
@pytest.mark.parametrize("bad", [0.0, -1.0, 1000.5, float("inf")])
def test_grid_frequencies_must_be_positive_and_at_most_1000(field, unit, bad):
    with pytest.raises(ParameterError) as err:
        ReportConfig(**{field: (1.0, bad)})
    text = str(err.value)
    assert text.startswith(f"ReportConfig.{field} must be > 0 {unit} and <= 1000 {unit}")


@pytest.mark.parametrize("field", ["frequencies_hz", "omct_frequencies_rad_s"])
def test_grid_frequencies_up_to_1000_are_accepted(field):
    assert getattr(ReportConfig(**{field: (1e-3, 1e3)}), field) == (1e-3, 1e3)


def test_an_unknown_scheme_or_preset_is_refused_with_the_choices():
    with pytest.raises(ParameterError) as err:
        ReportConfig(scheme="pd")
    assert str(err.value) == (
        "ReportConfig.scheme must be one of position, velocity, digital, lqr, mrac, got 'pd'"
    )
    with pytest.raises(ParameterError) as err:
        ReportConfig(preset="nasa")
    assert str(err.value) == "ReportConfig.preset must be one of simona, jaxa, got 'nasa'"


@pytest.mark.parametrize("scheme", ["position", "lqr"])
def test_every_known_scheme_and_preset_is_accepted(scheme):
    assert ReportConfig(scheme=scheme, preset="jaxa").scheme == scheme


# --- the configurations the report runs ------------------------------------------------------


@pytest.mark.parametrize("direction", [1.0, -1.0])
def test_the_column_is_the_scheme_on_the_linkage_with_the_scaled_gain(direction):
    c = ReportConfig(follower_gain_scale=2.5, scheme="digital").column("rigid", direction)
    assert c.linkage == "rigid" and c.scheme == "digital"
    assert c.position_gain_scale == 2.5
    # the release's deflection: ColumnConfig's documented 30 % of the throw, signed
    assert c.deflection_fraction == pytest.approx(0.30 * direction, abs=1e-12)  # exact scaling


def test_the_column_defaults_to_a_forward_release():
    assert ReportConfig().column("compliant").deflection_fraction == pytest.approx(0.30, 1e-12)


def test_the_motion_base_scales_only_the_servo_position_gain():
    from ffstwin.sim.motion.run import MotionBaseConfig

    base = MotionBaseConfig()
    m = ReportConfig(servo_gain_scale=3.0).motion()
    assert m.servo.position_gain == pytest.approx(3.0 * base.servo.position_gain, rel=1e-12)
    assert m.servo.velocity_gain == base.servo.velocity_gain
    assert m.geometry == base.geometry and m.motion_rate == base.motion_rate


def test_the_configuration_json_is_plain_and_names_the_servo_gain():
    c = ReportConfig(servo_gain_scale=0.5, sections=("omct",), motion_dofs=("heave",))
    j = c.to_json()
    # through strict JSON and back unchanged: only lists, numbers and text
    assert json.loads(json.dumps(j, allow_nan=False)) == j
    assert j["sections"] == ["omct"] and j["motion_dofs"] == ["heave"]
    assert j["servo_gain_scale"] == 0.5 and j["preset"] == "simona" and j["refine"] is True
    # the default jack servo KP is 6 A/m (JackServoParams), halved
    assert j["servo_position_gain_a_per_m"] == pytest.approx(3.0, rel=1e-12)
    assert j["amplitudes"] == ["qtg", "third"]


def test_the_electric_base_scales_its_own_servos_position_loop():
    from ffstwin.sim.motion.run import MotionBaseConfig

    c = ReportConfig(servo_gain_scale=2.0, actuators="electric")
    m = c.motion()
    base = MotionBaseConfig(actuators="electric")
    assert m.electric and m.servo == base.servo  # (the hydraulic servo untouched)
    assert m.electric_servo.position_gain == pytest.approx(2 * base.electric_servo.position_gain)
    j = c.to_json()
    assert j["actuators"] == "electric" and "servo_position_gain_a_per_m" not in j
    assert j["electric_servo_position_gain_1_per_s"] == pytest.approx(60.0)
    with pytest.raises(ParameterError, match="actuators must be one of hydraulic, electric"):
        ReportConfig(actuators="pneumatic")


# --- criterion and section_result -------------------------------------------------------------


def test_number_is_a_finite_float_or_none():
    assert _number(None) is None
    assert _number(True) is True and _number(False) is False
    assert _number(np.float32(1.5)) == 1.5 and type(_number(np.float32(1.5))) is float
    assert type(_number(3)) is float
    assert _number(float("nan")) is None and _number(-math.inf) is None


def test_a_criterion_row_holds_what_it_was_given():
    c = criterion("heave: gain", np.float64(2.5), np.bool_(True), "<= 3 dB", "target",
                  reference=np.int64(3), unit="dB")  # fmt: skip
    assert c == {
        "name": "heave: gain",
        "measured": 2.5,
        "reference": 3.0,
        "unit": "dB",
        "tolerance": "<= 3 dB",
        "why": "target",
        "passed": True,
        "judged": True,
    }
    assert type(c["passed"]) is bool and type(c["judged"]) is bool
    assert json.dumps(c)


def test_a_criterion_defaults_to_judged_without_unit_or_reference():
    c = criterion("x", 1.0, False, "t", "w")
    assert c["unit"] == "" and c["reference"] is None and c["judged"] is True
    assert c["passed"] is False


def test_a_judged_criterion_not_measured_fails():
    assert criterion("x", None, True, "t", "w")["passed"] is False
    assert criterion("x", float("nan"), True, "t", "w")["passed"] is False
    assert criterion("x", float("nan"), True, "t", "w")["measured"] is None


def test_a_reported_criterion_not_measured_keeps_its_verdict():
    c = criterion("x", None, True, "-", "w", judged=False)
    assert c["passed"] is True and c["judged"] is False and c["measured"] is None
    assert criterion("x", None, False, "-", "w", judged=False)["passed"] is False


def test_text_measurements_and_references_are_kept_as_text():
    c = criterion("x", "3 of 4", False, "all", "w", reference="all")
    assert c["measured"] == "3 of 4" and c["reference"] == "all"
    assert criterion("x", "ok", True, "t", "w")["passed"] is True
    assert criterion("x", 1.0, True, "t", "w", reference=math.inf)["reference"] is None


def _row(passed, judged=True):
    return criterion("c", 1.0, passed, "t", "w", judged=judged)


@pytest.mark.parametrize(
    "criteria, errors, passed",
    [
        ([_row(True)], [], True),
        ([_row(True), _row(False, judged=False)], [], True),  # reported only: no verdict
        ([_row(True), _row(False)], [], False),
        ([_row(True)], ["heave: cavitated"], False),  # a failed run fails the section
        ([], [], False),  # nothing judged is no pass
        ([_row(True, judged=False)], [], False),
    ],
)
def test_a_section_passes_when_everything_judged_passed_and_no_run_failed(criteria, errors, passed):
    s = section_result("omct", criteria, {"k": 1}, "basis text", errors)
    assert s["passed"] is passed
    assert s["name"] == "omct" and s["title"] == TITLES["omct"]
    assert s["criteria"] is criteria and s["data"] == {"k": 1} and s["basis"] == "basis text"
    assert s["errors"] == list(errors) and type(s["errors"]) is list


def test_a_section_without_errors_lists_none():
    assert section_result("turn-around", [_row(True)], {}, "b")["errors"] == []


def test_every_section_has_a_title_citing_its_source():
    from ffstwin.qtg.report import RUNNERS

    # every section the report offers has a title and a runner, and nothing else does
    assert set(SECTIONS) == set(TITLES) == set(RUNNERS) and len(SECTIONS) == 7
    cites = {
        "control-dynamics": ("Control dynamics", "(Part 60 Table A2A 2.b, Attachment 2)"),
        "control-statics": ("Control statics", "(Part 60 Table A2A 2.a.1.a)"),
        "motion-frequency-response": ("Motion system frequency response", "(Part 60 3.a)"),
        "turn-around": ("Motion system turn-around", "(Part 60 3.b)"),
        "repeatability": ("Motion system repeatability", "(Part 60 3.c)"),
        "transport-delay": ("Motion system transport delay", "(Part 60 4.a)"),
        "omct": ("Objective Motion Cueing Test", "(ICAO 9625 Attachment F)"),
    }
    for name, (start, end) in cites.items():
        assert TITLES[name].startswith(start) and TITLES[name].endswith(end)


# --- the report's assembly --------------------------------------------------------------------


def test_jsonable_makes_strict_json():
    value = {
        1: np.array([1.0, np.nan]),
        "t": (np.int64(2), np.bool_(False), True),
        "f": np.float32(0.25),
        "inf": math.inf,
        "s": "text",
        "n": None,
    }
    out = report._jsonable(value)
    assert out == {"1": [1.0, None], "t": [2, False, True], "f": 0.25, "inf": None,
                   "s": "text", "n": None}  # fmt: skip
    assert [type(v) for v in out["t"]] == [int, bool, bool]
    assert type(out["f"]) is float
    assert json.loads(json.dumps(out, allow_nan=False)) == out


class _Clock:
    """perf_counter advancing 1 s a call, so every wall time is a count of calls."""

    def __init__(self):
        self.now = 100.0

    def perf_counter(self):
        self.now += 1.0
        return self.now


def _fake_section(name, criteria, errors=()):
    def run(config):
        return section_result(name, criteria, {"x": np.array([1.5, np.nan])}, f"{name} basis",
                              list(errors))  # fmt: skip

    return run


@pytest.fixture
def fake_runners(monkeypatch):
    """Every section runner replaced: turn-around passes, omct fails one of two judged rows."""
    calls = []
    for name, (module, function) in report.RUNNERS.items():
        rows = [criterion("ok", np.float64(0.01), True, "<= 0.05 g", "3.c")]
        if name == "omct":
            rows = [criterion("bad", 4.0, False, "+/-1 dB", "target"), rows[0],
                    criterion("info", 1.0, False, "-", "reported only", judged=False)]  # fmt: skip
        fake = _fake_section(name, rows)

        def run(config, fake=fake, name=name):
            calls.append((name, config))
            return fake(config)

        monkeypatch.setattr(__import__(module, fromlist=["x"]), function, run)
    monkeypatch.setattr(report, "time", types.SimpleNamespace(perf_counter=_Clock().perf_counter))
    return calls


def test_the_report_runs_the_selected_sections_in_order_and_judges_them(fake_runners):
    config = ReportConfig(sections=("turn-around", "omct"))
    progress = []
    r = report.qtg_report(config, progress=lambda name, result: progress.append((name, result)))
    assert [n for n, _ in fake_runners] == ["turn-around", "omct"]
    assert all(c is config for _, c in fake_runners)
    assert list(r["sections"]) == ["turn-around", "omct"]
    assert r["passed"] is False  # omct failed a judged row
    assert r["title"] == "ffstwin QTG report"
    assert r["summary"] == [
        {"section": "turn-around", "title": TITLES["turn-around"], "passed": True,
         "criteria_judged": 1, "criteria_failed": 0, "runs_failed": 0, "wall_s": 1.0},
        {"section": "omct", "title": TITLES["omct"], "passed": False,
         "criteria_judged": 2, "criteria_failed": 1, "runs_failed": 0, "wall_s": 1.0},
    ]  # fmt: skip
    # the clock: start, then two reads per section (1 s apart), then the end: 5 s in all
    assert r["wall_s"] == 5.0
    assert [(n, res is None) for n, res in progress] == [
        ("turn-around", True), ("turn-around", False), ("omct", True), ("omct", False)
    ]  # fmt: skip
    assert progress[1][1] is r["sections"]["turn-around"]
    assert r["sections"]["omct"]["data"] == {"x": [1.5, None]}  # strict JSON
    assert r["configuration"] == config.to_json()
    assert r["ffstwin_version"] == ffstwin.__version__
    assert re.fullmatch(r"\d{4}-\d\d-\d\d \d\d:\d\d:\d\d UTC", r["generated_utc"])
    assert json.dumps(r, allow_nan=False)


def test_the_report_passes_when_every_section_does(fake_runners):
    r = report.qtg_report(ReportConfig(sections=("turn-around", "repeatability")))
    assert r["passed"] is True
    assert [s["passed"] for s in r["summary"]] == [True, True]


def test_the_default_report_runs_every_section(fake_runners):
    r = report.qtg_report()
    assert [n for n, _ in fake_runners] == list(SECTIONS)
    assert [s["section"] for s in r["summary"]] == list(SECTIONS)
    assert r["configuration"] == ReportConfig().to_json()


def test_a_section_whose_run_fails_is_listed_with_its_error_and_the_rest_still_run(
    fake_runners, monkeypatch
):
    from ffstwin.qtg import report_motion

    def cavitates(config):
        raise SimulationError("heave:  chamber A\n   cavitated")

    monkeypatch.setattr(report_motion, "repeatability", cavitates)
    r = report.qtg_report(ReportConfig(sections=("repeatability", "turn-around")))
    s = r["sections"]["repeatability"]
    assert s["passed"] is False and s["criteria"] == [] and s["data"] == {}
    assert s["errors"] == ["heave: chamber A cavitated"]  # one line, single spaces
    assert s["basis"] == "the section's run failed"
    assert s["title"] == TITLES["repeatability"]
    assert r["summary"][0]["runs_failed"] == 1 and r["summary"][0]["criteria_judged"] == 0
    assert r["sections"]["turn-around"]["passed"] is True
    assert r["passed"] is False


def test_an_error_other_than_a_simulation_error_is_not_hidden(fake_runners, monkeypatch):
    from ffstwin.qtg import report_omct

    def broken(config):
        raise KeyError("bug")

    monkeypatch.setattr(report_omct, "omct_section", broken)
    with pytest.raises(KeyError):
        report.qtg_report(ReportConfig(sections=("omct",)))


def test_every_section_has_its_runner():
    assert set(report.RUNNERS) == set(SECTIONS)
    for name, (module, function) in report.RUNNERS.items():
        assert callable(getattr(__import__(module, fromlist=["x"]), function)), name


# --- the lazy namespace -----------------------------------------------------------------------


def test_the_qtg_namespace_imports_its_names_on_first_use():
    import ffstwin.qtg as qtg
    from ffstwin.qtg import control_dynamics, motion_tests

    assert qtg.qtg_report is report.qtg_report
    assert qtg.transport_delay is motion_tests.transport_delay
    assert qtg.analyse_free_response is control_dynamics.analyse_free_response
    assert qtg.__all__ == sorted(qtg.__all__) and "frequency_response" in qtg.__all__
    for name in qtg.__all__:
        assert callable(getattr(qtg, name)), name


def test_an_unknown_qtg_name_is_an_attribute_error_naming_it():
    import ffstwin.qtg as qtg

    with pytest.raises(AttributeError) as err:
        qtg.no_such_test  # noqa: B018
    assert str(err.value) == "module 'ffstwin.qtg' has no attribute 'no_such_test'"


def test_the_report_is_stamped_in_utc_whatever_the_local_zone(fake_runners):
    import datetime
    import os
    import time

    old = os.environ.get("TZ")
    os.environ["TZ"] = "Asia/Kolkata"  # UTC+05:30, no daylight saving
    time.tzset()
    try:
        r = report.qtg_report(ReportConfig(sections=("omct",)))
    finally:
        if old is None:
            del os.environ["TZ"]
        else:
            os.environ["TZ"] = old
        time.tzset()
    stamp = datetime.datetime.strptime(r["generated_utc"], "%Y-%m-%d %H:%M:%S UTC")
    now = datetime.datetime.now(datetime.UTC).replace(tzinfo=None)
    # the stamp is UTC: seconds from now, not the 5.5 h of the local zone
    assert abs((now - stamp).total_seconds()) < 60
