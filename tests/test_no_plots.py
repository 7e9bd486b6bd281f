"""``--no-plots`` writes the CSV, metrics and logs of a run and no PNG."""

import pytest

from ffstwin.cli import main


def _pngs(path):
    return sorted(p.name for p in path.rglob("*.png"))


def test_part_a_no_plots(tmp_path, capsys):
    assert (
        main(["part-a", "--out", str(tmp_path / "a"), "--experiments", "step_10mA", "--no-plots"])
        == 0
    )
    assert "plots:" not in capsys.readouterr().out
    assert _pngs(tmp_path / "a") == [] and (tmp_path / "a" / "step_10mA.csv").exists()
    assert (tmp_path / "a" / "metrics.json").exists() and (
        tmp_path / "a" / "logs" / "step_10mA.h5"
    ).exists()
    assert main(["part-a", "--out", str(tmp_path / "b"), "--experiments", "step_10mA"]) == 0
    assert _pngs(tmp_path / "b") == ["step_10mA.png"]


@pytest.mark.parametrize(
    "argv, written",
    [
        (["column", "--input", "pilot-step"], "velocity_pilot-step_compliant.csv"),
        (["feel-study", "end-stop", "--sweep", "stop_timeconst=0.005"], "end_stop_study.json"),
    ],
)
def test_column_and_feel_study_no_plots(tmp_path, capsys, argv, written):
    assert main([*argv, "--out", str(tmp_path), "--no-plots"]) == 0
    assert ".png" not in capsys.readouterr().out
    assert _pngs(tmp_path) == [] and (tmp_path / written).exists()
