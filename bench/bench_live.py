"""Benchmark: the twin live, in real time - JSBSim's 737 in its own process (paced to the wall
clock, its FLIGHTGEAR output at 60 Hz) flying ``ffstwin live`` at 120 Hz, as
``tests/test_live.py`` does, measured: the share of motion ticks whose frame's step ended
after the next frame was due (the bar: 0.1 %), the packet-to-tick latency (p50, p99; the bar:
p99 10 ms) and the longest step, per session, and their medians over the sessions.

A real-time figure of a shared machine is its load's as much as the code's: run it with
nothing else on the machine (the test suite only guards that the loop keeps to the clock).

    python bench/bench_live.py [--json out/bench/live.json] [--seconds 60] [--pairs 3]
"""

from __future__ import annotations

import json
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

from report import bench_arguments, machine, write_json

SENDER = Path(__file__).resolve().parents[1] / "tests" / "live_jsbsim_sender.py"
LATE_BAR = 1e-3  # of the ticks
P99_BAR_MS = 10.0


def _free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def session(seconds: float) -> dict:
    """One live session of ``seconds`` (the sender stops 6 s before: the start's margin)."""
    with tempfile.TemporaryDirectory(prefix="ffstwin-bench-live-") as folder:
        out = Path(folder) / "o"
        port = _free_port()
        live = subprocess.Popen(
            [sys.executable, "-m", "ffstwin.cli", "live", "--listen", f"127.0.0.1:{port}",
             "--duration", f"{seconds:g}", "--out", str(out), "--no-rerun"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
        )  # fmt: skip
        try:
            deadline = time.monotonic() + 120
            while not (out / "twin.h5").exists():
                if live.poll() is not None or time.monotonic() > deadline:
                    raise SystemExit(f"ffstwin live did not start: {live.stderr.read()}")
                time.sleep(0.02)
            subprocess.run([sys.executable, str(SENDER), str(port), f"{seconds - 6:g}",
                            str(Path(folder) / "jsbsim.npz")], check=True,
                           capture_output=True)  # fmt: skip
            live.communicate(timeout=180)
        finally:
            if live.poll() is None:
                live.kill()
        host = json.loads((out / "summary.json").read_text())["host"]
    return {
        "late_ticks": host["late_ticks"],
        "ticks": host["ticks"],
        "late_share": host["late_ticks"] / host["ticks"],
        "latency_p50_ms": host["latency_ms"]["p50"],
        "latency_p99_ms": host["latency_ms"]["p99"],
        "step_max_ms": host["step_max_ms"],
        "frames_received": host["frames_received"],
    }


def run(seconds: float = 60.0, sessions: int = 3) -> dict:
    runs = [session(seconds) for _ in range(sessions)]
    keys = ("late_share", "latency_p50_ms", "latency_p99_ms", "step_max_ms")
    medians = {k: statistics.median(r[k] for r in runs) for k in keys}
    return {
        "seconds": seconds,
        "sessions": runs,
        "median": medians,
        "bars": {"late_share": LATE_BAR, "latency_p99_ms": P99_BAR_MS},
        "met": medians["late_share"] <= LATE_BAR and medians["latency_p99_ms"] <= P99_BAR_MS,
        "machine": machine(),
    }


def main() -> None:
    a = bench_arguments(__doc__)
    seconds = a.seconds if a.seconds != 5.0 else 60.0
    sessions = a.pairs if a.pairs != 5 else 3
    r = run(seconds, sessions)
    print(f"ffstwin live, JSBSim's 737 at 60 Hz -> 120 Hz frames, {sessions} sessions of "
          f"{seconds:g} s:")  # fmt: skip
    for k, s in enumerate(r["sessions"]):
        print(f"  session {k + 1}: late ticks {s['late_ticks']} of {s['ticks']} "
              f"({s['late_share']:.3%}), latency p50 {s['latency_p50_ms']:.2f} ms, p99 "
              f"{s['latency_p99_ms']:.2f} ms, longest step {s['step_max_ms']:.2f} ms")  # fmt: skip
    m = r["median"]
    print(f"  median: late {m['late_share']:.3%} (bar {LATE_BAR:.1%}), p99 "
          f"{m['latency_p99_ms']:.2f} ms (bar {P99_BAR_MS:g} ms): "
          f"{'met' if r['met'] else 'NOT met'}")  # fmt: skip
    write_json(a.json, r)


if __name__ == "__main__":
    main()
