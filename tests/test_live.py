"""``ffstwin live`` (:mod:`ffstwin.cli.live`) and its host (:class:`ffstwin.host.live.LiveHost`):
the pacing, the counts and the latency against a fake clock with datagrams sent through a real
loopback socket; the column back as the elevator; a short session fed every kind of bad
datagram (the twin never sees one, the counts match what was sent); the one-line errors; a
Ctrl-C ending a session with every output written; and (slow) JSBSim in another process
flying the twin for 60 s, the flight received equal to JSBSim's own to float32."""

from __future__ import annotations

import json
import math
import os
import signal
import socket
import struct
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.host.fgnet import (
    FDM_FIELD_OFFSETS,
    CtrlsSender,
    FdmPacket,
    FdmReceiver,
    PacketError,
    decode_ctrls,
    decode_fdm,
    encode_fdm,
)
from ffstwin.host.frames import HostReadback, RecordedFrames
from ffstwin.host.live import LIVE_REJECT_REASONS, LiveHost

RATE = 120.0
FT = 0.3048
THROW = math.radians(15.0)  # the column's end stops (ColumnGeometry.stop_angle)
HERE = Path(__file__).parent


def ticks_of(n: int, per: float = 500.0 / RATE) -> int:
    """HostLoop.ticks_of at 120 Hz over 500 Hz: 5, 4, 4, 4, 4, 4, ..."""
    return math.ceil(per * (n + 1) - 1e-9) - math.ceil(per * n - 1e-9)


def packet(k: int, **changes) -> FdmPacket:
    values = dict(phi_rad=0.05 * math.sin(k / 10), theta_rad=0.02, psi_rad=1.0,
                  phidot_rad_s=0.005 * math.cos(k / 10), a_x_pilot_m_s2=0.5 * math.sin(k / 7),
                  a_z_pilot_m_s2=-9.8, elevator=0.01, cur_time=1000 + k)  # fmt: skip
    return FdmPacket(**{**values, **changes})


def patched(data: bytes, field: str, value, code: str = "f") -> bytes:
    out = bytearray(data)
    struct.pack_into(">" + code, out, FDM_FIELD_OFFSETS[field], value)
    return bytes(out)


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture
def rx():
    with FdmReceiver(("127.0.0.1", 0)) as receiver:
        yield receiver


@pytest.fixture
def tx():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        yield s


class FakeWire:
    """A fake wall clock [s] for a LiveHost and its wait: time moves 10 us per read and when
    waited on; datagrams scheduled at fake times go out for real through the loopback when a
    wait reaches them (one per time: a wait returns once its datagram is readable)."""

    READ = 1e-5

    def __init__(self, receiver: FdmReceiver, tx: socket.socket, start: float = 100.0):
        self.now, self.rx, self.tx = start, receiver, tx
        self.queue: list[tuple[float, bytes]] = []
        self.waits = 0

    def __call__(self) -> float:
        self.now += self.READ
        if self.queue and self.queue[0][0] <= self.now:  # came while the twin stepped
            self._deliver(self.queue.pop(0)[1])
        return self.now

    def send_at(self, t: float, data: bytes) -> None:
        self.queue.append((t, data))
        self.queue.sort(key=lambda item: item[0])

    def wait(self, timeout: float) -> bool:
        self.waits += 1
        end = self.now + timeout
        if not self.queue or self.queue[0][0] > end:
            self.now = end
            return False
        t, data = self.queue.pop(0)
        self.now = max(self.now, t)
        self._deliver(data)
        return True

    def _deliver(self, data: bytes) -> None:
        import select

        self.tx.sendto(data, self.rx.address)
        assert select.select([self.rx.fileno()], [], [], 2.0)[0]  # it is there to read

    def step(self, seconds: float) -> None:
        """The twin's step of a frame takes ``seconds`` of wall time."""
        self.now += seconds


# ---------------------------------------------------------------- LiveHost on a fake clock


def test_live_host_paces_counts_and_measures_latency(rx, tx):
    """Frames due at t0 + n / 120 s; the newest packet of a frame used, an older one of the
    same frame superseded; a frame without one None; a packet the twin would refuse rejected
    as "range"; a step that ends after the next frame's due time makes its ticks late and the
    next frame starts at once; latency is a packet's arrival (when it is read: one that came
    while the twin stepped is read after the step) to its frame's start."""
    wire = FakeWire(rx, tx)
    host = LiveHost(rx, RATE, clock=wire, ticks_of=ticks_of, wait=wire.wait)
    t0 = wire.now + wire.READ  # the first read of frame 0
    period = 1.0 / RATE
    wire.send_at(t0 + 0.002, encode_fdm(packet(0)))  # frame 1's
    wire.send_at(t0 + 0.010, encode_fdm(packet(1)))  # frame 2's, superseded by
    wire.send_at(t0 + 0.012, encode_fdm(packet(2)))  # this one
    wire.send_at(t0 + 0.030, encode_fdm(packet(3, phidot_rad_s=800.0)))  # p > 50 rad/s
    wire.send_at(t0 + 0.0345, encode_fdm(packet(4)))  # comes in frame 4's long step
    got, starts = [], []
    for n in range(8):
        frame = host.frame(n, None if n == 0 else HostReadback(time=n * period))
        starts.append(wire.now)
        got.append(frame)
        wire.step(0.012 if n == 4 else 0.001)  # frame 4's step overruns frame 5's due time
    host.end()
    assert host.t0 == pytest.approx(t0)
    # frames 0-4 start on the clock (to the spin's reads), frame 5 late at once
    for n in (0, 1, 2, 3, 4, 6, 7):
        assert t0 + n * period <= starts[n] < t0 + n * period + 1e-4, n
    assert starts[5] > t0 + 5 * period + 0.003
    assert [f is None for f in got] == [True, False, False, True, True, False, True, True]
    sent = [decode_fdm(encode_fdm(packet(k))) for k in range(3)]  # (float32 on the wire)
    assert got[1].specific_force == sent[0].specific_force_pilot
    assert got[2].euler == (sent[2].phi_rad, sent[2].theta_rad, sent[2].psi_rad)
    assert got[2].rates == sent[2].body_rates and got[2].time == 2 * period
    assert got[5].time == 5 * period and got[5].mode is None
    stats = host.stats()
    assert (stats["frames_received"], stats["frames_superseded"]) == (3, 1)
    assert stats["frames_rejected"]["by_reason"]["range"] == 1
    assert stats["frames_rejected"]["total"] == 1 and stats["datagrams"] == 5
    assert (stats["late_ticks"], stats["late_frames"]) == (ticks_of(4), 1)
    assert stats["ticks"] == sum(ticks_of(n) for n in range(8))
    assert stats["late_at"][0]["time_s"] == 4 * period
    assert stats["late_at"][0]["step_ms"] == pytest.approx(12.0, abs=0.1)
    # latency: arrival (the read right after the wait) to the frame's start
    expected = [period - 0.002, 2 * period - 0.012, 0.0]
    assert np.allclose(list(host.latency_s), expected, atol=1e-4)
    assert stats["latency_ms"]["max"] == pytest.approx(max(expected) * 1e3, abs=0.1)
    assert stats["latency_ms"]["p50"] == pytest.approx(expected[1] * 1e3, abs=0.1)
    # it slept (the wait) until SPIN_S before each frame that was not late, then spun
    assert wire.waits >= 6


def test_live_host_resumes_after_the_watchdog_and_reports_the_elevator(rx, tx):
    wire = FakeWire(rx, tx)
    host = LiveHost(rx, RATE, clock=wire, wait=wire.wait, column_throw=THROW, column_gearing=2.0)
    wire.send_at(wire.now + 0.001, encode_fdm(packet(0, elevator=0.0)))
    wire.send_at(wire.now + 0.010, encode_fdm(packet(1, elevator=0.0)))
    wire.send_at(wire.now + 0.018, encode_fdm(packet(2, elevator=-0.25)))
    assert host.frame(0, None) is None
    read = HostReadback(time=0.0, column_angle=0.01)
    # a packet with no elevator (0): the elevator is the column's through the gearing
    assert host.frame(1, read).mode is None and host.elevator(0.0, read) == 0.02
    faded = HostReadback(time=0.0, column_angle=0.01, watchdog=True)
    assert host.frame(2, faded).mode == "fade_in"  # the watchdog faded out: resume
    assert host.frame(3, read).mode is None  # (resumed: the twin's watchdog re-armed)
    assert host.frame(4, faded) is None  # no packet: no request
    # a sender that fills it: its normalised elevator times the gearing and the throw
    assert host.elevator(0.0, read) == pytest.approx(-0.25 * 2.0 * THROW)


def test_the_column_goes_back_as_the_elevator(rx, tx):
    """FGNetCtrls elevator = column angle / full throw (+ forward = + elevator = nose down, as
    FlightGear's /controls/flight/elevator), clipped to +/-1; one packet per frame after the
    first, carrying the readback of the frame before."""
    wire = FakeWire(rx, tx)
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as fg:
        fg.bind(("127.0.0.1", 0))
        fg.settimeout(2.0)
        with CtrlsSender(fg.getsockname()) as sender:
            host = LiveHost(rx, RATE, clock=wire, wait=wire.wait, sender=sender,
                            column_throw=THROW)  # fmt: skip
            angles = [0.0, 0.1, -0.2, THROW, 0.5, -0.5]
            host.frame(0, None)
            for n, angle in enumerate(angles, start=1):
                host.frame(n, HostReadback(time=n / RATE, column_angle=angle))
            got = [decode_ctrls(fg.recvfrom(4096)[0]) for _ in angles]
            assert host.stats()["ctrls"]["sent"] == len(angles)
    elevators = [p.elevator for p in got]
    assert elevators == [0.0, 0.1 / THROW, -0.2 / THROW, 1.0, 1.0, -1.0]
    assert all(p.throttle == (0.0,) * 4 for p in got)  # the rest: the base packet's


# ---------------------------------------------------------------- a short session


def _bad(k: int, kind: str, good: bytes, rng) -> bytes:
    """A datagram of ``kind`` sent after the good one of slot ``k``."""
    if kind == "truncated":
        return good[: 100 + k]
    if kind == "oversize":
        return good + bytes(4)
    if kind == "version":
        return patched(good, "version", 25, "I")
    if kind == "garbage":
        return patched(good, "num_engines", 9, "I")
    if kind == "non_finite":
        return patched(good, "phi", math.nan)
    if kind == "duplicate":
        return good
    if kind == "reordered":  # older, other content
        return encode_fdm(packet(k - 3, phi_rad=0.3))
    if kind == "range":  # decodes, but p = 900 rad/s: the twin would refuse it
        return encode_fdm(packet(k, phidot_rad_s=900.0))
    data = rng.integers(0, 256, int(rng.integers(0, 600)), dtype=np.uint8).tobytes()
    return b"\xff" + data[1:] if data else data  # "random": never v24


BAD_KINDS = ("truncated", "oversize", "version", "garbage", "non_finite", "duplicate",
             "reordered", "range", "random", "sender")  # fmt: skip


def _feed(out: Path, port: int, slots: int, sent: dict, stop: threading.Event) -> None:
    """Once the session has begun (its twin.h5 exists): a good datagram every 1/60 s, each
    followed by a bad one of the next kind; ``sent`` counts what went."""
    rng = np.random.default_rng(7)
    deadline = time.monotonic() + 120
    while not (out / "twin.h5").exists() and not stop.is_set():
        if time.monotonic() > deadline:
            return
        time.sleep(0.01)
    time.sleep(0.1)
    tx = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    other = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    try:
        other.bind(("127.0.0.2", 0))
    except OSError:  # no 127/8 loopback here: no other sender
        other.close()
        other = None
    t0 = time.monotonic()
    for k in range(slots):
        good = encode_fdm(packet(k))
        tx.sendto(good, ("127.0.0.1", port))
        sent["good"].append(good)
        kind = BAD_KINDS[k % len(BAD_KINDS)]
        if kind == "sender":
            if other is not None:
                other.sendto(encode_fdm(packet(k + 1)), ("127.0.0.1", port))
                sent["sender"] += 1
        else:
            bad = _bad(k, kind, good, rng)
            if kind == "random":
                try:
                    decode_fdm(bad)
                    raise AssertionError("a random datagram decoded")
                except PacketError as e:
                    kind = e.kind
            tx.sendto(bad, ("127.0.0.1", port))
            sent[kind] += 1
        time.sleep(max(0.0, t0 + (k + 1) / 60 - time.monotonic()))
    tx.close()
    if other is not None:
        other.close()


def _ctrls(sock: socket.socket, got: list, stop: threading.Event) -> None:
    """Every FGNetCtrls elevator that came, until ``stop`` and the socket is empty."""
    sock.settimeout(0.05)
    while True:
        try:
            got.append(decode_ctrls(sock.recv(4096)).elevator)
        except TimeoutError:
            if stop.is_set():
                return


def test_a_short_session_takes_the_good_frames_and_counts_every_bad_one(tmp_path, capsys,
                                                                        monkeypatch):  # fmt: skip
    """3 s of ``ffstwin live`` fed 90 good datagrams, each followed by a bad one (truncated,
    oversize, wrong version, garbage, NaN, duplicate, reordered, out of range, random bytes,
    from another host): the twin flies the good ones only (no NaN anywhere, no failure), the
    counts in summary.json are what was sent, the column goes back as the elevator and the
    live viewer gets the readbacks at 30 Hz."""
    import rerun as rr

    from ffstwin.host.flight_profile import read_flight_profile
    from ffstwin.sim.recording import load_log
    from ffstwin.visualization import rerun_live

    viewers = []

    class Recorded(rerun_live.LiveViewer):  # a viewer in memory (no window here)
        def __init__(self, folder):
            rec = rr.RecordingStream("ffstwin-test")
            self.memory = rec.memory_recording()
            super().__init__(folder, recording=rec)
            viewers.append(self)

    monkeypatch.setattr(rerun_live, "LiveViewer", Recorded)
    out, port, slots = tmp_path / "o", free_port(), 90
    sent = {"good": [], **dict.fromkeys(LIVE_REJECT_REASONS, 0)}
    stop = threading.Event()
    elevators: list[float] = []
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as fg:
        fg.bind(("127.0.0.1", 0))
        fg.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 21)
        threads = [threading.Thread(target=_feed, args=(out, port, slots, sent, stop)),
                   threading.Thread(target=_ctrls, args=(fg, elevators, stop))]  # fmt: skip
        for t in threads:
            t.start()
        try:
            rc = main(["live", "--listen", f"127.0.0.1:{port}", "--duration", "3", "--out",
                       str(out), "--no-rerun", "--spawn",
                       "--send", f"127.0.0.1:{fg.getsockname()[1]}"])  # fmt: skip
        finally:
            time.sleep(0.1)
            stop.set()
            for t in threads:
                t.join()
    err = capsys.readouterr().err
    assert rc == 0, err
    assert "warning" not in err
    host = json.loads((out / "summary.json").read_text())["host"]
    good = len(sent["good"])
    assert good == slots
    # every good datagram used or superseded; every bad one counted under its reason
    assert host["frames_received"] + host["frames_superseded"] == good
    assert host["frames_received"] >= 0.9 * good
    expected = {reason: sent[reason] for reason in LIVE_REJECT_REASONS}
    assert host["frames_rejected"]["by_reason"] == expected
    assert host["frames_rejected"]["total"] == sum(expected.values()) >= 8 * slots // 10
    assert host["datagrams"] == good + host["frames_rejected"]["total"]
    assert host["frames"] == 360 and host["ticks"] == 1500 and host["send"] is not None
    assert host["latency_ms"]["p99"] < 50.0  # (the in-process sender shares the GIL)
    # the frames the twin took: a good datagram's values each, never a NaN
    table = RecordedFrames(out / "frames.h5").table
    assert len(table) == 360
    taken = table[~np.isnan(table[:, 1])]
    assert len(taken) == host["frames_received"] and np.isfinite(taken[:, :10]).all()
    assert np.isnan(table[np.isnan(table[:, 1])][:, 1:10]).all()  # a missing frame: no data
    sent_values = {(decode_fdm(d).a_x_pilot_m_s2, decode_fdm(d).phi_rad) for d in sent["good"]}
    assert {(row[1], row[7]) for row in taken} <= sent_values
    log = load_log(out / "twin.h5")
    assert log.complete and np.isfinite(log.states).all()
    # the column back: the elevator of each frame's readback, in order (flight.csv's rows
    # start at the first frame with a packet)
    flight = read_flight_profile(out / "flight.csv")
    column = np.loadtxt(out / "flight.csv", delimiter=",", skiprows=1)[:, -2]
    assert len(elevators) == 359 and len(column) == len(flight.t)
    first = 360 - len(column)
    assert elevators[first:] == [min(1.0, max(-1.0, c / THROW)) for c in column[:-1]]
    # the live viewer: 30 samples a second of the 120 readbacks, closed after
    (viewer,) = viewers
    assert viewer.samples == pytest.approx(3 * 30, abs=2)


def test_the_live_viewer_streams_to_a_rerun_server(tmp_path, monkeypatch):
    """The viewer's own gRPC server (``rerun --serve-grpc``: a viewer without its window),
    started here on a free port in the spawned viewer's place: the live viewer connects, logs
    30 samples a second of the readbacks (the cab's rotation Rz Ry Rx as its quaternion) and
    flushes without an error."""
    from scipy.spatial.transform import Rotation

    from ffstwin.visualization import rerun_live

    port = free_port()
    rerun = Path(sys.executable).parent / "rerun"
    command = [str(rerun) if rerun.exists() else "rerun", "--serve-grpc", "--port", str(port)]
    grpc = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 30
        while True:  # (what spawn_viewer waits for)
            try:
                socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
                break
            except OSError:
                assert time.monotonic() < deadline and grpc.poll() is None
                time.sleep(0.1)
        monkeypatch.setattr(rerun_live, "spawn_viewer", lambda *args: None)  # it is up
        viewer = rerun_live.LiveViewer(tmp_path, port=port)
        for n in range(240):
            viewer.log(HostReadback(n / RATE, column_angle=0.01, cab_pose=(0.1, 0, 0, 0, 0.02, 0)))
        viewer.close()
        assert grpc.poll() is None  # up all along
    finally:
        os.killpg(grpc.pid, signal.SIGTERM)  # the wrapper script and the server it started
        grpc.wait(timeout=10)
    assert viewer.samples == 60
    q = rerun_live.cab_quaternion(0.1, -0.2, 0.3)
    assert np.allclose(q, Rotation.from_euler("ZYX", [0.3, -0.2, 0.1]).as_quat())


def test_a_session_with_nothing_coming_holds_level_flight(tmp_path, capsys, monkeypatch):
    """An explicit wildcard listens (with a warning), a viewer that cannot start is a warning,
    and a session no packet came to is summarised as the level flight the twin held."""
    from ffstwin.visualization import rerun_stream

    def no_viewer(port, recording):
        raise RuntimeError("Failed to find Rerun Viewer executable in PATH.")

    monkeypatch.setattr(rerun_stream, "_start_viewer", no_viewer)
    out = tmp_path / "o"
    rc = main(["live", "--listen", "0.0.0.0:0", "--duration", "0.5", "--out", str(out),
               "--no-rerun", "--spawn"])  # fmt: skip
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 0, err
    assert len(err) == 2
    assert err[0].startswith("ffstwin: warning: --listen 0.0.0.0:0 takes datagrams on every")
    assert err[1].startswith("ffstwin: warning: --spawn: no live rerun viewer (Failed to find")
    summary = json.loads((out / "summary.json").read_text())
    host = summary["host"]
    assert host["frames_received"] == 0 and host["missing_frames"] == host["frames"] == 60
    assert host["latency_ms"] == {"p50": None, "p99": None, "max": None}
    assert host["listen"].startswith("0.0.0.0:") and summary["duration_s"] == pytest.approx(0.5)


def test_a_failing_host_ends_the_session_with_its_counts(tmp_path, capsys, monkeypatch):
    """A failure mid-session (here the host's own): exit 2 with its one line, the log up to it
    and summary.json with the failure and the session's counts."""
    from ffstwin.errors import FfstwinError
    from ffstwin.sim.recording import load_log

    frame = LiveHost.frame

    def failing(self, n, readback):
        if n == 30:
            raise FfstwinError("the sender went mad")
        return frame(self, n, readback)

    monkeypatch.setattr(LiveHost, "frame", failing)
    out = tmp_path / "o"
    assert main(["live", "--listen", "127.0.0.1:0", "--duration", "1", "--out", str(out)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line == (f"ffstwin: error: the host at t = 0.2500 s: the sender went mad (the state "
                    f"log up to the failure is in {out / 'twin.h5'})")  # fmt: skip
    summary = json.loads((out / "summary.json").read_text())
    assert summary["failure"].endswith("the sender went mad") and not summary["interrupted"]
    assert summary["host"]["ticks"] == sum(ticks_of(n) for n in range(30))
    assert load_log(out / "twin.h5").stopped["stopped_at_s"] == 0.25


# ---------------------------------------------------------------- bad arguments


@pytest.fixture
def taken_port():
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        yield s.getsockname()[1]


@pytest.mark.parametrize(
    "argv, pattern",
    [
        (["--listen", "127.0.0.1"], r"--listen '127.0.0.1': give HOST:PORT"),
        (["--listen", "localhost:5500"], r"literal IP address .* got 'localhost'"),
        (["--listen", "127.0.0.1:65536"], r"the port must be an integer in \[0, 65535\]"),
        (["--listen", "::1:5500"], r"give HOST:PORT.*\[::1\]:5500 for IPv6"),
        (["--listen", "127.0.0.1:0", "--from", "localhost"], r"--from: .* got 'localhost'"),
        (["--listen", "[::1]:0", "--from", "127.0.0.1"], r"an IPv4 host, but --listen"),
        (["--listen", "127.0.0.1:0", "--send", "0.0.0.0:5600"], r"--send .*not a wildcard"),
        (["--listen", "127.0.0.1:0", "--send", "127.0.0.1:0"], r"\[1, 65535\], got '0'"),
        (["--listen", "127.0.0.1:0", "--rate", "30"], r"--rate must be .* in \[60, 500\] Hz"),
        (["--listen", "127.0.0.1:0", "--duration", "0"], r"--duration must be .*\(0, "),
        (["--listen", "127.0.0.1:0", "--preset", "nope"], r"--preset: unknown 'nope'"),
        (["--out", "o"], r"the following arguments are required: --listen"),
    ],
)
def test_bad_arguments_are_one_line_and_exit_2(tmp_path, capsys, argv, pattern):
    import re

    if "--out" not in argv:
        argv = [*argv, "--out", str(tmp_path / "o")]
    assert main(["live", *argv]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("ffstwin: error: ") and re.search(pattern, line), line


def test_a_port_in_use_and_an_unwritable_out_are_one_line(tmp_path, capsys, taken_port):
    assert main(["live", "--listen", f"127.0.0.1:{taken_port}", "--out", str(tmp_path)]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith(f"ffstwin: error: --listen 127.0.0.1:{taken_port}: cannot listen "
                           "there (")  # fmt: skip
    assert "in use" in line
    (tmp_path / "file").write_text("")
    assert main(["live", "--listen", "127.0.0.1:0", "--out", str(tmp_path / "file" / "o")]) == 2
    (line,) = capsys.readouterr().err.strip().splitlines()
    assert line.startswith("ffstwin: error: --out ") and "is a file, not a directory" in line


# ---------------------------------------------------------------- Ctrl-C


def test_ctrl_c_ends_a_session_with_every_output_written(tmp_path):
    """SIGINT to ``python -m ffstwin.cli live`` (no --duration: until Ctrl-C) while packets
    come: exit 130 with the interrupt's one line, and every output there and readable."""
    from ffstwin.host.flight_profile import read_flight_profile
    from ffstwin.sim.recording import load_log

    port = free_port()
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "ffstwin.cli", "live", "--listen",
                             f"127.0.0.1:{port}", "--out", "o"], cwd=tmp_path, env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)  # fmt: skip
    out = tmp_path / "o"
    sent = {"good": [], **dict.fromkeys(LIVE_REJECT_REASONS, 0)}
    stop = threading.Event()
    feeder = threading.Thread(target=_feed, args=(out, port, 60, sent, stop))
    feeder.start()
    try:
        deadline = time.monotonic() + 120
        while not (out / "twin.h5").exists():
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            time.sleep(0.02)
        time.sleep(1.5)
        assert proc.poll() is None
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=120)
    finally:
        stop.set()
        feeder.join()
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 130, stderr
    line = stderr.strip().splitlines()[-1]
    assert line.startswith("ffstwin: interrupted (Ctrl-C) at t = "), stderr
    assert f"(the state log up to the interrupt is in {Path('o') / 'twin.h5'})" in line
    assert "frames received (used)" in stdout  # the session's table, before the exit
    summary = json.loads((out / "summary.json").read_text())
    assert summary["interrupted"] is True and summary["stopped_at_s"] > 1.0
    host = summary["host"]
    assert 0 < host["frames_received"] <= len(sent["good"])
    assert summary["duration_s"] == pytest.approx(summary["stopped_at_s"], abs=0.01)
    log = load_log(out / "twin.h5")
    assert not log.complete and log.stopped["interrupted"] is True
    assert log.time[-1] == pytest.approx(summary["stopped_at_s"])
    assert len(RecordedFrames(out / "frames.h5")) == host["frames"]
    assert len(read_flight_profile(out / "flight.csv").t) > 0
    assert (out / "twin.rrd").stat().st_size > 100_000
    assert json.loads((out / "interrupted.json").read_text())["interrupted"] is True


# ---------------------------------------------------------------- JSBSim, live, 60 s


@pytest.mark.slow
def test_jsbsim_in_another_process_flies_the_twin_in_real_time(tmp_path):
    """JSBSim's 737 in its own process, paced to real time, its FLIGHTGEAR output (60 Hz) to
    ``ffstwin live`` for 30 s: every packet it sent is received and used (or superseded or
    rejected, counted), the flight the twin took equals JSBSim's own pilot-point output to the
    float32 of the wire, and the twin kept to the wall clock (late motion ticks under 1 %,
    latency p99 under 10 ms: a guard a stalled or unpaced loop fails; the real-time bars,
    0.1 % and 10 ms, are measured by ``bench/bench_live.py`` on a quiet machine - a shared
    2-core CI runner stalls a process for 50 ms at times, and one such stall is 0.2 % of the
    ticks)."""
    port = free_port()
    out = tmp_path / "o"
    proc = subprocess.Popen([sys.executable, "-m", "ffstwin.cli", "live", "--listen",
                             f"127.0.0.1:{port}", "--duration", "30", "--out", str(out),
                             "--no-rerun"], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                            text=True)  # fmt: skip
    try:
        deadline = time.monotonic() + 120
        while not (out / "twin.h5").exists():
            assert proc.poll() is None and time.monotonic() < deadline, proc.stderr.read()
            time.sleep(0.02)
        flown = subprocess.run([sys.executable, str(HERE / "live_jsbsim_sender.py"), str(port),
                                "24", str(tmp_path / "jsbsim.npz")], capture_output=True,
                               text=True, timeout=120)  # fmt: skip
        assert flown.returncode == 0, flown.stderr
        stdout, stderr = proc.communicate(timeout=180)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 0, stderr
    host = json.loads((out / "summary.json").read_text())["host"]
    jsb = np.load(tmp_path / "jsbsim.npz")
    rows, resolution = jsb["rows"], float(jsb["resolution"])
    steps = len(rows)
    # JSBSim's output fires on every second step of 120 Hz: steps 0, 2, 4, ...
    sent = (steps + 1) // 2
    assert host["datagrams"] == sent
    assert host["frames_rejected"]["total"] == 0
    assert host["frames_received"] + host["frames_superseded"] == sent
    # the frames the twin took, each a sent step's state to the float32 of the wire
    table = RecordedFrames(out / "frames.h5").table
    taken = table[~np.isnan(table[:, 1])]
    assert len(taken) == host["frames_received"]
    f32 = rows[:, 1:10].astype(np.float32).astype(float)
    expected = np.column_stack([f32[:, :3] * FT, f32[:, 3:6]])  # f (ft/s^2 -> m/s^2), Euler
    index = {tuple(v): k for k, v in enumerate(expected[::2].tolist())}
    matched = [index.get(tuple(row)) for row in np.column_stack([taken[:, 1:4], taken[:, 7:10]])
               .tolist()]  # fmt: skip
    assert None not in matched and matched == sorted(set(matched))
    k = 2 * np.array(matched)
    f_si = rows[k, 1:4] * FT
    relative = np.abs(taken[:, 1:4] - f_si) / np.abs(f_si).clip(1e-3)
    assert relative.max() <= 2.0**-24 * 1.01  # one float32 rounding of the ft/s^2
    assert np.abs(taken[:, 4:7] - rows[k, 7:10]).max() < 1e-5  # p, q, r of the Euler rates
    # real time
    assert host["late_ticks"] <= 1e-2 * host["ticks"], host["late_at"]
    assert host["latency_ms"]["p99"] <= 10.0
    figures = {
        k: host[k]
        for k in (
            "frames_received",
            "frames_superseded",
            "late_ticks",
            "ticks",
            "late_frames",
            "step_max_ms",
            "latency_ms",
        )
    }
    figures.update(sent=sent, f_relative_max=float(relative.max()),
                   rate_error_max=float(np.abs(taken[:, 4:7] - rows[k, 7:10]).max()),
                   cur_time_resolution=resolution)  # fmt: skip
    print("\nlive JSBSim figures:", json.dumps(figures))
