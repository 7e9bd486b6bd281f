"""The electric jack (thesis section 11): its sizing against hand calculations and the
REFERENCES' figures, its kernel against the closed forms it must reproduce and against scipy's
Radau on the same equations."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from ffstwin.errors import ParameterError
from ffstwin.sim.actuators.electric import (
    ELECTRIC_PARAM,
    ELECTRIC_STATE,
    N_ELECTRIC_STATE,
    BallScrewParams,
    BrushlessMotorParams,
    CushionParams,
    ElectricJackParams,
    ServoDriveParams,
)
from ffstwin.sim.actuators.electric.kernel import POWER_BLEND, advance_electric
from ffstwin.sim.studies.electric_sizing import (
    SIMPLY_SUPPORTED,
    critical_speed,
    jack_sizing,
)

DT = 5e-4  # s, the motion base's physics step
S = ELECTRIC_STATE


def _run(params, command, rod, steps, state=None, dt=DT):
    """The kernel over ``steps`` physics steps; ``command(k)`` [A], ``rod(k)`` -> (x, v)."""
    row = params.packed() if isinstance(params, ElectricJackParams) else params
    s = np.zeros(N_ELECTRIC_STATE) if state is None else state.copy()
    new = np.zeros_like(s)
    out = np.zeros((steps, N_ELECTRIC_STATE))
    for k in range(steps):
        x, v = rod(k)
        assert advance_electric(s, new, command(k), x, v, row, dt) == 0
        s[:] = new
        out[k] = s
    return out


# ----------------------------------------------------------------------------- sizing
def test_critical_speed_is_the_references_whirling_speed():
    # REFERENCES: a 50 mm screw over a 1.5 m free span whirls at 2680 rpm simply supported and
    # 4190 rpm fixed-supported (Euler-Bernoulli, steel)
    assert critical_speed(0.05, 1.5, SIMPLY_SUPPORTED) == pytest.approx(2680.0, rel=2e-3)
    assert critical_speed(0.05, 1.5) == pytest.approx(4190.0, rel=2e-3)


def test_motor_torque_and_speed_through_the_screw_are_the_hand_figures():
    # REFERENCES: 50 kN at 1.5 m/s needs 2810 rpm / 283 N m at a 32 mm lead (eta 0.9) and
    # 1800 rpm / 442 N m at 50 mm
    for lead, rpm, torque in ((0.032, 2810.0, 283.0), (0.050, 1800.0, 442.0)):
        assert 1.5 / lead * 60.0 == pytest.approx(rpm, rel=2e-3)
        assert 50e3 * lead / (2 * math.pi * 0.9) == pytest.approx(torque, rel=2e-3)
    p = ElectricJackParams(screw=BallScrewParams(lead=0.032))
    assert p.rotor_mass == pytest.approx(0.025 * (2 * math.pi / 0.032) ** 2)  # J (2 pi/L)^2
    # the REFERENCES' 0.01 kg m^2 at 32 mm: 386 kg
    assert 0.01 * (2 * math.pi / 0.032) ** 2 == pytest.approx(386.0, rel=2e-3)


def test_the_default_jack_covers_the_rated_envelope_with_margins():
    z = jack_sizing()
    # the static load and the peak of the rated corners, by the same kinematics as the
    # hydraulic base's sizing (21.4 kN a jack; the worst corner 84 kN)
    assert z.static_force == pytest.approx(21.4e3, rel=0.01)
    assert 60e3 < z.peak_force < 100e3
    assert z.peak_motor_force > z.peak_force  # the rotor's own inertia and the nut's friction
    assert z.peak_current < 0.9 * z.current_limit
    assert z.back_emf_at_peak < z.voltage_limit  # the speed-torque corner is reachable
    assert z.critical_speed_use < 0.8  # the usual 80 % of the whirling speed
    assert z.dn_value <= 150_000
    assert z.cushion_energy > 1.5 * z.leg_kinetic_energy
    # holding the payload costs copper loss only: (T / K_m)^2 (REFERENCES: 0.9-9.6 kW for six
    # motors at K_m 10..3 N m/sqrt(W))
    km = ElectricJackParams().motor.motor_constant
    assert z.holding_copper_loss == pytest.approx((z.motor_holding_torque / km) ** 2)
    assert 900.0 < 6 * z.holding_copper_loss < 9600.0


@pytest.mark.parametrize(
    "make, field",
    [
        (lambda: BrushlessMotorParams(torque_constant=-1.0), "torque_constant"),
        (lambda: BrushlessMotorParams(winding_resistance=math.nan), "winding_resistance"),
        (lambda: BrushlessMotorParams(cogging_cycles=0), "cogging_cycles"),
        (lambda: ServoDriveParams(efficiency=1.5), "efficiency"),
        (lambda: BallScrewParams(lead=0.0), "lead"),
        (lambda: BallScrewParams(breakaway_friction=100.0), "breakaway_friction"),
        (lambda: BallScrewParams(root_diameter=0.1), "root_diameter"),
        (lambda: CushionParams(start=-0.1), "start"),
        (lambda: ElectricJackParams(nominal_bus_voltage=100.0), "nominal_bus_voltage"),
        (lambda: ElectricJackParams(motor="fast"), "motor"),
    ],
)
def test_a_bad_parameter_is_refused_by_name(make, field):
    with pytest.raises(ParameterError, match=field):
        make()


def test_the_packed_row_fits_the_actuator_rows_model_slots():
    from ffstwin.sim.actuators.layout import MODEL_PARAM_SIZE

    assert len(ELECTRIC_PARAM) <= MODEL_PARAM_SIZE
    row = ElectricJackParams().packed()
    assert np.all(np.isfinite(row))


# ----------------------------------------------------------------------------- kernel
def test_the_current_loop_is_the_first_order_lag_of_its_bandwidth():
    # rod and rotor held (a step command well inside the voltage limit): i(t) = I (1 - e^-wt)
    p = ElectricJackParams(screw=BallScrewParams(coulomb_friction=0.0, breakaway_friction=1e6))
    out = _run(p, lambda k: 20.0, lambda k: (0.0, 0.0), 20)
    t = DT * np.arange(1, 21)
    w = 2 * math.pi * p.drive.current_bandwidth
    np.testing.assert_allclose(out[:, S["motor_current"]], 20.0 * (1 - np.exp(-w * t)),
                               rtol=1e-12, atol=1e-12)  # fmt: skip


def test_back_emf_caps_the_current_at_speed():
    # the rod (and the rotor on its stiff screw) driven at 1.55 m/s: the winding can take
    # only (V - K_e' v) / R of the 350 A asked for
    p = ElectricJackParams()
    v = 1.55
    start = np.zeros(N_ELECTRIC_STATE)
    start[S["rotor_position"]], start[S["rotor_velocity"]] = -0.3, v  # moving with the rod
    out = _run(p, lambda k: 350.0, lambda k: (-0.3 + v * k * DT, v), 400, state=start)
    ke = p.motor.torque_constant * p.screw.force_per_torque
    # (the rotor rings on the screw about the rod's speed; the limit takes its velocity now)
    assert out[-200:, S["rotor_velocity"]].mean() == pytest.approx(v, rel=5e-3)
    vr = out[-1, S["rotor_velocity"]]
    expected = (p.drive.voltage_limit - ke * vr) / p.motor.winding_resistance
    # (the limit sees the rotor's velocity of the sub-step before: 1 mm/s is 3.5 A here)
    assert out[-1, S["motor_current"]] == pytest.approx(expected, rel=5e-3)
    assert out[-1, S["motor_current"]] < 0.75 * 350.0


def test_a_held_load_neither_creeps_nor_chatters():
    # the rod held, the motor pushing 21.4 kN: the rotor settles on the screw's compliance
    # and stays (dry friction set-valued: exactly still)
    p = ElectricJackParams()
    i = 21.4e3 / p.force_per_current
    out = _run(p, lambda k: i, lambda k: (0.0, 0.0), 4000)
    late = out[2000:]
    # (it comes to rest on the breakaway's edge from above: 5e-17 m/s, 2e-20 m a sub-step,
    # below the position's last bit)
    assert np.max(np.abs(late[:, S["rotor_velocity"]])) < 1e-12
    assert np.ptp(late[:, S["rotor_position"]]) == 0.0
    assert np.ptp(late[:, S["rod_force"]]) < 1e-6
    # the force: within the breakaway of K_t' i over the screw's efficiency at rest
    mean_eff = 0.5 * (1 / p.screw.forward_efficiency + p.screw.backdrive_efficiency)
    f = late[-1, S["rod_force"]]
    cogging = p.motor.cogging_torque * p.screw.force_per_torque
    assert abs(f * mean_eff - 21.4e3) <= p.screw.breakaway_friction + cogging
    # holding costs R i^2 (the copper_energy state; the electrical input is the same once the
    # inductance is charged)
    watts = (late[-1, S["copper_energy"]] - late[0, S["copper_energy"]]) / (DT * 1999)
    assert watts == pytest.approx(p.motor.winding_resistance * i * i, rel=1e-9)


def test_the_brake_holds_a_load_with_the_drive_off():
    # the drive off, the brake applied, the rotor wound 80 um onto the screw (21.6 kN): it
    # stays where it is
    p = ElectricJackParams()
    row = p.packed()
    row[ELECTRIC_PARAM["drive_enabled"]] = 0.0
    row[ELECTRIC_PARAM["brake_command"]] = 1.0
    s0 = np.zeros(N_ELECTRIC_STATE)
    s0[S["rotor_position"]] = 8e-5
    s0[S["brake"]] = 1.0
    out = _run(row, lambda k: 300.0, lambda k: (0.0, 0.0), 2000, state=s0)
    assert np.all(out[:, S["motor_current"]] == 0.0)  # no current with the drive off
    assert np.all(out[:, S["rotor_position"]] == 8e-5)
    assert out[-1, S["rod_force"]] == pytest.approx(p.screw.axial_stiffness * 8e-5)
    # released, the same load back-drives the screw
    row[ELECTRIC_PARAM["brake_command"]] = 0.0
    out = _run(row, lambda k: 0.0, lambda k: (0.0, 0.0), 2000, state=out[-1])
    assert out[-1, S["brake"]] < 1e-6
    assert abs(out[-1, S["rotor_position"]]) < 2e-5


def test_the_cushion_is_hunt_crossley_beyond_its_start():
    p = ElectricJackParams()
    c = p.cushion
    row = p.packed()
    s = np.zeros(N_ELECTRIC_STATE)
    s[S["rotor_position"]] = 0.56  # the rotor with the rod: no screw force
    new = np.zeros_like(s)
    assert advance_electric(s, new, 0.0, 0.56, 0.0, row, DT) == 0
    d = 0.56 - c.start
    assert new[S["rod_force"]] == pytest.approx(-c.stiffness * d**1.5, rel=1e-6)
    # moving into it: more; moving out fast: never a pull
    assert advance_electric(s, new, 0.0, 0.56, 0.5, row, DT) == 0
    assert new[S["rod_force"]] < -c.stiffness * d**1.5
    s[S["rotor_position"]] = -0.56
    assert advance_electric(s, new, 0.0, -0.56, 0.0, row, DT) == 0
    assert new[S["rod_force"]] == pytest.approx(c.stiffness * d**1.5, rel=1e-3)


def test_a_non_finite_input_is_status_1():
    p = ElectricJackParams().packed()
    s = np.zeros(N_ELECTRIC_STATE)
    assert advance_electric(s, s.copy(), math.nan, 0.0, 0.0, p, DT) == 1
    assert advance_electric(s, s.copy(), 1.0, math.inf, 0.0, p, DT) == 1


def _reference(params: ElectricJackParams, current, rod, t_end):
    """scipy Radau on the kernel's equations with the dry friction left out (a slipping jack)
    and the command held over each physics step as the kernel holds it."""
    m, d, s = params.motor, params.drive, params.screw
    n = s.force_per_torque
    kf = ke = m.torque_constant * n
    mr = m.rotor_inertia * n * n
    wc = 2 * math.pi * d.current_bandwidth
    fcog, kcog = m.cogging_torque * n, m.cogging_cycles * n
    visc = s.viscous_friction + m.viscous_damping * n * n

    def f(t, y):
        i, xm, vm = y
        x, v = rod(t)
        i_ref = current(math.floor(t / DT + 1e-9) * DT)
        fs = s.axial_stiffness * (xm - x) + s.axial_damping * (vm - v)
        blend = 0.5 * (1 + math.tanh(fs * vm / POWER_BLEND))
        eff = s.backdrive_efficiency + (1 / s.forward_efficiency - s.backdrive_efficiency) * blend
        acc = (kf * i - fcog * math.sin(kcog * xm) - eff * fs - visc * vm) / mr
        return [wc * (i_ref - i), vm, acc]

    del ke
    x0, v0 = rod(0.0)
    return solve_ivp(f, (0.0, t_end), [0.0, x0, v0], method="DOP853", rtol=1e-9, atol=1e-12,
                     max_step=DT / 2, dense_output=True)  # fmt: skip


def test_the_kernel_follows_radau_on_the_same_equations():
    # a frictionless screw (the set-valued dry friction has no smooth reference), a 2 Hz rod
    # motion of 20 mm and a 3 Hz current that rings the rotor on the screw (~100 Hz), the
    # efficiency switching with each power reversal: over 0.2 s the rotor within 1e-3 of its
    # range (measured 1.5e-5) and the screw's force within 1 % (measured 0.48 %: the kernel
    # moves the rod at the step's initial velocity, 1/2 a dt^2 k_s = 108 N off the sine)
    p = ElectricJackParams(screw=BallScrewParams(coulomb_friction=0.0, breakaway_friction=0.0))

    def rod(t):
        w = 2 * math.pi * 2.0
        return 0.02 * math.sin(w * t), 0.02 * w * math.cos(w * t)

    def current(t):
        return 40.0 * math.sin(2 * math.pi * 3.0 * t)

    steps = 400
    start = np.zeros(N_ELECTRIC_STATE)
    start[S["rotor_velocity"]] = rod(0.0)[1]  # the rotor moving with the rod, as Radau's
    out = _run(p, lambda k: current(k * DT), lambda k: rod(k * DT), steps, state=start)
    ref = _reference(p, current, rod, steps * DT)
    t = DT * np.arange(1, steps + 1)
    y = ref.sol(t)
    xm = out[:, S["rotor_position"]]
    assert np.max(np.abs(xm - y[1])) < 1e-3 * np.ptp(y[1])
    x = np.array([rod(tt)[0] for tt in t])
    v = np.array([rod(tt)[1] for tt in t])
    fs = p.screw.axial_stiffness * (y[1] - x) + p.screw.axial_damping * (y[2] - v)
    assert np.max(np.abs(out[:, S["rod_force"]] - fs)) < 0.01 * np.ptp(fs)
    np.testing.assert_allclose(out[:, S["motor_current"]], y[0], atol=0.01 * 40.0)


def test_the_electrical_energy_is_copper_plus_the_inductance_plus_the_back_emfs_work():
    # int v i dt = int R i^2 dt + L i^2 / 2 + int K_e' v_m i dt, with the rotor moving
    p = ElectricJackParams()
    ke = p.motor.torque_constant * p.screw.force_per_torque

    def rod(k):
        w = 2 * math.pi
        return 0.05 * math.sin(w * k * DT), 0.05 * w * math.cos(w * k * DT)

    out = _run(p, lambda k: 60.0 * math.sin(2 * math.pi * 1.5 * k * DT), rod, 2000)
    i, vm = out[:, S["motor_current"]], out[:, S["rotor_velocity"]]
    emf_work = np.sum(ke * vm * i) * DT  # (rectangle rule: the check's own 1 % tolerance)
    lhs = out[-1, S["electrical_energy"]]
    rhs = out[-1, S["copper_energy"]] + 0.5 * p.motor.winding_inductance * i[-1] ** 2 + emf_work
    assert lhs == pytest.approx(rhs, rel=0.01, abs=1.0)
