"""Appendix B state-space models: SI implementation vs the thesis listing in its own units.

The reference matrices below are typed from Appendix B exactly as listed (cm, N, mA,
V). Eigenvalues do not depend on the unit system, so the SI models must have the same
eigenvalues to round-off; a unit slip in any entry would move them.
"""

import math

import numpy as np
import pytest

from ffstwin.controllers.linear import (
    ColumnLinearParams,
    compliant_closed,
    compliant_open,
    linkage_frequency,
    modes,
    rigid_closed,
    rigid_open,
    root_locus_over_spring_rate,
)

# Appendix B, "Control Loading State Space Representation" (thesis units)
A, B, c, Ci, Cp = 15.22, 15434.74, 28.372, 89.309, 0.24243
Gmax = 325396 / 2
G = Gmax
# I_m is the listing's I (the model inertia), renamed only because a lone I reads like 1 or l
I_m, J, k, K1, K2, K3 = 677.91, 422.56, 10695, 0.0011240, 1.56, 3.0047
Rb, Rp, VE, alpha, beta, xi, wn, K = 25.4, 79.6925, 191.73, 0.59, 172350, 0.2, 377, 0.2

Ar_cl = np.array(
    [
        [0, 1, 0, 0, 0, 0, 0],
        [0, 0, alpha**2 * Rb**2 * A / J, 0, 0, 0, 0],
        [0, -4 * A * beta / VE, -4 * beta * Cp / VE, 4 * beta / VE, 0, 0, 0],
        [0, 0, 0, 0, 1, 0, 0],
        [-Ci * wn**2 * K2 * K3, 0, 0, -(wn**2), -2 * xi * wn, Ci * wn**2 * K2, 0],
        [0, 0, 0, 0, 0, 0, 1],
        [0, 0, -K * K1 * G * A / I_m, 0, 0, -G / I_m, -B / I_m],
    ]
)
Ar_op = Ar_cl.copy()
Ar_op[4, 5] = 0
Ar_op[6, 2] = K1 * Gmax * A / I_m
Ac_cl = np.array(
    [
        [-k / c, A / c, 0, 0, 0, 0, alpha * k / c, alpha],
        [
            4 * A * beta * k / VE / c,
            -4 * beta * (A**2 + Cp * c) / VE / c,
            4 * beta / VE,
            0,
            0,
            0,
            -4 * A * beta * alpha * k / VE / c,
            -4 * A * beta * alpha / VE,
        ],
        [0, 0, 0, 1, 0, 0, 0, 0],
        [-Ci * wn**2 * K2 * K3, 0, -(wn**2), -2 * xi * wn, Ci * wn**2 * K2, 0, 0, 0],
        [0, 0, 0, 0, 0, 1, 0, 0],
        [0, -K * K1 * G * A / I_m, 0, 0, -G / I_m, -B / I_m, 0, 0],
        [0, 0, 0, 0, 0, 0, 0, 1],
        [0, alpha * Rb**2 * A / J, 0, 0, 0, 0, 0, 0],
    ]
)
Ac_op = Ac_cl.copy()
Ac_op[3, 4] = 0
Ac_op[5, 1] = K1 * Gmax * A / I_m


def _eig(m):
    return np.sort_complex(np.linalg.eigvals(m))


@pytest.mark.parametrize(
    "build, reference",
    [
        (rigid_closed, Ar_cl),
        (rigid_open, Ar_op),
        (compliant_closed, Ac_cl),
        (compliant_open, Ac_op),
    ],
    ids=["rigid_closed", "rigid_open", "compliant_closed", "compliant_open"],
)
def test_si_models_have_the_thesis_eigenvalues(build, reference):
    # the same matrices built two ways: eigvals' rounding only (|lambda| up to ~1e3)
    np.testing.assert_allclose(_eig(build().A), _eig(reference), rtol=1e-9, atol=1e-9)


def test_compliant_linkage_adds_the_12_hz_mode():
    p = ColumnLinearParams()
    f_link = linkage_frequency(p) / (2 * math.pi)
    # the hand value is 11.9992 Hz: 12 to the thesis' rounding
    assert f_link == pytest.approx(12.0, abs=0.01)  # sqrt(k a^2 Rb^2 / J) by hand: 75.4 rad/s
    # the closed loop pulls the linkage mode 4 % low, to 11.5 Hz
    near = [m for m in modes(compliant_closed()) if abs(m[0] - f_link) < 0.05 * f_link]
    assert len(near) == 1 and near[0][1] < 0.3  # lightly damped
    assert not [m for m in modes(rigid_closed()) if 0.75 * f_link < m[0] < 1.25 * f_link]


def test_compliance_costs_gain_margin_near_12_hz():
    import control as ct

    gm_r, _, _, w180_r, _, _ = ct.stability_margins(rigid_open())
    gm_c, _, _, w180_c, _, _ = ct.stability_margins(compliant_open())
    assert gm_c < 0.5 * gm_r
    # the -180 deg crossing, where the gain margin is read, sits at the linkage resonance (Fig 38)
    assert 9.0 < w180_c / (2 * math.pi) < 16.0 < w180_r / (2 * math.pi)


def test_steady_state_follows_the_model():
    # trim step at rest: no column acceleration so p = 0 and delta = T (model DC gain 1); the
    # servo then holds K3 x_p = delta, so x_b = x_p / alpha = T / (K3 alpha)
    import control as ct

    p = ColumnLinearParams()
    dc = ct.dcgain(rigid_closed())
    # a linear solve against the closed form: rounding only
    assert dc[0, 0] == pytest.approx(1.0 / (p.position_gain * p.gear_ratio), rel=1e-9)
    dcc = ct.dcgain(compliant_closed())
    assert dcc[0, 0] == pytest.approx(dc[0, 0], rel=1e-9)  # the static stretch is not in x_p


def test_root_locus_over_g_and_param_validation():
    p = ColumnLinearParams()
    locus = root_locus_over_spring_rate(p, np.linspace(0.1, 1.0, 5) * p.max_spring_rate)
    assert locus.shape == (5, 8) and np.all(np.isfinite(locus))
    from ffstwin.errors import ParameterError

    with pytest.raises(ParameterError, match="ColumnLinearParams.linkage_stiffness"):
        ColumnLinearParams(linkage_stiffness=-1.0)


def test_analyze_column_cli_writes_modes_json(tmp_path, capsys):
    import json

    from ffstwin.cli import main

    assert main(["analyze", "column", "--out", str(tmp_path)]) == 0
    table = json.loads((tmp_path / "modes.json").read_text())
    assert set(table) == {"rigid_closed", "rigid_open", "compliant_closed", "compliant_open"}
    assert all(len(m) == 2 for ms in table.values() for m in ms)
    for name in ("bode_open_loop.png", "step_responses.png", "root_locus_G.png", "margins.json"):
        assert (tmp_path / name).exists()
    assert "linkage resonance" in capsys.readouterr().out
