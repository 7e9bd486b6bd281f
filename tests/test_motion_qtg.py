"""Motion-system QTG (Part 60 3.a-3.c) on the twin, and the Bode bookkeeping."""

import pytest

from ffstwin.qtg.motion_tests import (
    FrequencyResponse,
    frequency_response,
    repeatability,
    turn_around,
)


def test_phase_90_interpolation():
    fr = FrequencyResponse(
        frequencies={"heave": [1.0, 10.0, 100.0]},
        gain_db={"heave": [0, 0, 0]},
        phase_deg={"heave": [-10.0, -80.0, -100.0]},
    )
    # -90 deg lies halfway (in log f) between 10 and 100 Hz
    assert fr.phase_90_frequency("heave") == pytest.approx(10**1.5)
    fr.phase_deg["heave"] = [-10.0, -20.0, -30.0]
    assert fr.phase_90_frequency("heave") is None


@pytest.mark.slow
def test_heave_frequency_response_turn_around_repeatability():
    fr = frequency_response(dofs=("heave",), frequencies=(0.5, 2.0, 20.0))
    g = fr.gain_db["heave"]
    assert abs(g[0]) < 0.2 and abs(g[1]) < 1.0
    f90 = fr.phase_90_frequency("heave")
    assert f90 is not None and 5.0 < f90 < 20.0
    ta = turn_around()
    assert ta["reversals"] >= 4 and ta["turnaround_peak_noise"] < 0.1 * 9.81
    rp = repeatability()
    assert rp["passed"] and rp["max_deviation_g"] < 0.05
