"""``ffstwin motion``: run a profile, write CSV, metrics.json, plots, log, .rrd and .mp4."""

from __future__ import annotations

import contextlib
import json
from pathlib import Path

import numpy as np

from ffstwin.errors import SimulationError
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.qtg.motion_metrics import (
    electric_bus_metrics,
    electric_energy_metrics,
    energy_metrics,
    profile_metrics,
)
from ffstwin.sim import interrupt
from ffstwin.sim.motion.run import (
    MotionBaseConfig,
    MotionBaseSimulation,
    MotionRecord,
    StoredMotionRecord,
    record_table,
)
from ffstwin.sim.recording import LogStream, StateLog, load_log, replay_samples
from ffstwin.sim.scenarios.motion_profiles import make_profile
from ffstwin.sim.tables import CsvStream
from ffstwin.visualization.plot_worker import PlotWorker

__all__ = ["run_motion", "MOTION_SERIES", "MOTION_FULL_RATE"]

# the samples the state log keeps: the first at or after each frame of a real-time video
REPLAY_RATE = 30.0  # frames per simulated second
PLOT_POINTS = 100_000  # samples per curve of the run's plot at most (a long run is decimated)
MOTION_SERIES = {
    "pose command [m, rad]": tuple(f"{d}_cmd" for d in DOF_NAMES),
    "pose [m, rad]": DOF_NAMES,
    "pose error [m, rad]": tuple(f"{d}_error" for d in DOF_NAMES),
    "leg length commands [m]": tuple(f"leg_length_cmd_{k}" for k in range(6)),
    "leg lengths [m]": tuple(f"leg_length_{k}" for k in range(6)),
    "pressures A [Pa]": tuple(f"pressure_a_{k}" for k in range(6)),
    "pressures B [Pa]": tuple(f"pressure_b_{k}" for k in range(6)),
    "valve currents [A]": tuple(f"current_{k}" for k in range(6)),
}

# the rerun signals kept at the 500 Hz motion rate: what a servo engineer zooms into (a jack's
# pressure ripple or current chatter at 10-40 Hz aliases at the 25 Hz viewing rate)
MOTION_FULL_RATE = (
    *(f"pressure_{c}_{k}" for c in "ab" for k in range(6)),
    *(f"current_{k}" for k in range(6)),
)

# a flight profile's rerun series: the aircraft beside the cab, the washout's tilt
CUEING_SERIES = {
    **{f"specific force {a} [m/s^2]": (f"f_{a}", f"f_sim_{a}") for a in "xyz"},
    **{f"rate {a} [rad/s]": (f"omega_{a}", f"omega_sim_{a}") for a in "xyz"},
    "washout tilt [rad]": ("tilt_roll", "tilt_pitch"),
    "legs' use of the usable stroke [-]": ("leg_use",),
}


def _signals(rec: MotionRecord, profile=None) -> dict[str, np.ndarray]:
    cols = rec.columns() if profile is None else _csv_columns(profile, rec)
    for k, d in enumerate(DOF_NAMES):
        cols[f"{d}_error"] = rec.pose[:, k] - rec.pose_cmd[:, k]
    cols["loop_gap"] = rec.loop_gap
    wo = None if profile is None else profile.meta.get("washout_output")
    if wo is not None:
        n = min(len(rec.t), wo.pose.shape[0])
        for k, name in enumerate(("tilt_roll", "tilt_pitch")):
            cols[name] = np.pad(wo.tilt[:n, k], (0, len(rec.t) - n), mode="edge")
        cols["leg_use"] = np.pad(wo.leg_use[:n], (0, len(rec.t) - n), mode="edge")
    return cols


def _csv_columns(profile, rec: MotionRecord) -> dict[str, np.ndarray]:
    """The record's columns; for a flight profile also the aircraft's inputs at each tick and
    the cab's PRP accelerometer and gyro (cab axes)."""
    cols = rec.columns()
    flight = profile.meta.get("flight")
    if flight is None:
        return cols
    f, w = flight.sample(rec.t)
    sensed = {"f_sim": rec.cab_specific_force(), "omega_sim": rec.cab_angular_velocity()}
    for prefix, values in (("f", f), ("omega", w), *sensed.items()):
        if values is not None:
            for k, axis in enumerate("xyz"):
                cols[f"{prefix}_{axis}"] = values[:, k]
    return cols


def run_motion(
    profile_name: str,
    out: str | Path,
    amplitude: float | None = None,
    frequency: float | None = None,
    duration: float | None = None,
    rerun_path: str | Path | None = None,
    video_path: str | Path | None = None,
    config: MotionBaseConfig | None = None,
    plots: bool = True,
    washout: str | None = None,
    preset: str | None = None,
    effects: tuple[str, ...] | None = None,
) -> dict:
    """Run one profile and write its outputs into ``out``; returns {"metrics", "files"}.

    Args:
        profile_name, amplitude, frequency, duration: the profile (:func:`make_profile`);
            washout, preset, effects: a flight-profile CSV's cueing and special effects.
        out: output directory (created).
        rerun_path, video_path: also write a rerun recording / an MP4 replay there.
        config: the motion base (default ``MotionBaseConfig()``).
        plots: write the PNG plot (False for sweeps); it is drawn by a :class:`PlotWorker`
            started now, which loads matplotlib on another core while the base runs.

    On a failure the CSV, log and plot up to the failure and metrics.json with the failure are
    still written, and the :class:`SimulationError` is re-raised with ``recording`` set.
    """
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    profile = make_profile(
        profile_name,
        amplitude,
        frequency,
        duration=duration,
        washout=washout,
        preset=preset,
        effects=effects,
    )
    files = {}
    with (
        PlotWorker() if plots else contextlib.nullcontext() as worker,
        MotionBaseSimulation(config) as mb,
    ):
        meta = {"profile": profile.name, "ehv_actuators": list(mb.sim.coupling.names)}
        xml = mb.spec.to_xml()
        # the states a replay shows stream to the file as the run goes
        keep = replay_samples(mb.log_times(profile.duration), REPLAY_RATE)
        tables: list[CsvStream] = []

        def observe(rows, part):  # each chunk's table rows to the log and the CSV, as they come
            stream.add_record(record_table(part))
            columns = _csv_columns(profile, part)
            if not tables:
                tables.append(CsvStream(out / f"{profile.name}.csv", list(columns)))
            tables[0].add(columns)

        failure = None
        try:
            with interrupt.guard():  # from the log's first byte, a Ctrl-C keeps the log
                stream = LogStream(out / f"{profile.name}.h5", mb.model, xml, meta, keep=keep)
                log = StateLog(mb.model, xml, meta, stream=stream)
                stub = mb.run(profile, log=log, observe=observe, keep_record=False)
        except SimulationError as err:  # (a Ctrl-C while sampling the cues: no record yet)
            failure, stub = err, getattr(err, "partial", None)
        for table in tables:
            files["csv"] = str(table.close())
        files["log"] = str(log.save(stopped=None if failure is None else failure.as_summary()))
        # the signals are read from the log as they are used
        rec = None if stub is None else StoredMotionRecord(files["log"], stub)
        # where the base parks: on the end stops (hydraulic), above its cushions (electric)
        bottom = -mb.config.geometry.jack_stroke / 2 + mb.control.park_margin
        # a record cut short by a failure may lack what the profile's figures need (a sine fit
        # needs whole periods after the fade): then the metrics are the failure, as for the column
        metrics = (
            profile_metrics(profile, rec, mb.config.geometry, bottom)
            if failure is None
            else failure.as_summary()
        )
        if failure is None and mb.config.electric:  # what the drives took from the mains
            metrics.pop("supply_pressure_min_pa", None)  # (the bus voltage: below)
            metrics.update(electric_energy_metrics(rec, mb.config.electric_jack))
            metrics.update(electric_bus_metrics(rec, mb.config.electric_jack,
                                                mb.config.geometry.neutral_leg_length))  # fmt: skip
        elif failure is None:  # what the supply took from the mains
            supply = mb.config.jack_params.supply.supply_pressure
            metrics.update(energy_metrics(rec, mb.config.power_unit, supply))
        if worker is not None and rec is not None:  # drawn while the metrics are written
            every = max(1, len(rec.t) // PLOT_POINTS)  # (an hour's run: every 18th tick)
            worker.submit(
                "ffstwin.visualization.motion_plots:plot_motion",
                profile.name,
                DOF_NAMES,
                rec.t[::every],
                rec.pose[::every],
                rec.pose_cmd[::every],
                rec.leg_length[::every],
                (rec.jack_force if mb.config.electric
                 else rec.pressure_a - rec.pressure_b)[::every],
                out / f"{profile.name}.png",
                ("jack force [kN]", 1e-3) if mb.config.electric else ("p_A - p_B [MPa]", 1e-6),
            )  # fmt: skip
        (out / "metrics.json").write_text(json.dumps(metrics, indent=2, default=float))
        files["metrics"] = str(out / "metrics.json")
        if worker is not None and rec is not None:
            files["plot"] = str(worker.wait()[0])
    if failure is not None:
        failure.recording = files["log"]
        raise failure
    if rerun_path is not None or video_path is not None:
        loaded = load_log(files["log"])  # the states a replay shows
    if rerun_path is not None:
        from ffstwin.visualization.rerun_stream import write_rrd

        files["rrd"] = str(
            write_rrd(
                rerun_path,
                {profile.name: (loaded, _signals(rec, profile))},
                series_groups={**MOTION_SERIES, **CUEING_SERIES}
                if "flight" in profile.meta
                else MOTION_SERIES,
                full_rate=MOTION_FULL_RATE,
            )
        )
    if video_path is not None:
        from ffstwin.visualization.video import render_mp4

        files["mp4"] = str(render_mp4(files["log"], video_path, "replay", slowdown=1.0, log=loaded))
    return {"metrics": metrics, "files": files}
