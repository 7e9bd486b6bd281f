"""The compiled control-loading loop ``column_sample`` (``ffstwin.controllers.column_kernel``)
called as a function, on the compiled code and on its Python source (conftest.kernel_mode),
with its parameter row packed by ``ColumnLoop.packed`` and synthetic measurements (no MuJoCo,
no native library). References: the analytic step response of Eq 24 (scipy.signal), the
static trim balance, hand calculations of the load cell, motion compensation and monitors'
trip times, scipy's lfilter for the compensation biquad, and the separately written Python
objects of ``ffstwin.controllers`` (feel models, followers, static compensation) that the
loop's docstring says it reproduces."""

import dataclasses
import math

import numpy as np
import pytest
from scipy import signal

from ffstwin.controllers import column_kernel as ck
from ffstwin.controllers.column_loop import COLUMN_PARAM, COLUMN_STATE, ColumnLoop
from ffstwin.controllers.feel import (
    FeelParams,
    ForwardAftFeel,
    NonlinearForces,
    SecondOrderFeel,
)
from ffstwin.controllers.followers import (
    DigitalServo,
    LqrFollower,
    PositionFollower,
    VelocityFollower,
)
from ffstwin.controllers.loadcell_monitor import LoadCellMonitorParams
from ffstwin.controllers.oscillation_monitor import OscillationMonitorParams

DT = 5e-4  # s, the loop's 2 kHz step
S = COLUMN_STATE
LEVER = 0.59 * 0.254  # alpha R_b [m] of the default FollowerGeometry
COL_V, COL_Q = 0, 0  # the column hinge's qvel and qpos addresses in the synthetic arrays


@pytest.fixture
def column_kernel(kernel_mode):
    """Each test once on the compiled loop and once on its Python source."""
    return kernel_mode


def _loop(feel=None, follower=None, loadcell="rigid", **kw):
    args = dict(
        feel=feel or SecondOrderFeel(),
        follower=follower or PositionFollower(),
        loadcell=loadcell,
        linkage_actuator=1,
        linkage_bias=(0.0, 0.0, 0.0),
        column_dof=COL_V,
        column_qpos=COL_Q,
        piston_mass_gear=0.0,
        loadcell_inertial=0.0,
        lever=LEVER,
        loadcell_filter=None,
        flow_per_spool=0.1,
    )
    args.update(kw)
    return ColumnLoop(**args)


class Column:
    """One loop's parameter row and state block, and a call of ``column_sample`` through the
    module attribute (the swapped one under kernel_mode)."""

    def __init__(self, loop, dt=DT):
        self.p = loop.packed(dt)
        self.s = np.zeros(len(COLUMN_STATE))
        self.dt = dt
        self.qpos, self.qvel = np.zeros(3), np.zeros(3)
        self.lengths, self.velocities = np.zeros(2), np.zeros(2)
        self.sensordata = np.zeros(3)

    def __call__(self, trim=0.0, piston=0.0, piston_rate=0.0, dp=0.0, spool=0.0,
                 spool_rate=0.0, cylinder_force=0.0):  # fmt: skip
        return ck.column_sample(
            self.p, self.s, trim, piston, piston_rate, dp, spool, spool_rate, self.qpos,
            self.qvel, self.lengths, self.velocities, cylinder_force, self.dt, self.sensordata,
        )  # fmt: skip

    def __getitem__(self, name):
        return self.s[S[name]]


def test_eq24_trim_step_is_the_analytic_second_order_and_balances_statically(column_kernel):
    """No load on the cell, a 50 N m trim step: the model angle follows the analytic step
    response of I d'' + B d' + G d = T (scipy.signal.step of T / (I s^2 + B s + G)), settles
    on the static balance T / G, and the position follower commands K (alpha R_b T / G - x_p)."""
    fp = FeelParams()
    col = Column(_loop())
    trim = 50.0
    n = 2000  # 1 s: the response decays as exp(-zeta wn t) = exp(-11.4 t)
    angle = np.empty(n)
    for k in range(n):
        col(trim=trim)
        angle[k] = col["feel_angle"]
    t = DT * np.arange(1, n + 1)
    _, y = signal.step(([trim], [fp.inertia, fp.damping, fp.spring_rate]), T=t)
    # the loop integrates backward Euler: a global error O(dt wn) = 0.8 % of the final angle
    np.testing.assert_allclose(angle, y, atol=0.01 * trim / fp.spring_rate)
    # at 1 s the transient is exp(-11.4) = 1e-5 of it: the static balance to 1e-4
    assert angle[-1] == pytest.approx(trim / fp.spring_rate, rel=1e-4)
    gain = PositionFollower().gain
    i = col(trim=trim, piston=1e-3)
    expected = gain * (LEVER * col["feel_angle"] - 1e-3)  # the follower's law at this angle
    assert i == pytest.approx(expected, rel=1e-12)  # one product, a few ulps
    assert abs(i) < 0.02  # inside the 20 mA limit
    # a piston 1 m off saturates the current at the valve's 20 mA, either side
    assert col(trim=trim, piston=-1.0) == 0.02
    assert col(trim=trim, piston=1.0) == -0.02


def test_the_load_cell_reading_by_hand(column_kernel):
    """Eq 35 by hand. Linkage: b0 + b1 L + b2 L' - m_lc alpha R_b theta'' with (10 N,
    -2e3 N/m, -50 N s/m), L = 0.01 m, L' = 0.2 m/s, m_lc alpha R_b = 3 kg m/rad and the column
    rate 0 -> 0.5 rad/s over the 0.5 ms step (1000 rad/s^2): 10 - 20 - 10 - 3000 = -3020 N.
    Rigid: m_p x_p'' - F_cyl less the same term, 2 x 1000 - 150 - 3000 = -1150 N; a fault's
    gain 0.5 and offset 7 N read 0.5 (-1150) + 7 = -568 N. The loop's torque alpha R_b F
    accelerates the model from rest at alpha R_b F / I (Eq 24)."""
    link = Column(
        _loop(loadcell="linkage", linkage_bias=(10.0, -2e3, -50.0), loadcell_inertial=3.0)
    )
    link.lengths[1], link.velocities[1] = 0.01, 0.2
    link.qvel[COL_V] = 0.5
    link()
    assert link["loadcell_force"] == pytest.approx(-3020.0, rel=1e-12)  # exact decimals
    assert link["last_column_rate"] == 0.5
    inertia = FeelParams().inertia
    # from rest the first step's acceleration is the torque over I: a few ulps
    assert link["feel_acceleration"] == pytest.approx(LEVER * -3020.0 / inertia, rel=1e-12)
    rigid = Column(_loop(piston_mass_gear=2.0, loadcell_inertial=3.0))
    rigid.qvel[COL_V] = 0.5
    rigid(cylinder_force=150.0)
    assert rigid["loadcell_force"] == pytest.approx(-1150.0, rel=1e-12)  # exact decimals
    faulty = Column(_loop(piston_mass_gear=2.0, loadcell_inertial=3.0))
    faulty.p[COLUMN_PARAM["loadcell_gain"]] = 0.5
    faulty.p[COLUMN_PARAM["loadcell_offset"]] = 7.0
    faulty.qvel[COL_V] = 0.5
    faulty(cylinder_force=150.0)
    assert faulty["loadcell_force"] == pytest.approx(-568.0, rel=1e-12)  # exact decimals


def test_the_motion_compensation_by_hand(column_kernel):
    """The cab's angular acceleration (its rate 0 -> 0.1 rad/s in a step: 200 rad/s^2) on the
    column's 0.2 kg m^2 adds 0.2 x 200 / (alpha R_b) to the cell's force; the pivot's specific
    force (f_x, f_z) = (1, 9.81) m/s^2 on the unbalance m r = (0.3, 0.1) kg m, with the column
    turned a quarter turn (m r turned to (r_x, r_z) = (0.1, -0.3)), adds its moment
    (r_z f_x - r_x f_z) / (alpha R_b) = (-0.3 x 1 - 0.1 x 9.81) / (alpha R_b).
    The reading stored is the cell's (0); the model is driven by the sum."""
    col = Column(
        _loop(motion_dof=1, motion_inertia=0.2, pivot_accelerometer=0, unbalance=(0.3, 0.1))
    )
    col.qvel[1] = 0.1
    col.qpos[COL_Q] = math.pi / 2
    col.sensordata[:] = (1.0, 0.0, 9.81)
    col()
    force = 0.2 * 200.0 / LEVER + (-0.3 * 1.0 - 0.1 * 9.81) / LEVER
    assert col["loadcell_force"] == 0.0
    assert col["last_motion_rate"] == 0.1
    inertia = FeelParams().inertia
    # cos(pi/2) = 6e-17 in floats leaves 1e-16 of m r: far inside 1e-12
    assert col["feel_acceleration"] * inertia / LEVER == pytest.approx(force, rel=1e-12)
    still = Column(_loop(motion_dof=1, motion_inertia=0.2))  # no accelerometer: inertia only
    still.qvel[1] = 0.1
    still.sensordata[:] = (1.0, 0.0, 9.81)
    still()
    assert still["feel_acceleration"] * inertia / LEVER == pytest.approx(
        0.2 * 200.0 / LEVER, rel=1e-12
    )  # as above


def _followers():
    return {
        "position": PositionFollower(),
        "velocity": VelocityFollower(),
        "digital": DigitalServo(force_gain=2e-5),
        "lqr": LqrFollower(),
    }


@pytest.mark.parametrize("name", ["position", "velocity", "digital", "lqr"])
def test_each_follower_is_its_python_object(column_kernel, name):
    """A random drive of the measured piston, pressure, spool, column and load cell (rigid,
    with the static compensation on): each step's valve current equals the Python follower's
    ``current`` on the Python ``SecondOrderFeel``'s output and the Python
    ``StaticCompensation``'s shift and bias (the separately written objects the loop's
    docstring says it reproduces operation for operation)."""
    follower = _followers()[name]
    loop = _loop(
        follower=follower, static_compliance=2e-7, leakage_current_gain=3e-10,
        static_filter_hz=2.0, piston_mass_gear=0.5,
    )  # fmt: skip
    col = Column(loop)
    feel = SecondOrderFeel(FeelParams())
    comp = loop.static_compensation(DT)
    rng = np.random.default_rng(21)
    last_rate, limit = 0.0, follower.geometry.current_limit
    saturated = 0
    for _ in range(300):
        trim = rng.uniform(-20, 20)
        piston, piston_rate = rng.uniform(-0.01, 0.01), rng.uniform(-0.1, 0.1)
        dp, spool, spool_rate = rng.uniform(-5e6, 5e6), rng.uniform(-1e-3, 1e-3), rng.uniform(-1, 1)
        force = rng.uniform(-500, 500)
        col.qvel[COL_V], col.qpos[COL_Q] = rng.uniform(-1, 1), rng.uniform(-0.2, 0.2)
        i = col(trim, piston, piston_rate, dp, spool, spool_rate, force)
        # the Python side of the same step
        acc_col = (col.qvel[COL_V] - last_rate) / DT
        last_rate = col.qvel[COL_V]
        cell = 0.5 * acc_col - force
        shift, bias = comp(cell, dp)
        torque = LEVER * cell
        feel.trim = trim
        angle, rate, acc = feel.step(torque, DT)
        extra = {}
        if name == "lqr":
            extra["state"] = (dp, 0.1 * spool, 0.1 * spool_rate, col.qpos[COL_Q], col.qvel[COL_V])
        ref = follower.current(
            angle, rate, acc, piston, piston_rate, torque, feel.params.inertia * acc, DT,
            shift, bias, **extra,
        )  # fmt: skip
        # the same operations in the same order (the docstring's last bit); 1e-12 leaves an
        # ulp for a compiler's fused or reordered sum
        assert i == pytest.approx(ref, rel=1e-12, abs=1e-18)
        assert col["feel_angle"] == pytest.approx(angle, rel=1e-12, abs=1e-18)  # as above
        assert abs(i) <= limit
        saturated += abs(i) == limit
    assert saturated < 300  # the drive exercises the law, not the clamp alone


def test_forward_aft_feel_is_its_python_object_through_stops_and_backlash(column_kernel):
    """The forward/aft-mass model with every nonlinear force on (breakout, Coulomb, viscous,
    a detent, soft and hard stops, the stick shaker), cable backlash and the aft mass every
    4 steps, driven by the cell through both stops: the loop's forward and aft angles and
    rates equal ``ForwardAftFeel``'s; and from rest a torque inside the breakout never moves
    the column (a hand check of the deadband)."""
    forces = NonlinearForces(
        breakout=3.0, coulomb=2.0, viscous=5.0, detent_width=0.02, detent_torque=1.5,
        soft_stop_stiffness=5e3, hard_stop_stiffness=5e4, hard_stop_damping=50.0,
        shaker_torque=4.0,
    )  # fmt: skip

    def make():
        f = ForwardAftFeel(forward_inertia=0.5, backlash=0.004, forces=forces, aft_every=4)
        f.shaker_on = True
        return f

    col = Column(_loop(feel=make(), follower=DigitalServo()))
    ref = make()
    n = 1200
    t = DT * np.arange(n)
    torque = 1500.0 * np.sin(2 * np.pi * 1.5 * t)  # N m at the pivot: beyond 14 deg both ways
    hit = 0.0
    for k in range(n):
        col(trim=5.0, cylinder_force=-torque[k] / LEVER)  # rigid cell: reads -F_cyl
        ref.trim = 5.0
        angle, rate, _ = ref.step(LEVER * (torque[k] / LEVER), DT)
        hit = max(hit, abs(angle))
        # the same operations (the docstring); 1e-12 leaves a compiler's ulp in a sum
        assert col["feel_angle"] == pytest.approx(angle, rel=1e-12, abs=1e-15)
        assert col["feel_rate"] == pytest.approx(rate, rel=1e-12, abs=1e-15)
        assert col["aft_angle"] == pytest.approx(ref.aft.angle, rel=1e-12, abs=1e-15)
        assert col["cable_torque"] == pytest.approx(ref._cable, rel=1e-12, abs=1e-12)
    assert hit > forces.hard_stop_angle  # the drive reaches the hard stop
    still = Column(_loop(feel=make(), follower=DigitalServo()))
    still.p[COLUMN_PARAM["shaker_on"]] = 0.0
    for _ in range(50):
        still(cylinder_force=-2.9 / LEVER)  # 2.9 N m < the 3 N m breakout
    assert still["feel_angle"] == 0.0 and still["feel_rate"] == 0.0


def test_the_compensation_filter_is_scipys_lfilter(column_kernel):
    """A biquad on the cell's torque (a 12 Hz notch): the model driven by the loop equals the
    Python ``SecondOrderFeel`` driven by scipy.signal.lfilter of the same torques."""
    from ffstwin.controllers.filters import notch_coefficients

    b0, b1, b2, a1, a2 = notch_coefficients(2 * math.pi * 12.0, DT, 0.02, 0.2)
    col = Column(_loop(loadcell_filter=(b0, b1, b2, a1, a2)))
    rng = np.random.default_rng(4)
    force = rng.uniform(-300, 300, 400)
    filtered = signal.lfilter([b0, b1, b2], [1.0, a1, a2], LEVER * force)
    feel = SecondOrderFeel()
    for f, y in zip(force, filtered, strict=True):
        col(cylinder_force=-f)
        angle, _, _ = feel.step(y, DT)
        # lfilter's direct form II transposed is the loop's, to an ulp of the memories
        assert col["feel_angle"] == pytest.approx(angle, rel=1e-9, abs=1e-15)


def test_mrac_adaptation_is_the_static_compensations(column_kernel):
    """The MRAC follower's adapted compliance: with the column held beyond the model under a
    steady load, the loop's ``compliance_adjust`` follows ``StaticCompensation.adapt`` step
    for step, rises (the column leads: more compliance) and stays within its bounds."""
    from ffstwin.controllers.followers import MracFollower

    loop = _loop(
        follower=MracFollower(compliance_adaptation=50.0), static_compliance=1e-7,
        static_filter_hz=20.0, compliance_adaptation=50.0,
    )  # fmt: skip
    col = Column(loop)
    comp = loop.static_compensation(DT)
    feel = SecondOrderFeel()
    low, high = comp.adjust_bounds
    model_angle = 0.0
    for _ in range(2000):
        col.qpos[COL_Q] = model_angle + 0.01  # the column 10 mrad beyond the model
        col(cylinder_force=-400.0)  # the cell carries 400 N
        comp(400.0, 0.0, col.qpos[COL_Q], model_angle, LEVER)
        model_angle, _, _ = feel.step(LEVER * 400.0, DT)
        assert col["compliance_adjust"] == pytest.approx(comp.adjust, rel=1e-12, abs=1e-24)
        assert low <= col["compliance_adjust"] <= high
    assert col["compliance_adjust"] == high  # a persistent lead drives it to its top bound


def _monitored(**kw):
    return _loop(
        monitor=OscillationMonitorParams(), supply_pressure=2e7,
        loadcell_monitor=LoadCellMonitorParams(**kw), piston_area=1.522e-3,
    )  # fmt: skip


def test_load_cell_out_of_range_is_ridden_through_then_trips(column_kernel):
    """The range check (loadcell_monitor's doc): an isolated out-of-range spike is replaced by
    the last good reading and ridden through; a reading stuck out of range trips the channel
    on the 20th count (cause 2), the valve to null and latched. Range: 1.25 x the stall force
    at the cell, alpha R_b A P_S / (alpha R_b) = 1.522e-3 x 2e7 = 30.44 kN, 38.05 kN."""
    col = Column(_monitored())
    assert col.p[COLUMN_PARAM["cell_range"]] == pytest.approx(38050.0, rel=1e-12)  # by hand
    col(cylinder_force=-100.0)
    assert col["loadcell_force"] == 100.0
    col(cylinder_force=-5e4)  # a spike beyond range: the last good reading is used
    assert col["loadcell_force"] == 100.0 and col["loadcell_rejects"] == 1.0
    col(cylinder_force=-100.0)
    assert col["loadcell_rejects"] == pytest.approx(0.98, rel=1e-12)  # one 0.02 leak
    spikes = 0
    while not col["tripped"] and spikes < 25:
        i = col(piston=-0.01, cylinder_force=-5e4)
        spikes += 1
    # 0.98 + 20 counts pass 20 on the 20th spike
    assert spikes == 20 and col["trip_cause"] == 2.0 and i == 0.0
    assert col(piston=-0.01, cylinder_force=-100.0) == 0.0  # latched
    assert col["trip_cause"] == 2.0


def test_load_cell_disagreement_trips_after_its_persistence(column_kernel):
    """The agreement check: a cell reading 400 N (61 N m about the pivot) while the cylinder
    carries nothing disagrees by 61 N m > 40 N m; its 5 Hz low-pass crosses 40 N m after n1
    steps with 61 (1 - (1 - a)^n1) > 40, a = w dt / (1 + w dt); 0.1 s (200 steps) later the
    channel trips (cause 3). A disagreement that stops before the persistence never trips."""
    loop = _loop(
        feel=SecondOrderFeel(), follower=PositionFollower(), loadcell="linkage",
        linkage_bias=(400.0, 0.0, 0.0), monitor=OscillationMonitorParams(threshold=1.9),
        supply_pressure=2e7, loadcell_monitor=LoadCellMonitorParams(), piston_area=1.522e-3,
    )  # fmt: skip
    col = Column(loop)
    w = 2 * math.pi * 5.0
    a = w * DT / (1 + w * DT)
    total = LEVER * 400.0
    n1 = math.ceil(math.log(1 - 40.0 / total) / math.log(1 - a))
    steps = 0
    while not col["tripped"] and steps < 2000:
        col()
        steps += 1
    # the persistence is a sum of 0.5 ms steps: its 200th may round below 0.1 s, one more
    assert n1 + 199 <= steps <= n1 + 200
    assert col["trip_cause"] == 3.0
    # stamped with the loop's clock at the end of the tripping step
    assert col["trip_time"] == pytest.approx(steps * DT, rel=1e-12)  # a sum of steps
    # the same disagreement for 0.05 s, then the cylinder takes the load: no trip
    ok = Column(loop)
    for _ in range(n1 + 100):
        ok()
    for _ in range(2000):
        ok(cylinder_force=-400.0)  # alpha R_b F + dx/dtheta F_cyl = 0
    assert ok["tripped"] == 0.0 and ok["cell_disagreement_time"] == 0.0
    # with the oscillation monitor off the loop's clock still runs: the same stamp
    alone = Column(dataclasses.replace(loop, monitor=None))
    for _ in range(steps):
        alone()
    assert alone["tripped"] == 1.0 and alone["trip_cause"] == 3.0
    assert alone["trip_time"] == pytest.approx(steps * DT, rel=1e-12)  # a sum of steps


def test_oscillation_monitor_trips_on_a_sustained_ring_not_on_a_decaying_one(column_kernel):
    """The oscillation monitor (its module doc), 20 MPa supply (threshold 1 %: 0.2 MPa): a
    100 Hz ring of p_A - p_B growing 1.5x a half cycle from 0.3 MPa counts every half cycle
    and trips after 6 of them, 30 ms (cause 1), the valve to null; a steady 1 MPa one needs
    at least those 6 and trips by 45 ms (the 8 ms high-pass's start-up transient may break
    the count once, over its first 3 half cycles); one that loses half its amplitude each
    half cycle never counts two in a row and never trips."""
    loop = _loop(monitor=OscillationMonitorParams(), supply_pressure=2e7)
    t = DT * np.arange(1, 400)

    def ring(amplitude):
        col = Column(loop)
        for tk in t:
            i = col(piston=-0.01, dp=amplitude(tk) * math.sin(2 * math.pi * 100 * tk))
            if col["tripped"]:
                return col, i
        return col, i

    col, i = ring(lambda tk: 3e5 * 1.5 ** (tk / 0.005))
    # 6 half cycles of 5 ms; the high-pass leads by atan(0.2) / (2 pi 100) = 0.3 ms and the
    # count is judged at the step after a sign change: 30 ms within a millisecond
    assert col["trip_time"] == pytest.approx(0.030, abs=1e-3)
    assert col["trip_cause"] == 1.0 and i == 0.0 and col["valve_command"] == 0.0
    assert col(piston=-0.01) == 0.0  # latched
    steady, _ = ring(lambda tk: 1e6)
    assert steady["tripped"] == 1.0 and 0.029 <= steady["trip_time"] <= 0.0455  # as stated
    decay, _ = ring(lambda tk: 1e6 * 0.5 ** math.floor(tk / 0.005))
    assert decay["tripped"] == 0.0 and decay["monitor_count"] <= 1.0


@pytest.mark.parametrize("kernel", ["both"])  # once, not per kernel: it compares the two
def test_the_compiled_loop_is_its_python_source(kernel):
    """A random drive through the forward/aft model with a filter, the digital follower, the
    motion compensation and both monitors, and through Eq 24 with the LQR follower on the
    linkage: the compiled loop and its Python source agree to 1e-12 relative every step (libm's
    tanh/sin/cos may differ by an ulp)."""
    python = getattr(ck.column_sample, "py_func", ck.column_sample)
    loops = (
        _loop(
            feel=ForwardAftFeel(forces=NonlinearForces(coulomb=2.0, breakout=3.0, viscous=5.0)),
            follower=DigitalServo(force_gain=1e-5), loadcell_filter=(0.9, 0.1, 0.05, -0.1, 0.1),
            motion_dof=1, motion_inertia=0.2, pivot_accelerometer=0, unbalance=(0.3, 0.1),
            monitor=OscillationMonitorParams(), supply_pressure=2e7,
            loadcell_monitor=LoadCellMonitorParams(), piston_area=1.522e-3,
        ),
        _loop(
            follower=LqrFollower(), loadcell="linkage", linkage_bias=(5.0, -1e5, -200.0),
            static_compliance=1e-7, leakage_current_gain=1e-10, static_filter_hz=2.0,
        ),
    )  # fmt: skip
    rng = np.random.default_rng(8)
    for loop in loops:
        a, b = Column(loop), Column(loop)
        for _ in range(300):
            u = (
                rng.uniform(-20, 20), rng.uniform(-0.01, 0.01), rng.uniform(-0.1, 0.1),
                rng.uniform(-5e6, 5e6), rng.uniform(-1e-3, 1e-3), rng.uniform(-1, 1),
                rng.uniform(-300, 300),
            )  # fmt: skip
            for arr in ("qpos", "qvel", "lengths", "velocities", "sensordata"):
                x = rng.uniform(-0.3, 0.3, getattr(a, arr).shape)
                getattr(a, arr)[:] = x
                getattr(b, arr)[:] = x
            ia = a(*u)
            ib = python(
                b.p, b.s, *u[:6], b.qpos, b.qvel, b.lengths, b.velocities, u[6], DT, b.sensordata
            )
            assert ia == pytest.approx(ib, rel=1e-12, abs=1e-18)  # see the docstring
            np.testing.assert_allclose(a.s, b.s, rtol=1e-12, atol=1e-15)  # see the docstring
            b.s[:] = a.s  # each step from the same state: an ulp does not grow
