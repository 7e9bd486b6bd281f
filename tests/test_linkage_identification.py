"""Linkage identification from a chirp (spectrum analysis) recovers k and c within 5 %."""

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.errors import FfstwinError
from ffstwin.sim.column.identification import identify_linkage


def test_fit_recovers_the_link_from_a_time_domain_record():
    """A record made without the frequency response the fit uses: the column on the link,
    J_r y'' = k (x - y) + c (x' - y') (y = alpha R_b theta, J_r = J / (alpha R_b)^2), driven
    by a multisine piston motion x (2-45 Hz, random phases, derivative exact), integrated in
    time by scipy (DOP853, rtol 1e-10), the cell reading -(k (x - y) + c (x' - y')), sampled at
    2 kHz. The fit recovers k within 0.5 % and c within 2 % (measured 0.09 % and 0.6 %: the
    spectral estimate's bias and leakage, larger for the damping, a small imaginary part)."""
    from scipy.integrate import solve_ivp

    k, c, j, alpha, rb = 1.0e6, 3000.0, 4.2256, 0.59, 0.254
    jr = j / (alpha * rb) ** 2
    fs, n = 2000.0, 16000
    t = np.arange(n) / fs
    rng = np.random.default_rng(2)
    freqs = np.linspace(2.0, 45.0, 80)
    phases = rng.uniform(0, 2 * np.pi, freqs.size)
    w = 2 * np.pi * freqs
    amp = 2e-5

    def x(tt):
        return amp * np.sin(np.multiply.outer(tt, w) + phases).sum(axis=-1)

    def xdot(tt):
        return amp * (w * np.cos(np.multiply.outer(tt, w) + phases)).sum(axis=-1)

    def rhs(tt, state):
        y, v = state
        return [v, (k * (x(tt) - y) + c * (xdot(tt) - v)) / jr]

    sol = solve_ivp(rhs, (0.0, t[-1]), [0.0, 0.0], method="DOP853", t_eval=t, rtol=1e-10,
                    atol=1e-14)  # fmt: skip
    y, v = sol.y
    force = -(k * (x(t) - y) + c * (xdot(t) - v))
    r = identify_linkage(t, x(t), force, j, alpha, rb)
    assert r["stiffness"] == pytest.approx(k, rel=5e-3)
    assert r["damping"] == pytest.approx(c, rel=0.02)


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
