"""Ctrl-C during a run: the native loops run in short chunks, and a SIGINT that arrives while
one runs is held until the chunk ends, then stops the run as a :class:`RunInterrupted` at a
consistent state (the log and the record complete up to that tick), so the runner can keep
what it has. Outside a run a SIGINT is Python's usual ``KeyboardInterrupt``; a second SIGINT
during a run is too (a chunk that never ends cannot hold the user).

Chunks are sized so a held interrupt waits well under 0.1 s (``MOTION_CHUNK_TICKS``,
``STEP_CHUNK``); the signal handler is process-global, so the guard is only armed from the
main thread (elsewhere, and in worker processes' threads, runs go on unguarded).
"""

from __future__ import annotations

import contextlib
import signal
import threading

from ffstwin.errors import RunInterrupted

__all__ = ["guard", "check", "MOTION_CHUNK_TICKS", "STEP_CHUNK"]

# motion ticks per native call: 250 ticks = 0.5 s simulated, ~25 ms of wall at the twin's ~20x
MOTION_CHUNK_TICKS = 250
# physics steps per native call of the plain input loop: 2000 steps (0.2-1 s simulated at
# 0.1-0.5 ms; the column's steps take ~15 us, so ~30 ms of wall)
STEP_CHUNK = 2000

_state = {"depth": 0, "requested": False, "previous": None}
_lock = threading.Lock()


def _handler(signum, frame):
    if _state["requested"]:  # a second Ctrl-C: do not wait
        raise KeyboardInterrupt
    _state["requested"] = True


@contextlib.contextmanager
def guard():
    """Hold SIGINT while the block runs: it is then seen by :func:`check`. Nestable; a no-op
    off the main thread or where SIGINT is ignored."""
    armed = False
    if threading.current_thread() is threading.main_thread():
        with _lock:
            if _state["depth"] == 0:
                current = signal.getsignal(signal.SIGINT)
                if current is signal.default_int_handler:
                    _state["previous"] = current
                    _state["requested"] = False
                    signal.signal(signal.SIGINT, _handler)
                    armed = True
            else:
                armed = True
            if armed:
                _state["depth"] += 1
    try:
        yield
    finally:
        if armed:
            with _lock:
                _state["depth"] -= 1
                if _state["depth"] == 0:
                    signal.signal(signal.SIGINT, _state["previous"])
                    requested, _state["requested"] = _state["requested"], False
                else:
                    requested = False
            if requested:  # held but never checked (the run ended first): honour it now
                raise KeyboardInterrupt


def check(time: float) -> None:
    """Raise :class:`RunInterrupted` at simulation ``time`` [s] if a SIGINT is held."""
    if _state["requested"]:
        _state["requested"] = False
        raise RunInterrupted(f"interrupted (Ctrl-C) at t = {time:.3f} s", time=float(time))
