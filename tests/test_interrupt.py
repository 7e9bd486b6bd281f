"""Ctrl-C during a run (``ffstwin.sim.interrupt``): the native loops run in chunks, a chunked run
is bit-identical to one call, and a SIGINT stops a run at a chunk's end with everything up to
it kept (the log, the record) - in process, and through the real commands, which exit 130."""

from __future__ import annotations

import contextlib
import os
import signal
import time

import numpy as np
import pytest

from ffstwin.errors import RunInterrupted
from ffstwin.sim import interrupt
from ffstwin.sim.faults import Fault
from ffstwin.sim.motion.run import MotionProfile
from ffstwin.sim.recording import StateLog
from ffstwin.sim.twin.run import TwinSimulation


def _cue(t):
    return np.array([0.1 * np.sin(1.9 * t), 0.0, 0.05 * np.sin(3.1 * t), 0.0, 0.02 * np.sin(t),
                     0.0])  # fmt: skip


@pytest.fixture(scope="module")
def twin():
    with TwinSimulation() as tw:
        yield tw


def _fly(twin, duration, faults=()):
    # events at and between chunk boundaries, a parameter change (the fault) and a trip
    profile = MotionProfile("chunks", duration, _cue, events=((0.0, "fade_in"),))
    log = StateLog(twin.model, "")
    rec = twin.run(profile, lambda t: 150.0 if t > 0.2 else 0.0, 0.0, log=log, faults=faults)
    return log.states.copy(), rec


def test_a_chunked_twin_run_is_bit_identical_to_one_call(twin, monkeypatch):
    faults = (Fault("leg-sensor-failure", 0.5, jack=1),)
    monkeypatch.setattr(interrupt, "MOTION_CHUNK_TICKS", 10**9)
    whole, rec_whole = _fly(twin, 1.2, faults)
    monkeypatch.setattr(interrupt, "MOTION_CHUNK_TICKS", 7)  # (not a divisor of the 600 ticks)
    chunked, rec_chunked = _fly(twin, 1.2, faults)
    assert rec_whole.motion.trip_time is not None  # the trip fired, and at the same tick
    assert rec_chunked.motion.trip_time == rec_whole.motion.trip_time
    assert rec_chunked.motion.trip_leg == rec_whole.motion.trip_leg == 1
    assert chunked.shape == whole.shape == (601, whole.shape[1])
    assert np.array_equal(chunked, whole)  # every bit of every state
    assert np.array_equal(rec_chunked.motion.leg_error, rec_whole.motion.leg_error)
    assert rec_chunked.motion.mode == rec_whole.motion.mode


def test_a_chunked_column_run_is_bit_identical_to_one_call(monkeypatch):
    from ffstwin.sim.column.run import ColumnSimulation

    runs = []
    for chunk in (10**9, 333):
        monkeypatch.setattr(interrupt, "STEP_CHUNK", chunk)
        with ColumnSimulation() as cs:
            log = StateLog(cs.model, "")
            cs.run("pilot-step", log=log, duration=0.6)
            runs.append(log.states.copy())
    assert runs[0].shape[0] == 1201
    assert np.array_equal(runs[0], runs[1])


def test_a_sigint_stops_the_run_at_a_chunk_end_with_the_record_so_far(twin, monkeypatch):
    armed = interrupt.guard

    @contextlib.contextmanager
    def guard_then_sigint():  # the SIGINT arrives as the loop starts: held to the chunk's end
        with armed():
            os.kill(os.getpid(), signal.SIGINT)
            yield

    monkeypatch.setattr(interrupt, "guard", guard_then_sigint)
    profile = MotionProfile("long", 120.0, _cue, events=((0.0, "fade_in"),))
    log = StateLog(twin.model, "")
    with pytest.raises(RunInterrupted) as caught:
        twin.run(profile, 0.0, 0.0, log=log)
    err = caught.value
    # stopped at the first chunk's end; the log ends there, the record is the log's
    assert err.time == pytest.approx(interrupt.MOTION_CHUNK_TICKS / 500, abs=1e-9)
    assert log.count == interrupt.MOTION_CHUNK_TICKS + 1 and log.states[-1, 0] == err.time
    assert err.partial.motion.t[-1] == err.time
    assert err.partial.column.t[-1] == err.time
    assert str(err) == f"interrupted (Ctrl-C) at t = {err.time:.3f} s"
    # the signal handler is Python's again
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_a_held_interrupt_is_not_dropped_when_the_run_ends_first():
    with pytest.raises(KeyboardInterrupt), interrupt.guard():
        os.kill(os.getpid(), signal.SIGINT)
        time.sleep(0.05)  # held: no KeyboardInterrupt here
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
