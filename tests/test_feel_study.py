"""End-stop feel study: softer contact stops let the column in further; bad sweeps are clear
errors."""

import math

import pytest

from ffstwin.cli import main
from ffstwin.errors import FfstwinError
from ffstwin.sim.feel_study import end_stop_study, parse_sweep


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
