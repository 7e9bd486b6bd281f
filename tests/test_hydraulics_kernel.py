"""Hand-checkable physics of the EHV kernel (no MuJoCo), each check run on the compiled kernel
and on its Python source (``py_func``: what coverage and mutation testing can see)."""

import math

import numpy as np
import pytest

from ffstwin.sim.actuators.hydraulic import (
    N_STATE,
    STATE,
    EhvActuatorParams,
    ServoValveParams,
    advance,
    advance_actuator,
    initial_state,
)
from ffstwin.sim.actuators.hydraulic import kernel as ehv_kernel

P = EhvActuatorParams()
ROW = P.packed()
PS = 2e7
K = 0.611 * math.sqrt(2 / 867.0)  # Cd sqrt(2/rho), App B "Ko = 0.0293"
W, C, XLIM, ISAT = 2e-3, 1e-6, 1e-3, 0.1332
BETA, VC, AP = 1.5e9, 32.25e-6, 645e-6


@pytest.fixture(autouse=True)
def kernel(kernel_mode):
    """Every test of this module once on the compiled kernel and once on its Python source
    (conftest.kernel_mode)."""
    return kernel_mode


def valve_flows(spool_position, pressure_a, pressure_b, row):
    """The kernel's own Eq 4-7 at one spool position (the swapped one per kernel_mode)."""
    qa, qb = np.empty(1), np.empty(1)
    ehv_kernel.valve_flows_kernel(
        np.array([spool_position]), np.array([pressure_a]), np.array([pressure_b]), row, qa, qb
    )
    return qa[0], qb[0]


def step(*args):
    return ehv_kernel.advance_actuator(*args)  # looked up per call: the swapped one


def run(state, command, x=0.0, v=0.0, dt=1e-4, n=1, row=ROW):
    s = state.copy()
    out = np.empty(N_STATE)
    for _ in range(n):
        code = step(s, out, command, x, v, row, dt)
        assert code == 0
        s[:] = out
    return s


def held_spool(xv):
    """A state with the spool parked at xv and the command that keeps it there."""
    s = initial_state(P)
    s[STATE["spool_position"]] = xv
    return s, xv / XLIM * ISAT


def test_null_current_no_flow_equal_pressures():
    s = run(initial_state(P), 0.0, n=5000)
    assert s[STATE["spool_position"]] == 0.0
    assert s[STATE["pressure_a"]] == s[STATE["pressure_b"]]
    # R_e = 1e20 Pa s/m^3 drains 1e-13 m^3/s per chamber; against the null bridge's
    # conductance (~2e-14 m^3/s/Pa) that settles both chambers ~5 Pa below Ps/2.
    assert s[STATE["pressure_a"]] == pytest.approx(PS / 2, abs=20.0)
    assert s[STATE["piston_force"]] == 0.0
    qa, qb = valve_flows(0.0, PS / 2, PS / 2, ROW)
    assert abs(qa) < 1e-20 and abs(qb) < 1e-20  # null at Ps/2: the bridge's equal terms cancel


def test_blocked_piston_steady_pressures_match_orifice_bridge():
    # Spool at xv = c: metering areas w*sqrt(2)*c (P->A) and w*c (A->T). With no piston
    # motion, QA = 0 gives A_a^2 (Ps - pA) = A_b^2 pA (Eq 3-4): pA = Ps * 2/3.
    s, cmd = held_spool(C)
    s = run(s, cmd, dt=1e-3, n=20000)
    pa = s[STATE["pressure_a"]]
    assert pa == pytest.approx(PS * 2 / 3, rel=1e-4)  # regularisation shifts it by < 1e-4
    flow_a, _ = valve_flows(C, pa, s[STATE["pressure_b"]], ROW)
    bridge = K * W * C * math.sqrt(pa)  # steady P->A->T flow through the bridge, Eq 3
    # steady: flow_a feeds only chamber A's leakage (R_e: 1.3e-13 m^3/s, and R_i's) of the
    # ~2e-7 m^3/s bridge flow (measured 9.3e-7 of it)
    assert abs(flow_a) < 1e-6 * bridge


def test_initial_pressure_rise_is_beta_over_vc_times_flow():
    xv = 0.2e-3
    s, cmd = held_spool(xv)
    dt = 1e-8
    s1 = run(s, cmd, dt=dt)
    q = K * W * math.hypot(xv, C) * math.sqrt(PS / 2) - K * W * C * math.sqrt(
        PS / 2
    )  # Eq 4-5 at pA = Ps/2
    # the kernel's regularised law, not Eq 4-5's sqrt: p_cr^2 / (4 dp^2) = 2.6e-5 at Ps/2
    assert (s1[STATE["pressure_a"]] - PS / 2) / dt == pytest.approx(BETA / VC * q, rel=1e-4)
    assert (s1[STATE["pressure_b"]] - PS / 2) / dt == pytest.approx(-BETA / VC * q, rel=1e-4)


def test_moving_piston_volume_term():
    # Spool null, piston pushed into B at v: dpB/dt = beta/Vc * Ap v (Eq 9), dpA/dt = -same.
    v = 0.01
    s1 = run(initial_state(P), 0.0, v=v, dt=1e-8)
    # one 1e-8 s step moves 3 Pa: its rounding on 1e7 Pa is 6e-10, the null bridge's
    # counter-flow at 3 Pa 1e-8 of A_p v (measured 2e-8)
    assert (s1[STATE["pressure_b"]] - PS / 2) / 1e-8 == pytest.approx(BETA / VC * AP * v, rel=1e-6)
    assert (s1[STATE["pressure_a"]] - PS / 2) / 1e-8 == pytest.approx(-BETA / VC * AP * v, rel=1e-6)


def test_spool_step_is_second_order_and_limited():
    # Eq 2: exact 2nd-order response; peak at pi/wd with overshoot exp(-zeta pi/sqrt(1-zeta^2)).
    wn, z = 534.0, 0.48
    cmd = 0.02  # 15 % of I_sat, far from the stop
    s = initial_state(P)
    dt = 1e-5
    t_peak = math.pi / (wn * math.sqrt(1 - z * z))
    s = run(s, cmd, dt=dt, n=int(round(t_peak / dt)))
    final = XLIM * cmd / ISAT
    assert s[STATE["spool_position"]] == pytest.approx(
        final * (1 + math.exp(-z * math.pi / math.sqrt(1 - z * z))), rel=1e-5
    )  # exact steps; n rounds t_peak by 0.4 dt, at zero slope: O((0.4 wd dt)^2) ~ 1e-6
    s = run(initial_state(P), 0.5, n=200)  # 0.5 A >> I_sat
    assert s[STATE["spool_position"]] == XLIM


def test_voltage_drive_coil_time_constant():
    # Eq 1: I(t) = V/R (1 - exp(-t R/L)); after one L/R = 5.9 ms, 63.2 % of V/R.
    p = EhvActuatorParams(valve=ServoValveParams(drive="voltage")).packed()
    tau = 0.59 / 100.0
    s = run(initial_state(P), 5.0, dt=tau / 100, n=100, row=p)
    # the coil sub-step is the exact exponential: 100 of them, rounding only
    assert s[STATE["coil_current"]] == pytest.approx(5.0 / 100.0 * (1 - math.exp(-1)), rel=1e-9)


def test_reversed_current_mirrors_state():
    a = run(initial_state(P), 0.05, v=0.02, n=300)
    b = run(initial_state(P), -0.05, v=-0.02, n=300)
    # mirrored arithmetic: rounding only; the force is a ~1e7 Pa difference: cancellation
    assert b[STATE["spool_position"]] == pytest.approx(-a[STATE["spool_position"]], rel=1e-12)
    assert b[STATE["pressure_a"]] == pytest.approx(a[STATE["pressure_b"]], rel=1e-12)
    assert b[STATE["piston_force"]] == pytest.approx(-a[STATE["piston_force"]], rel=1e-9)


def test_vectorised_advance_matches_single_and_reports_first_failure():
    n = 3
    states = np.tile(initial_state(P), (n, 1))
    out = np.empty_like(states)
    params = np.tile(ROW, (n, 1))
    codes = np.zeros(n, dtype=np.int64)
    commands = np.array([0.01, -0.02, 0.0])
    first = advance(
        states, out, commands, np.zeros(n), np.array([0.0, 0.0, math.nan]), params, 1e-4, codes
    )
    assert first == 2 and list(codes) == [0, 0, 1]
    single = np.empty(N_STATE)
    step(states[0], single, 0.01, 0.0, 0.0, ROW, 1e-4)
    np.testing.assert_array_equal(out[0], single)


def test_out_of_range_pressure_and_volume_are_reported():
    out = np.empty(N_STATE)
    s = initial_state(P)
    # a piston dragged out of chamber B far faster than the valve can fill it: cavitation
    assert step(s, out, 0.0, 0.0, -5.0, ROW, 1e-3) == 3
    # both chambers at Ps, piston pushed into B: pB above 1.5 Ps while pA stays positive
    s[STATE["pressure_a"]] = s[STATE["pressure_b"]] = PS
    assert step(s, out, 0.0, 0.0, 0.4, ROW, 1e-3) == 4
    assert out[STATE["pressure_a"]] > 0
    # beyond the 50 mm oil column
    assert step(s, out, 0.0, 0.051, 0.0, ROW, 1e-4) == 2


@pytest.mark.parametrize("kernel", ["both"])  # once, not per kernel: it compares the two
def test_the_compiled_kernel_is_its_python_source(kernel):
    """A random drive (current, piston position and velocity, the voltage drive too): the
    compiled kernel and its Python source agree to 1e-12 relative (the compiled code's libm
    may differ from Python's by an ulp in exp/sin/cos)."""
    python = getattr(advance_actuator, "py_func", advance_actuator)  # njit is identity w/o JIT
    rng = np.random.default_rng(11)
    for row in (ROW, EhvActuatorParams(valve=ServoValveParams(drive="voltage")).packed()):
        a, b = initial_state(P), initial_state(P)
        out_a, out_b = np.empty(N_STATE), np.empty(N_STATE)
        for _ in range(400):
            u = (rng.uniform(-0.2, 0.2), rng.uniform(-0.02, 0.02), rng.uniform(-0.05, 0.05))
            code_a = advance_actuator(a, out_a, *u, row, 1e-4)
            code_b = python(b, out_b, *u, row, 1e-4)
            assert code_a == code_b
            # atol for the states that cross zero (spool, velocities): ulps of their terms
            np.testing.assert_allclose(out_a, out_b, rtol=1e-12, atol=1e-12)
            a[:], b[:] = out_a, out_b
