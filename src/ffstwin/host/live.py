"""A live host: FlightGear's native FDM over UDP, paced to the wall clock.

:class:`LiveHost` is a host of :func:`~ffstwin.sim.twin.fly.fly` whose frames come from a
running flight model - FlightGear (``--native-fdm=socket,out,60,127.0.0.1,5500,udp``) or
JSBSim (``<output type="FLIGHTGEAR" .../>``) - through an
:class:`~ffstwin.host.fgnet.FdmReceiver`. Frame n is due on the wall clock at
t0 + n / rate (t0: the first :meth:`~LiveHost.frame` call); the host waits for it, then hands
the twin the newest packet that came since the last frame, or None when none came (the twin
holds the last one, and its host watchdog fades the motion out after 0.1 s without one; a
packet after that requests ``fade_in`` again).

**Pacing.** The wait is a ``select`` on the receiver's socket until ``SPIN_S`` before the due
time - it wakes for each datagram, which is read and stamped at once, so a packet's arrival
time is its own and not the next frame's - then a spin of polls to the due time (0.3 ms of
8.3 ms at 120 Hz: a few per cent of a core, not a whole one). A frame whose step ends after the
next frame's due time makes its motion ticks late (``late_ticks``); the twin then steps without
waiting until it has caught up with the clock (it never skips a frame: its time is the frames').

**What comes in.** A packet's specific force is ``A_X/Y/Z_pilot`` (body axes at the pilot's
eye point, x forward, y right, z down, SI), its rates the body rates p, q, r of its Euler rates
(:func:`~ffstwin.host.fgnet.body_rates`: FGNetFDM carries no p, q, r), its Euler angles
phi, theta, psi; the frame's time is n / rate. A packet the twin would refuse
(:meth:`~ffstwin.host.frames.HostFrame.check`: a body rate beyond 50 rad/s, say) is rejected
as ``"range"``; the receiver rejects the rest by kind (``REJECT_REASONS``) and counts repeated
(``"duplicate"``) and older (``"reordered"``) datagrams. A valid packet that a newer one
replaced before its frame was due is ``superseded``.

**What goes back.** With a :class:`~ffstwin.host.fgnet.CtrlsSender`, after each frame the
column's angle as FlightGear's normalised elevator: elevator = column_angle / column_throw,
clipped to [-1, 1]. Both are + forward: FlightGear's ``/controls/flight/elevator`` is +1 stick
full forward (nose down) and -1 stick full back (nose up) - the opposite of the aerodynamic
sign convention, as John Denker noted on flightgear-devel (2007, the ``flipper`` property) -
and JSBSim's ``fcs/elevator-cmd-norm`` is the same (-1 = nose up). ``column_throw`` defaults
to the column's end stops (:class:`~ffstwin.mjcf.column.ColumnGeometry` ``stop_angle``).

**Latency** is a packet's arrival (``FdmFrame.arrival_s``, this host's clock) to the wall time
its frame's first motion tick starts (:meth:`~LiveHost.frame` returning it): up to one frame
period of waiting for the frame's due time, plus the pacing's error.
"""

from __future__ import annotations

import dataclasses
import math
import select
import time
from array import array
from collections.abc import Callable

from ffstwin.errors import FfstwinError
from ffstwin.host.fgnet.ctrls import CtrlsPacket
from ffstwin.host.fgnet.udp import REJECT_REASONS, CtrlsSender, FdmFrame, FdmReceiver
from ffstwin.host.frames import HostFrame, HostReadback
from ffstwin.mjcf.column import ColumnGeometry
from ffstwin.validation import check_range

__all__ = ["LiveHost", "LIVE_REJECT_REASONS", "SPIN_S"]

SPIN_S = 3e-4  # s before a frame is due spun (polls) rather than slept (select)
LATE_KEPT = 20  # late frames whose time and step length the counts keep
LIVE_REJECT_REASONS = REJECT_REASONS + ("duplicate", "reordered", "range")
_OWNER = "LiveHost"


class LiveHost:
    """Frames of a live FGNetFDM sender at ``rate`` [Hz] on the wall clock (module doc).

    Args:
        receiver: the :class:`~ffstwin.host.fgnet.FdmReceiver` the packets come through.
        rate: the host frame rate [Hz] (the twin's :class:`~ffstwin.sim.twin.host_loop.HostLoop`
            ``frame_rate``).
        clock: the wall clock [s], monotonic (packets are stamped on it too).
        sender: a :class:`~ffstwin.host.fgnet.CtrlsSender` the column goes back through as the
            elevator, or None.
        column_throw: the column angle of a full elevator (+/-1) [rad].
        column_gearing: elevator per column angle [rad/rad]: a packet's normalised elevator
            is ``column_gearing * column_throw`` rad at +/-1 (the elevator :meth:`elevator`
            reports).
        ticks_of: the motion ticks of frame n (``HostLoop.ticks_of``); None: one per frame.
        ctrls_base: the rest of the FGNetCtrls packet the elevator is sent in (best what
            FlightGear itself sends; see :mod:`ffstwin.host.fgnet.ctrls`).
        watch: called with each readback before the wait (a live viewer), or None.
        idle: called after each step is timed, before the wait: the twin's work left for the
            frame's slack (``HostLoop.idle``), or None.
        wait: ``wait(timeout) -> bool``: block up to ``timeout`` [s] or until a datagram is
            waiting (default: ``select`` on the receiver's socket); a test's fake clock
            advances in it.

    Raises:
        ParameterError: a rate, throw or gearing out of range.
    """

    def __init__(
        self,
        receiver: FdmReceiver,
        rate: float,
        clock: Callable[[], float] = time.monotonic,
        sender: CtrlsSender | None = None,
        column_throw: float = ColumnGeometry().stop_angle,
        *,
        column_gearing: float = 2.0,
        ticks_of: Callable[[int], int] | None = None,
        ctrls_base: CtrlsPacket | None = None,
        watch: Callable[[HostReadback], None] | None = None,
        wait: Callable[[float], bool] | None = None,
        idle: Callable[[], None] | None = None,
    ):
        self.receiver, self.sender, self.clock = receiver, sender, clock
        self.rate = check_range(_OWNER, "rate", rate, "Hz", 0.0, 10_000.0, low_open=True)
        self.column_throw = check_range(_OWNER, "column_throw", column_throw, "rad", 0.0,
                                        math.pi / 2, low_open=True)  # fmt: skip
        self.column_gearing = check_range(_OWNER, "column_gearing", column_gearing, "rad/rad",
                                          0.0, 10.0, low_open=True)  # fmt: skip
        self.ticks_of = ticks_of if ticks_of is not None else (lambda n: 1)
        self.ctrls_base, self.watch, self.idle = ctrls_base, watch, idle
        self._fd = receiver.fileno()
        self._wait = wait if wait is not None else self._select
        self.t0: float | None = None  # the wall time frame 0 was due [s]
        self.frames_received = 0  # packets used (handed to the twin)
        self.frames_superseded = 0  # valid packets a newer one replaced within a frame
        self.out_of_range = 0  # valid packets the twin would refuse (rejected "range")
        self.late_ticks = 0
        self.ticks = 0  # motion ticks of the frames stepped
        self.late_frames = 0
        self.late: list[tuple[float, float]] = []  # (time [s], step [s]) of the first LATE_KEPT
        self.step_max_s = 0.0  # the longest step of a frame (wall) [s]
        self.latency_s = array("d")  # per packet used [s]
        self._fresh: tuple[HostFrame, FdmFrame] | None = None  # the newest packet, unused
        self._packet = None  # the last packet used
        self._elevator_given = False  # whether the sender fills the elevator
        self._pending: int | None = None  # the frame handed out whose step has not been timed
        self._start = 0.0  # when it was handed out [s]

    # ------------------------------------------------------------------ the host protocol
    def frame(self, n: int, readback: HostReadback | None) -> HostFrame | None:
        """Frame ``n``: wait for its wall time, send the column back, and return the newest
        packet since the last frame as a frame at n / rate, or None if none came."""
        now = self.clock()
        if self.t0 is None:
            self.t0 = now
        self._timed(now)
        if readback is not None:
            if self.sender is not None:
                self.sender.send_controls(self.elevator_norm(readback), base=self.ctrls_base)
            if self.watch is not None:
                self.watch(readback)
        if self.idle is not None:
            self.idle()
        due = self.t0 + n / self.rate
        while True:
            left = due - self.clock()
            if left <= 0.0:
                break
            if left <= SPIN_S or self._wait(left - SPIN_S):
                self._read(n)
        self._read(n)
        self._pending = n
        fresh, self._fresh = self._fresh, None
        start = self._start = self.clock()  # the frame's first tick starts now
        if fresh is None:
            return None
        frame, got = fresh
        self.frames_received += 1
        self.latency_s.append(start - got.arrival_s)
        self._packet = got.packet
        self._elevator_given = self._elevator_given or got.packet.elevator != 0.0
        if readback is not None and readback.watchdog:  # the watchdog faded out: resume
            frame = dataclasses.replace(frame, mode="fade_in")
        return frame

    def hands(self, t: float) -> float:
        """The pilot's force when no frame comes [N]: no pilot here (0)."""
        return 0.0

    def elevator(self, t: float, readback: HostReadback) -> float:
        """The elevator the aircraft flew [rad, + trailing edge down]: the last packet's
        (normalised, times ``column_gearing * column_throw``) where the sender fills it, else
        the one the column commands through the gearing."""
        if self._elevator_given:
            return self._packet.elevator * self.column_gearing * self.column_throw
        return self.column_gearing * readback.column_angle

    def elevator_norm(self, readback: HostReadback) -> float:
        """FlightGear's normalised elevator of the column in ``readback`` (module doc)."""
        return min(1.0, max(-1.0, readback.column_angle / self.column_throw))

    def end(self) -> None:
        """The last frame has stepped (:func:`~ffstwin.sim.twin.fly.fly` calls this): time its
        step (its ticks late or not)."""
        self._timed(self.clock())

    # ------------------------------------------------------------------ counts
    def stats(self) -> dict:
        """The counts (module doc): ``frames_received``, ``frames_superseded``,
        ``frames_rejected`` (``total`` and ``by_reason``, ``LIVE_REJECT_REASONS``),
        ``late_ticks`` of ``ticks``, ``late_frames`` (the first ``LATE_KEPT`` in ``late_at``:
        frame time, its step's wall time), ``step_max_ms``, ``latency_ms`` (p50, p99, max; None
        before a packet), the receiver's ``datagrams`` and ``resync`` and the sender's
        ``ctrls`` counts."""
        rx = self.receiver.stats()
        reasons = {**rx["rejected"], "duplicate": rx["duplicate"],
                   "reordered": rx["reordered"], "range": self.out_of_range}  # fmt: skip
        latency = sorted(self.latency_s)
        out = {
            "frames_received": self.frames_received,
            "frames_superseded": self.frames_superseded,
            "frames_rejected": {"total": sum(reasons.values()), "by_reason": reasons},
            "late_ticks": self.late_ticks,
            "ticks": self.ticks,
            "late_frames": self.late_frames,
            "late_at": [{"time_s": t, "step_ms": step * 1e3} for t, step in self.late],
            "step_max_ms": self.step_max_s * 1e3,
            "latency_ms": {
                "p50": _percentile(latency, 50.0),
                "p99": _percentile(latency, 99.0),
                "max": latency[-1] * 1e3 if latency else None,
            },
            "datagrams": rx["datagrams"],
            "resync": rx["resync"],
            "socket_errors": rx["socket_errors"],
            "last_error": rx["last_error"],
        }
        if self.sender is not None:
            out["ctrls"] = self.sender.stats()
        return out

    # ------------------------------------------------------------------ inside
    def _timed(self, now: float) -> None:
        """The step of the frame handed out last ended at ``now``: late if after the next
        frame's due time."""
        n, self._pending = self._pending, None
        if n is None:
            return
        ticks = self.ticks_of(n)
        self.ticks += ticks
        step = now - self._start
        self.step_max_s = max(self.step_max_s, step)
        if now > self.t0 + (n + 1) / self.rate:
            self.late_ticks += ticks
            self.late_frames += 1
            if len(self.late) < LATE_KEPT:
                self.late.append((n / self.rate, step))

    def _select(self, timeout: float) -> bool:
        ready, _, _ = select.select([self._fd], [], [], timeout)
        return bool(ready)

    def _read(self, n: int) -> None:
        """Take the datagrams waiting: the newest valid packet is frame ``n``'s so far."""
        for got in self.receiver.poll_all(self.clock()):
            p = got.packet
            frame = HostFrame(n / self.rate, p.specific_force_pilot, p.body_rates,
                              (p.phi_rad, p.theta_rad, p.psi_rad))  # fmt: skip
            try:
                frame.check()
            except FfstwinError:
                self.out_of_range += 1
                continue
            if self._fresh is not None:
                self.frames_superseded += 1
            self._fresh = (frame, got)


def _percentile(sorted_s, q: float) -> float | None:
    """The ``q`` th percentile of the sorted seconds [ms] (the nearest rank); None if empty."""
    if not sorted_s:
        return None
    k = min(len(sorted_s) - 1, max(0, math.ceil(q / 100.0 * len(sorted_s)) - 1))
    return sorted_s[k] * 1e3
