"""Feel models and followers as units."""

import math

import numpy as np
import pytest

from ffstwin.controllers.feel import (
    FeelParams,
    ForwardAftFeel,
    NonlinearForces,
    SecondOrderFeel,
    nonlinear_torque,
)
from ffstwin.controllers.followers import NotchFilter, PositionFollower, VelocityFollower
from ffstwin.errors import ParameterError


def test_second_order_feel_statics_and_frequency():
    p = FeelParams()
    feel = SecondOrderFeel(p)
    for _ in range(20000):
        feel.step(100.0, 5e-4)
    assert feel.angle == pytest.approx(100.0 / p.spring_rate, rel=1e-6)  # G delta = tau
    # Q-feel: G and B grow with dynamic pressure
    q = FeelParams(spring_rate_per_q=0.1, damping_per_q=0.01, dynamic_pressure=5000.0)
    assert q.scheduled_spring_rate == pytest.approx(1626.98 + 500.0)
    assert q.scheduled_damping == pytest.approx(154.3474 + 50.0)


def test_forward_aft_reduces_to_the_surface_with_a_stiff_cable():
    aft = FeelParams()
    fa = ForwardAftFeel(
        aft, forward_inertia=0.05, cable_stiffness=2e5, cable_damping=500.0, aft_every=1
    )
    ref = SecondOrderFeel(aft)
    for _ in range(4000):
        fa.step(80.0, 5e-4)
        ref.step(80.0, 5e-4)
    assert fa.aft.angle == pytest.approx(ref.angle, rel=2e-3)
    assert fa.angle - fa.aft.angle == pytest.approx(
        80.0 / 2e5, rel=1e-2
    )  # the cable stretch carries the torque


def test_breakout_friction_stops_and_shaker():
    f = NonlinearForces(
        breakout=10.0,
        coulomb=5.0,
        viscous=2.0,
        soft_stop_stiffness=1e3,
        hard_stop_stiffness=1e5,
        shaker_torque=3.0,
    )
    fa = ForwardAftFeel(FeelParams(), forces=f)
    for _ in range(2000):
        fa.step(8.0, 5e-4)  # below breakout: the column does not move
    assert fa.angle == 0.0
    assert nonlinear_torque(f, 0.0, 1.0, 0.0, False) == pytest.approx(2.0 + 5.0 * math.tanh(100.0))
    beyond = f.hard_stop_angle + 0.01
    assert nonlinear_torque(f, beyond, 0.0, 0.0, False) == pytest.approx(
        1e3 * (beyond - f.soft_stop_angle) + 1e5 * 0.01
    )
    t = 0.25 / 20.0  # a quarter shaker period
    assert nonlinear_torque(f, 0.0, 0.0, t, True) == pytest.approx(3.0)
    with pytest.raises(ParameterError, match="hard_stop_angle"):
        NonlinearForces(soft_stop_angle=0.3, hard_stop_angle=0.2)


def test_followers_and_notch():
    pos = PositionFollower()
    # i = K2 K3 (alpha R_b theta - x_p) = 0.469 A/m * (0.14986 * 0.01 - 0.001)
    assert pos.current(0.01, 0, 0, 0.001, 0, 0, 0, 5e-4) == pytest.approx(
        1.56e-3 * 300.47 * (0.59 * 0.254 * 0.01 - 0.001)
    )
    assert pos.current(10.0, 0, 0, 0.0, 0, 0, 0, 5e-4) == pytest.approx(0.020)  # saturates at I_sat
    vel = VelocityFollower(position_gain=0.0, rate_gain=0.0)
    # pure flow feed-forward: the piston rate per ampere is C_i / A
    assert vel.current(0, 0.1, 0, 0, 0, 0, 0, 5e-4) == pytest.approx(
        0.59 * 0.254 * 0.1 * 15.22e-4 / 0.089309
    )
    w0, dt = 2 * math.pi * 12.0, 5e-4
    n = NotchFilter(w0, dt, damping_zero=0.0, damping_pole=0.5)
    t = np.arange(0, 2.0, dt)
    y = np.array([n(v) for v in np.sin(w0 * t)])
    assert np.abs(y[len(y) // 2 :]).max() < 1e-3  # the notch frequency is removed
