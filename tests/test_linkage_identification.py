"""Linkage identification from a chirp (spectrum analysis) recovers k and c within 5 %."""

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.errors import FfstwinError
from ffstwin.sim.identification import identify_linkage, link_frf


def test_fit_recovers_a_synthetic_frf():
    # synthetic record: x_p white-ish, F = link response computed in the frequency domain
    rng = np.random.default_rng(2)
    fs, n = 2000.0, 16000
    t = np.arange(n) / fs
    x = rng.standard_normal(n) * 1e-4
    f = np.fft.rfftfreq(n, 1 / fs)
    jr = 4.2256 / (0.59 * 0.254) ** 2
    h = link_frf(f, 1.0e6, 3000.0, jr)
    force = np.fft.irfft(np.fft.rfft(x) * h, n)
    r = identify_linkage(t, x, force, 4.2256, 0.59, 0.254)
    assert r["stiffness"] == pytest.approx(1.0e6, rel=0.02) and r["damping"] == pytest.approx(
        3000.0, rel=0.05
    )


@pytest.mark.slow
def test_identification_on_the_twin(tmp_path, capsys):
    assert main(["analyze", "linkage", "--out", str(tmp_path), "--duration", "6"]) == 0
    import json

    r = json.loads((tmp_path / "linkage_identification.json").read_text())
    assert abs(r["stiffness_error_percent"]) < 5.0 and abs(r["damping_error_percent"]) < 5.0


def test_too_little_data():
    with pytest.raises(FfstwinError, match=">= 1000 samples"):
        identify_linkage(np.arange(10.0), np.zeros(10), np.zeros(10), 4.2, 0.59, 0.254)
    t = np.arange(4000) / 2000.0
    with pytest.raises(FfstwinError, match="coherent frequency points"):
        identify_linkage(
            t, np.sin(t), np.random.default_rng(0).standard_normal(4000), 4.2, 0.59, 0.254
        )


def test_chirp_scenario_returns_and_writes_the_result(tmp_path):
    import json

    from ffstwin.errors import ParameterError
    from ffstwin.sim.scenarios.linkage import MIN_DURATION, identify_linkage_from_chirp

    r = identify_linkage_from_chirp(tmp_path, duration=MIN_DURATION)
    assert abs(r["stiffness_error_percent"]) < 5.0 and abs(r["damping_error_percent"]) < 5.0
    assert r["duration"] == MIN_DURATION and r["model_stiffness"] == pytest.approx(1.0695e6)
    saved = json.loads((tmp_path / "linkage_identification.json").read_text())
    assert saved["stiffness"] == r["stiffness"] and "files" not in saved
    assert (
        (tmp_path / "chirp.csv")
        .read_text()
        .startswith("t,model_angle,column_position,piston_position")
    )
    for bad in (1.9, float("nan"), float("inf"), 121.0):
        with pytest.raises(ParameterError, match="duration must be >= 2 s and <= 120 s"):
            identify_linkage_from_chirp(tmp_path, duration=bad)
