"""Property: whatever the arguments, ``ffstwin`` exits 0, 1 or 2, prints no traceback, and an
exit 2 comes with exactly one ``ffstwin: error:`` line.

Every subcommand is driven in-process (``ffstwin.cli.main``) with generated arguments: numbers
(nan, inf, negative, huge, not numbers), random names, unwritable and odd paths, files of
random bytes. The heavy run functions commands call after their checks are replaced by fakes that
bind their arguments to the real signature, assert what the checks promise (finite, in range,
an output directory that exists) and return a result of the real shape, so this file tests
the validation layer in seconds; tests/test_cli_errors.py runs the concrete faults for real.
"""

from __future__ import annotations

import contextlib
import inspect
import io
import itertools
import math
import zipfile
from pathlib import Path

import mujoco
import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from ffstwin import cli
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.sim.recording import StateLog
from ffstwin.sim.scenarios.linkage import MAX_DURATION, MIN_DURATION
from ffstwin.sim.scenarios.motion_profiles import PROFILE_NAMES, make_profile
from ffstwin.sim.scenarios.part_a import EXPERIMENTS
from ffstwin.sim.studies.feel_study import SWEEPABLE, parse_sweep

SETTINGS = settings(
    max_examples=80,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow],
)

CALLS: list[tuple[str, dict]] = []


def _fake(module: str, name: str, body):
    """A stand-in for ``module.name``: binds the call to the real signature, records it, runs
    ``body``."""
    import importlib

    real = getattr(importlib.import_module(module), name)
    signature = inspect.signature(real)

    def fake(*args, **kwargs):
        bound = signature.bind(*args, **kwargs)
        bound.apply_defaults()
        CALLS.append((name, dict(bound.arguments)))
        return body(**bound.arguments)

    return module, name, fake


def _is_out_dir(out) -> None:
    assert Path(out).is_dir(), out


def _part_a(out, names, rerun_path, video_path, video_experiment, video_slowdown, plots):
    _is_out_dir(out)
    assert names and set(names) <= set(EXPERIMENTS) and len(set(names)) == len(names)
    assert video_experiment in names and math.isfinite(video_slowdown) and video_slowdown > 0
    assert video_path is None or Path(video_path).suffix.lower() == ".mp4"
    return {
        "metrics": {
            n: {"figure": "", "spool_time_to_peak": 1e-3, "rise_time": 0.02} for n in names
        },
        "files": {} if rerun_path is None else {"rrd": str(rerun_path)},
    }


def _motion(
    profile_name,
    out,
    amplitude,
    frequency,
    duration,
    rerun_path,
    video_path,
    config,
    plots,
    washout,
    preset,
    effects,
):
    _is_out_dir(out)
    # the checks let through only what runs
    length = make_profile(profile_name, amplitude, frequency, duration=duration).duration
    assert length <= 110.0 if duration is None else length <= 3600.0 + 1.0, length
    return {
        "metrics": {
            "loop_gap_max_m": 0.0,
            "pressure_min_pa": 1e6,
            "pressure_max_pa": 2e7,
            "final_mode": "neutral",
        },
        "files": {"csv": str(Path(out) / "x.csv")},
    }


def _qtg(out, dofs, frequencies, actuators="hydraulic"):
    _is_out_dir(out)
    dofs = dofs or DOF_NAMES
    freqs = frequencies or [1.0]
    assert (
        all(0.05 <= f <= 50.0 for f in freqs) and len(freqs) <= 40 and set(dofs) <= set(DOF_NAMES)
    )
    per = {d: list(freqs) for d in dofs}
    return {
        "frequency_response": {
            "summary": {
                d: {
                    "qtg": {
                        "peak_gain_db": 0.0,
                        "peak_frequency_hz": per[d][0],
                        "phase_90_frequency_hz": None,
                        "all_settled": True,
                        "max_distortion": 0.0,
                        "min_chamber_pressure_pa": 8e6,
                    }
                }
                for d in dofs
            },
            "failures": [],
        },
        "targets": {d: {"passed": True} for d in dofs},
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
            "max_deviation_g": 0.01,
            "passed": len(freqs) % 2 == 1,
        },
    }


def _analyze_column(out, params, twin_modes):
    _is_out_dir(out)
    margin = {"gain_margin_db": 10.0, "phase_crossover_hz": 20.0}
    both = {"rigid_open": margin, "compliant_open": margin}
    return {
        "modes": {"rigid_closed": [(11.5, 0.1)]},
        "margins": {"linkage_frequency_hz": 12.0, **both, "with_gmax_equal_g": both},
        "twin_modes": {"velocity/rigid": [(57.7, 0.2)]},
        "files": {},
    }


def _analyze_motion(out, search=False, evaluations=200, log=print):
    _is_out_dir(out)
    assert isinstance(evaluations, int) and 1 <= evaluations <= 5000
    servo = {
        "position_gain": 6.0,
        "pressure_gain": 4e-9,
        "pressure_highpass": 3.14,
        "velocity_gain": 0.05,
        "acceleration_gain": 5e-4,
    }
    point = {
        "heave_velocity_m_s": 0.03,
        "min_damping_to_40hz": 0.2,
        "min_decay_above_40hz_per_s": 60.0,
        "modes": [{"frequency": 4.0, "damping": 0.2, "dof": "surge"}],
        "peak_db": {"surge": {"gain_db": 1.0, "frequency_hz": 4.0}},
    }
    return {"servo": servo, "operating_points": [point], "cost": -0.1, "files": {"modes": out}}


def _column(
    scheme, input_name, linkage, out, rerun_path, video_path, feel, plots, position_gain_scale
):
    _is_out_dir(out)
    return {"metrics": {}, "files": {}}


def _feel(sweep, out, scheme, plots, workers, cluster, platform):
    _is_out_dir(out)
    assert platform in ("none", "still", "moving", "both")
    name, values = parse_sweep(sweep)
    return {
        "sweep": name,
        "files": {},
        "summary": [
            {
                "setting": {name: v},
                "platform": platform,
                "stop": "contact",
                "peak_loadcell_n": 1.0,
                "stop_contact_force_peak_n": 2.0,
                "stop_contact_impulse_n_s": 0.1,
                "stop_contact_time_s": 0.05,
                "stop_penetration_m": 1e-4,
                "penetration_rad": 0.0,
                "rebound_rad": 0.0,
            }
            for v in values
        ],
    }


def _linkage(out, duration, config):
    _is_out_dir(out)
    assert MIN_DURATION <= duration <= MAX_DURATION
    return {
        "duration": duration,
        "stiffness": 1e6,
        "model_stiffness": 1e6,
        "stiffness_error_percent": 0.0,
        "damping": 2800.0,
        "model_damping": 2800.0,
        "damping_error_percent": 0.0,
        "resonance_hz": 12.0,
        "damping_ratio": 0.1,
        "points": 20,
        "files": {},
    }


def _rrd(path, runs, series_groups=None, full_rate=(), view_rate=25.0, spawn=False):
    assert spawn is False  # replay writes files only
    return Path(path)


def _mp4(log_path, path, camera, fps=30, slowdown=1.0, width=640, height=480, layers=None,
         workers=None, progress=None, log=None):  # fmt: skip
    from ffstwin.sim.recording import load_log
    from ffstwin.visualization.video_layers import LAYERS

    assert Path(log_path).is_file()  # the workers load the log from its file
    log = log if log is not None else load_log(log_path)
    assert layers is None or layers in LAYERS
    cameras = [log.model.cam(i).name for i in range(log.model.ncam)]
    assert all(c in cameras for c in ([camera] if isinstance(camera, str) else camera))
    assert (
        math.isfinite(slowdown)
        and slowdown > 0
        and slowdown * (log.time[-1] - log.time[0]) <= 1800.0 * (1 + 1e-9)
    )
    assert Path(path).suffix.lower() == ".mp4"
    return Path(path)


def _tune(out, profiles, start, iterations, population, workers, twin, cluster=None):
    from ffstwin.host.maneuvers import FLIGHT_PROFILES

    _is_out_dir(out)
    assert cluster is None  # the generated arguments name no cluster
    assert profiles and set(profiles) <= set(FLIGHT_PROFILES)
    assert 1 <= iterations <= 200 and 1 <= population <= 50 and 1 <= workers <= 64
    r = {
        "started_from": start or "jaxa",
        "evaluations": 1,
        "objective": {"simona": 2.0, "jaxa": 1.5, "tuned": 1.0},
        "files": {"json": str(Path(out) / "tuned.json")},
    }
    if twin:
        r["twin"] = {
            k: {p: {"score": 1.0, "leg_use": 0.5} for p in profiles} for k in r["objective"]
        }
    return r


def _omct(out, preset, washout, twin):
    from ffstwin.qtg.omct import FREQUENCIES, RESPONSES

    _is_out_dir(out)
    assert washout in ("classical", "adaptive")
    table = {n: {"gain": [1.0] * len(FREQUENCIES), "phase_deg": [0.0] * len(FREQUENCIES)}
             for n in RESPONSES}  # fmt: skip
    r = {"frequencies_rad_s": list(FREQUENCIES), "mca": table, "files": {}}
    if twin:
        r["twin"] = table
    return r


def _scenario(scenario, out, progress, spawn):
    _is_out_dir(out)
    summary = {
        "duration_s": 1.0,
        "wall_s": 0.1,
        "real_time_factor": 10.0,
        "motion": {
            "tracking_error_max": {"translation_m": 1e-3, "rotation_rad": 1e-4},
            "pressure_min_pa": 1e6,
            "pressure_max_pa": 2e7,
            "leg_use_of_usable_max": 0.5,
            "leg_tracking_error_max_m": 2e-3,
            "tracking_trip_s": None,
        },
        "column": {
            "loadcell_peak_n": 10.0,
            "column_angle_range_rad": [-0.1, 0.1],
            "model_following_error_max_rad": 1e-3,
            "tripped": False,
            "trip_cause": "none",
        },
        "perception": {},
        "faults": [],
    }
    assert spawn is False  # the generated arguments never ask for a viewer
    return {"summary": summary, "files": {}, "warnings": []}


FAKES = [
    _fake("ffstwin.cli.part_a", "reproduce_part_a", _part_a),
    _fake("ffstwin.cli.motion", "run_motion", _motion),
    _fake("ffstwin.cli.qtg_motion", "run_motion_qtg", _qtg),
    _fake("ffstwin.cli.analyze_column", "analyze_column", _analyze_column),
    _fake("ffstwin.cli.analyze_motion", "analyze_motion", _analyze_motion),
    _fake("ffstwin.cli.column", "run_column", _column),
    _fake("ffstwin.cli.feel_study", "run_end_stop_study", _feel),
    _fake("ffstwin.sim.scenarios.linkage", "identify_linkage_from_chirp", _linkage),
    _fake("ffstwin.visualization.rerun_stream", "write_rrd", _rrd),
    _fake("ffstwin.visualization.video", "render_mp4", _mp4),
    _fake("ffstwin.cli.tune", "run_tune", _tune),
    _fake("ffstwin.cli.qtg_omct", "run_omct", _omct),
    _fake("ffstwin.cli.run", "run_scenario", _scenario),
]


@pytest.fixture(scope="module")
def ws(tmp_path_factory):
    """A workspace: a file, a directory, two free-response CSVs, a tiny state log; the fakes
    installed."""
    root = tmp_path_factory.mktemp("cli-properties")
    (root / "file").write_text("a regular file\n")
    (root / "dir").mkdir()
    t = np.arange(0.0, 4.0, 1e-3)
    for name, wn in (("ref.csv", 12.0), ("resp.csv", 15.0)):
        x = np.where(t < 0.1, 1.0, np.exp(-1.0 * (t - 0.1)) * np.cos(wn * (t - 0.1)))
        rows = (f"{a!r},{b!r}" for a, b in zip(t.tolist(), x.tolist(), strict=True))
        (root / name).write_text("t,position\n" + "\n".join(rows) + "\n")
    xml = (
        '<mujoco><worldbody><camera name="cam" pos="0 -1 0.3" xyaxes="1 0 0 0 0.3 1"/>'
        '<body><joint type="slide" axis="0 0 1"/><geom size="0.05"/></body></worldbody></mujoco>'
    )
    model = mujoco.MjModel.from_xml_string(xml)
    data = mujoco.MjData(model)
    log = StateLog(model, xml, {"experiment": "tiny"})
    for _ in range(11):
        log.append(data)
        mujoco.mj_step(model, data)
    log.save(root / "tiny.h5")
    with zipfile.ZipFile(root / "junk.h5", "w") as z:
        z.writestr("states.npy", b"not an array")
    with pytest.MonkeyPatch.context() as mp:
        for module, name, fake in FAKES:
            mp.setattr(f"{module}.{name}", fake)
        yield root


_counter = itertools.count()

NUMBER_TEXT = st.one_of(
    st.floats(min_value=0.01, max_value=130.0).map(
        repr
    ),  # often inside the ranges, to reach the runs
    st.floats(allow_nan=True, allow_infinity=True).map(repr),
    st.floats(min_value=-200.0, max_value=200.0).map(lambda x: f"{x:.6g}"),
    st.integers(-(10**6), 10**6).map(str),
    st.sampled_from(
        [
            "nan",
            "-nan",
            "NaN",
            "inf",
            "-inf",
            "Infinity",
            "1e309",
            "-1e309",
            "0",
            "-0",
            "1e-300",
            "1e300",
            "abc",
            "",
            " ",
            "1,2",
            "0x10",
            "1_000",
            "5e-324",
        ]
    ),
)
WORD = st.text(
    alphabet=st.characters(whitelist_categories=("L", "N"), whitelist_characters=" _-.,=é"),
    max_size=12,
)
PART = WORD.filter(lambda s: s not in ("", ".", "..") and "/" not in s)


SWEEP_RANGES = {
    "stop_timeconst": (1e-3, 1.0),
    "stop_dampratio": (1e-3, 10.0),
    "stop_width": (1e-6, 1.0),
    "hard_stop_stiffness": (1e-3, 8e6),
    "hard_stop_damping": (1e-3, 2000.0),
    "hard_stop_angle": (0.192, 0.2617),
}  # inside the documented limits


def _out_dir(ws):
    """Output directories: fresh ones under the workspace, and the odd places."""
    return st.one_of(
        st.lists(PART, min_size=1, max_size=3).map(lambda parts: str(ws.joinpath("out", *parts))),
        st.sampled_from(
            [
                str(ws / "file"),
                str(ws / "file" / "sub"),
                "/proc/ffstwin-x",
                "/proc/ffstwin-x/y",
                str(ws / "dir"),
                "",
                "a\0b",
                str(ws / ("x" * 300)),
                str(ws / "out" / "plain"),
            ]
        ),
    )


def _out_file(ws, suffixes=(".rrd", ".mp4", ".MP4", ".json", ".txt", "")):
    return st.one_of(
        st.tuples(st.lists(PART, min_size=1, max_size=2), st.sampled_from(suffixes)).map(
            lambda ps: str(ws.joinpath("files", *ps[0][:-1], ps[0][-1] + ps[1]))
        ),
        st.sampled_from(
            [
                str(ws / "file"),
                str(ws / "dir"),
                str(ws / "file" / "x.mp4"),
                "/proc/ffstwin-x.mp4",
                "/proc/x/y.rrd",
                "",
                str(ws / ("y" * 300 + ".mp4")),
            ]
        ),
    )


def _opt(draw, name, values, p_absent=0.3):
    """``[]``, ``[name, v]`` or ``[name=v]`` (the last lets values start with '-')."""
    if draw(st.floats(0, 1)) < p_absent:
        return []
    v = draw(values)
    return [f"{name}={v}"] if draw(st.booleans()) else [name, v]


def _names(known):
    return st.lists(st.one_of(st.sampled_from(known), WORD), min_size=0, max_size=4).map(",".join)


def _random_file(draw, ws):
    """A file of random bytes (sometimes valid-looking text, sometimes a zip of junk)."""
    path = ws / "rand" / f"{next(_counter)}.bin"
    path.parent.mkdir(exist_ok=True)
    kind = draw(st.sampled_from(["bytes", "text", "csvish", "zip"]))
    if kind == "bytes":
        path.write_bytes(draw(st.binary(max_size=600)))
    elif kind == "text":
        path.write_text(draw(st.text(max_size=300)), encoding="utf-8", errors="surrogatepass")
    elif kind == "csvish":
        rows = draw(st.lists(st.tuples(NUMBER_TEXT, NUMBER_TEXT), max_size=40))
        path.write_text("t,position\n" + "\n".join(f"{a},{b}" for a, b in rows))
    else:
        with zipfile.ZipFile(path, "w") as z:
            z.writestr(
                draw(st.sampled_from(["states.npy", "meta.npy", "x"])),
                draw(st.binary(max_size=200)),
            )
    return str(path)


def _input_file(draw, ws, valid):
    choice = draw(st.sampled_from(["valid", "random", "odd"]))
    if choice == "valid":
        return draw(st.sampled_from(valid))
    if choice == "random":
        return _random_file(draw, ws)
    return draw(
        st.sampled_from(
            [
                str(ws / "dir"),
                str(ws / "missing.csv"),
                "/dev/null",
                "",
                str(ws / "file"),
                "/proc/ffstwin-missing",
                "a\0b",
            ]
        )
    )


def _check_flags(draw, argv: list[str], *flags: str) -> int:
    """:func:`_check` of ``argv`` with each of ``flags`` added or not."""
    return _check(argv + [f for f in flags if draw(st.booleans())])


def _check(argv: list[str]) -> int:
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        rc = cli.main(argv)
    text = err.getvalue()
    assert rc in (0, 1, 2), (argv, rc, text)
    assert "Traceback" not in text, (argv, text)
    error_lines = [line for line in text.splitlines() if "ffstwin: error:" in line]
    if rc == 2:
        assert len(error_lines) == 1 and error_lines[0].startswith("ffstwin: error: "), (argv, text)
        assert text.strip() == error_lines[0], (argv, text)  # nothing else on stderr: one line
    else:
        assert not error_lines, (argv, text)
    return rc


@SETTINGS
@given(data=st.data())
def test_part_a(ws, data):
    d = data.draw
    argv = [
        "part-a",
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--experiments", _names(tuple(EXPERIMENTS))),
        *_opt(d, "--rerun", _out_file(ws), 0.6),
        *_opt(d, "--video", _out_file(ws), 0.5),
        *_opt(d, "--video-experiment", st.one_of(st.sampled_from(tuple(EXPERIMENTS)), WORD), 0.6),
        *_opt(d, "--video-slowdown", NUMBER_TEXT, 0.5),
    ]
    if d(st.booleans()):
        argv.append("--no-plots")
    _check(argv)


@SETTINGS
@given(data=st.data())
def test_motion(ws, data):
    d = data.draw
    profile = st.one_of(st.sampled_from(PROFILE_NAMES), WORD, WORD.map(lambda w: f"sine-{w}"))
    argv = [
        "motion",
        *_opt(d, "--profile", profile, 0.05),
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--amplitude", NUMBER_TEXT, 0.4),
        *_opt(d, "--frequency", NUMBER_TEXT, 0.4),
        *_opt(d, "--duration", NUMBER_TEXT, 0.3),
        *_opt(d, "--rerun", _out_file(ws), 0.7),
        *_opt(d, "--video", _out_file(ws), 0.7),
    ]
    _check(argv)


@SETTINGS
@given(data=st.data())
def test_qtg_motion(ws, data):
    d = data.draw
    numbers = st.lists(NUMBER_TEXT, min_size=0, max_size=30).map(",".join)
    argv = [
        "qtg",
        "motion",
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--dofs", _names(DOF_NAMES)),
        *_opt(d, "--frequencies", numbers),
    ]
    _check(argv)


@SETTINGS
@given(data=st.data())
def test_qtg_control_dynamics(ws, data):
    d = data.draw
    valid = [str(ws / "ref.csv"), str(ws / "resp.csv")]
    argv = [
        "qtg",
        "control-dynamics",
        "--reference",
        _input_file(d, ws, valid),
        "--response",
        _input_file(d, ws, valid),
        *_opt(d, "--json", _out_file(ws), 0.4),
    ]
    _check(argv)


@SETTINGS
@given(data=st.data())
def test_column(ws, data):
    d = data.draw

    def choice(values):
        return st.one_of(st.sampled_from(values), WORD)

    argv = [
        "column",
        *_opt(d, "--scheme", choice(("position", "velocity", "digital", "lqr"))),
        *_opt(d, "--input", choice(("trim-step", "pilot-step", "release"))),
        *_opt(d, "--linkage", choice(("compliant", "rigid"))),
        *_opt(d, "--feel", choice(("eq24", "forward-aft"))),
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--rerun", _out_file(ws), 0.6),
        *_opt(d, "--video", _out_file(ws), 0.6),
    ]
    if d(st.booleans()):
        argv.append("--no-plots")
    _check(argv)


@SETTINGS
@given(data=st.data())
def test_feel_study_end_stop(ws, data):
    d = data.draw
    name = st.one_of(st.sampled_from(sorted(SWEEPABLE)), WORD)
    values = st.lists(st.one_of(NUMBER_TEXT, st.floats(1e-4, 1e8).map(repr)), max_size=22).map(
        ",".join
    )
    inside = st.sampled_from(sorted(SWEEP_RANGES)).flatmap(
        lambda n: st.lists(st.floats(*SWEEP_RANGES[n]).map(repr), min_size=1, max_size=4).map(
            lambda vs: f"{n}={','.join(vs)}"
        )
    )
    sweep = st.one_of(st.tuples(name, values).map("=".join), WORD, inside)
    argv = [
        "feel-study",
        "end-stop",
        *_opt(d, "--sweep", sweep, 0.05),
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--scheme", st.one_of(st.sampled_from(("position", "velocity", "lqr")), WORD)),
        *_opt(d, "--workers", st.one_of(NUMBER_TEXT, st.integers(0, 80).map(str))),
    ]
    _check_flags(d, argv, "--no-plots")


@SETTINGS
@given(data=st.data())
def test_tune(ws, data):
    from ffstwin.host.maneuvers import FLIGHT_PROFILES

    d = data.draw
    count = st.one_of(NUMBER_TEXT, st.integers(0, 80).map(str))
    argv = [
        "tune",
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--profiles", _names(list(FLIGHT_PROFILES))),
        *_opt(d, "--start", st.one_of(st.sampled_from(("simona", "jaxa")), WORD)),
        *_opt(d, "--iterations", count),
        *_opt(d, "--population", count),
        *_opt(d, "--workers", count),
    ]
    _check_flags(d, argv, "--no-twin")


def _preset_file(draw, ws):
    """Presets: the hand ones, words, random files named .json, odd paths, a valid tuned.json."""
    good = ws / "tuned.json"
    if not good.exists():
        good.write_text('{"parameters": {"tilt_frequency": 3.0}}')
    kind = draw(st.sampled_from(["name", "word", "random", "good", "odd"]))
    if kind == "name":
        return draw(st.sampled_from(("simona", "jaxa")))
    if kind == "word":
        return draw(WORD)
    if kind == "good":
        return str(good)
    if kind == "random":
        path = Path(_random_file(draw, ws)).with_suffix(".json")
        Path(_random_file(draw, ws)).rename(path)
        return str(path)
    return draw(st.sampled_from([str(ws / "dir") + ".json", str(ws / "missing.json"), "a\0b.json"]))


@SETTINGS
@given(data=st.data())
def test_qtg_omct(ws, data):
    d = data.draw
    preset = _preset_file(d, ws)
    argv = [
        "qtg",
        "omct",
        *_opt(d, "--out", _out_dir(ws), 0.05),
        *_opt(d, "--preset", st.just(preset)),
        *_opt(d, "--washout", st.one_of(st.sampled_from(("classical", "adaptive")), WORD)),
    ]
    _check_flags(d, argv, "--no-twin")


def _scenario_file(draw, ws):
    """Scenario TOMLs: valid ones, ones with wrong keys/types/values, random files, odd paths."""
    kind = draw(st.sampled_from(["valid", "bad", "random", "odd", "none"]))
    if kind == "none":
        return None
    if kind in ("valid", "bad"):
        path = ws / "scen" / f"{next(_counter)}.toml"
        path.parent.mkdir(exist_ok=True)
        key = draw(st.sampled_from(["duration", "flight.profile", "column.scheme",
                                    "pilot.force", "faults", "outputs.video"]))  # fmt: skip
        good = {"duration": "3.0", "flight.profile": '"takeoff"', "column.scheme": '"lqr"',
                "pilot.force": "[[0, 1], [1, 2]]", "faults": None,
                "outputs.video": "false"}  # fmt: skip
        value = good[key] if kind == "valid" else draw(NUMBER_TEXT.map(repr) | WORD.map(repr))
        if key == "faults":
            time = "1.0" if kind == "valid" else draw(NUMBER_TEXT.map(repr))
            text = f'[[faults]]\nkind = "host-freeze"\ntime = {time}\n'
        elif "." in key:
            table, name = key.split(".")
            text = f"[{table}]\n{name} = {value}\n"
        else:
            text = f"{key} = {value}\n"
        path.write_text(text)
        return str(path)
    if kind == "random":
        return _random_file(draw, ws)
    return draw(st.sampled_from([str(ws / "dir"), str(ws / "missing.toml"), "/dev/null", ""]))


@SETTINGS
@given(data=st.data())
def test_run(ws, data):
    d = data.draw
    scenario = _scenario_file(d, ws)
    argv = ["run", *([] if scenario is None else [scenario]),
            *_opt(d, "--out", _out_dir(ws), 0.1)]  # fmt: skip
    _check_flags(d, argv, "--no-video", "--no-rerun")


@SETTINGS
@given(data=st.data())
def test_analyze(ws, data):
    d = data.draw
    kind = d(st.sampled_from(["column", "motion", "linkage"]))
    if kind == "column":
        argv = ["analyze", "column", *_opt(d, "--out", _out_dir(ws), 0.05)]
    elif kind == "motion":
        argv = [
            "analyze",
            "motion",
            *_opt(d, "--out", _out_dir(ws), 0.05),
            *(["--design"] if d(st.booleans()) else []),
            *_opt(d, "--evaluations", NUMBER_TEXT, 0.5),
        ]
    else:
        argv = [
            "analyze",
            "linkage",
            *_opt(d, "--out", _out_dir(ws), 0.05),
            *_opt(d, "--duration", NUMBER_TEXT),
        ]
    _check(argv)


@SETTINGS
@given(data=st.data())
def test_replay(ws, data):
    d = data.draw
    log = _input_file(d, ws, [str(ws / "tiny.h5"), str(ws / "junk.h5")])
    argv = [
        "replay",
        log,
        *_opt(d, "--rerun", _out_file(ws), 0.4),
        *_opt(d, "--video", _out_file(ws), 0.4),
        *_opt(d, "--camera", st.one_of(st.just("cam"), WORD), 0.6),
        *_opt(d, "--video-slowdown", NUMBER_TEXT, 0.5),
    ]
    _check(argv)


@SETTINGS
@given(
    argv=st.lists(
        st.one_of(
            st.sampled_from(
                [
                    "part-a",
                    "motion",
                    "qtg",
                    "motion",
                    "control-dynamics",
                    "column",
                    "feel-study",
                    "end-stop",
                    "analyze",
                    "linkage",
                    "replay",
                    "--out",
                    "--help-me",
                    "-x",
                    "--duration",
                    "--",
                    "-",
                ]
            ),
            WORD,
            NUMBER_TEXT,
        ),
        max_size=6,
    )
)
def test_any_tokens(ws, argv):
    if "--help" in argv or "-h" in argv:
        return
    _check(argv)


@pytest.mark.parametrize(
    "argv, reached",
    [
        (
            [
                "part-a",
                "--out",
                "{ws}/ok/a",
                "--experiments",
                "step_10mA",
                "--video",
                "{ws}/ok/a.mp4",
                "--video-slowdown",
                "100",
            ],
            "reproduce_part_a",
        ),
        (
            [
                "motion",
                "--profile",
                "sine-pitch",
                "--amplitude=-0.1",
                "--frequency",
                "0.05",
                "--out",
                "{ws}/ok/m",
            ],
            "run_motion",
        ),
        (
            [
                "qtg",
                "motion",
                "--out",
                "{ws}/ok/q",
                "--dofs",
                "heave,roll",
                "--frequencies",
                "0.05,1,50",
            ],
            "run_motion_qtg",
        ),
        (["analyze", "column", "--out", "{ws}/ok/c"], "analyze_column"),
        (["analyze", "motion", "--out", "{ws}/ok/am"], "analyze_motion"),
        (
            ["column", "--scheme", "lqr", "--out", "{ws}/ok/co", "--rerun", "{ws}/ok/co.rrd"],
            "run_column",
        ),
        (
            [
                "feel-study",
                "end-stop",
                "--sweep",
                "hard_stop_stiffness=8e6,2e4",
                "--out",
                "{ws}/ok/f",
                "--no-plots",
            ],
            "run_end_stop_study",
        ),
        (
            [
                "feel-study",
                "end-stop",
                "--sweep",
                "stop_timeconst=0.01",
                "--platform",
                "both",
                "--out",
                "{ws}/ok/fb",
            ],
            "run_end_stop_study",
        ),
        (
            ["analyze", "linkage", "--duration", "120", "--out", "{ws}/ok/l"],
            "identify_linkage_from_chirp",
        ),
        (
            [
                "replay",
                "{ws}/tiny.h5",
                "--video",
                "{ws}/ok/r.MP4",
                "--camera",
                "cam",
                "--video-slowdown",
                "9e4",
            ],
            "render_mp4",
        ),
    ],
)
def test_valid_arguments_reach_the_run(ws, argv, reached):
    """The checks let valid arguments (here at the edges of their ranges) through to the run."""
    before = len(CALLS)
    assert _check([a.replace("{ws}", str(ws)) for a in argv]) == 0
    assert [name for name, _ in CALLS[before:]] == [reached]


def test_the_workspace_csvs_are_free_responses(ws):
    """The valid inputs of test_qtg_control_dynamics are: the same response passes, the other
    fails."""
    cd = ["qtg", "control-dynamics", "--reference", str(ws / "ref.csv"), "--response"]
    assert _check([*cd, str(ws / "ref.csv")]) == 0
    assert _check([*cd, str(ws / "resp.csv"), "--json", str(ws / "ok" / "cd.json")]) == 1
    assert (ws / "ok" / "cd.json").exists()
