"""``ffstwin live --listen HOST:PORT --out DIR``: the composed twin paced to the wall clock, its
frames FlightGear's native FDM (FGNetFDM v24) over UDP (:class:`~ffstwin.host.live.LiveHost`),
the column sent back as FGNetCtrls with ``--send``.

It writes what ``ffstwin run`` writes (:mod:`ffstwin.cli.run`'s helpers) - ``twin.h5`` (the
state log, streamed), ``frames.h5`` (the frames as they came: flown again bit for bit),
``flight.csv`` (the flight as flown), ``summary.json`` and, unless told not to, ``twin.rrd``
after the session - and, with ``--spawn``, streams the cab and the column to a rerun viewer
while it runs. ``summary.json``'s ``host`` holds the session's counts: frames received
(used), rejected (by reason), superseded, late ticks of ticks, latency p50/p99 [ms].

A session without ``--duration`` runs until Ctrl-C, which ends it as a session's normal end:
every output written, then exit 130. Its state log keeps the samples of a 30 Hz replay for
``UNTIMED_HORIZON`` s (6 h; after that only its last state), and the twin's record, which the
summary reads, and the flight as flown grow in memory by ~0.4 MB a simulated second (1.4 GB an
hour).

Real time: the session flies with the set-up's objects frozen out of the garbage collector (a
full collection of them stopped the process ~40 ms, five frames), and with ``realtime`` under
``SCHED_FIFO``.
"""

from __future__ import annotations

import dataclasses
import gc
import json
import os
import sys
from pathlib import Path

import numpy as np

from ffstwin.cli.args import ArgumentError
from ffstwin.cli.run import REPLAY_RATE, flown_summary, fly_logged, log_meta, write_rerun

__all__ = ["run_live", "live_rows", "UNTIMED_HORIZON", "replay_keep"]

UNTIMED_HORIZON = 6 * 3600.0  # s: a session without --duration keeps its replay this long
# the files written a little and often, in the frames' slack: 12 frames of the frame log and
# the flight (0.4 ms of CSV), 32 states of the log (a 30 Hz replay's 1.1 s; ~0.3 ms): their
# defaults' blocks took 2.5 ms at once, and a frame's step with one 4-9 ms on a busy host
WRITE_FRAMES = 12
WRITE_STATES = 32


def replay_keep(motion_rate: float, duration: float) -> np.ndarray:
    """The state-log samples a replay at ``REPLAY_RATE`` shows of ``duration`` s (sample k
    ends tick k, nominally at k / ``motion_rate``): the first at or after each replay frame.
    :func:`~ffstwin.sim.recording.replay_samples` picks the same from the tick times MuJoCo
    accumulates, but for the next one where those round a frame's exact tick below it; this
    needs no times (an untimed session's 6 h of ticks would take 86 MB)."""
    frames = np.arange(int(duration * REPLAY_RATE) + 1)
    return np.unique(np.ceil(frames * (motion_rate / REPLAY_RATE) - 1e-6).astype(np.int64))


def _level(duration: float):
    """The flight of a session no packet came in: the twin held level flight (1 g)."""
    from ffstwin.host.flight_profile import FlightProfile

    f = np.array([[0.0, 0.0, -9.80665]] * 2)
    return FlightProfile("live", np.array([0.0, max(duration, 1e-3)]), f, np.zeros((2, 3)))


REALTIME_PRIORITY = 50  # SCHED_FIFO priority of --realtime (1-99; the kernel's threads ~50)


def _realtime(on: bool) -> list[str]:
    """The calling thread under ``SCHED_FIFO`` at ``REALTIME_PRIORITY`` (``on``) or back to the
    usual time sharing; a warning where the system refuses (it needs CAP_SYS_NICE or an
    RLIMIT_RTPRIO, and Linux)."""
    try:
        if on:
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(REALTIME_PRIORITY))
        else:
            os.sched_setscheduler(0, os.SCHED_OTHER, os.sched_param(0))
    except (AttributeError, OSError) as err:
        why = getattr(err, "strerror", None) or str(err)
        return [f"--realtime: the system refused SCHED_FIFO ({why}); the session runs "
                "time-shared"] if on else []  # fmt: skip
    return []


def _text(address) -> str | None:
    if address is None:
        return None
    host, port = address[:2]
    return f"[{host}]:{port}" if ":" in host else f"{host}:{port}"


def run_live(
    listen: tuple[str, int],
    out,
    *,
    sender_host: str = "127.0.0.1",
    send: tuple[str, int] | None = None,
    duration: float | None = None,
    rate: float = 120.0,
    washout: str = "adaptive",
    preset: str = "simona",
    rerun: bool = True,
    spawn: bool = False,
    allow_wildcard: bool = False,
    realtime: bool = False,
    announce=None,
) -> dict:
    """Run a live session into ``out`` (module doc); returns {"summary", "files", "warnings",
    "stopped"} (``stopped``: the Ctrl-C that ended it, a
    :class:`~ffstwin.errors.RunInterrupted` with ``recording`` set, or None).

    Args:
        listen: the (host, port) to take FGNetFDM from [literal IP; port 0: any free one].
        sender_host: the only host frames are taken from; the rest count as rejected.
        send: where FGNetCtrls go (FlightGear's ``--native-ctrls=socket,in,...``), or None.
        duration: the session's length [s]; None: until Ctrl-C.
        rate: the host frame rate [Hz]. washout, preset: the motion cueing (as a scenario's).
        rerun: write twin.rrd after. spawn: stream to a live rerun viewer while it runs.
        allow_wildcard: bind a wildcard ``listen`` address (every interface).
        realtime: fly the session under ``SCHED_FIFO`` (a warning where refused): the
            scheduler then wakes it at its frames whatever else runs (time-shared with
            CPU-bound processes a wake-up waits ~3 ms for their slice, and a stall of 7 ms
            makes a frame late).
        announce: called with one line once the twin listens (where, what, how to stop).

    Raises:
        ArgumentError: ``listen`` cannot be bound (names the address and the OS's reason).
        SimulationError: the twin's failure (its log and summary.json written).
    """
    import time

    from ffstwin.host.fgnet import CtrlsSender, FdmReceiver, FgnetError
    from ffstwin.host.live import LiveHost
    from ffstwin.sim.column.run import ColumnConfig
    from ffstwin.sim.motion.cueing import cueing_washout
    from ffstwin.sim.motion.run import MotionBaseConfig
    from ffstwin.sim.recording import load_log
    from ffstwin.sim.scenarios.twin import DEFAULT, ELEVATOR_PER_COLUMN
    from ffstwin.sim.twin.run import TwinConfig, TwinSimulation

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    try:
        receiver = FdmReceiver(listen, sender_host=sender_host, allow_wildcard=allow_wildcard)
    except FgnetError as err:
        why = str(err).partition(": ")[2] or str(err)
        raise ArgumentError(f"--listen {_text(listen)}: cannot listen there ({why})") from None
    sender = CtrlsSender(send) if send is not None else None
    scenario = dataclasses.replace(DEFAULT, name="live", profile="live", duration=duration or 0.0,
                                   washout=washout, preset=preset, video=False, rerun=rerun,
                                   source="ffstwin live")  # fmt: skip
    files: dict[str, str] = {}
    warnings: list[str] = []
    hosts: list[LiveHost] = []
    viewer = None

    def host_summary() -> dict:
        counts = hosts[0].stats() if hosts else {}
        return {"kind": "live", **counts, "rate_hz": rate, "listen": _text(receiver.address),
                "from": sender_host, "send": _text(send)}  # fmt: skip

    try:
        column = ColumnConfig(scheme=scenario.scheme, linkage=scenario.linkage,
                              motion_compensation=scenario.motion_compensation)  # fmt: skip
        cfg = TwinConfig(column=column, motion=MotionBaseConfig(actuators=scenario.actuators))
        with TwinSimulation(cfg) as tw:
            cueing = cueing_washout(washout, preset, cfg.motion.motion_rate, cfg.motion.geometry)
            horizon = duration if duration is not None else UNTIMED_HORIZON
            keep = replay_keep(cfg.motion.motion_rate, horizon)
            frames = int(round(duration * rate)) if duration is not None else sys.maxsize
            if spawn:
                from ffstwin.visualization.rerun_live import LiveViewer
                from ffstwin.visualization.rerun_stream import ViewerError

                try:
                    viewer = LiveViewer(out)
                except ViewerError as err:
                    warnings.append(str(err))

            def host_of(loop) -> LiveHost:
                hosts.append(LiveHost(receiver, rate, sender=sender,
                                      column_throw=cfg.column.geometry.stop_angle,
                                      column_gearing=ELEVATOR_PER_COLUMN, ticks_of=loop.ticks_of,
                                      watch=None if viewer is None else viewer.log,
                                      idle=loop.idle))  # fmt: skip
                if announce is not None:
                    until = f"for {duration:g} s" if duration is not None else "until Ctrl-C"
                    announce(f"ffstwin live: listening on {_text(receiver.address)} for FGNetFDM"
                             f" v24 from {sender_host}"
                             + (f", the column to {_text(send)}" if send else "")
                             + f"; {rate:g} Hz frames {until}")  # fmt: skip
                return hosts[0]

            # what the set-up made, out of the collector's sight: a full collection of it
            # stops the process ~40 ms, five frames late; the session's own are few
            gc.collect()
            gc.freeze()
            if realtime:
                warnings += _realtime(True)
            try:
                flew = fly_logged(tw, cueing, host_of, frames, out, rate=rate,
                                  meta=log_meta(scenario.name, tw), keep=keep,
                                  duration=duration or 0.0, name="live", interrupted_ok=True,
                                  failure=lambda: {"host": host_summary()},
                                  frame_block=WRITE_FRAMES,
                                  state_block=WRITE_STATES, defer_chunks=True)  # fmt: skip
            finally:
                gc.unfreeze()
                if realtime:
                    _realtime(False)  # the outputs' writing at the usual priority
                receiver.close()  # the session is over: the port is free again
                if sender is not None:
                    sender.close()
            start = time.perf_counter()
            stopped = flew.stopped
            ended = {} if stopped is None else stopped.as_summary()
            # the counts at once: what a second Ctrl-C in the outputs' writing keeps
            (out / "summary.json").write_text(json.dumps({**ended, "host": host_summary()},
                                                         indent=2, default=float))  # fmt: skip
            flight = flew.flown.profile()
            if not len(flight.t):
                flight = _level(float(flew.rec.motion.t[-1]))
            summary, profile = flown_summary(scenario, flew, cfg.motion.geometry, flight)
            summary["host"] = host_summary()
            summary["host"].update(frames=flew.loop.frames, missing_frames=flew.loop.missing)
            summary.update(ended)
            files["flight"] = str(out / "flight.csv")
            files["frames"] = str(out / "frames.h5")
            files["log"] = str(flew.log.save(stopped=ended or None))
            (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
            files["summary"] = str(out / "summary.json")
            if rerun:
                loaded = load_log(files["log"])
                warning = write_rerun(out, scenario.name, loaded, flew.rec, profile)
                warnings += [warning] if warning else []
                files["rrd"] = str(out / "twin.rrd")
            summary["timing_s"] = {"session": flew.wall, "outputs": time.perf_counter() - start}
            (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    finally:
        receiver.close()
        if sender is not None:
            sender.close()
        if viewer is not None:
            viewer.close()
    if stopped is not None:
        stopped.recording = files["log"]
    return {"summary": summary, "files": files, "warnings": warnings, "stopped": stopped}


def live_rows(host: dict) -> list[tuple[str, str]]:
    """The summary table's rows of a session's ``host`` counts."""
    rejected = host["frames_rejected"]
    reasons = ", ".join(f"{k} {v}" for k, v in rejected["by_reason"].items() if v) or "none"
    latency = host["latency_ms"]
    lat = ("no packet" if latency["p50"] is None
           else f"p50 {latency['p50']:.2f} ms, p99 {latency['p99']:.2f} ms")  # fmt: skip
    share = host["late_ticks"] / host["ticks"] if host["ticks"] else 0.0
    return [
        ("listening", f"{host['listen']} (from {host['from']})"
         + (f", column to {host['send']}" if host["send"] else "")),
        ("frames received (used)", f"{host['frames_received']} of {host['frames']} frames "
         f"at {host['rate_hz']:g} Hz"),
        ("frames superseded", str(host["frames_superseded"])),
        ("frames rejected", f"{rejected['total']} ({reasons})"),
        ("late motion ticks", f"{host['late_ticks']} of {host['ticks']} ({share:.3%})"),
        ("latency packet -> tick", lat),
    ]  # fmt: skip
