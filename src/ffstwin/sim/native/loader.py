"""Loading the native library: one cached object file, mapped with llvmlite's MCJIT.

The object lives in the user cache (``$XDG_CACHE_HOME/ffstwin/native``, or
``$FFSTWIN_CACHE_DIR/native``) under a key that hashes everything its code depends on: the
generated module (struct offsets, actuator layout), the source of every kernel it compiles,
the MuJoCo, numba and llvmlite versions and the host CPU and its features. A process finds
it there and maps it (~30 ms, no numba import); a missing or stale one is built first
(:mod:`ffstwin.sim.native.build`, seconds to a minute, once per key). Without a writable
cache the object is built into a private temporary folder.
"""

from __future__ import annotations

import ctypes
import hashlib
import importlib.metadata
import logging
import threading
from pathlib import Path

import mujoco

from ffstwin.cache import cache_folder
from ffstwin.sim.native.entries import ENTRIES, FAILED, pack

__all__ = ["NativeLibrary", "PreparedCall", "library", "key", "cache_dir"]

# Files whose source the library compiles: a change to any of them is a new key.
SOURCES = (
    "controllers/electric_servo.py",
    "controllers/electric_servo_kernel.py",
    "controllers/jack_servo.py",
    "controllers/jack_servo_kernel.py",
    "controllers/pid.py",
    "controllers/pid_kernel.py",
    "controllers/column_loop.py",
    "controllers/column_kernel.py",
    "controllers/motion_kernels.py",
    "controllers/motion_layout.py",
    "sim/actuators/hydraulic/kernel.py",
    "sim/actuators/hydraulic/params.py",
    "sim/actuators/hydraulic/states.py",
    "sim/actuators/electric/bus.py",
    "sim/actuators/electric/bus_kernel.py",
    "sim/actuators/electric/kernel.py",
    "sim/actuators/electric/params.py",
    "sim/actuators/electric/states.py",
    "sim/actuators/layout.py",
    "sim/native/build.py",
    "sim/native/entries.py",
    "sim/native/intrinsics.py",
    "sim/native/loops.py",
    "sim/struct_offsets.py",
    "washout/kernel.py",
    "washout/layout.py",
)

_LOCK = threading.Lock()
_LIBRARY: NativeLibrary | None = None
_LOG = logging.getLogger("ffstwin.native")


def _llvm():
    import llvmlite.binding as llvm

    llvm.initialize_native_target()
    llvm.initialize_native_asmprinter()
    return llvm


def target_machine():
    """The host's LLVM target machine (the one the object is built for and keyed by)."""
    llvm = _llvm()
    target = llvm.Target.from_default_triple()
    return target.create_target_machine(
        cpu=llvm.get_host_cpu_name(),
        features=llvm.get_host_cpu_features().flatten(),
        opt=3,
        codemodel="jitdefault",
    )


def key() -> str:
    """The library's cache key (20 hex digits)."""
    from ffstwin.sim.native.build import source

    llvm = _llvm()
    root = Path(__file__).resolve().parents[2]
    h = hashlib.sha256(source().encode())
    for rel in SOURCES:
        h.update((root / rel).read_bytes())
    for part in (
        mujoco.__version__,
        importlib.metadata.version("numba"),
        importlib.metadata.version("llvmlite"),
        llvm.get_default_triple(),
        llvm.get_host_cpu_name(),
        llvm.get_host_cpu_features().flatten(),
    ):
        h.update(b"\0" + part.encode())
    return h.hexdigest()[:20]


def cache_dir() -> Path:
    """Where the object is cached (created); a private temporary folder if not writable."""
    return cache_folder("native")


class NativeLibrary:
    """The mapped object: the actuator callback's address and the entries, callable.

    ``call`` releases the GIL for the duration of the compiled code (ctypes does), so
    simulations in other threads step meanwhile.
    """

    def __init__(self, path: Path):
        from ffstwin.sim.native.build import CALLBACK_SYMBOL, entry_symbol, unseal

        llvm = _llvm()
        self.path = path
        obj = unseal(path.read_bytes())
        self._engine = llvm.create_mcjit_compiler(llvm.parse_assembly(""), target_machine())
        self._engine.add_object_file(llvm.ObjectFileRef.from_data(obj))
        self._engine.finalize_object()
        self.callback_address = self._engine.get_function_address(CALLBACK_SYMBOL)
        signature = ctypes.CFUNCTYPE(ctypes.c_int64, ctypes.c_void_p)
        self._entries = {}
        for name in ENTRIES:
            address = self._engine.get_function_address(entry_symbol(name))
            if not address:
                raise RuntimeError(f"the native library {path} has no entry {name!r}")
            self._entries[name] = signature(address)
        if not self.callback_address:
            raise RuntimeError(f"the native library {path} has no actuator callback")
        self.callback = ctypes.CFUNCTYPE(
            ctypes.c_double, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_int
        )(self.callback_address)

    def call(self, name: str, *values) -> int:
        """Run entry ``name`` (:data:`~ffstwin.sim.native.entries.ENTRIES`) on ``values``.

        Raises:
            TypeError: an argument the compiled code could misread.
            RuntimeError: the compiled code raised (a bug: it is built not to).
        """
        argv, keep = pack(ENTRIES[name], values)
        result = self._entries[name](argv.ctypes.data)
        del keep
        if result == FAILED:
            raise RuntimeError(f"the native entry {name!r} failed")
        return int(result)

    def prepare(self, name: str, *values) -> PreparedCall:
        """Entry ``name`` with its arguments packed once, to be called many times
        (:class:`PreparedCall`)."""
        return PreparedCall(name, self._entries[name], values)


class PreparedCall:
    """A native entry's ``argv`` packed once (checked as :meth:`NativeLibrary.call` checks
    it) and called as often as needed: a host frame's few ticks cost one ctypes call, not a
    packing of fifty arguments.

    Between calls an array argument may be re-pointed at a window of its rows
    (:meth:`rows`: the leading dimension narrowed to ``count`` rows from ``start``, in place
    in ``argv``) or at another array of the same kind (:meth:`bind`). The arrays are held
    alive by the call; whoever writes into them between calls sees the entry read it.
    """

    def __init__(self, name: str, function, values: tuple):
        self.name = name
        self.entry = ENTRIES[name]
        self._function = function
        self.argv, keep = pack(self.entry, values)
        self._pointer = self.argv.ctypes.data
        self._arrays: dict[str, object] = {}
        self._where: dict[str, tuple[int, int, int, int]] = {}
        slot, i = 0, 0
        for arg in self.entry.args:
            if arg.dtype is not None:
                self._remember(arg.name, slot, keep[i])
                i += 1
            slot += arg.slots
        self._slots = {}
        slot = 0
        for arg in self.entry.args:
            self._slots[arg.name] = slot
            slot += arg.slots

    def _remember(self, name: str, slot: int, array) -> None:
        self._arrays[name] = array
        stride = array.strides[0] if array.ndim else 0
        self._where[name] = (
            slot,
            int(self.argv[slot]),
            stride,
            array.shape[0] if array.ndim else 0,
        )

    def bind(self, name: str, array) -> None:
        """Point argument ``name`` at ``array`` (checked as a call checks it), whole."""
        arg = next(a for a in self.entry.args if a.name == name)
        probe = type(self.entry)(self.entry.name, self.entry.module, self.entry.function, (arg,))
        packed, keep = pack(probe, (array,))
        slot = self._slots[name]
        self.argv[slot : slot + arg.slots] = packed
        self._remember(name, slot, keep[0])

    def rows(self, name: str, start: int, count: int) -> None:
        """Argument ``name`` seen as its rows ``start .. start + count`` (of the array last
        bound to it).

        Raises:
            IndexError: a window outside the array.
        """
        slot, base, stride, length = self._where[name]
        if start < 0 or count < 0 or start + count > length:
            raise IndexError(f"{self.name}: rows {start}..{start + count} of {name!r} "
                             f"({length} rows)")  # fmt: skip
        self.argv[slot] = base + start * stride
        self.argv[slot + 1] = count

    def windows(self, names, extra=None) -> Windows:
        """The arguments ``names`` re-pointed together, each at the same rows
        (:class:`Windows`); ``extra``: rows more than the count per argument (default 0)."""
        return Windows(self, tuple(names), extra)

    def __call__(self) -> int:
        result = self._function(self._pointer)
        if result == FAILED:
            raise RuntimeError(f"the native entry {self.name!r} failed")
        return int(result)


def library() -> NativeLibrary:
    """The process's native library, built into the cache first if need be."""
    global _LIBRARY
    with _LOCK:
        if _LIBRARY is None:
            path = cache_dir() / f"ffstwin-native-{key()}.o"
            if path.exists():
                try:
                    _LIBRARY = NativeLibrary(path)
                except Exception as err:  # damaged (not ours, truncated): build it anew
                    _LOG.warning("rebuilding the native library %s: %s", path, err)
            if _LIBRARY is None:
                from ffstwin.sim.native.build import build

                build(path, target_machine())
                _LIBRARY = NativeLibrary(path)
        return _LIBRARY


class Windows:
    """Several arguments of a :class:`PreparedCall` seen as the same rows of each, set in one
    vectorised write into ``argv`` (what a host frame does to a dozen arguments)."""

    def __init__(self, call: PreparedCall, names: tuple[str, ...], extra=None):
        self.call = call
        where = [call._where[n] for n in names]
        extra = [0] * len(names) if extra is None else [int(e) for e in extra]
        # (slot, base address, row stride, extra rows) per argument; argv written through a
        # memoryview: a dozen item stores cost less than two numpy fancy-index writes
        self._items = [(w[0], w[1], w[2], e) for w, e in zip(where, extra, strict=True)]
        self._argv = memoryview(call.argv)
        self._fit = min(w[3] - e for w, e in zip(where, extra, strict=True)) if names else 0

    def set(self, start: int, count: int) -> None:
        """Every argument as its rows ``start .. start + count (+ extra)``.

        Raises:
            IndexError: a window outside an array.
        """
        if start < 0 or count < 0 or start + count > self._fit:
            raise IndexError(f"{self.call.name}: rows {start}..{start + count} outside "
                             f"{self._fit} rows")  # fmt: skip
        argv = self._argv
        for slot, base, stride, extra in self._items:
            argv[slot] = base + start * stride
            argv[slot + 1] = count + extra
