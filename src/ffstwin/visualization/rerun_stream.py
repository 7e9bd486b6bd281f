"""Stream recorded runs to a rerun ``.rrd`` file with a default blueprint.

Each run goes under its own entity root ``/<run>``: the model's visual geoms as 3D shapes
under ``/<run>/world/<body>/<geom>`` (static, in body frames), every body's pose over
time (``Transform3D`` columns), and the run's scalar signals under ``/<run>/signals/...``,
all batched with ``send_columns`` on the ``sim_time`` timeline.
"""

from __future__ import annotations

import os
import socket
import sys
import time
from collections.abc import Mapping
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ffstwin.errors import FfstwinError
from ffstwin.sim.recording import LoadedLog
from ffstwin.visualization.kinematics_replay import body_poses

__all__ = ["write_rrd", "spawn_viewer", "ViewerError", "VIEWER_PORT"]

_TIMELINE = "sim_time"
VIEWER_PORT = 9876  # the spawned viewer's gRPC port (rerun's default)


class ViewerError(FfstwinError):
    """The live viewer could not be reached; the .rrd file was written all the same."""


def _xyzw(wxyz: np.ndarray) -> np.ndarray:
    return np.concatenate([wxyz[..., 1:], wxyz[..., :1]], axis=-1)


def _body_name(m: mujoco.MjModel, b: int) -> str:
    return mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_BODY, b) or f"body{b}"


def _log_geoms(rec: rr.RecordingStream, root: str, m: mujoco.MjModel) -> None:
    g = mujoco.mjtGeom
    for i in range(m.ngeom):
        b = int(m.geom_bodyid[i])
        name = mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_GEOM, i) or f"geom{i}"
        path = f"{root}/world/{_body_name(m, b)}/{name}"
        size = m.geom_size[i]
        pos = m.geom_pos[i]
        quat = _xyzw(m.geom_quat[i])
        rgba = m.geom_rgba[i]
        if m.geom_matid[i] >= 0:
            rgba = m.mat_rgba[m.geom_matid[i]]
        color = (np.clip(rgba, 0, 1) * 255).astype(np.uint8)
        t = m.geom_type[i]
        if t == g.mjGEOM_BOX:
            arch = rr.Boxes3D(
                half_sizes=[size],
                centers=[pos],
                quaternions=[quat],
                colors=[color],
                fill_mode="solid",
            )
        elif t == g.mjGEOM_CYLINDER:
            arch = rr.Cylinders3D(
                lengths=[2 * size[1]],
                radii=[size[0]],
                centers=[pos],
                quaternions=[quat],
                colors=[color],
                fill_mode="solid",
            )
        elif t == g.mjGEOM_CAPSULE:
            arch = rr.Capsules3D(
                lengths=[2 * size[1]],
                radii=[size[0]],
                translations=[pos],
                quaternions=[quat],
                colors=[color],
            )
        elif t == g.mjGEOM_SPHERE:
            arch = rr.Ellipsoids3D(
                half_sizes=[[size[0]] * 3], centers=[pos], colors=[color], fill_mode="solid"
            )
        elif t == g.mjGEOM_ELLIPSOID:
            arch = rr.Ellipsoids3D(
                half_sizes=[size],
                centers=[pos],
                quaternions=[quat],
                colors=[color],
                fill_mode="solid",
            )
        else:
            continue  # planes and meshes are not drawn
        rec.log(path, arch, static=True)


def write_rrd(
    path: str | Path,
    runs: Mapping[str, tuple[LoadedLog, Mapping[str, np.ndarray]]],
    pose_rate: float = 2000.0,
    series_groups: Mapping[str, tuple[str, ...]] | None = None,
    spawn: bool = False,
) -> Path:
    """Write runs to ``path`` (and, with ``spawn``, stream them live to a rerun viewer).

    Args:
        runs: run name -> (log, signals), signals being name -> array aligned with the log
            samples (SI units; the name says what it is, e.g. ``pressure_a``).
        pose_rate: body poses are sent at most at this rate of simulated time [Hz].
        series_groups: title -> signal names plotted together in the blueprint.
        spawn: also start a rerun viewer (``VIEWER_PORT``; its console in
            ``rerun_viewer.log`` beside the file) and stream to it, blueprint and all.

    Raises:
        ViewerError: ``spawn`` and the viewer did not connect (no display, say); the file is
            complete.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("ffstwin")
    names = list(runs)
    groups = dict(series_groups or {})
    tabs = []
    for run in names:
        signals = runs[run][1]
        used = groups or {k: (k,) for k in signals}
        views = [rrb.Spatial3DView(origin=f"/{run}/world", name=f"{run}: rig")]
        views += [
            rrb.TimeSeriesView(
                origin=f"/{run}/signals",
                name=title,
                contents=[f"/{run}/signals/{s}" for s in sig if s in signals],
            )
            for title, sig in used.items()
        ]
        tabs.append(rrb.Grid(*views, name=run))
    blueprint = rrb.Blueprint(rrb.Tabs(*tabs), collapse_panels=True)
    viewer_failed = None
    if spawn:
        try:
            spawn_viewer(VIEWER_PORT, rec, path.parent / "rerun_viewer.log")
        except RuntimeError as exc:  # no viewer executable
            viewer_failed = str(exc).strip().splitlines()[0]
    if spawn and viewer_failed is None:
        url = f"rerun+http://127.0.0.1:{VIEWER_PORT}/proxy"
        rec.set_sinks(rr.GrpcSink(url), rr.FileSink(str(path)), default_blueprint=blueprint)
    else:
        rec.save(str(path), default_blueprint=blueprint)
    for run in names:
        log, signals = runs[run]
        m = log.model
        t = log.time
        _log_geoms(rec, f"/{run}", m)
        dt = float(np.median(np.diff(t))) if len(t) > 1 else 1.0
        step = max(1, int(round(1.0 / (pose_rate * dt))))
        idx = np.arange(0, len(t), step)
        xpos, xquat = body_poses(log, idx)
        times = rr.TimeColumn(_TIMELINE, duration=t[idx])
        for b in range(1, m.nbody):
            rr.send_columns(
                f"/{run}/world/{_body_name(m, b)}",
                indexes=[times],
                columns=rr.Transform3D.columns(
                    translation=xpos[:, b], quaternion=_xyzw(xquat[:, b])
                ),
                recording=rec,
            )
        all_times = rr.TimeColumn(_TIMELINE, duration=t)
        for name, values in signals.items():
            if name == "t":
                continue
            rr.send_columns(
                f"/{run}/signals/{name}",
                indexes=[all_times],
                columns=rr.Scalars.columns(scalars=np.asarray(values, float)),
                recording=rec,
            )
    try:
        rec.flush(timeout_sec=60.0)
    except RuntimeError as exc:  # the live sink; the file sink has been written
        viewer_failed = str(exc).strip().splitlines()[0]
    rec.disconnect()
    if viewer_failed is not None:
        raise ViewerError(
            f"--spawn: no live rerun viewer ({viewer_failed}); the recording is complete in "
            f"{path} (open it with: rerun {path})"
        )
    return path


def spawn_viewer(port: int, recording: rr.RecordingStream, log_path: Path) -> None:
    """Start a rerun viewer listening on ``port`` (the venv's own ``rerun`` first, then PATH)
    and wait until it listens; its console output goes to ``log_path``.

    Raises:
        RuntimeError: no viewer executable, or it did not listen (its last words, e.g. no
            display).
    """
    fd = os.open(log_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
    saved = os.dup(2)
    os.dup2(fd, 2)  # the viewer inherits it: its console stays out of ours
    try:
        _start_viewer(port, recording)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(fd)
    deadline = time.monotonic() + 3.0  # (rr.spawn has waited for the port already)
    while time.monotonic() < deadline:
        try:
            socket.create_connection(("127.0.0.1", port), timeout=0.5).close()
            return
        except OSError:
            time.sleep(0.2)
    said = [line for line in Path(log_path).read_text(errors="replace").splitlines() if line]
    errors = [line for line in said if "error" in line.lower()]
    raise RuntimeError((errors or said or [f"the viewer did not listen on port {port}"])[-1][-200:])


def _start_viewer(port: int, recording: rr.RecordingStream) -> None:
    own = Path(sys.executable).parent / "rerun"
    rr.spawn(port=port, connect=False, executable_path=str(own) if own.exists() else None,
             recording=recording)  # fmt: skip
