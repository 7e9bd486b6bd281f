"""Motion-system QTG (Part 60 3.a-3.c) on the twin, and the Bode bookkeeping."""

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
    # at 20 Hz, the band's edge, the heave response lags between 45 and 90 deg (measured
    # -74 deg: the servo's bandwidth ends there, it does not cross -90 deg inside the band)
    assert -90.0 < ph[2] < -45.0
    ta = turn_around()
    # the turn-around bump held to the 0.05 g band the QTG report judges it by (Part 60 gives
    # no number; the same band as its repeatability tolerance; measured 0.008-0.015 g)
    assert ta["reversals"] >= 4 and ta["turnaround_peak_noise"] < 0.05 * 9.81
    rp = repeatability()
    assert rp["passed"]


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


def test_targets_outside_the_measured_band_are_not_judged():
    # a grid of 0.05 Hz alone does not reach 1 Hz: the lag is not judged (None, not failed);
    # flatness (a point to 2 Hz) and the peak are
    from ffstwin.qtg.motion_frequency_response import design_targets

    pts = [_point(0.05, 0.1, -0.5)]
    fr = FrequencyResponse(points={"heave": {"qtg": pts}}, pressure_min={"heave": {"qtg": [1]}})
    r = design_targets(fr)["heave"]
    assert r["lag_at_1hz"] is None and r["flat"] and r["peak"] and r["passed"]
    assert not r["full_band"]
    fr.points["heave"]["qtg"] = [_point(5.0, 3.5, -40.0)]  # above 2 Hz only, a high peak
    r = design_targets(fr)["heave"]
    assert r["flat"] is None and r["peak"] is False and not r["passed"]
    fr.failures["heave"] = ["heave 5 Hz: cavitated"]
    fr.points["heave"]["qtg"] = [_point(5.0, 1.0, -40.0)]
    assert design_targets(fr)["heave"]["passed"] is False  # a failed run fails the DOF
