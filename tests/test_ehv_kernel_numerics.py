"""The EHV kernel's numerics against references outside it, compiled and as Python
(conftest.kernel_mode): the orifice law's derivative by finite differences, one sub-step as
the linearly implicit Euler step written out here from Eq 4-9 with a finite-difference
Jacobian, the spool's free and forced response (analytic second order, and the coil and
spool as one linear system through scipy), the end stops, return pressure, the status codes.
"""

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

from ffstwin.sim.actuators.hydraulic import (
    N_STATE,
    STATE,
    CylinderParams,
    EhvActuatorParams,
    HydraulicSupplyParams,
    ServoValveParams,
    initial_state,
)
from ffstwin.sim.actuators.hydraulic import kernel as ehv_kernel

P = EhvActuatorParams()
PS, BETA, AP, VC = 2e7, 1.5e9, 645e-6, 32.25e-6
KQ = 0.611 * math.sqrt(2 / 867.0)  # Cd sqrt(2/rho)
W, C, XLIM, ISAT = 2e-3, 1e-6, 1e-3, 0.1332
WN, ZETA = 534.0, 0.48


@pytest.fixture(autouse=True)
def kernel(kernel_mode):
    return kernel_mode


def step(state, command, x=0.0, v=0.0, row=None, dt=1e-4):
    out = np.empty(N_STATE)
    code = ehv_kernel.advance_actuator(
        state.copy(), out, command, x, v, P.packed() if row is None else row, dt
    )
    return code, out


def test_orifice_derivative_is_the_derivative_of_its_flow():
    """d q / d dp of the regularised orifice against a central difference (relative 1e-6:
    the difference's truncation error at h = 1e-4 dp is ~1e-8), and q -> K a sqrt(dp) in the
    turbulent limit dp >> p_cr (the orifice equation, Eq 4)."""
    k_area, pcr = 2.3e-6, 3e4
    for dp in (-5e6, -2e4, 0.0, 1e3, 4e4, 2e7):
        h = max(abs(dp), pcr) * 1e-4
        up = ehv_kernel._orifice(k_area, dp + h, pcr)[0]
        down = ehv_kernel._orifice(k_area, dp - h, pcr)[0]
        assert ehv_kernel._orifice(k_area, dp, pcr)[1] == pytest.approx(
            (up - down) / (2 * h), rel=1e-6
        )
    q = ehv_kernel._orifice(k_area, 2e7, pcr)[0]
    assert q == pytest.approx(k_area * math.sqrt(2e7), rel=1e-5)  # (1 + (pcr/dp)^2)^-1/4


def _chamber_rates(pa, pb, xs, position, velocity, row):
    """Eq 4-9 written out from the thesis (not the kernel): dpA/dt, dpB/dt."""
    ps, pr = row[ehv_kernel._PS], row[ehv_kernel._PR]
    kq, pcr, w, c = row[ehv_kernel._KQ], row[ehv_kernel._PCR], W, C
    gi, ge = row[ehv_kernel._GI], row[ehv_kernel._GE]

    def q(area, dp):
        return kq * area * dp / (dp * dp + pcr * pcr) ** 0.25

    wide, narrow = w * math.hypot(xs, c), w * c
    a_pa, a_at = (wide, narrow) if xs >= 0 else (narrow, wide)  # P->A and A->T areas
    flow_a = q(a_pa, ps - pa) - q(a_at, pa - pr)  # into A
    flow_b = q(a_pa, pb - pr) - q(a_at, ps - pb)  # out of B
    va, vb = VC + AP * position, VC - AP * position
    leak = gi * (pa - pb)
    return np.array(
        [
            BETA / va * (flow_a - AP * velocity - leak - ge * pa),
            BETA / vb * (-flow_b + AP * velocity + leak - ge * pb),
        ]
    )


@pytest.mark.parametrize(
    "spool, pa, pb, x, v",
    [(4e-4, 6e6, 1.2e7, 0.01, 0.05), (-7e-4, 1.5e7, 3e6, -0.02, -0.2), (2e-6, 1e7, 1e7, 0, 0)],
)
def test_one_substep_is_the_linearly_implicit_euler_step(spool, pa, pb, x, v):
    """A single sub-step of a held spool (current at its position, its velocity 0) is
    p + h (I - h J)^-1 f(p), f from Eq 4-9 above at the sub-step's midpoint volumes and J its
    finite-difference Jacobian; leakage resistances low enough to count. Relative 1e-6: the
    Jacobian's difference error (~1e-7 of its entries) over a step where h J ~ 10."""
    cylinder = CylinderParams(internal_leakage_resistance=5e11, external_leakage_resistance=2e12)
    supply = HydraulicSupplyParams(return_pressure=1e5)
    params = EhvActuatorParams(supply=supply, cylinder=cylinder, substeps=1)
    row = params.packed()
    dt = 2e-4
    state = initial_state(params)
    state[STATE["spool_position"]] = spool
    state[STATE["spool_velocity"]] = 0.0
    state[STATE["pressure_a"]], state[STATE["pressure_b"]] = pa, pb
    command = spool / XLIM * ISAT  # holds the spool where it is
    code, out = step(state, command, x, v, row, dt)
    assert code == 0 and out[STATE["spool_position"]] == pytest.approx(spool, rel=1e-12)
    mid = x + 0.5 * v * dt
    p0 = np.array([pa, pb])
    f = _chamber_rates(pa, pb, spool, mid, v, row)
    jac = np.empty((2, 2))
    for j in range(2):
        e = np.zeros(2)
        e[j] = 10.0
        jac[:, j] = (
            _chamber_rates(*(p0 + e), spool, mid, v, row)
            - _chamber_rates(*(p0 - e), spool, mid, v, row)
        ) / 20.0
    expected = p0 + dt * np.linalg.solve(np.eye(2) - dt * jac, f)
    got = out[[STATE["pressure_a"], STATE["pressure_b"]]]
    np.testing.assert_allclose(got - p0, expected - p0, rtol=1e-6)
    force = AP * (got[0] - got[1])
    assert out[STATE["piston_force"]] == pytest.approx(force, rel=1e-12)


def test_blocked_piston_bridge_with_a_return_pressure():
    """QA = 0 through the bridge at xv = c: (sqrt2 w c)^2 (Ps - pA) = (w c)^2 (pA - Pr), so
    pA = Pr + (Ps - Pr) 2/3 (a hand calculation); and the mirror spool -c gives
    pA = Pr + (Ps - Pr) / 3. Relative 1e-4: the regularisation shifts it by less."""
    pr = 2e6
    params = EhvActuatorParams(supply=HydraulicSupplyParams(return_pressure=pr))
    row = params.packed()
    for xv, share in ((C, 2 / 3), (-C, 1 / 3)):
        s = initial_state(params)
        s[STATE["spool_position"]] = xv
        for _ in range(20000):
            code, s = step(s, xv / XLIM * ISAT, row=row, dt=1e-3)
            assert code == 0
        assert s[STATE["pressure_a"]] == pytest.approx(pr + (PS - pr) * share, rel=1e-4)
        assert s[STATE["pressure_b"]] == pytest.approx(pr + (PS - pr) * (1 - share), rel=1e-4)
        qa, qb = np.empty(1), np.empty(1)
        ehv_kernel.valve_flows_kernel(
            np.array([xv]), s[[STATE["pressure_a"]]], s[[STATE["pressure_b"]]], row, qa, qb
        )
        # settled: no flow into A or out of B, to the leakage's 1e-13 m^3/s ~ 1e-9 of full
        assert abs(qa[0]) < 1e-12 and abs(qb[0]) < 1e-12


def test_spool_free_and_forced_response_are_the_second_order_solution():
    """Eq 2 from rest and from a moving spool, at a step the row's propagators were not
    packed for (the kernel then computes them): x(t) of the damped second order in closed
    form, to 1e-9 relative of the travel (exact propagators, rounding only)."""
    wd = WN * math.sqrt(1 - ZETA**2)
    sigma = ZETA * WN
    row = P.packed(1e-4)  # propagators for h = 2.5e-5; the steps below are 3e-5 / 4
    s = initial_state(P)
    v0 = 0.2  # m/s, a spool released moving at zero current
    s[STATE["spool_velocity"]] = v0
    t = 0.0
    for _ in range(40):
        code, s = step(s, 0.0, row=row, dt=3e-5)
        t += 3e-5
        expect = v0 / wd * math.exp(-sigma * t) * math.sin(wd * t)
        assert s[STATE["spool_position"]] == pytest.approx(expect, abs=1e-9 * XLIM)
    s = initial_state(P)
    u = 0.5 * XLIM
    t = 0.0
    for _ in range(40):
        code, s = step(s, 0.5 * ISAT, row=row, dt=3e-5)
        t += 3e-5
        e = math.exp(-sigma * t) * (math.cos(wd * t) + sigma / wd * math.sin(wd * t))
        assert s[STATE["spool_position"]] == pytest.approx(u * (1 - e), abs=1e-9 * XLIM)


def test_voltage_drive_coil_and_spool_are_one_linear_system():
    """Voltage drive: L di/dt = V - R i (Eq 1) feeding the spool (Eq 2), against scipy's
    lsim of the same three-state linear system. 2e-4 of the travel: the kernel holds the
    sub-step's mean current on the spool (second order in h = 2.5e-5 s against the coil's
    L/R)."""
    valve = dataclasses.replace(ServoValveParams(), drive="voltage")
    params = EhvActuatorParams(valve=valve)
    row = params.packed(1e-4)
    r, ell = valve.coil_resistance, valve.coil_inductance
    kx = XLIM / ISAT
    a = np.array([[-r / ell, 0, 0], [0, 0, 1], [WN**2 * kx, -(WN**2), -2 * ZETA * WN]])
    b = np.array([[1 / ell], [0], [0]])
    system = signal.StateSpace(a, b, np.eye(3), np.zeros((3, 1)))
    volts = 0.3 * ISAT * r
    n = 60
    t = np.arange(n + 1) * 1e-4
    _, y, _ = signal.lsim(system, np.full(n + 1, volts), t)
    s = initial_state(params)
    for k in range(1, n + 1):
        code, s = step(s, volts, row=row)
        assert code == 0
        assert s[STATE["coil_current"]] == pytest.approx(y[k, 0], rel=1e-9)  # exact for Eq 1
        assert s[STATE["spool_position"]] == pytest.approx(y[k, 1], abs=2e-4 * XLIM)


def test_spool_stops_hold_it_and_release_it_at_once():
    """A drive beyond the travel parks the spool on the stop, its velocity zeroed only while
    it presses outward; a reversed drive moves it off the stop in the next sub-step."""
    for sign in (1.0, -1.0):
        s = initial_state(P)
        for _ in range(30):
            code, s = step(s, sign * 3 * ISAT)
        assert s[STATE["spool_position"]] == sign * XLIM
        assert s[STATE["spool_velocity"]] == 0.0
        code, s = step(s, -sign * ISAT, dt=2.5e-5)
        assert sign * s[STATE["spool_position"]] < XLIM
        assert sign * s[STATE["spool_velocity"]] < 0.0


def test_anti_cavitation_check_valves_hold_a_drawn_chamber_at_return_pressure():
    """The drag that cavitates chamber B (status 3) with the check valves in leaves B at
    P_r exactly and the step valid."""
    pr = 1e5
    supply = HydraulicSupplyParams(return_pressure=pr)
    plain = EhvActuatorParams(supply=supply)
    valved = dataclasses.replace(plain, anti_cavitation=True)
    s = initial_state(plain)
    assert step(s, 0.0, 0.0, -0.4, plain.packed(), 1e-3)[0] == 3
    code, out = step(s, 0.0, 0.0, -0.4, valved.packed(), 1e-3)
    assert code == 0 and out[STATE["pressure_b"]] == pr
    code, out = step(s, 0.0, 0.0, 0.4, valved.packed(), 1e-3)  # and chamber A the other way
    assert code == 0 and out[STATE["pressure_a"]] == pr


@pytest.mark.filterwarnings("ignore:invalid value encountered:RuntimeWarning")  # the inf state
def test_implicit_damping_adds_its_force_and_inputs_are_checked():
    """The force is A (pA - pB) + D v (the damping MuJoCo integrates implicitly); a
    non-finite input is status 1 with the state handed back unchanged, a non-finite state
    status 5."""
    damped = EhvActuatorParams(implicit_damping=3e4)
    s = initial_state(damped)
    code, out = step(s, 0.0, 0.0, 0.01, damped.packed(), 1e-5)
    dp = out[STATE["pressure_a"]] - out[STATE["pressure_b"]]
    assert out[STATE["piston_force"]] == pytest.approx(AP * dp + 3e4 * 0.01, rel=1e-12)
    s[STATE["pressure_a"]] = 7e6
    code, out = step(s, math.nan)
    assert code == 1 and np.array_equal(out, s)
    bad = s.copy()
    bad[STATE["spool_velocity"]] = math.inf
    assert step(bad, 0.0)[0] == 5


def test_vectorised_advance_reports_the_first_failing_actuator():
    """``advance`` returns -1 when every actuator steps, else the first failing index (0 too)."""
    n = 3
    states = np.tile(initial_state(P), (n, 1))
    params = np.tile(P.packed(), (n, 1))
    out, codes = np.empty_like(states), np.empty(n, dtype=np.int64)
    args = (np.zeros(n), np.zeros(n))
    assert ehv_kernel.advance(states, out, *args, np.zeros(n), params, 1e-4, codes) == -1
    for failing, expect in (([0, 2], 0), ([1, 2], 1)):
        velocities = np.zeros(n)
        velocities[failing] = math.nan
        first = ehv_kernel.advance(states, out, *args, velocities, params, 1e-4, codes)
        assert first == expect and codes[failing].tolist() == [1, 1]
