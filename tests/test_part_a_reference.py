"""Open-loop Part A runs in MuJoCo against an independent Radau solution of Eq (1)-(11).

Tolerances (issue 2): piston position within 1 % of its final excursion and chamber
pressures within 0.2 % of P_S at every 0.1 ms output sample. At the default 0.1 ms step
the measured errors are ~0.25 % and <= 0.09 % of P_S.
"""

import numpy as np
import pytest

from ffstwin.sim.scenarios.part_a import EXPERIMENTS, experiment_table, run_experiment
from reference_ehv import open_loop

PS = 2e7


@pytest.fixture(scope="module")
def runs():
    return {
        name: experiment_table(run_experiment(EXPERIMENTS[name]))
        for name in ("step_10mA", "step_200mA", "step_minus_50mA")
    }


@pytest.mark.parametrize(
    "name, current", [("step_10mA", 10e-3), ("step_200mA", 200e-3), ("step_minus_50mA", -50e-3)]
)
def test_open_loop_matches_radau(runs, name, current):
    tab = runs[name]
    t_ref, y = open_loop(current, t_end=0.05, dt_out=1e-4)
    assert len(t_ref) == len(tab["t"]) == 501
    np.testing.assert_allclose(tab["t"], t_ref, atol=1e-12)  # sums of 0.1 ms steps: rounding
    x_err = np.max(np.abs(tab["piston_position"] - y[:, 4])) / abs(y[-1, 4])
    p_err = (
        max(
            np.max(np.abs(tab["pressure_a"] - y[:, 2])), np.max(np.abs(tab["pressure_b"] - y[:, 3]))
        )
        / PS
    )
    spool_err = np.max(np.abs(tab["spool_position"] - y[:, 0])) / 1e-3
    assert x_err < 0.01, f"piston error {x_err:.3%} of final excursion"
    assert p_err < 0.002, f"pressure error {p_err:.4%} of Ps"
    # the spool's sub-step is Eq 2's exact solution: Radau's rtol 1e-10 differs (measured 7e-11)
    assert spool_err < 1e-8, f"spool error {spool_err:.3%} of X_lim"


def test_csv_columns_and_rest_start(runs):
    tab = runs["step_200mA"]
    assert tab["t"][0] == 0.0 and tab["piston_position"][0] == 0.0
    assert tab["pressure_a"][0] == tab["pressure_b"][0] == PS / 2
    assert tab["spool_position"][0] == 0.0
    assert np.all(tab["current"][1:] == 0.2)


def test_no_load_velocity_matches_orifice_equation(runs):
    # Full spool opening, quasi-steady piston: A_p pL = B_L v + K_L x (Eq 10-11) and, with
    # pA = (Ps + pL)/2, Q_A = Cd w sqrt(X_lim^2 + c^2) sqrt((Ps - pL)/rho) - the closed
    # edge's leak Cd w c sqrt(2 pA / rho) = A_p v (Eq 3-8).
    tab = runs["step_200mA"]
    x, v_sim = tab["piston_position"][-1], tab["piston_velocity"][-1]
    cd, w, c, rho, ap, xlim = 0.611, 2e-3, 1e-6, 867.0, 645e-6, 1e-3
    v = 0.28
    for _ in range(50):
        pl = (2000.0 * v + 2000.0 * x) / ap
        pa = (PS + pl) / 2
        q = cd * w * np.hypot(xlim, c) * np.sqrt((PS - pl) / rho) - cd * w * c * np.sqrt(
            2 * pa / rho
        )
        v = q / ap
    # measured -7.3e-5; 0.5 % still catches a 1 % error in C_d or w (v is linear in both)
    assert v_sim == pytest.approx(v, rel=5e-3)


def test_reversing_current_mirrors_response():
    a = experiment_table(run_experiment(EXPERIMENTS["step_minus_50mA"]))
    from ffstwin.sim.scenarios.part_a import Experiment

    b = experiment_table(
        run_experiment(Experiment("step_plus_50mA", 0.05, current=50e-3, kind="open_loop"))
    )
    np.testing.assert_array_equal(b["piston_position"], -a["piston_position"])
    np.testing.assert_allclose(b["pressure_a"], a["pressure_b"], rtol=1e-12)
    np.testing.assert_allclose(b["flow_a"], -a["flow_b"], rtol=1e-12)  # flow into A <-> out of B
