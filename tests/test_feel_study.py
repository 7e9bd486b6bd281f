"""End-stop feel study: softer contact stops let the column in further; bad sweeps are clear
errors."""

import math

import pytest

from ffstwin.cli import main
from ffstwin.errors import FfstwinError
from ffstwin.sim.studies.feel_study import end_stop_study, parse_sweep


def test_parse_sweep_errors():
    assert parse_sweep("stop_timeconst=0.002,0.01") == ("stop_timeconst", [0.002, 0.01])
    for bad, msg in (
        ("stop_timeconst", "NAME=v1"),
        ("color=1", "not sweepable"),
        ("stop_timeconst=a,b", "numbers"),
        ("hard_stop_stiffness=-5", "positive"),
        # each value as the run would build it, before any run
        (
            "stop_timeconst=0.01,5",
            r"stop_timeconst=5: ColumnGeometry.stop_timeconst must be >= 0.001 s",
        ),
        ("stop_width=2", r"ColumnGeometry.stop_solimp\[2\] must be > 0 m and <= 1 m, got 2"),
        ("hard_stop_stiffness=1e300", r"must be <= 8e\+06 N m/rad \(half the explicit stability"),
        ("hard_stop_damping=2001", r"must be <= 2000 N m s/rad"),
        ("hard_stop_angle=0.3", r"<= 0.261799 rad \(beyond the contact stop"),
        ("stop_dampratio=" + ",".join(["1"] * 21), "at most 20 values"),
    ):
        with pytest.raises(FfstwinError, match=msg):
            parse_sweep(bad)


@pytest.mark.slow
def test_contact_and_model_stops(tmp_path, capsys):
    contact = end_stop_study("stop_timeconst", [0.002, 0.03])
    assert contact[0]["penetration_rad"] < contact[1]["penetration_rad"]  # softer stop, deeper
    # peak - stop = the contact's penetration, measured 0.013 / 0.34 deg: 1 deg is ~3x the softer
    assert all(abs(r["peak_angle_rad"] - math.radians(15.0)) < math.radians(1.0) for r in contact)
    model = end_stop_study("hard_stop_stiffness", [2e4, 8e4])
    assert (
        model[1]["peak_angle_rad"] < model[0]["peak_angle_rad"]
    )  # stiffer model stop, less travel
    assert all(r["stop"] == "model" for r in model)
    assert (
        main(
            ["feel-study", "end-stop", "--sweep", "stop_dampratio=0.5,1.0", "--out", str(tmp_path)]
        )
        == 0
    )
    assert "penetration" in capsys.readouterr().out
    assert (tmp_path / "end_stop_loops.png").exists() and (
        tmp_path / "end_stop_study.json"
    ).exists()


def test_the_stop_contact_force_is_measured_from_mujocos_contact():
    # issue 9: the load cell does not see the stop (same peak within 0.1 %), the contact force
    # does: a stop with 5x and 15x the time constant is 25x and 225x softer, its peak force
    # several times lower (measured 6708 / 1286 / 428 N), its impulse alike within 3 % (it
    # holds the same push for the same time) and its penetration deeper
    rows = end_stop_study("stop_timeconst", [0.002, 0.01, 0.03])
    lc = [r["peak_loadcell_n"] for r in rows]
    assert max(lc) - min(lc) < 1e-3 * max(lc)
    peak = [r["stop_contact_force_peak_n"] for r in rows]
    assert peak[0] > 4 * peak[1] and peak[1] > 2.5 * peak[2]
    impulse = [r["stop_contact_impulse_n_s"] for r in rows]
    assert max(impulse) - min(impulse) < 0.03 * max(impulse)
    depth = [r["stop_penetration_m"] for r in rows]
    assert depth[0] < depth[1] < depth[2]
    # the model stop is not a contact: no contact force
    model = end_stop_study("hard_stop_stiffness", [2e4])
    assert model[0]["stop_contact_force_peak_n"] == 0.0


def test_the_loop_parameters_sweep_with_the_contact_stop():
    assert parse_sweep("linkage_stiffness=5e5,2e6") == ("linkage_stiffness", [5e5, 2e6])
    assert parse_sweep("position_gain_scale=0.5,2")[0] == "position_gain_scale"
    with pytest.raises(FfstwinError, match="position_gain_scale"):
        parse_sweep("position_gain_scale=5000")
    rows = end_stop_study("position_gain_scale", [0.5, 2.0])
    assert all(r["stop"] == "contact" and r["stop_contact_force_peak_n"] > 0 for r in rows)


def test_a_sweep_gives_the_same_numbers_on_one_process_many_and_a_dask_cluster():
    """Three contact-stop settings: in this process, on two spawned processes, and on a local
    Dask distributed cluster (the path a remote scheduler takes): identical results, loops
    included."""
    import json

    from distributed import LocalCluster

    from ffstwin.sim.studies.feel_study import end_stop_study

    values = [0.002, 0.01, 0.03]
    here = end_stop_study("stop_timeconst", values)
    local = end_stop_study("stop_timeconst", values, workers=2)
    twin_here = end_stop_study("stop_timeconst", values[:2], platform="both")
    twin_local = end_stop_study("stop_timeconst", values[:2], platform="both", workers=2)
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:  # fmt: skip
        dask = end_stop_study("stop_timeconst", values, cluster=cluster.scheduler_address)
        twin_dask = end_stop_study("stop_timeconst", values[:2], platform="both",
                                   cluster=cluster.scheduler_address)  # fmt: skip
    assert json.dumps(here) == json.dumps(local) == json.dumps(dask)
    assert [r["setting"]["stop_timeconst"] for r in dask] == values
    # the composed twin's settings (the cab still and moving) alike
    assert json.dumps(twin_here) == json.dumps(twin_local) == json.dumps(twin_dask)
    assert [r["platform"] for r in twin_dask] == ["still", "moving"] * 2


def test_the_stop_in_the_twins_cab_feels_as_the_column_alone_and_rides_the_platform():
    """The contact stop (0.01 s) in the composed twin's cab, every physics step's contact
    counted: with the base still the stop takes the same push as the column alone - impulse
    within 1 % (the pilot's force over the same time), contact time within 5 ms, penetration
    within 0.01 deg (the twin samples the pilot's push per 2 ms tick, the column alone per
    0.5 ms step); with the base riding heave and pitch the cab's motion reaches the column
    (its loop differs from the still cab's) and the compensated column still meets the stop
    as firmly (impulse within 1 %)."""
    alone = end_stop_study("stop_timeconst", [0.01])[0]
    still, moving = end_stop_study("stop_timeconst", [0.01], platform="both")
    assert still["platform"] == "still" and moving["platform"] == "moving"
    # both 1 %: the twin samples the pilot's push per 2 ms tick, the column alone per 0.5 ms
    for key, rel in (("stop_contact_impulse_n_s", 0.01), ("peak_loadcell_n", 0.01)):
        assert still[key] == pytest.approx(alone[key], rel=rel), key
    assert abs(still["stop_contact_time_s"] - alone["stop_contact_time_s"]) < 5e-3
    assert abs(still["penetration_rad"] - alone["penetration_rad"]) < math.radians(0.01)
    assert moving["loop"]["loadcell_force"] != still["loop"]["loadcell_force"]
    pairs = zip(moving["loop"]["loadcell_force"], still["loop"]["loadcell_force"], strict=True)
    ride = max(abs(a - b) for a, b in pairs)
    assert ride > 1.0  # N: the cab's pitch acceleration through the column's inertia
    assert moving["stop_contact_impulse_n_s"] == pytest.approx(still["stop_contact_impulse_n_s"],
                                                               rel=0.01)  # fmt: skip
    assert not still["tripped"] and not moving["tripped"]
    # the contact series of the twin (every physics step of each 2 ms tick) is the run's
    # contact: its sum is the impulse measured over the whole run (1e-9: the same floats)
    for r in (still, moving):
        c = r["contact"]
        assert sum(c["contact_force_n"]) * c["dt_s"] == pytest.approx(
            r["stop_contact_impulse_n_s"], rel=1e-9
        )
        assert max(c["contact_force_n"]) == r["stop_contact_force_peak_n"]


def test_an_unreachable_cluster_is_one_line(tmp_path, capsys):
    from ffstwin.cli import main

    argv = ["feel-study", "end-stop", "--sweep", "stop_timeconst=0.01", "--out", str(tmp_path),
            "--cluster", "tcp://127.0.0.1:9"]  # fmt: skip
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "no Dask scheduler there" in err[-1]
    argv[-1] = "abc"  # not an address
    assert main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--cluster 'abc': not a scheduler address" in err[-1]


def test_a_setting_that_leaves_the_domain_is_named(tmp_path, capsys):
    """The follower's gain x50 in the moving cab overloads a chamber: one error line naming
    the setting and the platform, exit 2 (a run that left the model's domain)."""
    from ffstwin.cli import main

    argv = ["feel-study", "end-stop", "--sweep", "position_gain_scale=50", "--platform",
            "moving", "--out", str(tmp_path), "--no-plots"]  # fmt: skip
    assert main(argv) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert "setting position_gain_scale=50, platform moving: actuator 'column/cylinder'" in line


def test_without_a_sweep_the_study_runs_the_stop_time_constants_the_readme_quotes():
    """The default sweep is the contact stop's solref time constant stiff to soft (0.002, 0.01,
    0.03 s around the column's 0.005 s), and --help says so in the words the parser uses."""
    import contextlib
    import io

    from ffstwin.mjcf.column import ColumnGeometry
    from ffstwin.sim.studies.feel_study import DEFAULT_SWEEP

    assert parse_sweep(DEFAULT_SWEEP) == ("stop_timeconst", [0.002, 0.01, 0.03])
    assert 0.002 < ColumnGeometry().stop_timeconst < 0.01  # stiffer and softer than the default
    text = io.StringIO()
    with contextlib.redirect_stdout(text):
        assert main(["feel-study", "end-stop", "--help"]) == 0
    help_text = " ".join(text.getvalue().split())  # argparse wraps lines at the terminal width
    assert f"(default {DEFAULT_SWEEP}:" in help_text
    for name, unit in (("stop_timeconst", "[s]"), ("linkage_stiffness", "[N/m]")):
        assert f"{name} {unit}" in help_text
    assert "end_stop_contact.png" in help_text and "end_stop_loops.png" in help_text


def test_the_default_study_carries_and_plots_the_stop_contact_series(tmp_path, capsys):
    """No --sweep: the three default settings run, and each result carries the stop's contact
    per physics step. The series is checked against the run's own scalar measures (computed
    from the whole run, not from the kept window): its peak, deepest penetration, impulse
    (sum x dt) and time in contact are theirs exactly (1e-9 relative: the same floats, summed
    over the window instead of the run), so the window lost no contact step; the contact
    starts within one 2 ms loop sample of the loop's first angle at the stop. The README's
    peak forces 6708 / 1286 / 428 N hold to 0.5 N (their rounding)."""
    import json

    assert main(["feel-study", "end-stop", "--out", str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "no --sweep: the default stop_timeconst=0.002,0.01,0.03" in out
    assert (tmp_path / "end_stop_loops.png").stat().st_size > 10_000
    assert (tmp_path / "end_stop_contact.png").stat().st_size > 10_000
    study = json.loads((tmp_path / "end_stop_study.json").read_text())
    rows = study["results"]
    assert [r["setting"]["stop_timeconst"] for r in rows] == [0.002, 0.01, 0.03]
    for r, readme in zip(rows, (6708, 1286, 428), strict=True):
        c = r["contact"]
        assert c["dt_s"] == 0.0005
        force, depth = c["contact_force_n"], c["penetration_m"]
        assert len(force) == len(depth) > 0
        assert abs(r["stop_contact_force_peak_n"] - readme) <= 0.5
        assert max(force) == r["stop_contact_force_peak_n"]
        assert max(depth) == r["stop_penetration_m"]
        assert sum(force) * c["dt_s"] == pytest.approx(r["stop_contact_impulse_n_s"], rel=1e-9)
        touching = sum(f > 0.0 for f in force)
        assert touching * c["dt_s"] == pytest.approx(r["stop_contact_time_s"], rel=1e-9)
        assert force[0] == 0.0 and force[-1] == 0.0  # the margin either side of the contact
        first = c["t0_s"] + c["dt_s"] * next(k for k, f in enumerate(force) if f > 0.0)
        loop = r["loop"]
        at_stop = next(t for t, a in zip(loop["t"], loop["angle"], strict=True)
                       if a >= r["stop_angle_rad"])  # fmt: skip
        assert abs(first - at_stop) <= 0.002
        assert loop["t"][1] - loop["t"][0] == pytest.approx(0.002)  # the loop at 500 Hz
        assert len(loop["t"]) == len(loop["angle"]) == len(loop["pilot_force"])


def test_a_model_stop_sweep_has_no_contact_to_plot(tmp_path, capsys):
    """The feel model's hard stop (12 deg) holds the column off the contact stop: its contact
    series is empty and the study writes the loops only."""
    import json

    from ffstwin.visualization.feel_plots import plot_end_stop_contact

    argv = ["feel-study", "end-stop", "--sweep", "hard_stop_stiffness=2e4", "--out", str(tmp_path)]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "end_stop_loops.png" in out and "end_stop_contact.png" not in out
    assert not (tmp_path / "end_stop_contact.png").exists()
    (row,) = json.loads((tmp_path / "end_stop_study.json").read_text())["results"]
    assert row["contact"] == {"t0_s": None, "dt_s": 0.0005, "contact_force_n": [],
                              "penetration_m": []}  # fmt: skip
    with pytest.raises(ValueError, match="no setting touched the contact stop"):
        plot_end_stop_contact("hard_stop_stiffness", [row], tmp_path / "x.png")


def _result(stop_deg: float, peak_deg: float, first_contact_step: int, deepest_step: int):
    """A hand-made study result (the fields the plots' windows read), 0.5 ms steps from 0.5 s."""
    force = [0.0] * 200
    depth = [0.0] * 200
    for k in range(first_contact_step, 150):
        force[k] = 100.0
    depth[deepest_step] = 1e-3
    return {
        "stop_angle_rad": math.radians(stop_deg),
        "peak_angle_rad": math.radians(peak_deg),
        "contact": {"t0_s": 0.5, "dt_s": 0.0005, "contact_force_n": force, "penetration_m": depth},
    }


def test_the_zoom_and_impact_windows_by_hand():
    """The loops' zoom: stop 15 deg, deepest peak 15.3 deg -> span 0.3 deg, from 14.85 to
    15.375 deg; a stop barely entered (0.005 deg) still spans 0.02 deg: 14.99 to 15.025.
    The impact: first contact at step 20 (0.51 s) -> from 0.507 s; the deepest 60 steps
    later (30 ms) -> to 0.51 + 0.06 s; a 1 ms reach still spans the 10 ms minimum."""
    from ffstwin.visualization.feel_plots import impact_window, zoom_window

    lo, hi = zoom_window([_result(15.0, 15.1, 20, 30), _result(15.0, 15.3, 20, 80)])
    assert (math.degrees(lo), math.degrees(hi)) == pytest.approx((14.85, 15.375), abs=1e-12)
    lo, hi = zoom_window([_result(15.0, 15.005, 20, 22)])
    assert (math.degrees(lo), math.degrees(hi)) == pytest.approx((14.99, 15.025), abs=1e-12)
    window = impact_window([_result(15.0, 15.1, 20, 80), _result(15.0, 15.1, 24, 26)])
    assert window == pytest.approx((0.507, 0.57), abs=1e-12)
    assert impact_window([_result(15.0, 15.1, 20, 22)]) == pytest.approx((0.507, 0.52))
    no_contact = _result(15.0, 14.0, 0, 0)
    no_contact["contact"] = {"t0_s": None, "dt_s": 0.0005, "contact_force_n": [],
                             "penetration_m": []}  # fmt: skip
    assert impact_window([no_contact]) is None


def test_a_diverging_setting_is_one_stderr_line_in_a_real_process(tmp_path):
    """A stop with almost no damping (dampratio 1e-9) diverges at the impact: MuJoCo's own
    warning is not printed before the error line (in a real process, where Python's logging
    would print it; pytest's log capture would hide it in-process), exit 2."""
    import os
    import subprocess
    import sys

    env = {**os.environ, "PYTHONPATH": os.pathsep.join(sys.path)}
    argv = [sys.executable, "-m", "ffstwin.cli", "feel-study", "end-stop", "--sweep",
            "stop_dampratio=1e-9", "--out", str(tmp_path), "--no-plots"]  # fmt: skip
    done = subprocess.run(argv, capture_output=True, text=True, env=env, timeout=120)
    assert done.returncode == 2, done.stderr
    (line,) = done.stderr.splitlines()
    assert line.startswith("ffstwin: error: setting stop_dampratio=1e-09: MuJoCo mjWARN_BADQACC")
