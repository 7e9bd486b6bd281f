"""Every bundled JSBSim script of the 737, the B747 and the C172 (its first 120 s at most) flown
open loop (``jsbsim:SCRIPT``) on the hydraulic motion base, through the classical and the
adaptive washout in turn (script by script: the suite's time; the 737's steady turn through
both): no run
fails, every beyond-rating cue is limited by the motion control and reported, no leg reaches
its end cushion's stop; in the 737's coordinated steady turn the cab gives no lateral cue."""

import math
from concurrent.futures import ProcessPoolExecutor

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.controllers.motion_control import MotionControlParams
from ffstwin.errors import ScenarioError
from ffstwin.host.jsbsim_script import script_flight, script_names

AIRCRAFT = ("737", "B747", "c172x", "c172r", "c172p")
BROKEN = {  # scripts JSBSim 1.3.3 itself cannot fly, and why
    "737_cruise_steady_turn_simplex": "simulation/do_simplex_trim",  # no such property in 1.3.3
}
SCRIPTS = tuple(s for a in AIRCRAFT for s in script_names(a) if s not in BROKEN)
LATERAL_THRESHOLD = 0.17  # m/s^2, Telban & Cardullo's sway threshold (REFERENCES.md)
FADE_IN = MotionControlParams().fade_time  # s the cue takes to fade in from the start


def _washouts(script: str) -> tuple[str, ...]:
    """The washouts ``script`` flies through: the two in turn, both for the 737's turn."""
    if script == "737_cruise_steady_turn":
        return ("classical", "adaptive")
    return (("classical", "adaptive")[SCRIPTS.index(script) % 2],)


def _fly(script: str) -> dict:
    """``script``'s first 120 s through its washouts (:func:`_washouts`) on the base."""
    from ffstwin.qtg.motion_metrics import cue_limitation
    from ffstwin.sim.motion.cueing import cueing_profile
    from ffstwin.sim.motion.run import MotionBaseSimulation

    flight = script_flight(script, duration=120.0)
    out = {"duration": float(flight.duration)}
    with MotionBaseSimulation() as base:
        for washout in _washouts(script):
            rec = base.run(cueing_profile(flight, washout, "simona"))
            ext = rec.leg_length - base.config.geometry.neutral_leg_length
            out[washout] = {
                "finite": bool(np.all(np.isfinite(rec.pose)) and np.all(np.isfinite(rec.pose_cmd))),
                "final_mode": rec.mode[-1],
                "leg_use": float(np.abs(ext).max() / (base.config.geometry.jack_stroke / 2)),
                "limitation": cue_limitation(rec),
                "t": rec.t,
                "lateral": rec.cab_specific_force()[:, 1],
            }
    return out


@pytest.fixture(scope="module")
def flown():
    with ProcessPoolExecutor(max_workers=2) as pool:  # CI's two cores
        return dict(zip(SCRIPTS, pool.map(_fly, SCRIPTS), strict=True))


@pytest.mark.slow
def test_every_bundled_script_flies_through_a_washout_limited_and_reported(flown):
    assert {"737_cruise_steady_turn", "B747_script1", "c172_elevator_doublet"} <= set(flown)
    assert {w for s in SCRIPTS for w in _washouts(s)} == {"classical", "adaptive"}
    for script, runs in flown.items():
        for washout in _washouts(script):
            r = runs[washout]
            assert r["finite"] and r["final_mode"] == "neutral", (script, washout)
            assert r["leg_use"] < 1.0, (script, washout, r["leg_use"])  # never on a stop
            lim = r["limitation"]
            for k in ("leg_velocity_limited_fraction", "leg_acceleration_limited_fraction"):
                assert 0.0 <= lim[k] <= 1.0 and math.isfinite(lim[k]), (script, washout, k)


@pytest.mark.slow
def test_the_737_steady_turn_gives_no_lateral_cue_in_the_cab(flown):
    """Once the coordinated turn is established (the bank within 1 deg of its held value - the
    script starts trimmed in it - and the cue faded in), the sensed lateral specific force in
    the cab stays below the 0.17 m/s^2 sway threshold."""
    flight = script_flight("737_cruise_steady_turn", duration=120.0)
    bank = flight.euler[:, 0]
    held = bank[-1]
    outside = np.flatnonzero(np.abs(bank - held) > math.radians(1.0))
    established = (flight.t[outside[-1]] if outside.size else 0.0) + FADE_IN
    assert abs(math.degrees(held)) > 20.0  # a real turn
    for washout in ("classical", "adaptive"):
        r = flown["737_cruise_steady_turn"][washout]
        sel = r["t"] > established
        assert sel.any()
        assert np.max(np.abs(r["lateral"][sel])) < LATERAL_THRESHOLD, washout


@pytest.mark.parametrize("script,why", sorted(BROKEN.items()))
def test_a_script_jsbsim_cannot_fly_is_one_line_naming_why(tmp_path, capsys, script, why):
    with pytest.raises(ScenarioError, match=why):
        script_flight(script, duration=5.0)
    assert main(["motion", "--profile", f"jsbsim:{script}", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and why in err[0], err


def test_an_unknown_script_is_refused_before_anything_flies(tmp_path, capsys):
    assert main(["motion", "--profile", "jsbsim:737_cruse", "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "no JSBSim script '737_cruse'" in err and "737_cruise" in err
