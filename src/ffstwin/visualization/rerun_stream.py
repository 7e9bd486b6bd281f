"""Write recorded runs to a rerun ``.rrd`` file with a default blueprint, column by column.

Each run goes under its own entity root ``/<run>``: the model's visual geoms as 3D shapes
under ``/<run>/world/<body>/<geom>`` (static, in body frames), every moving body's world pose
(``Transform3D`` columns) and the run's scalar signals under ``/<run>/signals/<plot>``, all sent
with rerun's columnar ``send_columns`` on the ``sim_time`` timeline (a duration, exact to the
nanosecond). A plot of the blueprint is one entity: its signals are the instances of one
``Scalars`` column (named by a static ``SeriesLines``), so they share a row's id and time.

Two rates keep the file small: the poses and the signals a viewer only watches go at the
viewing rate ``VIEW_RATE_HZ`` (25 Hz: every 20th tick of the 500 Hz motion rate, plain
subsampling at the log's own timestamps); the plots holding a signal a caller names in
``full_rate`` keep every logged sample (a 25 Hz chatter or a 12 Hz ring survives only there:
the viewing rate's Nyquist frequency is 12.5 Hz).
"""

from __future__ import annotations

import os
import re
import socket
import sys
import time
from collections.abc import Collection, Mapping
from pathlib import Path

import mujoco
import numpy as np
import rerun as rr
import rerun.blueprint as rrb

from ffstwin.errors import FfstwinError
from ffstwin.sim.recording import LoadedLog
from ffstwin.visualization.kinematics_replay import body_poses

__all__ = [
    "write_rrd",
    "entity_name",
    "decimation_step",
    "spawn_viewer",
    "ViewerError",
    "VIEWER_PORT",
    "VIEW_RATE_HZ",
]

_TIMELINE = "sim_time"
VIEWER_PORT = 9876  # the spawned viewer's gRPC port (rerun's default)
VIEW_RATE_HZ = 25.0  # poses and watched signals: every 20th tick of the 500 Hz motion rate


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


def entity_name(title: str) -> str:
    """The entity path part of a plot titled ``title``: its unit (``[...]``) dropped, lower case,
    every run of other characters than letters and digits one ``_``
    (``"pressures A [Pa]"`` -> ``pressures_a``)."""
    words = re.sub(r"\[[^\]]*\]", " ", title).lower()
    return re.sub(r"[^a-z0-9]+", "_", words).strip("_") or "signal"


def _plots(
    signals: Mapping[str, np.ndarray], series_groups: Mapping[str, tuple[str, ...]] | None
) -> tuple[list[tuple[str, str, tuple[str, ...]]], list[tuple[str, str, tuple[str, ...]]]]:
    """(the blueprint's plots, every plot sent): each (title, entity name, signal names). Without
    groups every signal is its own plot, named by it; with groups the signals in none are sent
    one per entity (named by the signal) but not drawn."""
    names = [k for k in signals if k != "t"]
    if series_groups is None:
        shown = [(n, n, (n,)) for n in names]
        return shown, shown
    shown = []
    for title, members in series_groups.items():
        present = tuple(s for s in members if s in signals)
        if present:
            shown.append((title, entity_name(title), present))
    grouped = {s for _, _, members in shown for s in members}
    sent = shown + [(n, n, (n,)) for n in names if n not in grouped]
    entities = [e for _, e, _ in sent]
    clash = sorted({e for e in entities if entities.count(e) > 1})
    if clash:
        raise ValueError(f"rerun plots share the entity name(s) {', '.join(clash)}")
    return shown, sent


def _durations(t: np.ndarray) -> rr.TimeColumn:
    """``t`` [s] as a ``sim_time`` duration column, each sample at its nearest nanosecond (rerun
    truncates float seconds: a clock a hair below k * dt, as MuJoCo's accumulated one often is,
    would land 1 ns early)."""
    ns = np.round(np.asarray(t, float) * 1e9).astype(np.int64)
    return rr.TimeColumn(_TIMELINE, duration=ns.astype("timedelta64[ns]"))


def decimation_step(t: np.ndarray, rate: float) -> int:
    """Every how many samples of the log's times ``t`` [s] a series at ``rate`` [Hz] takes one:
    the nearest integer to the log's median sample rate / ``rate``, at least 1."""
    if len(t) < 2:
        return 1
    dt = float(np.median(np.diff(t)))
    return max(1, int(round(1.0 / (rate * dt)))) if dt > 0 else 1


def write_rrd(
    path: str | Path,
    runs: Mapping[str, tuple[LoadedLog, Mapping[str, np.ndarray]]],
    series_groups: Mapping[str, tuple[str, ...]] | None = None,
    full_rate: Collection[str] = (),
    view_rate: float = VIEW_RATE_HZ,
    spawn: bool = False,
) -> Path:
    """Write runs to ``path`` (and, with ``spawn``, stream them live to a rerun viewer).

    Args:
        runs: run name -> (log, signals), signals being name -> array at the times
            ``signals["t"]`` (without it: at the log's samples; SI units, the name says what it
            is, e.g. ``pressure_a``).
        series_groups: plot title -> signal names plotted together in the blueprint (each plot
            one entity ``signals/<entity_name(title)>``); None: one plot per signal.
        full_rate: signal names kept at every logged sample; a plot holding one of them is
            sent whole at that rate. Everything else, the body poses included, at ``view_rate``.
        view_rate: the viewing rate [Hz] (``decimation_step`` of the log's sample rate).
        spawn: also start a rerun viewer (``VIEWER_PORT``; its console in
            ``rerun_viewer.log`` beside the file) and stream to it, blueprint and all.

    Raises:
        ViewerError: ``spawn`` and the viewer did not connect (no display, say); the file is
            complete.
    """
    if not (np.isfinite(view_rate) and view_rate > 0):
        raise ValueError(f"view_rate must be > 0 Hz, got {view_rate!r}")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    rec = rr.RecordingStream("ffstwin")
    names = list(runs)
    plots = {run: _plots(runs[run][1], series_groups) for run in names}
    tabs = []
    for run in names:
        views = [rrb.Spatial3DView(origin=f"/{run}/world", name=f"{run}: rig")]
        views += [
            rrb.TimeSeriesView(
                origin=f"/{run}/signals", name=title, contents=[f"/{run}/signals/{entity}"]
            )
            for title, entity, _ in plots[run][0]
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
    keep = set(full_rate)
    for run in names:
        log, signals = runs[run]
        t = np.asarray(log.time, float)
        _log_geoms(rec, f"/{run}", log.model)
        _send_poses(rec, f"/{run}/world", log, np.arange(0, len(t), decimation_step(t, view_rate)))
        # the signals at their own samples (a long run's log keeps fewer states than ticks)
        ts = np.asarray(signals["t"], float) if "t" in signals else t
        step = decimation_step(ts, view_rate)
        for _, entity, members in plots[run][1]:
            rows = slice(None) if keep.intersection(members) else slice(None, None, step)
            values = np.column_stack([np.asarray(signals[s], float)[rows] for s in members])
            where = f"/{run}/signals/{entity}"
            rec.log(where, rr.SeriesLines(names=list(members)), static=True)
            rr.send_columns(where, indexes=[_durations(ts[rows])],
                            columns=rr.Scalars.columns(scalars=values), recording=rec)  # fmt: skip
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


def _send_poses(rec: rr.RecordingStream, root: str, log: LoadedLog, idx: np.ndarray) -> None:
    """Every body's world pose at the samples ``idx``; a body that never moves, once, static."""
    m = log.model
    xpos, xquat = body_poses(log, idx)
    times = _durations(np.asarray(log.time, float)[idx])
    for b in range(1, m.nbody):
        where = f"{root}/{_body_name(m, b)}"
        pos, quat = xpos[:, b], _xyzw(xquat[:, b])
        if (pos == pos[0]).all() and (quat == quat[0]).all():
            rec.log(where, rr.Transform3D(translation=pos[0], quaternion=quat[0]), static=True)
            continue
        rr.send_columns(where, indexes=[times],
                        columns=rr.Transform3D.columns(translation=pos, quaternion=quat),
                        recording=rec)  # fmt: skip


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
