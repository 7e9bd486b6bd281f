"""Motion-system QTG (Part 60 3.a-3.c) on the twin, and the Bode bookkeeping."""

import math

import pytest

from ffstwin.qtg.motion_frequency_response import FrequencyResponse, frequency_response
from ffstwin.qtg.motion_tests import repeatability, turn_around
from ffstwin.qtg.sine_response import SinePoint


def _point(f, gain, phase):
    return SinePoint(f, gain, phase, True, 0.0, 0.0, 0.0, 1.0, (0.0, 1.0), 1.0, 1.0)


def test_phase_90_on_the_unwrapped_phase():
    # -90 deg lies halfway (in log f) between 10 and 100 Hz; a lag through -180 deg (wrapped
    # to +170) must not read as a crossing back
    pts = [_point(1.0, 0, -10.0), _point(10.0, 0, -80.0), _point(100.0, 0, -100.0),
           _point(200.0, 0, 170.0)]  # fmt: skip
    fr = FrequencyResponse(points={"heave": {"qtg": pts}}, pressure_min={"heave": {"qtg": [1] * 4}})
    assert fr.phase_90_frequency("heave") == pytest.approx(10**1.5)
    assert fr.series("heave")[2][-1] == pytest.approx(-190.0)
    fr.points["heave"]["qtg"] = pts[:1]
    assert fr.phase_90_frequency("heave") is None


@pytest.mark.slow
def test_heave_frequency_response_turn_around_repeatability():
    fr = frequency_response(
        dofs=("heave",), frequencies=(0.5, 2.0, 20.0), amplitudes={"qtg": 1.0}, refine=False
    )
    f, g, ph = fr.series("heave")
    # the Part 60 tolerances do not apply to 3.a; these are the design targets to 2 Hz
    assert abs(g[0]) < 0.2 and abs(g[1]) < 1.0
    assert all(p.settled for p in fr.points["heave"]["qtg"][:2])
    assert -ph[0] < 10.0 * 0.5  # lag at 0.5 Hz, under half the 1 Hz target
    assert math.isfinite(g[2])
    ta = turn_around()
    assert ta["reversals"] >= 4 and ta["turnaround_peak_noise"] < 0.1 * 9.81
    rp = repeatability()
    assert rp["passed"] and rp["max_deviation_g"] < 0.05


def test_transport_delay_of_a_command_step():
    from ffstwin.qtg.motion_tests import transport_delay

    # a 3 mm heave step at the motion command input: the 30 Hz command low-pass and the servo
    # put the 5 % onset after ~10 ms; the budget for the whole chain is 100 ms (Level C/D).
    # The bound: the command low-pass alone takes ~4 ms to 5 % of a step, and the motion
    # system's share must leave most of the 100 ms to the host
    r = transport_delay("heave", 0.003)
    assert 4.0 < r["transport_delay_ms"] < 30.0
    assert r["half_step_ms"] > r["transport_delay_ms"]
    assert r["share_of_budget"] == pytest.approx(r["transport_delay_ms"] / 100.0)


def test_leg_balance_in_heave():
    from ffstwin.qtg.motion_tests import leg_balance

    # the base is symmetric and the payload centred: in heave the six jacks move and carry
    # alike. 1 % / 1 deg would show a jack out of balance (a leaking chamber, a mis-set
    # offset); the twin's own spread is the sensor noise of the QTG runs
    r = leg_balance()
    assert r["extension_amplitude_spread_percent"] < 1.0
    assert r["extension_phase_spread_deg"] < 1.0
    assert r["pressure_difference_amplitude_spread_percent"] < 1.0
