"""Fast unit tests of ffstwin.qtg.control_static (Part 60 Table A2A 2.a.1.a static pitch check)
on synthetic sweeps whose figures are known by hand: a linear spring with Coulomb friction (a
play operator: the column sticks until the force has crossed the friction band), branch lines
of set slopes, and single samples moved to set errors. The twin run is replaced by a fake."""

import math
from types import SimpleNamespace

import numpy as np
import pytest

from ffstwin.controllers.feel import FeelParams, NonlinearForces
from ffstwin.qtg import control_static as cs
from ffstwin.qtg.control_static import (
    LB,
    StaticSweep,
    model_sweep,
    reference_force,
    scaled_feel,
    static_check,
    static_sweep,
)
from ffstwin.sim.column.run import ColumnConfig

T, DT = 4.0, 1e-3
TOL_5LB = 5 * 4.4482216  # 22.24 N: Part 60's +/-5 lb floor


def triangle(peak, period=T, dt=None):
    """Force 0 -> peak -> -peak -> 0 over one period (knots at 1/4 and 3/4), 4000 steps."""
    dt = period / 4000 if dt is None else dt
    t = np.arange(int(round(period / dt)) + 1) * dt
    return t, np.interp(t, [0, period / 4, 3 * period / 4, period], [0, peak, -peak, 0])


def play(force, k, c):
    """A spring of k [N/rad at the grip] behind Coulomb friction c [N]: the angle follows
    (F - c)/k with the force rising and (F + c)/k with it falling, and holds in between."""
    angle = np.zeros(force.size)
    for i in range(1, force.size):
        angle[i] = np.clip(angle[i - 1], (force[i] - c) / k, (force[i] + c) / k)
    return angle


def sweep_of(t, force, angle):
    return StaticSweep(t, force, angle, np.gradient(angle, t))


def crit(res, prefix):
    return next(c for c in res.criteria if c.name.startswith(prefix))


@pytest.mark.parametrize("period", [T, 1000.0])  # 110 and 0.44 N/s: the rate does not matter
def test_a_spring_with_friction_against_one_with_less_by_hand(period):
    # reference: 200 N/rad behind 3 N of friction; twin: the same spring behind 8 N; 110 N peak
    # (both pass 0.9 of a 0.5 rad throw, so their reversal dwell lies outside the judged range)
    t, f = triangle(110.0, period)
    ref = sweep_of(t, f, play(f, 200.0, 3.0))
    twin = sweep_of(t, f, play(f, 200.0, 8.0))
    res = static_check(twin, ref, 0.5)
    assert res.kind == "static (pitch)"
    assert [c.name for c in res.criteria] == [
        "force vs position, worst [N]",
        "breakout [N]",
        "gradient [N/deg]",
        "friction [N]",
        "hysteresis [deg]",
    ]
    force = crit(res, "force")
    # the twin reads 5 N off the reference on the same branch (8 - 3), inside the 5 lb floor
    assert abs(force.response - force.reference) == pytest.approx(5.0, abs=1e-6)
    assert (force.tolerance, force.passed, force.judged) == ("+/-10 % or +/-5 lb", True, True)
    # breakout: the force at the first sample past 0.1 deg, c + k rad(0.1); a sample is 0.11 N
    step = 4 * 110.0 / 4000
    moved = 200.0 * math.radians(0.1)
    breakout = crit(res, "breakout")
    assert 3.0 + moved < breakout.reference <= 3.0 + moved + step
    assert 8.0 + moved < breakout.response <= 8.0 + moved + step
    assert (breakout.tolerance, breakout.passed) == ("+/-2 lb (8.9 N)", True)
    gradient = crit(res, "gradient")
    per_deg = 200.0 * math.pi / 180  # 200 N/rad in N/deg
    assert gradient.reference == pytest.approx(per_deg, rel=1e-9)
    assert gradient.response == pytest.approx(per_deg, rel=1e-9)
    assert (gradient.tolerance, gradient.passed) == ("+/-10 %", True)
    friction = crit(res, "friction")
    # half the branches' force difference at one position: the friction itself
    assert friction.reference == pytest.approx(3.0, abs=1e-9)
    assert friction.response == pytest.approx(8.0, abs=1e-9)
    assert (friction.tolerance, friction.passed, friction.judged) == ("", True, False)
    hyst = crit(res, "hysteresis")
    # the branches' position difference at one force: 2 c / k rad
    assert hyst.reference == pytest.approx(math.degrees(0.03), abs=1e-9)
    assert hyst.response == pytest.approx(math.degrees(0.08), abs=1e-9)
    assert (hyst.tolerance, hyst.passed, hyst.judged) == ("", True, False)
    assert res.to_json()["criteria"][4]["passed"] is True  # reported, not failed
    assert res.passed is True


def test_a_breakout_10_n_off_fails_and_the_force_error_follows_the_branch():
    t, f = triangle(110.0)
    ref = sweep_of(t, f, play(f, 100.0, 3.0))
    twin = sweep_of(t, f, play(f, 100.0, 13.0))  # breakout 10 N above: outside +/-8.9 N
    res = static_check(twin, ref, 1.0)
    assert crit(res, "breakout").passed is False and res.passed is False
    # the force error is 10 N on either branch (13 - 3), not 16 (13 + 3, the other branch's)
    force = crit(res, "force")
    assert abs(force.response - force.reference) == pytest.approx(10.0, abs=1e-6)
    assert force.passed is True
    assert "breakout [N]" in res.table() and "FAIL" in res.table().splitlines()[2]


@pytest.mark.parametrize("scale, passed", [(1.08, True), (1.12, False), (0.93, True)])
def test_the_force_and_gradient_tolerance_is_10_percent_above_the_floor(scale, passed):
    # 1000 N/rad springs, forces to 1.1 kN: 10 % of the force is the larger tolerance
    t, f = triangle(1100.0)
    ref = sweep_of(t, f, play(f, 1000.0, 0.0))
    twin = sweep_of(t, f, play(f, 1000.0 * scale, 0.0))
    res = static_check(twin, ref, 1.0)
    assert crit(res, "force").passed is passed
    gradient = crit(res, "gradient")
    assert gradient.response == pytest.approx(gradient.reference * scale, rel=1e-9)
    assert gradient.passed is passed
    assert res.passed is passed


def moved_sample(t, f, angle, at, new, part=(0.0, 0.25)):
    """A copy of ``angle`` with the sample nearest ``at`` [rad] within ``part`` of the period
    (default the first quarter: rising force, positive side) moved to ``new``."""
    rising = np.flatnonzero((t >= part[0] * T) & (t <= part[1] * T))
    i = rising[np.argmin(np.abs(angle[rising] - at))]
    out = angle.copy()
    out[i] = new
    return out, f[i]


@pytest.mark.parametrize("shift, passed", [(0.020, True), (0.025, False)])
def test_the_5_lb_floor_where_10_percent_is_less(shift, passed):
    # one sample at 0.15 rad (150 N) read `shift` rad low: the reference there is 1000 shift N
    # less. 20 N passes on the 22.2 N floor (10 % would allow 13 N); 25 N fails
    t, f = triangle(1100.0)
    angle = play(f, 1000.0, 0.0)
    ref = sweep_of(t, f, angle)
    moved, force = moved_sample(t, f, angle, 0.15, 0.15 - shift)
    res = static_check(sweep_of(t, f, moved), ref, 1.0)
    worst = crit(res, "force")
    assert worst.passed is passed
    assert worst.response == pytest.approx(force)  # the grip force at the moved sample
    assert worst.reference == pytest.approx(1000.0 * (0.15 - shift), abs=1.0)


def test_the_worst_point_is_the_largest_error_relative_to_its_tolerance():
    # A: 21 N low at ~129 N (94 % of the 22.2 N floor); B: 70 N low at ~780 N (90 % of its
    # 78 N): A is the worst, though B's error is larger; both pass (a sample is +/-0.55 N)
    t, f = triangle(1100.0)
    angle = play(f, 1000.0, 0.0)
    ref = sweep_of(t, f, angle)
    moved, fa = moved_sample(t, f, angle, 0.15, 0.15 - 0.021)
    moved, fb = moved_sample(t, f, moved, 0.85, 0.85 - 0.070)
    res = static_check(sweep_of(t, f, moved), ref, 1.0)
    worst = crit(res, "force")
    assert worst.passed is True
    assert worst.response == pytest.approx(fa)
    assert worst.reference == pytest.approx(129.0, abs=1.0)


@pytest.mark.parametrize("at, new", [(0.045, 0.025), (0.525, 0.475), (0.25, 0.225), (0.1, 0.085)])
def test_only_10_to_90_percent_of_the_throw_is_judged(at, new):
    # a 0.5 rad throw, 2000 N/rad: a sample moved within 0-10 % or 90-100 % of the throw
    # (40 N and 100 N off) is not judged; one moved within 10-90 % (50 N off at 450 N, 10 % =
    # 45 N; 30 N off at 170 N, the floor 22 N) fails
    t, f = triangle(1100.0)
    angle = play(f, 2000.0, 0.0)
    moved, _ = moved_sample(t, f, angle, at, new)
    res = static_check(sweep_of(t, f, moved), sweep_of(t, f, angle), 0.5)
    assert crit(res, "force").passed is (not 0.05 <= new <= 0.45)


@pytest.mark.parametrize(
    "part, at",
    [((0.25, 0.5), 0.5), ((0.5, 0.75), -0.5), ((0.75, 1.0), -0.5)],
)
def test_every_branch_and_side_is_judged(part, at):
    # 60 N off at 500 N (10 %: 50 N) on the falling force, positive side; falling, negative
    # side; rising, negative side: each fails
    t, f = triangle(1100.0)
    angle = play(f, 1000.0, 0.0)
    moved, _ = moved_sample(t, f, angle, at, at - math.copysign(0.06, at), part)
    res = static_check(sweep_of(t, f, moved), sweep_of(t, f, angle), 1.0)
    assert crit(res, "force").passed is False


def test_a_force_hold_is_on_neither_branch():
    # the grip force holds at 550 N for 0.2 s on the way up while the twin creeps 0.08 rad out
    # and back: samples of a steady force belong to neither branch, so the check is that of
    # the same sweep without the hold (the reference's 1000 N/rad everywhere)
    t, f = triangle(1100.0)
    i0 = int(np.argmin(np.abs(f[: f.size // 4] - 550.0)))
    hold = 200
    f2 = np.concatenate([f[: i0 + 1], np.full(hold, f[i0]), f[i0 + 1 :]])
    t2 = np.arange(f2.size) * (t[1] - t[0])
    angle = f2 / 1000.0
    # the held samples i0 .. i0 + hold; the first and last of them have a rising force
    # either side (they are on the branch) and no creep
    angle[i0 : i0 + hold + 1] += 0.08 * np.sin(np.pi * np.arange(hold + 1) / hold)
    ref = sweep_of(t, f, f / 1000.0)
    res = static_check(sweep_of(t2, f2, angle), ref, 1.0)
    assert crit(res, "force").passed is True
    assert crit(res, "gradient").response == pytest.approx(1000.0 * math.pi / 180, rel=1e-9)
    assert crit(res, "friction").response == pytest.approx(0.0, abs=1e-9)
    assert crit(res, "hysteresis").response == pytest.approx(0.0, abs=1e-9)


def branch_lines(k_up, k_down, c, peak=110.0):
    """Angles on two straight branches: F = k_up theta + c rising, k_down theta - c falling."""
    t, f = triangle(peak)
    i, quarter = np.arange(t.size), (t.size - 1) // 4
    rising = (i <= quarter) | (i >= 3 * quarter)
    return t, f, np.where(rising, (f - c) / k_up, (f + c) / k_down)


def test_branch_slopes_friction_and_hysteresis_of_unequal_branches():
    # rising 200 N/rad + 1 N, falling 240 N/rad - 1 N, a 0.5 rad throw: the gradient is the
    # branches' mean slope; the friction half the force gap, (40 theta - 2) / 2, averaged over
    # 30-70 % of the throw (its mean at 0.25 rad): 4 N; the hysteresis the angle gap
    # (F - 1)/200 - (F + 1)/240 at the mean of 30-70 % of the peak force, 55 N (both gaps
    # linear there)
    t, f, angle = branch_lines(200.0, 240.0, 1.0)
    ref = sweep_of(t, f, play(f, 200.0, 0.0))
    res = static_check(sweep_of(t, f, angle), ref, 0.5)
    assert crit(res, "gradient").response == pytest.approx(220.0 * math.pi / 180, rel=1e-9)
    assert crit(res, "friction").response == pytest.approx(4.0, abs=1e-9)
    gap = (55.0 - 1.0) / 200.0 - (55.0 + 1.0) / 240.0
    assert crit(res, "hysteresis").response == pytest.approx(math.degrees(gap), abs=1e-9)
    assert crit(res, "friction").reference == pytest.approx(0.0, abs=1e-9)


def test_the_gradient_is_fitted_on_20_to_80_percent_of_the_throw_only():
    # the twin stiffens beyond 85 % and softens within 15 % of a 0.5 rad throw: the fitted
    # gradient is still the 200 N/rad of the middle
    t, f = triangle(110.0)
    angle = f / 200.0
    a = np.abs(angle)
    angle = np.where(a > 0.425, np.sign(angle) * (0.425 + 0.3 * (a - 0.425)), angle)
    angle = np.where(a < 0.075, angle * 0.5, angle)
    res = static_check(sweep_of(t, f, angle), sweep_of(t, f, f / 200.0), 0.5)
    assert crit(res, "gradient").response == pytest.approx(200.0 * math.pi / 180, rel=1e-9)


def test_a_column_that_never_breaks_out_fails_the_breakout():
    # a throw of 1e-3 rad (under 0.1 deg): the reference never moves 0.1 deg, the softer twin
    # does; a missing breakout is a FAIL whatever the other has
    t, f = triangle(1.1)
    ref = sweep_of(t, f, play(f, 1000.0, 0.0))
    twin = sweep_of(t, f, play(f, 400.0, 0.0))
    res = static_check(twin, ref, 1e-3)
    b = crit(res, "breakout")
    # the twin's breakout 400 N/rad x 0.1 deg, to a sample's 1.1 mN
    assert b.reference is None
    assert b.response == pytest.approx(400.0 * math.radians(0.1), abs=2e-3)
    assert b.passed is False
    both = static_check(ref, ref, 1e-3)
    assert crit(both, "breakout").passed is False and both.passed is False


# --- the reference law, the sweep input, the model sweep and the twin sweep --------------------


def test_reference_force_by_hand():
    f = FeelParams(inertia=1.0, damping=2.0, spring_rate=50.0)
    # (50 x 0.2 + 2 x 0.5) / 0.5 = 22 N
    assert reference_force(0.2, 0.5, f, 0.5) == pytest.approx(22.0)
    # a 200 N m/rad cable in series with 50: 1 / (1/50 + 1/200) = 40; (40 x 0.2) / 0.5 = 16 N
    assert reference_force(0.2, 0.0, f, 0.5, cable=200.0) == pytest.approx(16.0)
    forces = NonlinearForces(
        coulomb=4.0,
        coulomb_velocity=0.1,
        viscous=3.0,
        soft_stop_angle=0.2,
        soft_stop_stiffness=1000.0,
    )
    # -0.24 rad, 0.05 rad/s: 50(-0.24) + 2(0.05) + 3(0.05) + 4 tanh(0.5) - 1000(0.24 - 0.2)
    expect = (-12.0 + 0.1 + 0.15 + 4.0 * math.tanh(0.5) - 40.0) / 0.5
    assert reference_force(-0.24, 0.05, f, 0.5, forces) == pytest.approx(expect)
    # inside the soft stop it adds nothing
    assert reference_force(0.15, 0.0, f, 0.5, forces) == pytest.approx(50 * 0.15 / 0.5)
    got = reference_force(np.array([0.1, 0.2]), np.array([0.0, 0.0]), f, 1.0)
    assert got == pytest.approx([5.0, 10.0])
    scheduled = FeelParams(spring_rate=50.0, spring_rate_per_q=0.01, dynamic_pressure=1000.0)
    assert reference_force(0.1, 0.0, scheduled, 1.0) == pytest.approx(6.0)  # (50 + 10) 0.1
    damped = FeelParams(damping=2.0, damping_per_q=0.001, dynamic_pressure=1000.0)
    assert reference_force(0.0, 1.0, damped, 1.0) == pytest.approx(3.0)  # (2 + 1) 1.0


def fake_config(spring=200.0, stop=0.25, lever=0.8):
    return SimpleNamespace(
        geometry=SimpleNamespace(stop_angle=stop, pilot_lever=lever),
        feel=SimpleNamespace(scheduled_spring_rate=spring),
    )


def test_the_sweep_force_holds_90_percent_of_the_throw():
    # 0.9 x 0.25 rad x 200 N m/rad / 0.8 m = 56.25 N
    assert cs.peak_force(fake_config()) == pytest.approx(56.25)
    assert cs.peak_force(fake_config(), 0.5) == pytest.approx(31.25)
    tri = cs._triangle(10.0, 8.0)
    # a triangle 0 -> 10 at 2 s -> -10 at 6 s -> 0 at 8 s, repeating
    for tk, v in [(0, 0), (1, 5), (2, 10), (3, 5), (4, 0), (5, -5), (6, -10), (7, -5), (9, 5),
                  (11, 5), (13, -5), (17, 5)]:  # fmt: skip
        assert tri(tk) == pytest.approx(v, abs=1e-12), tk


class SpringFeel:
    """A massless spring feel: angle = torque / G at each step."""

    def __init__(self, g):
        self.g, self.dts = g, set()

    def step(self, torque, dt):
        self.dts.add(dt)
        return torque / self.g, 0.0, 0.0


def test_the_model_sweep_drives_the_feel_with_the_triangle():
    cfg = fake_config()
    feel = SpringFeel(200.0)
    s = model_sweep(cfg, period=1.0, feel=feel, dt=0.01)
    assert s.t.size == 101 and s.t[-1] == pytest.approx(1.0) and feel.dts == {0.01}
    # the force peaks at 56.25 N a quarter in; the angle lags it one step (angle k+1 from
    # force k), 56.25 x 0.8 / 200 = 0.225 rad (0.9 of the throw)
    assert s.force[25] == pytest.approx(56.25) and s.force[75] == pytest.approx(-56.25)
    assert s.angle[0] == 0.0 and s.angle[26] == pytest.approx(0.225)
    assert s.angle[1] == pytest.approx(0.0) and s.angle[2] == pytest.approx(0.00225 * 4)
    # the rate on the first quarter: 0.225 rad per 0.25 s
    assert s.rate[10] == pytest.approx(0.9)
    assert s.tripped_at is None and s.trip_cause is None
    default = model_sweep(cfg, period=0.1, feel=SpringFeel(200.0))
    assert default.t.size == 201 and default.t[1] == pytest.approx(5e-4)  # dt 0.5 ms
    assert model_sweep(cfg, feel=SpringFeel(200.0), dt=0.01).t[-1] == pytest.approx(40.0)


def test_the_model_sweep_defaults_to_the_configs_second_order_feel():
    # a feel twice as stiff as the default: 0.9 of the throw at the force peak, less the lag
    # of the damping (B/G 0.05 s on a 20 s sweep: ~1 %)
    cfg = ColumnConfig(feel=FeelParams(spring_rate=3000.0))
    s = model_sweep(cfg, period=20.0, dt=5e-3)
    quarter = int(round(5.0 / 5e-3))
    assert s.angle[quarter] == pytest.approx(0.9 * cfg.geometry.stop_angle, rel=0.02)


class FakeRecord:
    def __init__(self, t, pilot, lever, g, tripped):
        self.t = t
        self.pilot_force = np.array([pilot(tk) for tk in t])
        self.column_position = self.pilot_force * lever / g
        self.tripped = tripped
        self.trip_cause_name = None if tripped is None or not tripped.any() else "oscillation"


def fake_simulation(calls, tripped):
    class FakeSimulation:
        def __init__(self, config):
            calls["config"] = config

        def __enter__(self):
            return self

        def __exit__(self, *exc):
            calls["closed"] = True

        def run_custom(self, pilot, trim, duration, feel=None):
            calls.update(trim=trim(0.3), duration=duration, feel=feel)
            t = np.arange(int(round(duration / 0.01)) + 1) * 0.01
            g = calls["config"].feel.scheduled_spring_rate
            return FakeRecord(t, pilot, calls["config"].geometry.pilot_lever, g, tripped)

    return FakeSimulation


@pytest.mark.parametrize("trip_from", [None, -1, 30])
def test_the_twin_sweep_records_force_angle_rate_and_trip(monkeypatch, trip_from):
    import ffstwin.sim.column.run as column_run

    calls = {}
    n = 401
    tripped = None
    if trip_from is not None:
        tripped = np.zeros(n)
        if trip_from >= 0:
            tripped[trip_from:] = 1.0
    monkeypatch.setattr(column_run, "ColumnSimulation", fake_simulation(calls, tripped))
    cfg = fake_config()
    marker = object()
    s = static_sweep(cfg, period=4.0, feel=marker)
    assert calls["config"] is cfg and calls["closed"] is True
    assert calls["duration"] == 4.0 and calls["feel"] is marker and calls["trim"] == 0.0
    assert s.t.size == n and s.force[100] == pytest.approx(56.25)  # the peak at 1 s
    assert s.angle[100] == pytest.approx(0.225)
    assert s.rate[50] == pytest.approx(0.225)  # 0.225 rad over the first second
    if trip_from is None or trip_from < 0:
        assert s.tripped_at is None and s.trip_cause is None
    else:
        assert s.tripped_at == pytest.approx(0.30) and s.trip_cause == "oscillation"
    static_sweep(cfg)
    assert calls["duration"] == 40.0 and calls["feel"] is None  # the 40 s sweep


def test_scaled_feel_scales_both_spring_terms_only():
    cfg = ColumnConfig(feel=FeelParams(spring_rate=1000.0, spring_rate_per_q=0.5, damping=80.0))
    out = scaled_feel(cfg, 1.2)
    assert out.feel.spring_rate == pytest.approx(1200.0)
    assert out.feel.spring_rate_per_q == pytest.approx(0.6)
    assert out.feel.damping == 80.0 and out.feel.inertia == cfg.feel.inertia
    assert out.geometry == cfg.geometry and out.scheme == cfg.scheme
    assert cfg.feel.spring_rate == 1000.0  # the original is left alone


def test_the_module_constants_are_part_60s():
    assert LB == pytest.approx(4.4482216)
    assert cs.FORCE_FLOOR == pytest.approx(TOL_5LB)
    assert cs.BREAKOUT_TOLERANCE == pytest.approx(8.896, abs=1e-3)  # 2 lb
    assert cs.MOVED == pytest.approx(math.pi / 1800)  # 0.1 deg
