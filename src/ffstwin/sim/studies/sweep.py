"""Running a sweep's independent settings: in this process, on local processes, or on a Dask
distributed cluster - the same function on the same arguments, so the same numbers.

:func:`sweep` maps one function over one list of settings; :class:`SweepPool` holds the
processes (or the cluster's client) open across several maps, for a job that maps again and
again (the washout tuning's generations, whose evaluations it spreads as the map-like
``workers`` scipy's differential evolution accepts) or maps several functions (the QTG
report's sections).

Why Dask distributed (not Ray): a setting is one pure Python call returning a small JSON-able
dict, which ``Client.map`` maps directly; Dask installs from pip as pure Python and a
``LocalCluster`` runs the very path a remote scheduler does (tested); Ray would add a native
runtime and an object store this workload has no use for. Dask is optional: only ``cluster``
needs it (``pip install distributed``).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from ffstwin.errors import FfstwinError

__all__ = ["sweep", "SweepPool"]


def _call(fn_args):
    fn, args = fn_args
    return fn(*args)


def _connect(cluster: str):
    """A Dask client of the scheduler at ``cluster``.

    Raises:
        FfstwinError: Dask not installed, not an address, or no scheduler there.
    """
    try:
        from distributed import Client
        from distributed.comm.addressing import get_address_host_port
    except ImportError:
        raise FfstwinError("--cluster needs Dask distributed: pip install distributed") from None
    try:
        # checked first: a Client built on a malformed address fails only after leaving a
        # half-made client whose clean-up blocks for 20 s and prints a traceback
        _, port = get_address_host_port(cluster)
        if not 0 < port < 65536:
            raise ValueError(f"port {port} is not in [1, 65535]")
        return Client(cluster, timeout=10, set_as_default=False)
    except ValueError as exc:  # not an address at all
        raise FfstwinError(f"--cluster {cluster!r}: not a scheduler address ({exc})") from None
    except (OSError, TimeoutError) as exc:
        raise FfstwinError(f"--cluster {cluster!r}: no Dask scheduler there ({exc})") from None


class SweepPool:
    """Where a sweep's calls run, open from ``with`` to its end: this process (``workers`` 1),
    ``workers`` local processes (forked from a server that preloaded the ``preload`` modules;
    each maps its own native library), or the Dask cluster at ``cluster`` (its address; it
    takes precedence over ``workers``). Every way returns the same values in the same order.

    The pool is also a map-like callable, ``pool(fn, iterable) = [fn(x) for x in iterable]``
    (what scipy's ``differential_evolution(workers=...)`` takes).

    "The same values": bit for bit on the local processes and on a cluster of this machine's
    CPU and build (tested); workers of another CPU may differ in the last digits (numpy picks
    its vector kernels per CPU). A script that maps on local processes needs multiprocessing's
    ``if __name__ == "__main__":`` guard (the ``ffstwin`` command has it).

    Raises (on entering):
        FfstwinError: ``cluster`` without Dask installed, or a scheduler that cannot be reached.
    """

    def __init__(
        self, workers: int = 1, cluster: str | None = None, preload: Sequence[str] = ()
    ) -> None:
        self.workers = int(workers)
        self.cluster = cluster
        self.preload = tuple(preload)
        self._client = None
        self._executor: ProcessPoolExecutor | None = None

    def __enter__(self) -> SweepPool:
        if self.cluster is not None:
            self._client = _connect(self.cluster)
        elif self.workers > 1:
            # forkserver: workers fork from a clean server that has imported the modules (no
            # MuJoCo state or threads inherited from this process, no re-import per worker)
            context = multiprocessing.get_context("forkserver")
            context.set_forkserver_preload(list(self.preload))
            self._executor = ProcessPoolExecutor(max_workers=self.workers, mp_context=context)
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if self._client is not None:
            self._client.close()
            self._client = None
        if self._executor is not None:
            if exc_type is not None:  # an error or Ctrl-C: the calls still running not wanted
                # (concurrent.futures has no public way to stop them before Python 3.14)
                for process in list(getattr(self._executor, "_processes", {}).values()):
                    process.terminate()
            self._executor.shutdown(cancel_futures=True)
            self._executor = None

    def imap(self, fn: Callable, args: Iterable[tuple]) -> Iterator:
        """``fn(*a)`` for each ``a`` of ``args``, yielded in order as each is done (all are
        submitted at once to the processes or the cluster).

        Raises:
            FfstwinError: a worker process died (killed, out of memory), locally or on the
                cluster (Dask's ``KilledWorker``).
        """
        args = list(args)
        if self._client is not None:
            from distributed import KilledWorker

            client = self._client
            futures = client.map(_call, [(fn, a) for a in args], pure=False)
            try:
                for future in futures:
                    yield future.result()
            except KilledWorker as exc:
                raise FfstwinError(
                    f"--cluster {self.cluster!r}: the cluster's workers died running the "
                    f"sweep ({exc})"
                ) from None
            finally:  # the rest not wanted (an error, or the caller stopped early)
                client.cancel(futures)
        elif self._executor is not None and len(args) > 1:
            try:
                yield from self._executor.map(_call, [(fn, a) for a in args])
            except BrokenProcessPool as exc:
                raise FfstwinError(
                    f"a worker process of the sweep died ({exc}); run with --workers 1 to see "
                    "the failure here"
                ) from None
        else:
            for a in args:
                yield fn(*a)

    def map(self, fn: Callable, args: Iterable[tuple]) -> list:
        """``[fn(*a) for a in args]``, in order (:meth:`imap`)."""
        return list(self.imap(fn, args))

    def __call__(self, fn: Callable, iterable: Iterable) -> list:
        """``[fn(x) for x in iterable]``, in order: the map-like callable scipy takes."""
        return self.map(fn, [(x,) for x in iterable])


def sweep(fn: Callable, args: Sequence[tuple], workers: int = 1, cluster: str | None = None):
    """``[fn(*a) for a in args]``, in order: here (``workers`` 1), on ``workers`` local
    processes (at most one per setting; the server preloads ``fn``'s module), or on the Dask
    cluster at ``cluster`` (:class:`SweepPool`).

    Raises:
        FfstwinError: ``cluster`` without Dask installed, or a scheduler that cannot be reached.
    """
    args = list(args)
    with SweepPool(min(workers, len(args)), cluster, preload=[fn.__module__]) as pool:
        return pool.map(fn, args)
