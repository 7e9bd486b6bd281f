"""The feel model's parts one by one (controllers/feel.py), against hand calculations: every
parameter's validation and its message, Q-feel scheduling, each nonlinear torque term, the
second-order feel's first step and statics, the forward/aft model's breakout, cable free play,
host-rate aft mass and the documented default. Fast: the feel group of ``make mutation``."""

import math

import pytest

from ffstwin.controllers.feel import (
    FeelParams,
    ForwardAftFeel,
    NonlinearForces,
    SecondOrderFeel,
    forward_aft_default,
    nonlinear_torque,
)
from ffstwin.errors import ParameterError

RANGES = [  # (class, field, a refused value, the message's range, an accepted edge value)
    (FeelParams, "inertia", 0.0, "> 0 N m s^2", 1e-9),
    (FeelParams, "damping", -1.0, ">= 0 N m s/rad", 0.0),
    (FeelParams, "spring_rate", -1.0, ">= 0 N m/rad", 0.0),
    (FeelParams, "damping_per_q", -1.0, ">= 0 N m s/rad/Pa", 0.0),
    (FeelParams, "spring_rate_per_q", -1.0, ">= 0 N m/rad/Pa", 0.0),
    (FeelParams, "dynamic_pressure", 1.5e6, ">= 0 Pa and <= 1e+06 Pa", 1e6),
    (FeelParams, "dynamic_pressure", -1.0, ">= 0 Pa and <= 1e+06 Pa", 0.0),
    (NonlinearForces, "breakout", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "coulomb", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "viscous", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "detent_width", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "detent_torque", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "soft_stop_stiffness", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "hard_stop_stiffness", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "hard_stop_damping", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "shaker_torque", -1.0, ">= 0 SI", 0.0),
    (NonlinearForces, "coulomb_velocity", 0.0, "> 0 rad/s", 1e-9),
    (NonlinearForces, "shaker_frequency", 0.0, "> 0 rad/s", 1e-9),
    (NonlinearForces, "soft_stop_angle", 0.0, "> 0 rad and <= 1.5708 rad", 1e-9),
]


@pytest.mark.parametrize("cls, field, bad, text, edge", RANGES)
def test_each_parameter_is_checked_and_named(cls, field, bad, text, edge):
    """A refused value raises ParameterError naming Class.field, its range and unit; the
    range's edge itself is accepted (open ends refuse theirs)."""
    with pytest.raises(ParameterError) as err:
        cls(**{field: bad})
    assert str(err.value).startswith(f"{cls.__name__}.{field} must be {text}, got ")
    assert getattr(cls(**{field: edge}), field) == edge


def test_the_stop_angles_are_ordered():
    """The hard stop may not come before the soft one (equal is a stop with no soft band);
    neither beyond 90 deg."""
    with pytest.raises(ParameterError, match=r"NonlinearForces.hard_stop_angle must be >= 0.2 "):
        NonlinearForces(soft_stop_angle=0.2, hard_stop_angle=0.19)
    assert NonlinearForces(soft_stop_angle=0.2, hard_stop_angle=0.2).hard_stop_angle == 0.2
    edge = NonlinearForces(soft_stop_angle=math.pi / 2, hard_stop_angle=math.pi / 2)
    assert edge.hard_stop_angle == math.pi / 2
    with pytest.raises(ParameterError, match="soft_stop_angle must be > 0 rad and <= 1.5708"):
        NonlinearForces(soft_stop_angle=1.6)
    with pytest.raises(
        ParameterError, match=r"ForwardAftFeel.forward_inertia must be > 0 N m s\^2, got 0"
    ):
        ForwardAftFeel(forward_inertia=0.0)


@pytest.mark.parametrize(
    "field, bad, text",
    [
        ("cable_stiffness", -1.0, ">= 0 N m/rad"),
        ("cable_damping", math.nan, ">= 0 N m s/rad"),
        ("backlash", 0.6, ">= 0 rad and <= 0.5 rad"),
        ("aft_every", 0, "an integer in [1, 100000]"),
        ("aft_every", 2.5, "an integer in [1, 100000]"),
    ],
)
def test_the_forward_aft_links_are_checked(field, bad, text):
    """The cable and the host-rate divider refuse nonsense, naming the field."""
    with pytest.raises(ParameterError) as err:
        ForwardAftFeel(**{field: bad})
    assert str(err.value).startswith(f"ForwardAftFeel.{field} must be {text}, got ")


def test_q_feel_schedules_spring_and_damping():
    """G = G0 + G_q q, B = B0 + B_q q (Eq 24/25 with Q-feel), by hand at q = 8 kPa."""
    p = FeelParams(damping=100.0, spring_rate=1000.0, damping_per_q=0.01, spring_rate_per_q=0.2,
                   dynamic_pressure=8000.0)  # fmt: skip
    assert p.scheduled_spring_rate == 1000.0 + 0.2 * 8000.0
    assert p.scheduled_damping == 100.0 + 0.01 * 8000.0


def test_each_nonlinear_torque_term_by_hand():
    """Viscous, Coulomb (tanh over its velocity), detent (a sine lobe inside its width only),
    soft and hard stops (springs beyond their angles, either side; the hard stop's damper),
    the shaker only while on."""
    f = NonlinearForces(viscous=5.0, coulomb=2.0, coulomb_velocity=0.1)
    assert nonlinear_torque(f, 0.0, 0.3, 0.0, False) == pytest.approx(
        5.0 * 0.3 + 2.0 * math.tanh(3.0),
        rel=1e-15,  # the same arithmetic, rounding only
    )
    d = NonlinearForces(detent_angle=0.05, detent_width=0.02, detent_torque=4.0)
    assert nonlinear_torque(d, 0.06, 0.0, 0.0, False) == pytest.approx(4.0, rel=1e-12)  # u = 0.5
    assert nonlinear_torque(d, 0.04, 0.0, 0.0, False) == pytest.approx(-4.0, rel=1e-12)
    assert nonlinear_torque(d, 0.0701, 0.0, 0.0, False) == 0.0  # outside the width
    assert nonlinear_torque(d, 0.0299, 0.0, 0.0, False) == 0.0
    s = NonlinearForces(soft_stop_angle=0.2, soft_stop_stiffness=5e3, hard_stop_angle=0.25,
                        hard_stop_stiffness=5e4, hard_stop_damping=100.0)  # fmt: skip
    assert nonlinear_torque(s, 0.2, 1.0, 0.0, False) == 0.0  # on the soft stop, not in it
    assert nonlinear_torque(s, 0.22, 1.0, 0.0, False) == pytest.approx(5e3 * 0.02, rel=1e-12)
    assert nonlinear_torque(s, -0.22, 1.0, 0.0, False) == pytest.approx(-5e3 * 0.02, rel=1e-12)
    assert nonlinear_torque(s, 0.25, 1.0, 0.0, False) == pytest.approx(5e3 * 0.05, rel=1e-12)
    inside = 5e3 * 0.06 + 5e4 * 0.01 + 100.0 * 0.5
    assert nonlinear_torque(s, 0.26, 0.5, 0.0, False) == pytest.approx(inside, rel=1e-12)
    assert nonlinear_torque(s, -0.26, -0.5, 0.0, False) == pytest.approx(-inside, rel=1e-12)
    k = NonlinearForces(shaker_torque=3.0, shaker_frequency=2 * math.pi * 20.0)
    t = 0.0125  # a quarter period of 20 Hz
    assert nonlinear_torque(k, 0.0, 0.0, t, True) == pytest.approx(3.0, rel=1e-12)
    assert nonlinear_torque(k, 0.0, 0.0, t, False) == 0.0


def test_second_order_feel_first_step_and_statics():
    """From rest under T the first acceleration is T / I; the response settles at
    (T + trim) / G (the spring's static balance) and its rate at 0 (tolerance: 1e-9 of the
    deflection after 60 time constants of the slowest mode)."""
    p = FeelParams()
    f = SecondOrderFeel(p)
    angle, rate, acc = f.step(50.0, 1e-3)
    assert acc == pytest.approx(50.0 / p.inertia, rel=1e-15)  # the same quotient
    assert rate > 0.0 and angle == pytest.approx(1e-3 * rate, rel=1e-15)
    f.reset()
    f.trim = 20.0
    for _ in range(20000):
        angle, rate, acc = f.step(50.0, 1e-3)
    assert angle == pytest.approx(70.0 / p.spring_rate, rel=1e-9)
    assert abs(rate) < 1e-9 and abs(acc) < 1e-6
    f.reset(0.1)
    assert (f.angle, f.rate, f.acceleration, f.trim) == (0.1, 0.0, 0.0, 0.0)


def test_forward_aft_breakout_and_cable_free_play():
    """At rest the forward mass holds an applied torque up to the breakout; beyond it moves
    under the excess only (its first acceleration is (T - breakout) / I_f); with free play the
    cable carries nothing until its stretch passes half the backlash."""
    forces = NonlinearForces(breakout=3.0)
    f = ForwardAftFeel(forward_inertia=0.5, forces=forces)
    assert f.step(2.99, 5e-4) == (0.0, 0.0, 0.0)
    assert f.step(-3.0, 5e-4) == (0.0, 0.0, 0.0)
    _, _, acc = f.step(4.0, 5e-4)
    assert acc == pytest.approx((4.0 - 3.0) / 0.5, rel=1e-15)  # the same quotient
    _, _, acc = ForwardAftFeel(forward_inertia=0.5, forces=forces).step(-4.0, 5e-4)
    assert acc == pytest.approx(-2.0, rel=1e-15)
    free = ForwardAftFeel(forward_inertia=0.5, backlash=0.01, cable_stiffness=1e4)
    free.angle = 0.005  # exactly at half the free play: slack
    assert free._cable_torque() == 0.0
    free.angle = 0.008  # 3 mrad into the cable, the masses at rest
    assert free._cable_torque() == pytest.approx(1e4 * 0.003, rel=1e-12)
    free.angle = -0.008
    assert free._cable_torque() == pytest.approx(-1e4 * 0.003, rel=1e-12)


def test_the_aft_mass_runs_at_the_host_rate():
    """The surface is advanced every aft_every forward steps by aft_every x dt, driven by
    the cable torque; the trim reaches it."""
    f = ForwardAftFeel(aft_every=4)
    f.trim = 10.0
    assert f.aft.trim == 10.0 and f.trim == 10.0
    for _ in range(3):
        f.step(0.0, 5e-4)
    assert f.aft.angle == 0.0  # not yet
    f.step(0.0, 5e-4)
    reference = SecondOrderFeel(FeelParams())
    reference.trim = 10.0
    expected, _, _ = reference.step(f._cable, 4 * 5e-4)  # the cable torque of the 4th step
    assert f.aft.angle == pytest.approx(expected, rel=1e-12)
    f.reset(0.02)
    assert (f.angle, f.rate, f.time, f.aft.angle) == (0.02, 0.0, 0.0, 0.02)


def test_the_documented_default_forward_aft_feel():
    """forward_aft_default: 3 N m breakout held, a 1 N m s^2 forward mass (first acceleration
    (T - 3) / 1), the soft stop 5e3 N m/rad from 12 deg and the hard 5e4 N m/rad from 14 deg:
    a static push of 600 N m ends in the band between the static balances of 597 and 600 N m
    (found here by bisection on the stops, the aft spring and the cable)."""
    f = forward_aft_default()
    assert f.step(2.9, 5e-4) == (0.0, 0.0, 0.0)
    _, _, acc = f.step(5.0, 5e-4)
    assert acc == pytest.approx(2.0, rel=1e-12)
    g = FeelParams().spring_rate
    push = 600.0
    soft, hard = math.radians(12.0), math.radians(14.0)

    def root(applied):
        """Where applied = soft + hard stop torques + cable, the cable = G x aft angle and
        the forward angle = aft + cable / 2e4 (Coulomb's tanh is 0 at rest): bisection."""

        def residual(angle):
            stops = 5e3 * max(0.0, angle - soft) + 5e4 * max(0.0, angle - hard)
            cable = applied - stops
            return angle - (cable / g + cable / 2.0e4)

        lo, hi = 0.0, math.radians(20.0)
        for _ in range(80):
            mid = 0.5 * (lo + hi)
            lo, hi = (mid, hi) if residual(mid) < 0 else (lo, mid)
        return lo

    held, pushed = root(push - 3.0), root(push)
    f = forward_aft_default()
    angles = []
    for k in range(40000):
        f.step(push, 5e-4)
        if k >= 36000:
            angles.append(f.angle)
    # at rest the breakout deadband takes 3 N m off the push, moving it takes it back: the
    # column settles in the band between the two static balances (both in the hard stop)
    assert hard < held < pushed
    assert held - 1e-7 <= min(angles) and max(angles) <= pushed + 1e-7  # bisection to 1e-12
    frictionless = ForwardAftFeel(
        forces=NonlinearForces(
            coulomb=2.0, viscous=5.0, soft_stop_stiffness=5e3, hard_stop_stiffness=5e4
        )  # fmt: skip
    )
    for _ in range(40000):
        frictionless.step(push, 5e-4)
    # without breakout: the static balance itself, 1e-7 rad (the aft mode's residue after
    # 300 of its time constants)
    assert frictionless.angle == pytest.approx(pushed, abs=1e-7)
