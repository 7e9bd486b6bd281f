"""Faults injected into the composed twin and the interlocks' answers (``ffstwin.sim.faults``):
each fault's test asserts the response against a hand calculation or the interlock's own
specification, and that the log holds the whole run."""

import json

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.controllers.motion_interlocks import TrackingTripParams
from ffstwin.errors import ScenarioError
from ffstwin.sim.faults import Fault, interlock_response
from ffstwin.sim.motion.run import MotionProfile
from ffstwin.sim.recording import StateLog
from ffstwin.sim.twin.run import TwinSimulation

FAULT_TIME = 2.0  # s
PILOT_FORCE = 150.0  # N on the grip from 1 s on


def _cue(t):
    """A gentle surge/heave/pitch cue: the legs moving when the fault strikes."""
    return np.array([0.1 * np.sin(1.9 * t), 0.0, 0.05 * np.sin(3.1 * t), 0.0, 0.02 * np.sin(t),
                     0.0])  # fmt: skip


@pytest.fixture(scope="module")
def twin():
    with TwinSimulation() as tw:
        yield tw


def _run(twin, fault, duration=4.0, pilot=PILOT_FORCE, cue=_cue):
    profile = MotionProfile("fault", duration, cue, events=((0.0, "fade_in"),))
    log = StateLog(twin.model, "")
    rec = twin.run(profile, lambda t: pilot if t > 1.0 else 0.0, 0.0, log=log,
                   faults=() if fault is None else (fault,))  # fmt: skip
    # the log holds every tick to the end of the run
    assert log.count == int(round(duration * 500)) + 1
    assert rec.motion.t[-1] == pytest.approx(duration)
    return rec


@pytest.mark.parametrize("opening", [0.2, -0.2])
def test_a_stuck_valve_trips_on_tracking_error_and_parks_on_the_dumped_supply(twin, opening):
    """Jack 3's spool sticks 20 % open (either way) at 2 s: its leg runs away at ~0.2-0.45 m/s,
    so the 30 mm limit is crossed within ~0.15 s, + the 20 ms persistence; the trip dumps the
    supply (0.2 s time constant: under 1e-6 of it 4 s later) and the base settles."""
    fault = Fault("valve-stuck", FAULT_TIME, jack=3, value=opening)
    rec = _run(twin, fault, duration=14.0)
    r = interlock_response(fault, rec)
    assert r["trip_leg"] == 3
    assert TrackingTripParams().persistence <= r["tripped_after_s"] < 0.3
    assert r["final_mode"] == "settled" and r["parked_after_s"] is not None
    assert r["supply_at_end_pa"] < 1e-6 * 20.7e6
    # until the fault the leg tracked (a few mm); the fault took it far beyond the limit
    before = rec.motion.t < FAULT_TIME
    assert np.abs(rec.motion.leg_error[before, 3]).max() < 0.01
    assert r["max_leg_error_m"] > TrackingTripParams().limit


def test_a_failed_leg_transducer_trips_at_once(twin):
    """Jack 1's transducer falls to its zero (the retracted end, -0.6 m): the error is ~0.6 m
    at the next tick, so the trip fires after exactly the persistence (10 ticks, 20 ms)."""
    fault = Fault("leg-sensor-failure", FAULT_TIME, jack=1)
    rec = _run(twin, fault, duration=14.0)
    r = interlock_response(fault, rec)
    assert r["trip_leg"] == 1
    # counted in 2 ms motion ticks: one tick either way, plus its 0.5 ms physics step
    assert r["tripped_after_s"] == pytest.approx(TrackingTripParams().persistence, abs=2.5e-3)
    assert r["final_mode"] == "settled"


def test_a_valve_null_bias_is_held_by_the_servo(twin):
    """A 5 % null bias (0.01 A of the 0.2 A rated current) on jack 0 of a still base: no trip;
    the position loop holds it with a steady error shifted by -I_bias / K_P = -0.01 / 6 A/m
    = -1.667 mm (the servo's other terms vanish in a steady state; the notch passes DC at
    unit gain). 1 % tolerance: the 8 s it has to settle."""

    def still(t):
        return np.zeros(6)

    fault = Fault("valve-null-bias", FAULT_TIME, jack=0)
    healthy = _run(twin, None, duration=10.0, pilot=0.0, cue=still)
    biased = _run(twin, fault, duration=10.0, pilot=0.0, cue=still)
    r = interlock_response(fault, biased)
    assert r["tripped_after_s"] is None and r["final_mode"] == "neutral"
    last = biased.motion.t > 9.0
    shift = biased.motion.leg_error[last, 0].mean() - healthy.motion.leg_error[last, 0].mean()
    assert shift == pytest.approx(-0.05 * 0.2 / 6.0, rel=0.01)


def test_a_load_cell_dropout_under_the_pilots_hand_trips_the_control_loader(twin):
    """The cell reads 0 from 2 s while the pilot holds 150 N (cell torque 120 N m): the
    agreement check's 5 Hz low-pass crosses 40 N m after -ln(1 - 40/120) / (2 pi 5) = 13 ms,
    then 0.1 s of persistence: the trip at 0.113 s (+/- 10 ms: the column's own motion);
    the valve at null, the cause named."""
    fault = Fault("loadcell-dropout", FAULT_TIME)
    rec = _run(twin, fault)
    r = interlock_response(fault, rec)
    assert r["tripped_after_s"] == pytest.approx(0.113, abs=0.01)
    assert r["cause"] == "load cell disagrees with the actuator"
    assert r["valve_current_at_end_a"] == 0.0


def test_a_hands_off_dropout_does_not_trip(twin):
    """The same dropout with no hand on the grip: the cell would read what the actuator
    carries anyway - nothing disagrees, and the channel stays on."""
    rec = _run(twin, Fault("loadcell-dropout", FAULT_TIME), pilot=0.0)
    assert not rec.column.tripped.any()


def test_load_cell_spikes_are_rejected_then_trip_the_channel(twin):
    """20 kN spikes (beyond the 15.7 kN range) one tick (4 samples) every 50 ms from 2 s: each
    adds 4 to the rejection count and the 96 good samples between take 1.92 off, so the count
    reaches 20 during the 9th spike, 8 x 50 ms = 0.40 s after the first; the feel model never
    saw a spike (rejected readings are replaced by the last good one)."""
    fault = Fault("loadcell-spikes", FAULT_TIME, period=0.05)
    rec = _run(twin, fault)
    r = interlock_response(fault, rec)
    assert r["cause"] == "load cell out of range"
    # counted on the 2 ms tick the spike lands on, plus a 0.5 ms physics step
    assert r["tripped_after_s"] == pytest.approx(0.40, abs=0.0025)
    healthy = _run(twin, None)
    before = rec.column.t < FAULT_TIME + 0.39
    # the held sample differs from the live one by at most a tick's change of a smooth force
    err = np.abs(rec.column.model_angle[before] - healthy.column.model_angle[before]).max()
    assert err < 1e-4 * np.abs(healthy.column.model_angle).max()
    # no spike reached the loop: every reading it used is inside the cell's range
    # (1.25 x the 12.6 kN the cell carries when the actuator stalls)
    assert np.abs(rec.column.loadcell_force[before]).max() < 1.25 * 12.59e3


def test_a_jack_fault_through_a_scenario_keeps_its_log(tmp_path):
    """``ffstwin run`` with a stuck valve: the summary names the trip and the log is whole."""
    p = tmp_path / "s.toml"
    p.write_text(
        'name = "stuck"\nduration = 6.0\n[flight]\nprofile = "takeoff"\n'
        '[[faults]]\nkind = "valve-stuck"\ntime = 2.0\njack = 4\nvalue = 0.3\n'
    )
    out = tmp_path / "o"
    assert main(["run", str(p), "--out", str(out), "--no-video", "--no-rerun"]) == 0
    s = json.loads((out / "summary.json").read_text())
    (f,) = s["faults"]
    assert f["trip_leg"] == 4 and 0.0 < f["tripped_after_s"] < 0.3
    assert s["motion"]["tracking_trip_s"] == pytest.approx(2.0 + f["tripped_after_s"])
    from ffstwin.sim.recording import load_log

    assert load_log(out / "twin.h5").time[-1] == pytest.approx(6.0)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        ({"kind": "valve-stuck", "time": 1.0, "jack": 6}, "jack must be 0-5"),
        ({"kind": "valve-stuck", "time": 1.0, "value": 2.0}, "value must be a number in [-1, 1]"),
        ({"kind": "valve-stuck", "time": 1.0, "value": float("nan")}, "value must be a number"),
        ({"kind": "supply-loss", "time": 1.0, "value": 0.1}, "takes no value"),
        ({"kind": "loadcell-spikes", "time": 1.0, "period": 0.0}, "period must be"),
        ({"kind": "loadcell-dropout", "time": 1.0, "duration": -1.0}, "duration must be"),
        ({"kind": "supply-loss", "time": 1.0, "jack": 2}, "takes no jack"),
        ({"kind": "valve-stuck", "time": 1.0, "duration": 2.0}, "takes no duration or period"),
    ],
)
def test_bad_faults_are_named(kwargs, message):
    with pytest.raises(ScenarioError, match=None) as err:
        Fault(**kwargs)
    assert message in str(err.value)
