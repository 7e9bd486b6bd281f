"""The known CLI faults, end to end: each gives exit 2 and one ``ffstwin: error:`` line naming
the option, the value and what is allowed, before anything runs; exit 1 is a failed test,
130 an interrupt. The real commands run here (no fakes); each case takes well under a second
except the two short real runs at the end."""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np
import pytest

from ffstwin.cli import main

LINUX_PROC = pytest.mark.skipif(
    not Path("/proc/self").is_dir(), reason="needs Linux /proc (not writable by anyone)"
)


def error_of(capsys, argv: list[str]) -> str:
    """Run ``argv``; assert exit 2 with exactly one stderr line ``ffstwin: error: ...``; return
    the message."""
    rc = main([str(a) for a in argv])
    err = capsys.readouterr().err
    assert rc == 2, err
    lines = err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("ffstwin: error: "), err
    assert "Traceback" not in err
    return lines[0].removeprefix("ffstwin: error: ")


@pytest.fixture
def afile(tmp_path):
    p = tmp_path / "afile"
    p.write_text("not a directory\n")
    return p


@LINUX_PROC
@pytest.mark.parametrize(
    "argv",
    [
        ["analyze", "linkage"],
        ["analyze", "column"],
        ["part-a"],
        ["motion", "--profile", "engage"],
        ["column"],
        ["qtg", "motion"],
        ["feel-study", "end-stop", "--sweep", "stop_timeconst=0.01"],
    ],
)
def test_unwritable_out_directory(capsys, argv):
    msg = error_of(capsys, [*argv, "--out", "/proc/ffstwin-x"])
    assert msg.startswith("--out '/proc/ffstwin-x': cannot create the directory")


def test_out_naming_an_existing_file_or_a_path_through_one(capsys, afile):
    assert (
        error_of(capsys, ["analyze", "linkage", "--out", afile])
        == f"--out '{afile}' is an existing file; give a directory"
    )
    msg = error_of(capsys, ["part-a", "--out", afile / "sub"])
    assert msg == f"--out '{afile / 'sub'}': '{afile}' is a file, not a directory"
    assert error_of(capsys, ["column", "--out", ""]) == "--out: give a path, got ''"


@pytest.mark.skipif(
    sys.platform == "win32" or os.geteuid() == 0, reason="root writes into read-only directories"
)
def test_out_in_a_read_only_directory(capsys, tmp_path):
    ro = tmp_path / "ro"
    ro.mkdir()
    ro.chmod(0o555)
    try:
        assert "cannot" in error_of(capsys, ["analyze", "column", "--out", ro / "x"])
        assert "cannot write in" in error_of(capsys, ["analyze", "column", "--out", ro])
    finally:
        ro.chmod(0o755)


@pytest.mark.parametrize(
    "value, shown",
    [
        ("-1", "-1"),
        ("nan", "nan"),
        ("inf", "inf"),
        ("1e300", "1e+300"),
        ("1.9", "1.9"),
        ("121", "121"),
    ],
)
def test_linkage_duration(capsys, tmp_path, value, shown):
    msg = error_of(capsys, ["analyze", "linkage", "--out", tmp_path / "l", f"--duration={value}"])
    assert msg.startswith("--duration must be a finite number in [2, 120] s (") and msg.endswith(
        f"got {shown}"
    )
    assert not (tmp_path / "l").exists()  # checked before anything is created
    assert "invalid float value: 'abc'" in error_of(
        capsys, ["analyze", "linkage", "--out", tmp_path, "--duration", "abc"]
    )


def test_motion_frequency_bounds_the_run_length(capsys, tmp_path):
    msg = error_of(
        capsys,
        ["motion", "--profile", "sine-heave", "--frequency", "1e-3", "--out", tmp_path / "m"],
    )
    assert msg == (
        "--frequency must be in [0.05, 50] Hz (a sine run lasts 2 s + 5 periods, 102 s at 0.05 Hz; "
        "50 Hz is 10 samples a period at the 500 Hz motion rate), got 0.001"
    )
    assert "got 51" in error_of(
        capsys, ["motion", "--profile", "sine-roll", "--frequency", "51", "--out", tmp_path]
    )
    assert not (tmp_path / "m").exists()


@pytest.mark.parametrize(
    "options, named",
    [
        (["--amplitude", "0.1"], "--amplitude"),
        (["--frequency", "0.5"], "--frequency"),
        (["--amplitude", "0.1", "--frequency", "0.5"], "--amplitude or --frequency"),
        (["--duration", "20"], "--duration"),
    ],
)
@pytest.mark.parametrize("profile", ["envelope", "engage", "power-loss"])
def test_motion_rejects_options_a_profile_does_not_take(capsys, tmp_path, profile, options, named):
    msg = error_of(capsys, ["motion", "--profile", profile, *options, "--out", tmp_path])
    assert msg == (
        f"--profile {profile} takes no {named}: "
        "only the sine-<dof> profiles take --amplitude, --frequency and --duration"
    )


@pytest.mark.parametrize("value", ["nan", "-1", "0", "9", "1e9"])
def test_motion_sine_duration_is_checked(capsys, tmp_path, value):
    # at 0.5 Hz the ramp and 4 periods need 10 s; at most an hour
    argv = ["motion", "--profile", "sine-heave", "--duration", value, "--out", tmp_path]
    assert error_of(capsys, argv) == (
        f"--duration must be in [10, 3600] s at 0.5 Hz (the one-period ramp and at least 4 whole "
        f"periods to fit), got {float(value):g}"
    )


def test_a_long_sine_is_fitted_on_its_last_periods(tmp_path):
    from ffstwin.sim.scenarios.motion_profiles import make_profile

    p = make_profile("sine-surge", 0.01, 2.0, duration=30.0)
    # 30 s of sine after the 2 s fade; the fit: the last 8 whole periods (4 s at 2 Hz)
    assert p.duration == pytest.approx(2.0 + 30.0)
    assert p.meta["fit_start"] == pytest.approx(2.0 + 30.0 - 4.0)


@pytest.mark.parametrize(
    "value, shown", [("nan", "nan"), ("-inf", "-inf"), ("0", "0"), ("-0.6", "-0.6")]
)
def test_motion_amplitude(capsys, tmp_path, value, shown):
    msg = error_of(
        capsys, ["motion", "--profile", "sine-heave", f"--amplitude={value}", "--out", tmp_path]
    )
    assert (
        msg
        == f"--amplitude for heave must be nonzero with |a| <= 0.5 m (its excursion), got {shown}"
    )


def _csv(path: Path, t, x) -> Path:
    path.write_text(
        "t,position\n"
        + "\n".join(f"{float(a)!r},{float(b)!r}" for a, b in zip(t, x, strict=True))
        + "\n"
    )
    return path


@pytest.fixture
def free_responses(tmp_path):
    t = np.arange(0.0, 3.0, 1e-3)
    ref = _csv(tmp_path / "ref.csv", t, np.exp(-t) * np.cos(12 * t))
    bad = _csv(tmp_path / "bad.csv", t, np.exp(-t) * np.cos(17 * t))
    return ref, bad


def test_control_dynamics_bad_files(capsys, tmp_path, free_responses):
    ref, _ = free_responses
    binary = tmp_path / "binary.csv"
    binary.write_bytes(bytes(range(256)) * 4)
    latin1 = tmp_path / "latin1.csv"
    latin1.write_bytes("t,position\n0,1\n1,caf\xe9\n".encode("latin-1"))
    huge = tmp_path / "huge.csv"
    huge.write_text('t,position\n"' + "x" * 200_000 + '",1\n')
    cd = ["qtg", "control-dynamics", "--reference", ref, "--response"]
    assert error_of(capsys, [*cd, binary]) == (
        f"--response: '{binary}' is not UTF-8 text (it holds the byte 0x80): "
        f"expected a t,position CSV"
    )
    assert "is not UTF-8 text (it holds the byte 0xe9)" in error_of(capsys, [*cd, latin1])
    assert (
        error_of(capsys, [*cd, huge])
        == f"--response: '{huge}' is not a readable CSV: field larger than field limit (131072)"
    )
    assert (
        error_of(capsys, [*cd, tmp_path]) == f"--response '{tmp_path}' is a directory, not a file"
    )
    assert (
        error_of(capsys, [*cd, tmp_path / "missing.csv"])
        == f"--response '{tmp_path / 'missing.csv'}' does not exist"
    )
    if Path("/dev/null").exists():
        assert (
            error_of(capsys, [*cd, "/dev/null"]) == "--response '/dev/null' is not a regular file"
        )


@LINUX_PROC
def test_control_dynamics_unwritable_json_is_refused_before_reading(
    capsys, tmp_path, free_responses, afile
):
    ref, bad = free_responses
    cd = ["qtg", "control-dynamics", "--reference", ref, "--response", bad, "--json"]
    assert error_of(capsys, [*cd, "/proc/ffstwin.json"]).startswith(
        "--json '/proc/ffstwin.json': cannot write in '/proc'"
    )
    assert (
        error_of(capsys, [*cd, tmp_path]) == f"--json '{tmp_path}' is a directory; give a file name"
    )
    assert (
        error_of(capsys, [*cd, afile / "r.json"])
        == f"--json '{afile / 'r.json'}': '{afile}' is a file, not a directory"
    )
    assert capsys.readouterr().out == ""  # no table: nothing ran


def test_control_dynamics_exit_1_when_the_response_fails(capsys, tmp_path, free_responses):
    ref, bad = free_responses
    assert (
        main(
            [
                "qtg",
                "control-dynamics",
                "--reference",
                str(ref),
                "--response",
                str(bad),
                "--json",
                str(tmp_path / "j" / "r.json"),
            ]
        )
        == 1
    )
    captured = capsys.readouterr()
    assert "overall (underdamped): FAIL" in captured.out and captured.err == ""
    assert (tmp_path / "j" / "r.json").exists()
    assert main(["qtg", "control-dynamics", "--reference", str(ref), "--response", str(ref)]) == 0


@pytest.mark.parametrize(
    "value, expected",
    [
        (
            "0",
            "--video-slowdown must be a finite number > 0 "
            "(video seconds per simulated second), got 0",
        ),
        (
            "-1",
            "--video-slowdown must be a finite number > 0 "
            "(video seconds per simulated second), got -1",
        ),
        (
            "nan",
            "--video-slowdown must be a finite number > 0 "
            "(video seconds per simulated second), got nan",
        ),
        (
            "1e9",
            "--video-slowdown 1e+09 makes 8.333e+05 min of video of the 0.05 s experiment "
            "step_10mA; at most 30 min, so at most 36000",
        ),
    ],
)
def test_part_a_video_slowdown(capsys, tmp_path, value, expected):
    argv = [
        "part-a",
        "--out",
        tmp_path / "a",
        "--experiments",
        "step_10mA",
        "--video",
        tmp_path / "a.mp4",
        f"--video-slowdown={value}",
    ]
    assert error_of(capsys, argv) == expected
    assert not (tmp_path / "a").exists()


def test_part_a_names_and_video_options(capsys, tmp_path):
    out = ["part-a", "--out", tmp_path]
    assert error_of(capsys, [*out, "--experiments", "step_9mA"]).startswith(
        "--experiments: unknown experiment 'step_9mA'; known: step_10mA, step_200mA,"
    )
    assert (
        error_of(capsys, [*out, "--experiments", "step_10mA,step_10mA"])
        == "--experiments: experiment 'step_10mA' is given twice"
    )
    assert error_of(capsys, [*out, "--video-slowdown", "5"]) == (
        "--video-slowdown is used only with --video; give --video too or leave --video-slowdown out"
    )
    assert (
        error_of(
            capsys,
            [
                *out,
                "--experiments",
                "step_10mA",
                "--video",
                tmp_path / "v.mp4",
                "--video-experiment",
                "sine_pid",
            ],
        )
        == "--video-experiment 'sine_pid' is not among the experiments run (step_10mA)"
    )
    assert (
        error_of(capsys, [*out, "--video", tmp_path / "v.avi"])
        == f"--video '{tmp_path / 'v.avi'}': the file name must end in .mp4"
    )


def test_unknown_dofs_and_bad_frequency_lists(capsys, tmp_path):
    q = ["qtg", "motion", "--out", tmp_path]
    assert (
        error_of(capsys, [*q, "--dofs", "heave,twist"])
        == "--dofs: unknown DOF 'twist'; known: surge, sway, heave, roll, pitch, yaw"
    )
    assert (
        error_of(capsys, [*q, "--frequencies", "1,abc"])
        == "--frequencies must be comma-separated numbers [Hz], got 'abc' in '1,abc'"
    )
    assert error_of(capsys, [*q, "--frequencies", "0.5,nan"]).endswith("got nan")
    assert (
        error_of(capsys, [*q, "--frequencies", ",".join(["1"] * 41)])
        == "--frequencies: at most 40 values, got 41"
    )
    assert error_of(capsys, ["motion", "--profile", "sine-twist", "--out", tmp_path]) == (
        "--profile 'sine-twist': unknown DOF 'twist'; "
        "use one of surge, sway, heave, roll, pitch, yaw"
    )


@pytest.mark.parametrize(
    "sweep, expected",
    [
        ("stop_timeconst=nan", "--sweep stop_timeconst: give positive values [s], got 'nan'"),
        (
            "stop_timeconst=5",
            "--sweep stop_timeconst=5: "
            "ColumnGeometry.stop_timeconst must be >= 0.001 s and <= 1 s, got 5",
        ),
        (
            "hard_stop_stiffness=1e300",
            "--sweep hard_stop_stiffness=1e+300: hard_stop_stiffness must be <= 8e+06 N m/rad "
            "(half the explicit stability limit 4 I/dt^2 of the 1 N m s^2 forward mass), "
            "got 1e+300",
        ),
        (
            "hard_stop_angle=0.3",
            "--sweep hard_stop_angle=0.3: hard_stop_angle must be <= 0.261799 rad "
            "(beyond the contact stop the model stop is never reached), got 0.3",
        ),
        (
            "stop_width=" + ",".join(["0.001"] * 21),
            "--sweep stop_width: at most 20 values (one column run each), got 21",
        ),
    ],
)
def test_feel_study_sweeps(capsys, tmp_path, sweep, expected):
    assert (
        error_of(capsys, ["feel-study", "end-stop", "--sweep", sweep, "--out", tmp_path / "f"])
        == expected
    )
    assert not (tmp_path / "f").exists()


@pytest.fixture
def state_log(tmp_path):
    import mujoco

    from ffstwin.sim.recording import StateLog

    xml = (
        '<mujoco><worldbody><camera name="cam" pos="0 -1 0.3" xyaxes="1 0 0 0 0.3 1"/>'
        '<body><joint type="slide" axis="0 0 1"/><geom size="0.05"/></body></worldbody></mujoco>'
    )
    model = mujoco.MjModel.from_xml_string(xml)
    log = StateLog(model, xml, {"experiment": "tiny"})
    data = mujoco.MjData(model)
    for _ in range(6):
        log.append(data)
        mujoco.mj_step(model, data)
    return log.save(tmp_path / "tiny.h5")


def test_replay_bad_logs(capsys, tmp_path, afile):
    import zipfile

    binary = tmp_path / "x.h5"
    binary.write_bytes(os.urandom(500))
    with zipfile.ZipFile(tmp_path / "z.h5", "w") as z:
        z.writestr("states.npy", b"junk")
    r = ["--rerun", str(tmp_path / "r.rrd")]
    assert (
        error_of(capsys, ["replay", binary, *r])
        == f"'{binary}' is not an ffstwin state log (.h5): not an HDF5 file"
    )
    assert (
        error_of(capsys, ["replay", afile, *r])
        == f"'{afile}' is not an ffstwin state log (.h5): not an HDF5 file"
    )
    assert error_of(capsys, ["replay", tmp_path / "z.h5", *r]) == (
        f"'{tmp_path / 'z.h5'}' is not an ffstwin state log (.h5): not an HDF5 file"
    )
    import h5py

    with h5py.File(tmp_path / "foreign.h5", "w") as f:  # HDF5, but not ours
        f["states"] = np.zeros((3, 4))
    assert error_of(capsys, ["replay", tmp_path / "foreign.h5", *r]).startswith(
        f"'{tmp_path / 'foreign.h5'}' is not an ffstwin state log: "
    )
    assert (
        error_of(capsys, ["replay", tmp_path, *r])
        == f"state log '{tmp_path}' is a directory, not a file"
    )
    assert (
        error_of(capsys, ["replay", tmp_path / "m.h5", *r])
        == f"state log '{tmp_path / 'm.h5'}' does not exist"
    )
    assert (
        error_of(capsys, ["replay", afile])
        == "replay: give --rerun FILE.rrd and/or --video FILE.mp4"
    )


def test_replay_video_options(capsys, tmp_path, state_log):
    v = ["replay", state_log, "--video", tmp_path / "v.mp4"]
    assert (
        error_of(capsys, [*v, "--camera", "top"])
        == "--camera 'top': the logged model's cameras are cam"
    )
    assert error_of(capsys, [*v, "--video-slowdown", "0"]).startswith(
        "--video-slowdown must be a finite number > 0"
    )
    assert error_of(capsys, [*v, "--video-slowdown", "1e6"]).startswith(
        "--video-slowdown 1e+06 makes 166.7 min"
    )
    assert (
        error_of(capsys, ["replay", state_log, "--rerun", tmp_path / "r.rrd", "--camera", "cam"])
        == "--camera is used only with --video; give --video too or leave --camera out"
    )


@LINUX_PROC
@pytest.mark.parametrize(
    "option, path", [("--rerun", "/proc/ffstwin/r.rrd"), ("--video", "/proc/ffstwin.mp4")]
)
@pytest.mark.parametrize("command", [["part-a"], ["motion", "--profile", "engage"], ["column"]])
def test_rerun_and_video_in_unwritable_places(capsys, tmp_path, command, option, path):
    msg = error_of(capsys, [*command, "--out", tmp_path, option, path])
    assert msg.startswith(f"{option} '{path}': cannot ")


@LINUX_PROC
def test_replay_outputs_in_unwritable_places(capsys, tmp_path, state_log):
    assert error_of(capsys, ["replay", state_log, "--rerun", "/proc/ffstwin.rrd"]).startswith(
        "--rerun '/proc/ffstwin.rrd': cannot write in '/proc'"
    )
    (tmp_path / "d.mp4").mkdir()
    assert (
        error_of(capsys, ["replay", state_log, "--video", tmp_path / "d.mp4"])
        == f"--video '{tmp_path / 'd.mp4'}' is a directory; give a file name"
    )


def test_usage_errors_are_one_line(capsys, tmp_path):
    assert (
        error_of(capsys, [])
        == "the following arguments are required: {part-a,motion,qtg,run,live,tune,column,"
        "feel-study,analyze,replay} (see ffstwin --help)"
    )
    assert error_of(capsys, ["analyze"]) == (
        "analyze: the following arguments are required: {column,motion,linkage} "
        "(see ffstwin analyze --help)"
    )
    assert error_of(capsys, ["column", "--out", tmp_path, "--scheme", "pid"]).startswith(
        "column: argument --scheme: invalid choice: 'pid'"
    )
    assert (
        error_of(capsys, ["part-a", "--out", tmp_path, "--bogus"])
        == "unrecognized arguments: --bogus (see ffstwin --help)"
    )


def test_os_errors_interrupts_and_failed_runs(capsys, tmp_path, monkeypatch):
    import ffstwin.cli.column as column_report
    from ffstwin.errors import SimulationError

    def full_disk(*args, **kwargs):
        raise OSError(28, "No space left on device", str(tmp_path / "x.csv"))

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    def diverged(*args, **kwargs):
        raise SimulationError(
            "pressure_a out of range at t=0.1 s\n(details)", time=0.1, recording="out/x.h5"
        )

    argv = ["column", "--out", tmp_path]
    monkeypatch.setattr(column_report, "run_column", full_disk)
    assert (
        error_of(capsys, argv)
        == f"file system error on '{tmp_path / 'x.csv'}': No space left on device"
    )
    monkeypatch.setattr(column_report, "run_column", diverged)
    assert error_of(capsys, argv) == (
        "pressure_a out of range at t=0.1 s (details) "
        "(the state log up to the failure is in out/x.h5)"
    )
    monkeypatch.setattr(column_report, "run_column", interrupted)
    assert main([str(a) for a in argv]) == 130
    assert capsys.readouterr().err == "ffstwin: interrupted\n"


def test_qtg_motion_exits_1_when_repeatability_fails(capsys, tmp_path, monkeypatch):
    import ffstwin.cli.qtg_motion as qtg_report

    def run(out, dofs=None, frequencies=None, actuators="hydraulic"):
        return {
            "frequency_response": {
                "summary": {
                    "heave": {
                        "qtg": {
                            "peak_gain_db": 0.5,
                            "peak_frequency_hz": 1.0,
                            "phase_90_frequency_hz": None,
                            "all_settled": True,
                            "max_distortion": 0.01,
                            "min_chamber_pressure_pa": 8e6,
                        }
                    }
                },  # fmt: skip
                "failures": [],
            },
            "targets": {"heave": {"passed": True}},
            "turn_around": {
                "dof": "surge",
                "frequency_hz": 0.5,
                "turnaround_peak_noise": 0.1,
                "unit": "m/s^2",
                "rms_noise": 0.01,
            },
            "repeatability": {
                "dof": "surge",
                "frequency_hz": 1.0,
                "repeats": 3,
                "max_deviation_g": 0.07,
                "passed": False,
            },
        }

    monkeypatch.setattr(qtg_report, "run_motion_qtg", run)
    assert (
        main(["qtg", "motion", "--out", str(tmp_path), "--dofs", "heave", "--frequencies", "1"])
        == 1
    )
    assert "(tolerance 0.05 g): FAIL" in capsys.readouterr().out


def test_real_short_runs(capsys, tmp_path, monkeypatch):
    """A real linkage identification at the shortest chirp, and a real motion run that fails:
    its SimulationError is one line naming the state log, which is written."""
    from ffstwin.sim.motion import run as motion_run

    real = motion_run.jack_capability
    # the motion control's pressure check off (a budget 1000x the pressure a jack has)
    monkeypatch.setattr(
        motion_run,
        "jack_capability",
        lambda *a, **k: real(*a, **k, overshoot_allowance=1e-3),
    )
    assert main(["analyze", "linkage", "--duration", "2", "--out", str(tmp_path / "l")]) == 0
    assert "coherent points" in capsys.readouterr().out
    assert (tmp_path / "l" / "chirp.csv").exists()
    msg = error_of(
        capsys,
        [
            "motion",
            "--profile",
            "sine-surge",  # 0.08 m at 2 Hz: 1.3 g, unchecked, cavitates a jack
            "--amplitude=0.08",
            "--frequency",
            "2",
            "--out",
            tmp_path / "m",
            "--no-plots",
        ],
    )
    assert "failed at t=" in msg and msg.endswith(
        f"(the state log up to the failure is in {tmp_path / 'm'}/sine-surge.h5)"
    )
    assert (tmp_path / "m" / "sine-surge.h5").exists() and "failure" in (
        tmp_path / "m" / "metrics.json"
    ).read_text()
    assert math.isfinite(
        float((tmp_path / "m" / "sine-surge.csv").read_text().splitlines()[-1].split(",")[0])
    )


def test_analyze_motion_arguments(capsys, tmp_path):
    assert error_of(capsys, ["analyze", "motion", "--out", tmp_path, "--evaluations", "5"]) == (
        "--evaluations is used only with --design; give --design too or leave --evaluations out"
    )
    msg = error_of(
        capsys, ["analyze", "motion", "--out", tmp_path, "--design", "--evaluations", "2.5"]
    )
    assert msg == "--evaluations must be a whole number, got 2.5"
    msg = error_of(
        capsys, ["analyze", "motion", "--out", tmp_path, "--design", "--evaluations", "0"]
    )
    assert msg.startswith("--evaluations must be")
