"""``ffstwin run [SCENARIO.toml] --out DIR``: the composed twin on a scenario
(:mod:`ffstwin.sim.scenarios.twin`) - ``twin.h5`` (the state log), ``summary.json``,
``twin.mp4`` and ``twin.rrd`` - with a progress display and a summary table."""

from __future__ import annotations

import contextlib
import dataclasses
import json
import time
from dataclasses import dataclass
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ffstwin.errors import RunInterrupted, SimulationError
from ffstwin.sim.faults import interlock_response
from ffstwin.sim.scenarios.twin import Scenario, pilot_functions

__all__ = [
    "run_scenario",
    "summary_rows",
    "fly_logged",
    "Flew",
    "flown_summary",
    "write_rerun",
    "log_meta",
]


def _flight(scenario: Scenario):
    from ffstwin.sim.scenarios.motion_profiles import load_flight

    return load_flight(scenario.profile)


def _host(scenario: Scenario, flight, cfg, rate: float, frames: int):
    """The run's host and what the summary says of it: JSBSim in closed loop on an aircraft,
    else the recorded flight (with the scenario's pilot force and trim, effects and freeze)."""
    from ffstwin.host.recorded import RecordedHost
    from ffstwin.sim.scenarios.twin import ELEVATOR_PER_COLUMN
    from ffstwin.washout.effects import effect_poses

    g = cfg.column.geometry
    if scenario.aircraft:
        from ffstwin.host.feel_schedule import HingeMomentFeel
        from ffstwin.host.jsbsim_host import TRANSPORT_PILOT, JsbsimHost

        name = scenario.aircraft.removeprefix("jsbsim:")
        host = JsbsimHost(name, scenario.altitude, scenario.speed, rate, column=g,
                          feel=HingeMomentFeel(), force=scenario.force,
                          pilot=TRANSPORT_PILOT if scenario.fly_column else None,
                          pitch_targets=scenario.pitch)  # fmt: skip
        return host, {"kind": "jsbsim", "aircraft": name, "flight": name}
    force, trim = pilot_functions(scenario, flight, cfg.column.feel.spring_rate, g.pilot_lever)
    effects = effect_poses(scenario.effects, frames, 1.0 / rate) if scenario.effects else None
    freeze = min((f.time for f in scenario.faults if f.kind == "host-freeze"), default=None)
    host = RecordedHost(flight, rate, force, trim, effects, freeze,
                        column_gearing=ELEVATOR_PER_COLUMN)  # fmt: skip
    return host, {"kind": "recorded", "flight": flight.name}


def _aircraft_summary(host, flight) -> dict:
    """The closed-loop aircraft's start and how it flew (the flight as flown)."""
    s = host.start
    theta = flight.euler[:, 1]
    return {
        "altitude_m": float(s.altitude),
        "calibrated_airspeed_m_s": float(s.calibrated_airspeed),
        "dynamic_pressure_pa": float(s.dynamic_pressure),
        "trim_elevator_norm": float(host.trim_norm),
        "trim_column_angle_rad": float(host.trim_angle),
        "pitch_attitude_range_rad": [float(theta.min()), float(theta.max())],
        "model_pilot": host.model is not None,
    }


def _summary(scenario, rec, flight, profile, wall: float, geometry) -> dict:
    from ffstwin.qtg.motion_metrics import cueing_metrics

    m, c = rec.motion, rec.column
    cue = cueing_metrics(flight, m, geometry)
    track = np.abs(m.pose - m.pose_cmd)
    return {
        "scenario": {k: v for k, v in dataclasses.asdict(scenario).items() if k != "faults"},
        "duration_s": float(m.t[-1]),
        "wall_s": wall,
        "real_time_factor": float(m.t[-1]) / wall if wall > 0 else None,
        "motion": {
            "tracking_error_max": {
                "translation_m": float(track[:, :3].max()),
                "rotation_rad": float(track[:, 3:].max()),
            },
            **_jack_load(m),
            "leg_use_of_usable_max": cue["leg_use_of_usable_max"],
            "loop_gap_max_m": float(m.loop_gap.max()),
            "leg_tracking_error_max_m": float(np.abs(m.leg_error).max()),
            "tracking_trip_s": m.trip_time,
        },
        "column": {
            "loadcell_peak_n": float(np.abs(c.loadcell_force).max()),
            "column_angle_range_rad": [
                float(c.column_position.min()),
                float(c.column_position.max()),
            ],  # fmt: skip
            "pilot_force_peak_n": float(np.abs(c.pilot_force).max()),
            "model_following_error_max_rad": float(np.abs(c.column_position - c.model_angle).max()),
            "tripped": bool(c.tripped.any()),
            "trip_cause": c.trip_cause_name or "none",
        },
        "perception": cue.get("perception", {}),
        "washout": profile.meta.get("washout"),
    }


def _jack_load(m) -> dict:
    """The jacks' chamber pressure range [Pa], or on electric jacks (no chambers) their largest
    force [N] and the DC bus's range [V]."""
    if np.all(np.isnan(m.pressure_a)):
        return {"jack_force_max_n": float(np.abs(m.jack_force).max()),
                "bus_voltage_range_v": [float(m.supply_pressure.min()),
                                        float(m.supply_pressure.max())]}  # fmt: skip
    return {"pressure_min_pa": float(min(m.pressure_a.min(), m.pressure_b.min())),
            "pressure_max_pa": float(max(m.pressure_a.max(), m.pressure_b.max()))}  # fmt: skip


def summary_rows(summary: dict) -> list[tuple[str, str]]:
    """The summary table's (quantity, value) rows."""
    m, c = summary["motion"], summary["column"]
    p = summary.get("perception", {})
    rows = [
        (
            "simulated / wall",
            f"{summary['duration_s']:.1f} s / {summary['wall_s']:.1f} s "
            f"({summary['real_time_factor']:.1f}x real time)",
        ),  # fmt: skip
        (
            "pose tracking error max",
            f"{m['tracking_error_max']['translation_m'] * 1e3:.2f} mm, "
            f"{np.degrees(m['tracking_error_max']['rotation_rad']):.3f} deg",
        ),  # fmt: skip
        (
            (
                "chamber pressures",
                f"{m['pressure_min_pa'] / 1e6:.2f} .. {m['pressure_max_pa'] / 1e6:.2f} MPa",
            )
            if "pressure_min_pa" in m
            else (
                "electric jacks",
                f"force max {m['jack_force_max_n'] / 1e3:.1f} kN, DC bus "
                f"{m['bus_voltage_range_v'][0]:.0f}-{m['bus_voltage_range_v'][1]:.0f} V",
            )
        ),  # fmt: skip
        ("legs' use of usable stroke", f"{m['leg_use_of_usable_max']:.2f} (1 = cushion)"),
        (
            "leg tracking error max",
            f"{m['leg_tracking_error_max_m'] * 1e3:.2f} mm"
            + (
                ""
                if m["tracking_trip_s"] is None
                else f" (tripped at {m['tracking_trip_s']:.3f} s)"
            ),
        ),
        ("load cell peak", f"{c['loadcell_peak_n']:.0f} N"),
        (
            "column travel",
            f"{np.degrees(c['column_angle_range_rad'][0]):+.1f} .. "
            f"{np.degrees(c['column_angle_range_rad'][1]):+.1f} deg",
        ),  # fmt: skip
        ("model following error max", f"{np.degrees(c['model_following_error_max_rad']):.3f} deg"),
        ("control loading tripped", f"yes ({c['trip_cause']})" if c["tripped"] else "no"),
    ]
    for f in summary.get("faults", []):
        acted = {k: f[k] for k in ("tripped_after_s", "parked_after_s", "faded_out_after_s")
                 if k in f}  # fmt: skip
        when = ", ".join(
            f"{k.removesuffix('_after_s').replace('_', ' ')} "
            + ("never" if v is None else f"{v:.3f} s after")
            for k, v in acted.items()
        )
        rows.append((f"fault {f['fault']} at {f['time_s']:g} s",
                     f"{f['interlock']}: {when}; final mode {f['final_mode']}"))  # fmt: skip
    timing = summary.get("timing_s", {})
    for part, seconds in timing.items():
        if part != "total":
            rows.append((f"wall time: {part.replace('_', ' ')}", f"{seconds:.1f} s"))
    if "total" in timing:
        rows.append(("wall time: end to end", f"{timing['total']:.1f} s "
                     f"({summary['duration_s'] / timing['total']:.2f}x real time)"))  # fmt: skip
    for axis, s in p.items():
        ratio = s["perceived_error_rms"] / s["threshold"]
        rows.append((f"perceived error {axis}",
                     f"{ratio:.2f} x threshold, false {s['false_cue_fraction']:.1%}"))  # fmt: skip
    return rows


def _signals(rec, profile) -> dict[str, np.ndarray]:
    from ffstwin.cli.motion import _signals as motion_signals

    out = motion_signals(rec.motion, profile)
    for name, values in rec.column.columns().items():
        if name != "t":
            out[f"column_{name}"] = values
    return out


HOST_RATE = 120.0  # Hz: the recorded host's frame rate (a full flight simulator's host rate)
# twin.mp4: the external view beside the cab's, real time; kept in the log for the replay
VIDEO = {"camera": ["replay", "cab"], "slowdown": 1.0, "width": 480, "height": 360,
         "layers": "twin"}  # fmt: skip
# the samples the state log keeps: the first at or after each frame of a real-time video
REPLAY_RATE = 30.0  # frames per simulated second
SERIES = {
    "column angle vs feel model [rad]": ("column_column_position", "column_model_angle"),
    "load cell [N]": ("column_loadcell_force", "column_pilot_force"),
    "column actuator p_A - p_B [Pa]": ("column_pressure_difference",),
    "column valve current [A]": ("column_valve_current",),
}
# the rerun signals kept at the 500 Hz motion rate (the rest at the 50 Hz viewing rate): the
# control-loading channel's, where a 25 Hz chatter or the compliant linkage's 12 Hz ring shows
FULL_RATE = tuple(s for group in SERIES.values() for s in group)


def log_meta(name: str, tw) -> dict:
    """The state log's description of a run of the twin ``tw`` named ``name``."""
    return {"scenario": name, "ehv_actuators": list(tw.sim.coupling.names), "video": VIDEO}


@dataclass
class Flew:
    """A host's flight on the twin, logged (:func:`fly_logged`): the twin's record (the part
    up to the stop of an interrupted run), its :class:`~ffstwin.sim.twin.host_loop.HostLoop`,
    the flight as flown (:class:`~ffstwin.sim.twin.fly.Flown`), the state log (not yet saved),
    the wall time of the flight [s] and the interrupt it ended on (None: it ran its frames)."""

    rec: object
    loop: object
    flown: object
    log: object
    wall: float
    stopped: SimulationError | None = None


def fly_logged(
    tw, washout, host_of, frames: int, out: Path, *, rate: float, meta: dict, keep, duration: float,
    name: str, events=((0.0, "fade_in"),), schedule=(), progress=None,
    interrupted_ok: bool = False, failure=None, frame_block: int | None = None,
    state_block: int | None = None, defer_chunks: bool = False,
) -> Flew:  # fmt: skip
    """Fly ``host_of(loop)`` (the host, handed the :class:`~ffstwin.sim.twin.host_loop.HostLoop`
    it flies) for ``frames`` frames on the entered twin ``tw`` with ``washout``: the state log
    streamed to ``out/twin.h5`` (the samples ``keep``, in blocks of ``state_block``), the
    frames to ``out/frames.h5`` and the flight as flown to ``out/flight.csv`` (in blocks of
    ``frame_block`` frames; None: the files' defaults). ``events``, ``schedule``,
    ``duration``, ``defer_chunks``: the loop's; ``progress(n)``:
    :func:`~ffstwin.sim.twin.fly.fly`'s.

    Raises:
        SimulationError: the twin's failure or the host's, or a Ctrl-C (unless
            ``interrupted_ok``: then the run up to it returns, ``stopped`` set); the log up to
            it is saved (``recording``) and ``out/summary.json`` says how it stopped (with
            ``failure()``'s entries, if given).
    """
    from ffstwin.host.frames import FrameLog
    from ffstwin.sim import interrupt
    from ffstwin.sim.recording import LogStream, StateLog
    from ffstwin.sim.twin.fly import Flown, fly
    from ffstwin.sim.twin.host_loop import HostLoop

    start = time.perf_counter()
    xml = tw.motion.spec.to_xml()
    try:
        with interrupt.guard():  # from the log's first byte, a Ctrl-C keeps the log
            stream = LogStream(out / "twin.h5", tw.model, xml, meta, keep=keep, block=state_block)
            log = StateLog(tw.model, xml, meta, stream=stream)
            frame_log = FrameLog(out / "frames.h5", {"frame_rate_hz": rate}, block=frame_block)
            flown = Flown(out / "flight.csv", name=name, block=frame_block)
            loop = HostLoop(tw, washout, frame_rate=rate, events=events, schedule=schedule,
                            log=log, frame_log=frame_log, duration=duration,
                            keep_washout=True, defer_chunks=defer_chunks)  # fmt: skip
            try:
                rec = fly(loop, host_of(loop), frames, flown, progress=progress)
            finally:
                frame_log.close()
    except SimulationError as err:
        if interrupted_ok and isinstance(err, RunInterrupted) and err.partial is not None:
            return Flew(err.partial, loop, flown, log, time.perf_counter() - start, err)
        err.recording = str(log.save(stopped=err.as_summary()))
        stopped = {**err.as_summary(), **(failure() if failure is not None else {})}
        (out / "summary.json").write_text(json.dumps(stopped, indent=2, default=float))
        raise
    return Flew(rec, loop, flown, log, time.perf_counter() - start)


def flown_summary(scenario: Scenario, flew: Flew, geometry, flight=None):
    """(summary, profile) of ``flew``: :func:`_summary` against the flight as flown (or
    ``flight``), and the profile namespace the rerun signals read."""
    flight = flew.flown.profile() if flight is None else flight
    meta = {"flight": flight, "washout": scenario.washout,
            "washout_output": flew.loop.washout_output()}  # fmt: skip
    profile = SimpleNamespace(meta=meta)
    return _summary(scenario, flew.rec, flight, profile, flew.wall, geometry), profile


def write_rerun(out: Path, name: str, loaded, rec, profile, spawn: bool = False) -> str | None:
    """``out/twin.rrd`` of the run ``name`` (its ``loaded`` log, its record and profile), with
    ``spawn`` streamed to a live viewer too; returns the warning of a viewer that did not
    connect (None: none asked for, or it did)."""
    from ffstwin.cli.motion import CUEING_SERIES, MOTION_SERIES
    from ffstwin.visualization.rerun_stream import ViewerError, write_rrd

    try:
        write_rrd(out / "twin.rrd", {name: (loaded, _signals(rec, profile))},
                  series_groups={**MOTION_SERIES, **CUEING_SERIES, **SERIES},
                  full_rate=FULL_RATE, spawn=spawn)  # fmt: skip
    except ViewerError as err:
        return str(err)
    return None


def run_scenario(scenario: Scenario, out, progress: bool = True, spawn: bool = False) -> dict:
    """Run ``scenario`` into ``out`` (created); returns {"summary", "files"} (and "warnings":
    a live viewer ``spawn`` asked for that did not connect).

    On a failure the log up to it and summary.json with the failure are written, and the
    :class:`SimulationError` is re-raised with ``recording`` set.
    """
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    from ffstwin.host.frames import RecordedFrames, ReplayHost
    from ffstwin.sim.column.run import ColumnConfig
    from ffstwin.sim.faults import schedule
    from ffstwin.sim.motion.cueing import TAIL, cueing_washout
    from ffstwin.sim.motion.run import MotionBaseConfig
    from ffstwin.sim.recording import load_log, replay_samples
    from ffstwin.sim.scenarios.twin import AIRCRAFT_DURATION
    from ffstwin.sim.twin.run import TwinConfig, TwinSimulation

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    files: dict[str, str] = {}
    warnings: list[str] = []
    columns = (TextColumn("{task.description:28s}"), BarColumn(), TimeElapsedColumn())
    bar = Progress(*columns, transient=False) if progress else contextlib.nullcontext()
    timing: dict[str, float] = {}  # wall time of each part [s]
    mark = [time.perf_counter()]

    def lap() -> float:
        now = time.perf_counter()
        mark[0], elapsed = now, now - mark[0]
        return elapsed

    phase, written = ["the flight profile and washout"], {}
    try:
        with bar as prog:

            def task(text: str, total: float | None = None):
                return prog.add_task(text, total=total) if progress else None

            def done(t):
                if progress:
                    prog.update(
                        t, completed=prog.tasks[t].total or 1, total=prog.tasks[t].total or 1
                    )

            t = task("flight profile and washout")
            flight = None if scenario.aircraft or scenario.frames else _flight(scenario)
            replay = ReplayHost(RecordedFrames(scenario.frames)) if scenario.frames else None
            if scenario.duration > 0:
                duration = scenario.duration
            elif replay is not None:
                duration = len(replay) / replay.rate
            else:
                duration = AIRCRAFT_DURATION if flight is None else flight.duration + TAIL
            done(t)
            timing["flight_and_washout"] = lap()
            column = ColumnConfig(scheme=scenario.scheme, linkage=scenario.linkage,
                                  motion_compensation=scenario.motion_compensation)  # fmt: skip
            cfg = TwinConfig(column=column,
                             motion=MotionBaseConfig(actuators=scenario.actuators))  # fmt: skip
            t = task(f"twin: {duration:.0f} s simulated")
            phase[0] = "the twin's set-up"
            with TwinSimulation(cfg) as tw:
                rate = HOST_RATE if replay is None else replay.rate
                frames = max(1, int(round(duration * rate)))  # (a run flies a frame at least)
                if replay is not None:
                    frames = min(frames, len(replay))
                    host, about = (
                        replay,
                        {"kind": "replay", "flight": Path(scenario.frames).parent.name},
                    )
                else:
                    host, about = _host(scenario, flight, cfg, rate, frames)
                events = [(0.0, "fade_in")] + [(f.time, "power_loss") for f in scenario.faults
                                               if f.kind == "supply-loss"]  # fmt: skip
                changes = schedule(tuple(scenario.faults), tw, duration)
                meta = log_meta(scenario.name, tw)
                # the states a replay shows stream to the file as the run goes
                keep = replay_samples(tw.motion.log_times(duration), REPLAY_RATE)
                washout = cueing_washout(scenario.washout, scenario.preset,
                                         cfg.motion.motion_rate, cfg.motion.geometry)  # fmt: skip
                timing["twin_setup"] = lap()
                phase[0] = "the run"

                def moved(n: int) -> None:
                    if progress:
                        prog.update(t, completed=n, total=frames)

                flew = fly_logged(tw, washout, lambda loop: host, frames, out, rate=rate,
                                  meta=meta, keep=keep, duration=duration, name=about["flight"],
                                  events=events, schedule=changes, progress=moved)  # fmt: skip
                rec, loop = flew.rec, flew.loop
                done(t)
                timing["physics"] = lap()
                phase[0] = "the summary"
                files["flight"] = str(out / "flight.csv")
                files["frames"] = str(out / "frames.h5")
                summary, profile = flown_summary(scenario, flew, cfg.motion.geometry)
                flight = profile.meta["flight"]
                summary["host"] = {**about, "frame_rate_hz": rate, "frames": frames,
                                   "missing_frames": loop.missing, "hold": loop.hold}  # fmt: skip
                if scenario.aircraft:
                    summary["host"].update(_aircraft_summary(host, flight))
                summary["faults"] = [interlock_response(f, rec) for f in scenario.faults]
                timing["summary"] = lap()
                files["log"] = str(flew.log.save())
                (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
                files["summary"] = str(out / "summary.json")
                written.update(summary)  # the run's, complete: what a later Ctrl-C keeps
                loaded = load_log(files["log"])  # the states a replay shows
                timing["log"] = lap()
                del flew
            if scenario.rerun:
                t = task("rerun recording" + (" (live)" if spawn else ""))
                phase[0] = "the rerun recording"
                warning = write_rerun(out, scenario.name, loaded, rec, profile, spawn)
                warnings += [warning] if warning else []
                files["rrd"] = str(out / "twin.rrd")
                done(t)
                timing["rrd"] = lap()
            # the video reads the log: the run's record, profile and flight are let go (the
            # render workers hold their own, and the run's ~200 MB would sit beside them)
            del rec, profile, flight, tw
            if scenario.video:
                from ffstwin.visualization.video import render_mp4

                t = task("video", total=None)
                phase[0] = "the video"

                def frames_done(count: int, total: int) -> None:
                    if progress:
                        prog.update(t, completed=count, total=total,
                                    description=f"video: {count}/{total} frames")  # fmt: skip

                files["mp4"] = str(render_mp4(files["log"], out / "twin.mp4", VIDEO["camera"],
                                              slowdown=VIDEO["slowdown"], width=VIDEO["width"],
                                              height=VIDEO["height"], layers=VIDEO["layers"],
                                              progress=frames_done, log=loaded))  # fmt: skip
                done(t)
                timing["video"] = lap()
    except KeyboardInterrupt:  # outside the run (which stops as RunInterrupted): say where
        stopped = {**written, "interrupted": True, "interrupted_in": phase[0]}
        (out / "summary.json").write_text(json.dumps(stopped, indent=2, default=float))
        raise

    timing["total"] = sum(timing.values())
    summary["timing_s"] = timing
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=float))
    return {"summary": summary, "files": files, "warnings": warnings}
