"""Figures drawn in a second process, so that matplotlib's import and drawing overlap the run.

``PlotWorker()`` starts ``python -m ffstwin.visualization.plot_worker``, which imports
matplotlib's object API at once (on another core, while the parent still simulates) and
then draws the jobs it is sent: a function named ``"module:function"`` (a module that
imports numpy and matplotlib only, such as :mod:`ffstwin.visualization.motion_plots`) and
its arguments, pickled over a pipe. :meth:`PlotWorker.wait` returns the paths written, or
raises :class:`FfstwinError` with the worker's one-line reason. Where no second process can
be started, the jobs are drawn in this one.
"""

from __future__ import annotations

import importlib
import pickle
import struct
import subprocess
import sys
from pathlib import Path

from ffstwin.errors import FfstwinError

__all__ = ["PlotWorker"]

_HEADER = struct.Struct("<Q")


def _call(job: tuple[str, tuple, dict]):
    name, args, kwargs = job
    module, _, function = name.partition(":")
    return getattr(importlib.import_module(module), function)(*args, **kwargs)


def _send(stream, obj) -> None:
    data = pickle.dumps(obj, protocol=pickle.HIGHEST_PROTOCOL)
    stream.write(_HEADER.pack(len(data)) + data)
    stream.flush()


def _receive(stream):
    head = stream.read(_HEADER.size)
    if len(head) < _HEADER.size:
        return None
    (size,) = _HEADER.unpack(head)
    return pickle.loads(stream.read(size))


class PlotWorker:
    """A second process that draws figures; a context manager (``close`` ends it)."""

    def __init__(self):
        self._jobs: list[tuple[str, tuple, dict]] = []
        self._sent = 0
        try:
            self._proc = subprocess.Popen(
                [sys.executable, "-m", "ffstwin.visualization.plot_worker"],
                stdin=subprocess.PIPE,
                stdout=subprocess.PIPE,
            )
        except OSError:
            self._proc = None  # drawn here instead

    def submit(self, function: str, *args, **kwargs) -> None:
        """Queue ``module:function(*args, **kwargs)``; it starts drawing at once."""
        job = (function, args, kwargs)
        if self._proc is None:
            self._jobs.append(job)
            return
        try:
            _send(self._proc.stdin, job)
            self._sent += 1
        except (BrokenPipeError, OSError):
            self._proc = None
            self._jobs.append(job)

    def wait(self) -> list:
        """The results of every job submitted (in order), once drawn.

        Raises:
            FfstwinError: a job failed (its reason), or the worker died.
        """
        results = []
        if self._proc is not None:
            for _ in range(self._sent):
                reply = _receive(self._proc.stdout)
                if reply is None:
                    raise FfstwinError("the plot worker stopped before drawing every figure")
                ok, value = reply
                if not ok:
                    raise FfstwinError(f"drawing a figure failed: {value}")
                results.append(value)
            self._sent = 0
        results.extend(_call(job) for job in self._jobs)
        self._jobs.clear()
        return results

    def close(self) -> None:
        """End the worker: it exits on its own once its input is closed (not waited for:
        every figure asked for has been written when :meth:`wait` returned)."""
        if self._proc is not None:
            try:
                self._proc.stdin.close()
            except OSError:
                pass
            self._proc = None

    def __enter__(self) -> PlotWorker:
        return self

    def __exit__(self, *exc) -> None:
        self.close()


def main() -> None:
    """The worker: import matplotlib now, then draw each job received on stdin."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg  # noqa: F401 - the slow part, done early
    from matplotlib.figure import Figure  # noqa: F401

    stdin, stdout = sys.stdin.buffer, sys.stdout.buffer
    while (job := _receive(stdin)) is not None:
        try:
            value = _call(job)
            reply = (True, str(value) if isinstance(value, Path) else value)
        except Exception as exc:  # noqa: BLE001 - reported to the parent in one line
            reply = (False, f"{type(exc).__name__}: {exc}")
        _send(stdout, reply)


if __name__ == "__main__":
    main()
