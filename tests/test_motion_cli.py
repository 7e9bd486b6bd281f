"""``ffstwin motion`` and ``ffstwin qtg motion`` end to end."""

import csv
import json

import pytest

from ffstwin.cli import main

pytestmark = pytest.mark.slow


def test_motion_cli_engage_writes_everything(tmp_path, capsys):
    out = tmp_path / "engage"
    rc = main(
        [
            "motion",
            "--profile",
            "engage",
            "--out",
            str(out),
            "--rerun",
            str(tmp_path / "m.rrd"),
            "--video",
            str(tmp_path / "m.mp4"),
        ]
    )
    assert rc == 0
    text = capsys.readouterr().out
    assert "loop-closure gap" in text and "m.mp4" in text
    m = json.loads((out / "metrics.json").read_text())
    # 2x the connect's 0.5 mm design bound (stewart.py), off the cushions; measured 0.05 mm
    assert m["final_mode"] == "neutral" and m["loop_gap_max_m"] < 1e-3
    with (out / "engage.csv").open() as f:
        header = next(csv.reader(f))
    for col in (
        "t",
        "heave_cmd",
        "heave",
        "leg_length_cmd_0",
        "leg_length_5",
        "pressure_a_3",
        "pressure_b_3",
        "current_2",
    ):
        assert col in header
    from rerun.chunk import RrdReader

    ents = {
        str(c.entity_path) for c in RrdReader(str(tmp_path / "m.rrd")).store().stream().to_chunks()
    }
    assert "/engage/world/platform/cab" in ents and "/engage/signals/pressures_a" in ents
    assert (tmp_path / "m.mp4").stat().st_size > 10_000


def test_motion_cli_bad_input(tmp_path, capsys):
    assert main(["motion", "--profile", "sine-twist", "--out", str(tmp_path)]) == 2
    assert "unknown DOF 'twist'" in capsys.readouterr().err
    assert main(["qtg", "motion", "--out", str(tmp_path), "--frequencies", "1,abc"]) == 2
    assert "--frequencies" in capsys.readouterr().err


def test_a_flight_profile_run_streams_aircraft_beside_cab(tmp_path):
    """--rerun of a cueing run: the aircraft's specific force and rates beside the cab's
    measured ones, the washout's tilt and the legs' use, as signals."""
    from rerun.chunk import RrdReader

    rrd = tmp_path / "l.rrd"
    argv = ["motion", "--profile", "landing", "--washout", "adaptive", "--out",
            str(tmp_path / "o"), "--no-plots", "--rerun", str(rrd)]  # fmt: skip
    assert main(argv) == 0
    ents = {str(c.entity_path) for c in RrdReader(str(rrd)).store().stream().to_chunks()}
    for plot in ("specific_force_x", "rate_y", "washout_tilt", "legs_use_of_the_usable_stroke"):
        assert f"/landing/signals/{plot}" in ents
