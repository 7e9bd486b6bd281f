"""``ffstwin run --spawn``: the rerun recording streamed live to a viewer as it is written to
twin.rrd; without a viewer (no display, none installed) one warning line and the file whole."""

import socket

from ffstwin.cli import main
from ffstwin.visualization import rerun_stream

SCENARIO = (
    'name = "live"\nduration = 2.0\n[flight]\nprofile = "takeoff"\n[outputs]\nvideo = false\n'
)


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _run(tmp_path, capsys, *extra):
    p = tmp_path / "s.toml"
    p.write_text(SCENARIO)
    rc = main(["run", str(p), "--out", str(tmp_path / "o"), "--spawn", *extra])
    return rc, capsys.readouterr()


def test_spawn_streams_to_a_live_viewer(tmp_path, capsys, monkeypatch):
    """The viewer's own gRPC server (``rerun --serve-grpc``: the viewer without its window -
    CI has no display, and the headless viewer needs a GPU context) on a free port: the run
    connects, streams and flushes to it - no warning - and writes twin.rrd too."""
    import os
    import signal
    import subprocess
    import sys
    from pathlib import Path

    port = _free_port()
    own = Path(sys.executable).parent / "rerun"
    servers = []

    def server(port, recording):
        servers.append(subprocess.Popen(
            [str(own) if own.exists() else "rerun", "--serve-grpc", "--port", str(port)],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True,
        ))  # fmt: skip

    monkeypatch.setattr(rerun_stream, "VIEWER_PORT", port)
    monkeypatch.setattr(rerun_stream, "_start_viewer", server)
    try:
        rc, out = _run(tmp_path, capsys)
        assert servers and servers[0].poll() is None  # it was up all along
    finally:
        for s in servers:  # the wrapper script and the server binary it started
            os.killpg(s.pid, signal.SIGTERM)
            s.wait(timeout=10)
    assert rc == 0, out.err
    assert "warning" not in out.err
    rrd = tmp_path / "o" / "twin.rrd"
    assert rrd.stat().st_size > 100_000  # the model's geoms, the poses and the signals


def test_spawn_without_a_viewer_warns_once_and_keeps_the_file(tmp_path, capsys, monkeypatch):
    def missing(port, recording):
        raise RuntimeError("Failed to find Rerun Viewer executable in PATH.\n  more help")

    monkeypatch.setattr(rerun_stream, "_start_viewer", missing)
    rc, out = _run(tmp_path, capsys)
    assert rc == 0
    lines = out.err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("ffstwin: warning: --spawn: no live rerun")
    assert "Failed to find Rerun Viewer executable in PATH." in lines[0]
    assert (tmp_path / "o" / "twin.rrd").stat().st_size > 100_000


def test_spawn_needs_the_recording(tmp_path, capsys):
    rc, out = _run(tmp_path, capsys, "--no-rerun")
    assert rc == 2
    (line,) = out.err.strip().splitlines()
    assert line.startswith("ffstwin: error: --spawn streams the rerun recording")
