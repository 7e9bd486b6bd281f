"""Ctrl-C during a run: the native loops run in short chunks and check for a stop between two,
so a SIGINT stops a run at a consistent state (the log and the record complete up to that tick)
as a :class:`RunInterrupted`, and the runner keeps what it has.

One process-wide stop request: the SIGINT handler (:func:`install`) sets it, and every chunked
loop in every thread checks it (:func:`check`), so the runs a QTG section or a sweep flies on
worker threads stop too, within one chunk. While the main thread is inside a run
(:func:`guard`) the handler only sets the request; elsewhere it also raises Python's usual
``KeyboardInterrupt`` there at once (nothing is simulating there to finish). A second SIGINT
raises ``KeyboardInterrupt`` whatever runs (a chunk that never ends cannot hold the user).

Chunks are sized so a stop waits well under 0.1 s (``MOTION_CHUNK_TICKS``, ``STEP_CHUNK``).
``ffstwin`` installs the handler for a command's whole life; a library caller gets it for the
duration of each run (:func:`guard` installs it where Python's default handler is in place).
"""

from __future__ import annotations

import contextlib
import functools
import signal
import threading

from ffstwin.errors import RunInterrupted

__all__ = ["guard", "guarded", "check", "install", "requested", "MOTION_CHUNK_TICKS", "STEP_CHUNK"]

# motion ticks per native call: 250 ticks = 0.5 s simulated, ~25 ms of wall at the twin's ~20x
MOTION_CHUNK_TICKS = 250
# physics steps per native call of the plain input loop: 2000 steps (0.2-1 s simulated at
# 0.1-0.5 ms; the column's steps take ~15 us, so ~30 ms of wall)
STEP_CHUNK = 2000

_stop = threading.Event()
_depth = [0]  # the main thread's nesting of guard()
_seen = threading.Event()  # a check raised RunInterrupted for the request


def _handler(signum, frame):
    if _stop.is_set():  # a second Ctrl-C: do not wait
        raise KeyboardInterrupt
    _stop.set()
    if _depth[0] == 0:  # no run in the main thread to end at a chunk: stop it here
        raise KeyboardInterrupt


def requested() -> bool:
    """Whether a stop was requested (a SIGINT came)."""
    return _stop.is_set()


@contextlib.contextmanager
def install():
    """The handler for the block (``ffstwin``'s commands): a SIGINT stops every run, the main
    thread's at its chunk's end. A no-op off the main thread."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, _handler)
    _stop.clear()
    _seen.clear()
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)
        _stop.clear()


@contextlib.contextmanager
def guard():
    """A run in the block: in the main thread, a SIGINT then waits for :func:`check` (the
    handler installed for the block if Python's default is in place). Nestable."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    own = _depth[0] == 0 and signal.getsignal(signal.SIGINT) is signal.default_int_handler
    if own:
        signal.signal(signal.SIGINT, _handler)
        _stop.clear()
        _seen.clear()
    _depth[0] += 1
    try:
        yield
    finally:
        _depth[0] -= 1
        if own:
            signal.signal(signal.SIGINT, signal.default_int_handler)
            unseen = _stop.is_set() and not _seen.is_set()
            _stop.clear()
            if unseen:  # a request no check saw (the block ended first): honour it now
                raise KeyboardInterrupt


def guarded(fn):
    """``fn`` run inside :func:`guard` (a run's method: a Ctrl-C from its first line on waits
    for its next :func:`check`)."""

    @functools.wraps(fn)
    def call(*args, **kwargs):
        with guard():
            return fn(*args, **kwargs)

    return call


def check(time: float) -> None:
    """Raise :class:`RunInterrupted` at simulation ``time`` [s] if a stop was requested."""
    if _stop.is_set():
        _seen.set()
        raise RunInterrupted(f"interrupted (Ctrl-C) at t = {time:.3f} s", time=float(time))
