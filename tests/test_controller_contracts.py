"""Contracts of every controller and washout filter (hypothesis): for any bounded input
sequence it produces finite outputs, and the same sequence from the same start gives the same
outputs to the last bit. The inputs span each element's rated range and beyond it (a pilot
force to 2 kN, a cue to the envelope's corners, accelerations to 3 g), where saturation and
limits act; an element that returned NaN or inf there would be a blow-up the twin would
report as a failure mid-run."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ffstwin.controllers.feel import FeelParams, ForwardAftFeel, NonlinearForces, SecondOrderFeel
from ffstwin.controllers.followers import LowPass2, NotchFilter
from ffstwin.controllers.jack_servo import JackServo, JackServoParams
from ffstwin.controllers.pid import TUNED_PID, PidController
from ffstwin.sim.motion.washout_engine import Washout
from ffstwin.washout.adaptive import AdaptiveParams
from ffstwin.washout.classical import ClassicalWashout

SETTINGS = settings(max_examples=25, deadline=None, derandomize=True)


def sequences(low: float, high: float, width: int = 1, size: int = 200):
    """Piecewise-constant sequences (held 1-40 samples) of ``width``-vectors in [low, high]."""
    level = st.lists(st.floats(low, high, allow_nan=False), min_size=width, max_size=width)
    hold = st.integers(1, 40)
    return st.lists(st.tuples(level, hold), min_size=1, max_size=20).map(
        lambda pieces: np.array([lv for lv, n in pieces for _ in range(n)][:size], dtype=float)
    )


def _twice(make, feed, inputs):
    """The outputs of two fresh elements fed ``inputs``: checked finite and identical."""
    a = np.array([feed(e, u) for e in [make()] for u in inputs], dtype=float)
    b = np.array([feed(e, u) for e in [make()] for u in inputs], dtype=float)
    assert np.all(np.isfinite(a)), a[~np.isfinite(a)]
    assert np.array_equal(a, b)
    return a


@SETTINGS
@given(sequences(-0.05, 0.05, width=2))
def test_pid(inputs):
    """Reference and measured position [m] (the Part A stroke is +/-0.05 m)."""
    out = _twice(lambda: PidController(TUNED_PID, 5e-4), lambda c, u: c.update(u[0], u[1]), inputs)
    # rounding only: the output is clipped at the limit
    assert np.all(np.abs(out) <= TUNED_PID.output_limit + 1e-12)


@SETTINGS
@given(sequences(-0.7, 0.7, width=4))
def test_jack_servo(inputs):
    """Six jacks: target and measured extension [m] (the stroke is +/-0.6 m), p_A - p_B to
    +/-20 MPa, velocity to +/-2 m/s; the current stays within the servo's limit."""
    params = JackServoParams()

    def feed(servo, u):
        n = 6
        return servo(np.full(n, u[0]), np.full(n, u[1]), np.full(n, u[2] * 3e7),
                     np.full(n, u[3] * 3.0)).copy()  # fmt: skip

    out = _twice(lambda: JackServo(params, 6, 5e-4), feed, inputs)
    # rounding only: the output is clipped at the limit
    assert np.all(np.abs(out) <= params.current_limit + 1e-12)


@SETTINGS
@given(sequences(-2000.0, 2000.0))
def test_feel_models(inputs):
    """The pilot's torque through the grip lever (0.8 m): Eq 24/25 and the forward/aft model
    with every nonlinear force on (breakout, friction, detent, both stops, the shaker)."""
    forces = NonlinearForces(breakout=3.0, coulomb=2.0, viscous=5.0, detent_width=0.02,
                             detent_torque=2.0, soft_stop_stiffness=5e3, hard_stop_stiffness=5e4,
                             hard_stop_damping=50.0, shaker_torque=3.0)  # fmt: skip

    def forward_aft():
        f = ForwardAftFeel(FeelParams(), forces=forces)
        f.shaker_on = True
        return f

    for make in (lambda: SecondOrderFeel(FeelParams()), forward_aft):
        _twice(make, lambda f, u: f.step(0.8 * u[0], 5e-4), inputs)


@SETTINGS
@given(sequences(-1e4, 1e4))
def test_loop_filters(inputs):
    """The column loop's notch (at the linkage mode) and second-order low-pass on a load-cell
    torque [N m]."""
    for make in (lambda: NotchFilter(2 * np.pi * 12.0, 5e-4), lambda: LowPass2(20.0, 5e-4)):
        _twice(make, lambda f, u: f(u[0]), inputs)


@SETTINGS
@given(sequences(-30.0, 30.0, width=6))
def test_washouts(inputs):
    """Specific force to +/-3 g and rates to +/-3 rad/s (the inputs' scale: u[:3] m/s^2,
    u[3:] / 10 rad/s), the Python classical washout and the compiled classical and adaptive
    ones, on whole blocks; the compiled classical equals the Python one (its reference)."""
    f, w = inputs[:, :3], inputs[:, 3:] / 10.0
    python = ClassicalWashout()
    reference = np.array([python(fk, wk) for fk, wk in zip(f, w, strict=True)])
    assert np.all(np.isfinite(reference))
    for adaptive in (None, AdaptiveParams()):
        runs = [Washout(adaptive=adaptive).run(f, w) for _ in range(2)]
        for field in ("pose", "leg_use", "adaptation", "tilt"):
            a, b = getattr(runs[0], field), getattr(runs[1], field)
            assert np.all(np.isfinite(a)) and np.array_equal(a, b), field
        if adaptive is None:
            # the same recursion compiled: rounding only (operation order differs)
            np.testing.assert_allclose(runs[0].pose, reference, rtol=1e-9, atol=1e-9)
