"""Feel models and followers as units."""

import math

import numpy as np
import pytest

from ffstwin.controllers.feel import (
    FeelParams,
    ForwardAftFeel,
    NonlinearForces,
    SecondOrderFeel,
)
from ffstwin.controllers.followers import NotchFilter, PositionFollower, VelocityFollower
from ffstwin.errors import ParameterError


def test_second_order_feel_statics_and_frequency():
    p = FeelParams()
    feel = SecondOrderFeel(p)
    for _ in range(20000):
        feel.step(100.0, 5e-4)
    # G delta = tau: 10 s is e^-113 of the zeta wn = 11 /s transient, and the implicit step's
    # fixed point is exact: rounding only
    assert feel.angle == pytest.approx(100.0 / p.spring_rate, rel=1e-12)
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
    # after 2 s both have settled to the same statics (measured 1e-7 left of the transient)
    assert fa.aft.angle == pytest.approx(ref.angle, rel=1e-6)
    assert fa.angle - fa.aft.angle == pytest.approx(
        80.0 / 2e5, rel=1e-5
    )  # the cable stretch carries the torque (settled as above, of a 4e-4 rad stretch)


def test_breakout_friction_stops_and_shaker():
    """The forward mass's forces by what they do, each against another method:

    - below the breakout torque the column does not move;
    - friction: a free forward mass (no cable) under a constant torque T reaches the rate w at
      which viscous + Coulomb friction balance T - the root of T = b w + F_c tanh(w / w_c) found
      by brentq - to 1e-6 (the implicit step's steady state is exact);
    - stops: pushed beyond both stops it comes to rest where the push balances the stops and,
      through the cable, the aft spring: the root (brentq) of
      T - S(theta) = G (theta - (T - S(theta)) / k_cable), S the soft + hard stop law, to 1e-6;
    - the stick shaker shakes the column hands-off at its 20 Hz (the spectrum's peak, to the
      0.25 Hz resolution of a 4 s window); shaker off, nothing moves.
    """
    from scipy.optimize import brentq

    f = NonlinearForces(breakout=10.0, coulomb=5.0, viscous=2.0)
    fa = ForwardAftFeel(FeelParams(), forces=f)
    for _ in range(2000):
        fa.step(8.0, 5e-4)  # below breakout: the column does not move
    assert fa.angle == 0.0
    friction = NonlinearForces(coulomb=5.0, viscous=2.0)
    free = ForwardAftFeel(FeelParams(), forward_inertia=0.05, cable_stiffness=0.0,
                          cable_damping=0.0, forces=friction)  # fmt: skip
    for _ in range(8000):
        free.step(30.0, 5e-4)
    rate = brentq(lambda w: 2.0 * w + 5.0 * math.tanh(w / 0.01) - 30.0, 0.0, 100.0, xtol=1e-14)
    assert free.rate == pytest.approx(rate, rel=1e-6)  # 12.5 rad/s

    stops = NonlinearForces(soft_stop_stiffness=1e3, hard_stop_stiffness=1e5)
    fa = ForwardAftFeel(FeelParams(), cable_stiffness=2e4, cable_damping=200.0, forces=stops,
                        aft_every=1)  # fmt: skip
    push = 600.0
    for _ in range(40000):
        fa.step(push, 5e-4)
    g, k = FeelParams().spring_rate, 2e4

    def stop_law(theta):
        return (1e3 * max(0.0, theta - stops.soft_stop_angle)
                + 1e5 * max(0.0, theta - stops.hard_stop_angle))  # fmt: skip

    rest = brentq(lambda th: push - stop_law(th) - g * (th - (push - stop_law(th)) / k), 0.0, 1.0,
                  xtol=1e-15)  # fmt: skip
    assert rest > stops.hard_stop_angle  # into the hard stop
    assert fa.angle == pytest.approx(rest, rel=1e-6)

    shaker = ForwardAftFeel(FeelParams(), forces=NonlinearForces(shaker_torque=3.0))
    still = ForwardAftFeel(FeelParams(), forces=NonlinearForces(shaker_torque=3.0))
    shaker.shaker_on = True
    angles = []
    for _ in range(16000):
        shaker.step(0.0, 5e-4)
        still.step(0.0, 5e-4)
        angles.append(shaker.angle)
    window = np.asarray(angles[8000:])
    spectrum = np.abs(np.fft.rfft(window - window.mean()))
    frequencies = np.fft.rfftfreq(window.size, 5e-4)
    assert frequencies[np.argmax(spectrum)] == pytest.approx(20.0, abs=0.25)
    assert still.angle == 0.0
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
    # the notch frequency is removed: prewarped, the zero is exactly at w0, and the poles'
    # transient (zeta 0.5 at 75 rad/s) is e^-38 after 1 s: rounding only
    assert np.abs(y[len(y) // 2 :]).max() < 1e-9
