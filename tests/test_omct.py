"""The Objective Motion Cueing Test (ICAO 9625 Att. F): the algorithm alone against the
configured filters' analytic response, the twin beside it, the JSON format."""

import json
import math

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.qtg.omct import (
    FREQUENCIES,
    RESPONSES,
    aircraft_inputs,
    analytic,
    mca_response,
    prp_in_cab,
    prp_specific_force,
    twin_response,
)
from ffstwin.washout.classical import PRESETS
from ffstwin.washout.frames import GRAVITY


@pytest.mark.parametrize("preset", sorted(PRESETS))
def test_the_algorithm_alone_is_its_filters_analytic_response(preset):
    """All 10 responses at all 12 frequencies within 0.5 dB / 2 deg of the continuous
    transfer functions (the issue's tolerance); measured: 0.2 dB where a response has a notch,
    and the zero-order hold's half tick of lag, 0.9 deg at 15.85 rad/s."""
    params = PRESETS[preset]
    r = prp_in_cab(StewartGeometry())
    points = mca_response(params)
    assert sorted({p.response for p in points}) == sorted(RESPONSES)
    assert len(points) == 10 * 12 and all(p.settled for p in points)
    for p in points:
        h = analytic(params, p.frequency, r)[p.response]
        db = 20 * math.log10(p.gain / abs(h))
        dph = (p.phase_deg - math.degrees(np.angle(h)) + 180.0) % 360.0 - 180.0
        assert abs(db) < 0.5 and abs(dph) < 2.0, (p.response, p.frequency, db, dph)


def test_the_inputs_are_the_aircraft_motions_they_say():
    """Pitching up by theta about the PRP: f_x = g sin theta, f_z = -g cos theta, the rate
    theta'; a surge test adds to f_x only; the rigid-cab kinematics read 1 g at rest and the
    lever arm's r theta'' in a pure pitch about the origin."""
    t = np.arange(2000) * 2e-3
    f, w, u = aircraft_inputs("pitch", 0.1, 2.0, t)
    assert np.allclose(f[:, 0], GRAVITY * np.sin(u)) and np.allclose(f[:, 2], -GRAVITY * np.cos(u))
    assert np.allclose(w[:, 1], 0.2 * np.cos(2.0 * t)) and np.allclose(w[:, [0, 2]], 0.0)
    f, w, u = aircraft_inputs("fx", 0.5, 2.0, t)
    assert np.allclose(f[:, 0], u) and np.allclose(f[:, 2], -GRAVITY) and not w.any()
    pose = np.zeros((t.size, 6))
    assert np.allclose(prp_specific_force(pose, 2e-3, np.array([1.0, 0, -1.4])), [0, 0, -GRAVITY])
    pose[:, 4] = 1e-3 * np.sin(3.0 * t)  # pitch about the origin, PRP 1.4 m above it
    f = prp_specific_force(pose, 2e-3, np.array([0.0, 0.0, -1.4]))
    # np.gradient twice loses (w dt)^2 / 3 = 1.2e-5 of r theta'' = 1.3e-2: ~2e-7
    expect = GRAVITY * np.sin(pose[:, 4]) + 1.4 * 9.0 * pose[:, 4]  # g theta - r_z theta''
    assert np.allclose(f[5:-5, 0], expect[5:-5], atol=2e-6)


@pytest.mark.slow
def test_the_twin_follows_the_algorithm_up_to_its_own_dynamics():
    """Through the hydraulic base: at 0.1 rad/s the twin is the algorithm (0.1 dB, 0.5 deg);
    at 15.85 rad/s it lags by the motion system's own dynamics (the motion control's 30 Hz
    low-pass, servo and hydraulics: measured 9.5 deg) and stays within 1.5 dB."""
    params = PRESETS["simona"]
    r = prp_in_cab(StewartGeometry())
    points = twin_response(params, inputs=("pitch", "fy"), frequencies=(0.1, 15.85))
    assert all(p.settled for p in points)
    for p in points:
        h = analytic(params, p.frequency, r)[p.response]
        db = 20 * math.log10(p.gain / abs(h))
        dph = (p.phase_deg - math.degrees(np.angle(h)) + 180.0) % 360.0 - 180.0
        if p.frequency < 1.0:
            assert abs(db) < 0.1 and abs(dph) < 0.5, (p.response, db, dph)
        else:
            assert abs(db) < 1.5 and -20.0 < dph < -3.0, (p.response, db, dph)


def test_the_command_writes_the_json_and_the_bode_plots(tmp_path, capsys):
    out = tmp_path / "o"
    assert main(["qtg", "omct", "--out", str(out), "--no-twin"]) == 0
    d = json.loads((out / "omct.json").read_text())
    assert d["frequencies_rad_s"] == list(FREQUENCIES)
    assert set(d["mca"]) == set(RESPONSES) and "twin" not in d
    for name in RESPONSES:
        assert len(d["mca"][name]["gain"]) == 12 and len(d["mca"][name]["phase_deg"]) == 12
    assert (out / "omct.png").stat().st_size > 10_000
    assert "pitch_pitch" in capsys.readouterr().out


def test_an_unwritable_output_is_refused(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    assert main(["qtg", "omct", "--out", str(blocker / "o"), "--no-twin"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("ffstwin: error: --out")
