"""Running a sweep's independent settings: in this process, on local processes, or on a Dask
distributed cluster - the same function on the same arguments, so the same numbers.

Why Dask distributed (not Ray): a setting is one pure Python call returning a small JSON-able
dict, which ``Client.map`` maps directly; Dask installs from pip as pure Python and a
``LocalCluster`` runs the very path a remote scheduler does (tested); Ray would add a native
runtime and an object store this workload has no use for. Dask is optional: only ``cluster``
needs it (``pip install distributed``).
"""

from __future__ import annotations

import multiprocessing
from collections.abc import Callable, Sequence
from concurrent.futures import ProcessPoolExecutor

from ffstwin.errors import FfstwinError

__all__ = ["sweep"]


def _call(fn_args):
    fn, args = fn_args
    return fn(*args)


def sweep(fn: Callable, args: Sequence[tuple], workers: int = 1, cluster: str | None = None):
    """``[fn(*a) for a in args]``, in order: here (``workers`` 1), on ``workers`` local
    processes (forked from a server that preloaded ``fn``'s module; each maps its own native
    library), or on the Dask cluster at ``cluster`` (its address).

    Raises:
        FfstwinError: ``cluster`` without Dask installed, or a scheduler that cannot be reached.
    """
    args = list(args)
    if cluster is not None:
        try:
            from distributed import Client
        except ImportError:
            raise FfstwinError(
                "--cluster needs Dask distributed: pip install distributed"
            ) from None
        try:
            client = Client(cluster, timeout=10)
        except ValueError as exc:  # not an address at all
            raise FfstwinError(f"--cluster {cluster!r}: not a scheduler address ({exc})") from None
        except (OSError, TimeoutError) as exc:
            raise FfstwinError(f"--cluster {cluster!r}: no Dask scheduler there ({exc})") from None
        with client:
            futures = client.map(_call, [(fn, a) for a in args], pure=False)
            return client.gather(futures)
    if workers <= 1 or len(args) <= 1:
        return [fn(*a) for a in args]
    # forkserver: workers fork from a clean server that has imported the function's module
    # (no MuJoCo state or threads inherited from this process, no re-import per worker)
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([fn.__module__])
    with ProcessPoolExecutor(max_workers=min(workers, len(args)), mp_context=context) as pool:
        return list(pool.map(_call, [(fn, a) for a in args]))
