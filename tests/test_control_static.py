"""Part 60 static control check of the column twin against its feel model, and the free-response
table: pass on the default feel, fail on a 20 % steeper one; the reference is hand-calculated."""

import json
import math

import pytest

from ffstwin.cli import main
from ffstwin.controllers.feel import FeelParams, NonlinearForces
from ffstwin.qtg.control_static import (
    model_sweep,
    reference_force,
    scaled_feel,
    static_check,
    static_sweep,
)
from ffstwin.sim.column.run import ColumnConfig


def test_the_reference_force_is_the_feel_models_static_law():
    # by hand: (G theta + B theta' + Coulomb tanh(theta' / v_c) + viscous theta') / R_p, no
    # breakout on a moving column, the soft stop beyond its angle, the cable in series with G
    f = FeelParams()
    g, b = f.scheduled_spring_rate, f.scheduled_damping
    assert reference_force(0.1, 0.02, f, 0.8) == pytest.approx((g * 0.1 + b * 0.02) / 0.8)
    forces = NonlinearForces(breakout=2.0, coulomb=3.0, viscous=5.0, soft_stop_stiffness=1e3)
    assert reference_force(0.1, -0.02, f, 0.8, forces) == pytest.approx(
        (g * 0.1 - (b + 5.0) * 0.02 - 3.0 * math.tanh(2.0)) / 0.8
    )
    beyond = forces.soft_stop_angle + 0.01
    assert reference_force(beyond, 0.0, f, 0.8, forces) == pytest.approx(
        (g * beyond + 1e3 * 0.01) / 0.8
    )
    k = 2e4
    assert reference_force(0.1, 0.0, f, 0.8, None, k) == pytest.approx(0.1 / (1 / g + 1 / k) / 0.8)


@pytest.mark.parametrize("linkage", ["compliant", "rigid"])
@pytest.mark.parametrize("scheme", ["velocity", "digital", "lqr", "position"])
def test_the_static_check_passes_the_default_feel_and_fails_a_20_percent_steeper_one(
    scheme, linkage
):
    cfg = ColumnConfig(scheme=scheme, linkage=linkage)
    stop, model = cfg.geometry.stop_angle, model_sweep(cfg)
    ok = static_check(static_sweep(cfg), model, stop)
    assert ok.passed, ok.table()
    gradient = next(c for c in ok.criteria if c.name.startswith("gradient"))
    # the static compensation puts the column on the model: the gradient within 1 %
    assert gradient.response == pytest.approx(gradient.reference, rel=0.01)
    steep = static_sweep(scaled_feel(cfg, 1.2))
    bad = static_check(steep, model, stop)
    failed = {c.name for c in bad.criteria if c.judged and not c.passed}
    assert {"force vs position, worst [N]", "gradient [N/deg]"} <= failed


def test_the_forward_aft_feel_passes_and_a_steeper_one_fails(tmp_path, capsys):
    # breakout, friction, cable and soft stop in the reference (the model alone, in Python)
    argv = ["qtg", "control-static", "--feel", "forward-aft", "--out", str(tmp_path / "a")]
    assert main(argv) == 0
    assert main([*argv[:-1], str(tmp_path / "b"), "--spring-rate-scale", "1.2"]) == 1


def test_the_cli_exit_codes_and_files(tmp_path, capsys):
    assert main(["qtg", "control-static", "--out", str(tmp_path / "a")]) == 0
    doc = json.loads((tmp_path / "a" / "control_static.json").read_text())
    assert doc["passed"] is True and doc["spring_rate_scale"] == 1.0
    assert (tmp_path / "a" / "static_sweep.csv").exists()
    argv = ["qtg", "control-static", "--out", str(tmp_path / "b"), "--spring-rate-scale", "1.2"]
    assert main(argv) == 1
    assert "overall (static (pitch)): FAIL" in capsys.readouterr().out
    argv = ["qtg", "control-free", "--out", str(tmp_path / "c"), "--schemes", "velocity,lqr"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert out.count("PASS") == 4 and "from release" in out
    rows = json.loads((tmp_path / "c" / "control_free.json").read_text())
    assert {(r["scheme"], r["linkage"]) for r in rows} == {
        (s, k) for s in ("velocity", "lqr") for k in ("compliant", "rigid")
    }
    # the Appendix B position follower lags: the table says so, and the command exits 1
    argv = ["qtg", "control-free", "--out", str(tmp_path / "d"), "--schemes", "position"]
    assert main(argv) == 1
    assert math.isfinite(
        json.loads((tmp_path / "d" / "control_free.json").read_text())[0]["time_90_to_10_column_s"]
    )
