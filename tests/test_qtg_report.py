"""The QTG report (``ffstwin qtg report``): it passes on the default twin, fails on a mistuned
follower (the control sections) and on a mistuned jack servo (the frequency response), its
HTML page is self-contained and says what its JSON says, and bad arguments are one error line.

The report's own grids are shortened here (the frequency response on heave and yaw at 6
frequencies, the OMCT on two inputs at 1 and 15.85 rad/s): the same measurements at fewer
points, seconds instead of the full report's minutes.
"""

from __future__ import annotations

import base64
import html
import json
import math
import re

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ffstwin.cli import main
from ffstwin.qtg.report import SECTIONS, ReportConfig, qtg_report
from ffstwin.visualization.report_html import format_value, render_html

SHORT = dict(
    motion_dofs=("heave", "yaw"),
    frequencies_hz=(0.5, 1.0, 2.0, 5.0, 10.0, 20.0),
    amplitudes=("qtg",),
    refine=False,
    omct_inputs=("pitch", "fx"),
    omct_frequencies_rad_s=(1.0, 15.85),
)


def _failed(section: dict) -> list[dict]:
    return [c for c in section["criteria"] if c["judged"] and not c["passed"]]


@pytest.fixture(scope="module")
def default_report():
    return qtg_report(ReportConfig(**SHORT))


def test_the_report_passes_on_the_defaults(default_report):
    r = default_report
    assert list(r["sections"]) == list(SECTIONS)
    for name, s in r["sections"].items():
        assert s["passed"] and not s["errors"], (name, _failed(s), s["errors"])
        judged = [c for c in s["criteria"] if c["judged"]]
        assert judged and all(c["measured"] is not None for c in judged), name
    assert r["passed"] and all(row["passed"] for row in r["summary"])
    json.dumps(r, allow_nan=False)  # strict JSON, as report.json is written


def test_a_mistuned_follower_fails_the_control_sections():
    # the follower's position gain x5: the rigid linkage's oscillation monitor trips (in the
    # release's ramp and in the sweep) and the column is left in bypass; the compliant linkage
    # still passes, so the verdict is the rigid loop's, not a blanket failure
    r = qtg_report(ReportConfig(follower_gain_scale=5.0, sections=SECTIONS[:2]))
    assert not r["passed"]
    for name in ("control-dynamics", "control-statics"):
        s = r["sections"][name]
        failed = _failed(s)
        assert not s["passed"] and failed, name
        assert all(c["name"].startswith("rigid") for c in failed), [c["name"] for c in failed]
        monitors = [c for c in failed if "control-loading monitors" in c["name"]]
        assert monitors and all("(oscillation)" in c["measured"] for c in monitors), name
    static = {c["name"]: c for c in r["sections"]["control-statics"]["criteria"]}
    gradient = static["rigid: gradient [N/deg]"]
    assert gradient["measured"] < 0.5 * gradient["reference"]  # measured: 10.3 vs 35.6 N/deg


def test_a_mistuned_servo_fails_the_frequency_response():
    # the jacks' KP x3: gain peaks of 8 dB (heave at 20 Hz, yaw at 10 Hz) against the +3 dB
    # target; the transport delay, set by the command filter and the valve, stays ~13 ms
    cfg = ReportConfig(servo_gain_scale=3.0, sections=("motion-frequency-response",
                                                       "transport-delay"), **SHORT)  # fmt: skip
    r = qtg_report(cfg)
    fr, delay = r["sections"]["motion-frequency-response"], r["sections"]["transport-delay"]
    assert not r["passed"] and not fr["passed"] and delay["passed"]
    peaks = {c["name"]: c for c in fr["criteria"] if "gain peak" in c["name"]}
    for dof in ("heave", "yaw"):
        c = peaks[f"{dof}: gain peak [dB]"]
        assert not c["passed"] and c["measured"] > 3.0 + 2.0, c  # 2 dB clear of the target
    assert r["configuration"]["servo_position_gain_a_per_m"] == pytest.approx(3 * 6.0)


def test_a_run_that_cavitates_fails_its_section_and_is_listed():
    # KP x4 empties a chamber in the surge and sway bursts (cavitation is outside the model):
    # the section fails with the runs named; heave, which survives, is still judged
    s = qtg_report(ReportConfig(servo_gain_scale=4.0, sections=("repeatability",)))
    s = s["sections"]["repeatability"]
    assert not s["passed"]
    assert {m.split(":")[0] for m in s["errors"]} == {"surge", "sway"}
    assert [c["name"].split()[0] for c in s["criteria"]] == ["heave"]


def _cells(row: str) -> list[str]:
    return [html.unescape(re.sub(r"<[^>]+>", "", c))
            for c in re.findall(r"<td[^>]*>(.*?)</td>", row)]  # fmt: skip


def _check_page(page: str, report: dict) -> None:
    """Self-contained (no script, no stylesheet or image from elsewhere, every image a PNG data
    URI) and in agreement with ``report``: the verdict of every section and overall, and every
    criterion's measured value and result."""
    assert "<script" not in page.lower() and "<link" not in page.lower()
    assert not re.search(r"""(?:src|href)\s*=\s*["']?\s*(?:https?:|//)""", page, re.I)
    assert "url(" not in page  # no CSS fetch
    images = re.findall(r'<img [^>]*src="([^"]*)"', page)
    assert images
    for src in images:
        assert src.startswith("data:image/png;base64,")
        assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
    rows = dict(re.findall(r'<tr[^>]*data-section="([^"]+)"[^>]*>(.*?)</tr>', page, re.S))
    assert set(rows) == set(report["sections"]) | {"overall"}
    for name, s in report["sections"].items():
        assert _cells(rows[name])[1] == ("PASS" if s["passed"] else "FAIL"), name
        body = re.search(rf'<section id="{name}".*?</section>', page, re.S).group(0)
        shown = re.findall(r'<tr class="criterion".*?</tr>', body, re.S)
        assert len(shown) == len(s["criteria"]), name
        for row, c in zip(shown, s["criteria"], strict=True):
            cells = _cells(row)
            expect = ("PASS" if c["passed"] else "FAIL") if c["judged"] else "info"
            assert cells[4] == expect, (name, c["name"])
            assert cells[1] == format_value(c["measured"]), (name, c)
    assert _cells(rows["overall"])[1] == ("PASS" if report["passed"] else "FAIL")


def test_the_page_of_the_default_report_is_self_contained_and_agrees(default_report):
    page = render_html(default_report)
    _check_page(page, default_report)
    for name in SECTIONS:  # every section has its plot
        body = re.search(rf'<section id="{name}".*?</section>', page, re.S).group(0)
        assert "<img " in body, name


@pytest.mark.parametrize("scale, status", [(1.0, 0), (5.0, 1)])
def test_the_command_writes_the_page_and_the_json_and_exits_by_the_verdict(
    tmp_path, capsys, scale, status
):
    out = tmp_path / "report"
    argv = ["qtg", "report", "--out", str(out), "--follower-gain-scale", str(scale),
            "--sections", "transport-delay,control-dynamics"]  # fmt: skip
    assert main(argv) == status
    report = json.loads((out / "report.json").read_text())
    assert list(report["sections"]) == ["control-dynamics", "transport-delay"]  # report order
    assert report["passed"] is (status == 0)
    assert report["sections"]["transport-delay"]["passed"]  # the motion base is not mistuned
    assert report["configuration"]["follower_gain_scale"] == scale
    _check_page((out / "report.html").read_text(encoding="utf-8"), report)
    printed = capsys.readouterr()
    assert "Traceback" not in printed.err and printed.err == ""
    assert str((out / "report.html").resolve()) in printed.out
    assert ("QTG report: PASS" if status == 0 else "QTG report: FAIL") in printed.out


@pytest.fixture
def no_run(monkeypatch):
    """The report's run replaced by one that must not be reached."""
    import ffstwin.cli.qtg_report as module

    def refuse(*args, **kwargs):
        raise AssertionError("the run started despite a bad argument")

    monkeypatch.setattr(module, "run_qtg_report", refuse)


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert "Traceback" not in err and len(lines) == 1, err
    assert lines[0].startswith("ffstwin: error: ")
    return lines[0]


@pytest.mark.parametrize(
    "extra, names",
    [
        (["--follower-gain-scale", "nan"], "--follower-gain-scale"),
        (["--follower-gain-scale", "-1"], "--follower-gain-scale"),
        (["--servo-gain-scale", "0"], "--servo-gain-scale"),
        (["--servo-gain-scale", "1e6"], "--servo-gain-scale"),
        (["--servo-gain-scale", "inf"], "--servo-gain-scale"),
        (["--follower-gain-scale", "x3"], "--follower-gain-scale"),
        (["--sections", "omct,bogus"], "bogus"),
        (["--sections", "omct,omct"], "twice"),
        (["--sections", ""], "--sections"),
    ],
)
def test_a_bad_argument_is_one_line_and_exit_2(tmp_path, capsys, no_run, extra, names):
    assert main(["qtg", "report", "--out", str(tmp_path / "o"), *extra]) == 2
    assert names in _one_error_line(capsys)


def test_an_unwritable_out_is_one_line_and_exit_2(tmp_path, capsys, no_run):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    for out in (str(blocker / "o"), "/proc/qtg-report", str(blocker)):
        assert main(["qtg", "report", "--out", out]) == 2
        assert "--out" in _one_error_line(capsys)
    assert main(["qtg", "report"]) == 2  # --out is required
    assert "--out" in _one_error_line(capsys)


@settings(max_examples=40, deadline=None, database=None)
@given(
    follower=st.floats(allow_nan=True, allow_infinity=True),
    servo=st.one_of(st.floats(0.01, 100.0), st.floats(-1e3, 1e3)),
)
def test_any_scale_is_run_exactly_or_refused_in_one_line(follower, servo):
    """Whatever the numbers: exit 2 with one error line when a scale is outside [0.01, 100]
    (or not finite), else the run gets exactly those scales."""
    import contextlib
    import io

    import ffstwin.cli.qtg_report as module

    calls = []

    def fake(
        out,
        follower_gain_scale,
        servo_gain_scale,
        sections,
        progress,
        workers,
        cluster,
        actuators="hydraulic",
    ):
        assert workers == 1 and cluster is None  # the defaults: here
        calls.append((follower_gain_scale, servo_gain_scale))
        return {"report": {"passed": True, "summary": [], "sections": {}, "wall_s": 0.0},
                "files": {}}  # fmt: skip

    import tempfile

    real = module.run_qtg_report
    module.run_qtg_report = fake
    err = io.StringIO()
    try:
        with tempfile.TemporaryDirectory() as d, contextlib.redirect_stderr(err), \
                contextlib.redirect_stdout(io.StringIO()):  # fmt: skip
            argv = ["qtg", "report", "--out", d, f"--follower-gain-scale={follower!r}",
                    f"--servo-gain-scale={servo!r}"]  # fmt: skip
            status = main(argv)
    finally:
        module.run_qtg_report = real
    ok = all(math.isfinite(v) and 0.01 <= v <= 100.0 for v in (follower, servo))
    if ok:
        assert status == 0 and calls == [(follower, servo)]
    else:
        lines = err.getvalue().strip().splitlines()
        assert status == 2 and not calls and len(lines) == 1, err.getvalue()
        assert lines[0].startswith("ffstwin: error: --") and "-gain-scale" in lines[0]
        assert "Traceback" not in err.getvalue()
