"""End to end: ``ffstwin part-a`` writes CSV/metrics/plots/.rrd/.mp4; ``replay`` re-renders a
log."""

import csv
import json

import imageio.v2 as imageio
import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.errors import ScenarioError
from ffstwin.sim.recording import load_log
from ffstwin.sim.scenarios.part_a import CSV_COLUMNS

pytestmark = pytest.mark.slow


def _rrd_entities(path):
    from rerun.chunk import RrdReader

    return {str(c.entity_path) for c in RrdReader(str(path)).store().stream().to_chunks()}


def test_part_a_cli_writes_everything(tmp_path, capsys):
    out = tmp_path / "part-a"
    rc = main(
        [
            "part-a",
            "--out",
            str(out),
            "--experiments",
            "step_10mA,position_step_pid",
            "--rerun",
            str(tmp_path / "a.rrd"),
            "--video",
            str(tmp_path / "a.mp4"),
        ]
    )
    assert rc == 0
    printed = capsys.readouterr().out
    assert "a.rrd" in printed and "a.mp4" in printed and "plots" in printed
    with (out / "step_10mA.csv").open() as f:
        rows = list(csv.reader(f))
    assert tuple(rows[0]) == CSV_COLUMNS and len(rows) == 502
    assert float(rows[1][0]) == 0.0 and float(rows[2][0]) == pytest.approx(1e-4)
    metrics = json.loads((out / "metrics.json").read_text())
    assert set(metrics) == {"step_10mA", "position_step_pid"}
    assert metrics["position_step_pid"]["rise_time"] > 0
    assert (out / "step_10mA.png").stat().st_size > 10_000
    assert (out / "fig14_position_step.png").exists()
    ents = _rrd_entities(tmp_path / "a.rrd")
    assert "/position_step_pid/world/piston/rod" in ents
    assert "/step_10mA/signals/pressures" in ents
    frames = imageio.mimread(tmp_path / "a.mp4", memtest=False)
    assert len(frames) > 50 and np.mean(frames[0]) > 5  # rendered, not black

    rc = main(
        [
            "replay",
            str(out / "logs" / "step_10mA.h5"),
            "--rerun",
            str(tmp_path / "r.rrd"),
            "--video",
            str(tmp_path / "r.mp4"),
        ]
    )
    assert rc == 0
    assert "/step_10mA/world/piston" in _rrd_entities(tmp_path / "r.rrd")
    assert (tmp_path / "r.mp4").stat().st_size > 1000


def test_cli_errors_are_clear(tmp_path, capsys):
    assert main(["part-a", "--out", str(tmp_path), "--experiments", "step_9mA"]) == 2
    assert "unknown experiment 'step_9mA'" in capsys.readouterr().err
    assert main(["replay", str(tmp_path / "missing.h5"), "--video", str(tmp_path / "x.mp4")]) == 2
    assert "does not exist" in capsys.readouterr().err


def test_load_log_rejects_foreign_files(tmp_path):
    p = tmp_path / "x.h5"
    with open(p, "wb") as f:
        np.savez(f, something=np.zeros(3))  # a zip archive, not HDF5
    with pytest.raises(ScenarioError, match="not an ffstwin state log"):
        load_log(p)
