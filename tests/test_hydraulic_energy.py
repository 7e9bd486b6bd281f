"""What the hydraulic supply takes from the mains
(:mod:`ffstwin.sim.actuators.hydraulic.supply_energy`):
the supply flow against Eq 3 by hand, the energy balance of a steady sine, the cost of holding
at neutral by hand and measured, the power unit's validation, and ``ffstwin motion``'s
metrics.json."""

import json
import math

import numpy as np
import pytest

from ffstwin.errors import ParameterError
from ffstwin.sim.actuators.hydraulic import (
    STATE,
    HydraulicPowerUnit,
    holding_flow,
    orifice_flows,
    power_balance,
    pump_flow,
    supply_energy,
    supply_flow,
    valve_flows,
)
from ffstwin.sim.motion.base import jack_params

PARAMS = jack_params()  # the motion base's jack: 0.16 m ports, 0.5 um clearance, 20.7 MPa
ROW = PARAMS.packed()
PS = PARAMS.supply.supply_pressure


# --- (a) the supply flow against the orifice equation by hand --------------------------------


def _eq3(area, dp):
    """Eq 3, Q = A C_d sqrt(2 dp / rho), written out [m^3/s]."""
    return area * 0.611 * math.sqrt(2.0 * dp / 867.0)


@pytest.mark.parametrize(
    "spool, pa, pb",
    [
        (0.0, 11.6e6, 9.1e6),  # at null: the clearance alone (w c on every edge)
        (2e-4, 12e6, 8e6),  # extending: P->A opened, P->B closed
        (-5e-4, 6e6, 14e6),  # retracting: P->A closed, P->B opened
        (1e-3, 15e6, 3e6),  # full travel
    ],
)
def test_supply_flow_is_eq3_through_the_two_supply_edges(spool, pa, pb):
    """P->A + P->B by hand: w sqrt(x^2 + c^2) on the opened edge and w c on the closed one
    (Eq 6-7), Eq 3 across P_S - p (every drop here >= 5.7 MPa, 57 p_cr: the regularisation
    changes the flow by (1 + (p_cr/dp)^2)^(-1/4) - 1 > -8e-5, hence rtol 1e-4)."""
    w, c = 0.16, 0.5e-6
    opened, closed = w * math.sqrt(spool**2 + c**2), w * c
    a_pa, a_pb = (opened, closed) if spool >= 0 else (closed, opened)
    hand = _eq3(a_pa, PS - pa) + _eq3(a_pb, PS - pb)
    assert supply_flow(spool, pa, pb, ROW) == pytest.approx(hand, rel=1e-4)


def test_orifice_flows_are_the_step_kernels_port_flows():
    """The four edges make the kernel's Q_A = Q_a - Q_b and Q_B = Q_c - Q_d (Eq 5) exactly,
    and a per-sample supply pressure replaces the row's."""
    rng = np.random.default_rng(3)
    xs = rng.uniform(-1e-3, 1e-3, 50)
    pa, pb = rng.uniform(0.0, PS, 50), rng.uniform(0.0, PS, 50)
    q = orifice_flows(xs, pa, pb, ROW)
    qa, qb = valve_flows(xs, pa, pb, ROW)
    np.testing.assert_array_equal(q[:, 0] - q[:, 1], qa)
    np.testing.assert_array_equal(q[:, 2] - q[:, 3], qb)
    lower = orifice_flows(xs, pa, pb, ROW, supply_pressure=0.5 * PS)
    assert np.all(lower[:, [0, 3]] < q[:, [0, 3]]) and np.all(lower[:, [1, 2]] == q[:, [1, 2]])
    assert orifice_flows(np.zeros((3, 6)), 1e7, 1e7, ROW).shape == (3, 6, 4)


def test_the_pump_delivers_the_shared_lines_net_draw_never_less_than_zero():
    draws = np.array([[1e-3, -4e-4, 2e-4], [-1e-3, 2e-4, 1e-4]])  # m^3/s, 2 samples x 3 valves
    np.testing.assert_allclose(pump_flow(draws), [8e-4, 0.0])


def test_supply_energy_of_a_constant_draw_and_a_stopped_pump():
    """1e-3 m^3/s at 20.7 MPa for 2 s, then the supply falls (the pump stopped) for 1 s: the
    pump's 20.7 kW over the efficiency 0.92 x 0.90 x 0.93 = 0.770 for 2 s, plus the half
    sample interval the trapezoid ramps over."""
    t = np.linspace(0.0, 3.0, 1501)  # 2 ms
    ps = np.where(t <= 2.0, PS, 0.8 * PS)
    unit = HydraulicPowerUnit()
    e = supply_energy(t, ps, np.full(t.size, 1e-3), unit, PS)
    hydraulic = PS * 1e-3 * (2.0 + 0.001)
    assert e.hydraulic_energy_j == pytest.approx(hydraulic, rel=1e-9)
    assert unit.efficiency == pytest.approx(0.92 * 0.90 * 0.93)
    assert e.energy_input_j == pytest.approx(hydraulic / unit.efficiency, rel=1e-9)
    assert e.mean_input_power_w == pytest.approx(e.energy_input_j / 3.0)
    assert e.pump_stopped_s == pytest.approx(1.0, abs=1e-9)
    assert e.supply_flow_peak_m3_s == 1e-3
    standby = HydraulicPowerUnit(standby_power=500.0)
    with_standby = supply_energy(t, ps, np.full(t.size, 1e-3), standby, PS).energy_input_j
    assert with_standby - e.energy_input_j == pytest.approx(500.0 * 2.001, rel=1e-9)


# --- (b) the energy balance of a steady sine --------------------------------------------------


@pytest.fixture(scope="module")
def heave_sine():
    """A 1 Hz, 0.05 m heave sine (a 1 s ramp and 5 s of sine; ~1 s to run): its record and the
    jacks' spool positions from the state log."""
    from ffstwin.sim.motion.run import MotionBaseConfig, MotionBaseSimulation
    from ffstwin.sim.recording import LoadedLog, StateLog
    from ffstwin.sim.scenarios.motion_profiles import make_profile

    profile = make_profile("sine-heave", 0.05, 1.0, duration=5.0)
    with MotionBaseSimulation(MotionBaseConfig()) as mb:
        log = StateLog(mb.model, "", capacity=int(profile.duration * 500) + 2)
        rec = mb.run(profile, log=log)
        act = LoadedLog(model=mb.model, model_xml="", states=log.states).act
        spool = act[:, mb.sim.coupling.act_adr[mb._jk] + STATE["spool_position"]]
    return profile, rec, spool


def test_energy_drawn_balances_throttling_leakage_and_piston_work(heave_sine):
    """Over the 4 whole periods of the fit: the power in at the valves' ports less what their
    edges throttle and the cylinders leak is the pistons' work (F v of the MuJoCo legs), within
    0.2 % of the input (measured -0.005 %: the rest is the oil's stored compression energy,
    V p^2 / 2 beta ~ 3 kJ over the twelve chambers, back where it started after whole periods,
    and the 2 ms sampling of the trapezoid). The mains supplied more than the work out; nearly
    all of it is throttled (a valve-controlled drive at constant pressure)."""
    profile, rec, spool = heave_sine
    sel = rec.t >= profile.meta["fit_start"]
    b = power_balance(spool, rec.pressure_a, rec.pressure_b, rec.leg_velocity, PARAMS)

    def integral(p):
        return float(np.trapezoid(p[sel].sum(axis=1), rec.t[sel]))

    supplied, throttled, leaked, work = (
        integral(p) for p in (b.supplied, b.throttled, b.leaked, b.piston)
    )
    assert supplied - throttled - leaked - work == pytest.approx(0.0, abs=2e-3 * supplied)
    assert leaked < 1e-6 * supplied  # the thesis' 1e20 Pa s/m^3: no leakage to speak of
    e = supply_energy(rec.t[sel], rec.supply_pressure[sel], rec.supply_flow[sel],
                      HydraulicPowerUnit(), PS)  # fmt: skip
    # the record's supply flow is the same orifice law at the same states
    assert e.hydraulic_energy_j == pytest.approx(supplied, rel=1e-9)
    assert e.energy_input_j > e.hydraulic_energy_j > abs(work)
    assert throttled > 0.98 * supplied


# --- (c) holding at neutral: by hand and measured ---------------------------------------------


def test_holding_flow_is_the_closed_edges_at_the_holding_spool_offset():
    """The closed form against the kernel: at the spool offset x with
    sqrt(x^2 + c^2) / c = sqrt(p_A / (P_S - p_A)) (the loaded chamber's meter-in edge passing
    what its meter-out edge passes), the chambers at (P_S +- p_L)/2 draw no net flow
    (held still) and the supply feeds the holding flow."""
    p_load = 2.6e6
    pa, pb = (PS + p_load) / 2, (PS - p_load) / 2
    c = PARAMS.valve.radial_clearance
    x = c * math.sqrt(pa / (PS - pa) - 1.0)
    held = holding_flow(PARAMS, p_load)
    qa, qb = valve_flows(x, pa, pb, ROW)
    assert abs(qa) < 1e-3 * held and abs(qb) < 1e-3 * held
    # (x from Eq 3's sqrt: the regularised law's ratio differs by 1e-5 at these drops)
    assert supply_flow(x, pa, pb, ROW) == pytest.approx(held, rel=1e-4)
    assert holding_flow(PARAMS, -p_load) == holding_flow(PARAMS, p_load)


def test_holding_power_by_hand_and_measured_agree():
    """The mains power to hold the payload at neutral: the closed form at the static load
    pressures against the mean of a hold at neutral after 2 s (~1 s to run), within 5 %.

    The tolerance: the hand form leaves out the jacks' own moving masses (the chambers hold
    3 % more load than the platform's weight puts on them: 0.2 % more flow, the flow going as
    sqrt((P_S + p_L)/2)); 5 % is well clear of that and still catches the naive figure of the
    orifice law at spool null (6 % low, not a holding state). Measured now: 2581 W by hand,
    2586 W measured (:mod:`ffstwin.sim.motion.holding`'s docstring)."""
    from ffstwin.sim.motion.holding import holding_power_by_hand, measured_holding_power

    hand = holding_power_by_hand()
    measured = measured_holding_power(settle=2.0, window=1.0)
    assert measured == pytest.approx(hand, rel=0.05)
    assert hand == pytest.approx(2.58e3, rel=5e-3)  # the figure the docstrings state
    assert measured == pytest.approx(2.59e3, rel=5e-3)


# --- (d) the power unit's parameters ----------------------------------------------------------


@pytest.mark.parametrize(
    "field, value",
    [
        ("pump_volumetric_efficiency", 0.0),
        ("pump_volumetric_efficiency", 1.2),
        ("pump_hydromechanical_efficiency", -0.1),
        ("motor_efficiency", math.nan),
        ("standby_power", -1.0),
    ],
)
def test_invalid_power_unit_names_the_field(field, value):
    with pytest.raises(ParameterError, match=f"HydraulicPowerUnit.{field} must be"):
        HydraulicPowerUnit(**{field: value})


# --- (e) ffstwin motion's metrics.json --------------------------------------------------------


def test_motion_cli_reports_the_energy_from_the_mains(tmp_path, capsys):
    """A 6 s heave sine (1 Hz: 6 s holds the ramp and 4 periods; ~3 s to run)."""
    from ffstwin.cli import main

    out = tmp_path / "sine"
    args = ["motion", "--profile", "sine-heave", "--frequency", "1", "--duration", "6"]
    assert main([*args, "--out", str(out), "--no-plots"]) == 0
    assert "from the mains" in capsys.readouterr().out
    m = json.loads((out / "metrics.json").read_text())
    assert m["energy_input_j"] > m["hydraulic_energy_j"] > 0
    assert m["mean_input_power_w"] == pytest.approx(m["energy_input_j"] / m["duration"])
    assert m["supply_flow_peak_m3_s"] > 0 and m["pump_stopped_s"] == 0
    assert m["power_unit"]["supply_pressure_pa"] == PS
