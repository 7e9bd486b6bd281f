"""The ``ffstwin`` command.

Exit status: 0 the command ran (and its test passed); 1 it ran and its test failed
(``qtg control-dynamics``; ``qtg motion``: repeatability or the frequency-response targets;
``qtg report``: any section);
2 it could not run: a bad argument, an unreadable input, an unwritable output or a run that
left the model's domain, told in one ``ffstwin: error: ...`` line; 130 interrupted (Ctrl-C).

Every argument is checked (:mod:`ffstwin.cli.args`) before anything simulates, and the
output places are created and probed for writing first.

The commands' jobs live beside this module, one each (``part_a``, ``motion``, ``column``,
``feel_study``, ``qtg_motion``, ``analyze_column``): each runs a scenario (``ffstwin.sim``),
judges it (``ffstwin.qtg``) and hands the results to ``ffstwin.visualization`` to draw and
write; no simulation runs from ``visualization``.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError, only_with
from ffstwin.errors import FfstwinError, RunInterrupted, ScenarioError

__all__ = ["main", "build_parser"]

VIDEO = (".mp4",)
DEFAULT_VIDEO_SLOWDOWN = 10.0  # video seconds per simulated second
MAX_VIDEO_LENGTH = 1800.0  # s of video (30 min at 30 frames/s: 54 000 rendered frames)
MAX_QTG_FREQUENCIES = 40  # each frequency is a steady-state sine run per DOF and amplitude


def _video_slowdown(slowdown: float | None, span: float, what: str) -> float:
    """``--video-slowdown`` (default 10), checked against the length of video it makes of
    ``span`` [s]."""
    if slowdown is None:
        slowdown = DEFAULT_VIDEO_SLOWDOWN
    s = check.number(
        "--video-slowdown",
        slowdown,
        "",
        0.0,
        None,
        low_open=True,
        why="video seconds per simulated second",
    )
    if s * span > MAX_VIDEO_LENGTH * (1 + 1e-9):  # (the tolerance: a span of summed time steps)
        raise ArgumentError(
            f"--video-slowdown {s:g} makes {s * span / 60:.4g} min of video "
            f"of the {span:g} s {what}; "
            f"at most {MAX_VIDEO_LENGTH / 60:g} min, so at most {MAX_VIDEO_LENGTH / span:.6g}"
        )
    return s


def _outputs(args: argparse.Namespace) -> None:
    """Check ``--out`` (a directory) and the optional ``--rerun`` / ``--video`` files of
    ``args``."""
    check.output_dir("--out", args.out)
    if getattr(args, "rerun", None) is not None:
        check.output_file("--rerun", args.rerun)
    if getattr(args, "video", None) is not None:
        check.output_file("--video", args.video, VIDEO)


def _part_a(args: argparse.Namespace) -> int:
    from ffstwin.cli.part_a import reproduce_part_a
    from ffstwin.sim.scenarios.part_a import EXPERIMENTS

    names = (
        list(EXPERIMENTS)
        if args.experiments is None
        else check.names("--experiments", args.experiments, EXPERIMENTS, "experiment")
    )
    only_with("--video-experiment", args.video_experiment, "--video", args.video)
    only_with("--video-slowdown", args.video_slowdown, "--video", args.video)
    shown = args.video_experiment or (
        "position_step_pid" if "position_step_pid" in names else names[0]
    )
    if shown not in names:
        check.names("--video-experiment", shown, EXPERIMENTS, "experiment")
        raise ArgumentError(
            f"--video-experiment {shown!r} is not among the experiments run ({', '.join(names)})"
        )
    slowdown = (
        _video_slowdown(args.video_slowdown, EXPERIMENTS[shown].duration, f"experiment {shown}")
        if args.video is not None
        else DEFAULT_VIDEO_SLOWDOWN
    )
    _outputs(args)
    result = reproduce_part_a(
        args.out,
        names,
        rerun_path=args.rerun,
        video_path=args.video,
        video_experiment=shown,
        video_slowdown=slowdown,
        plots=not args.no_plots,
    )
    out = Path(args.out).resolve()
    print(f"Part A reproduction -> {out}")
    print(
        f"{'experiment':24s} {'rise [ms]':>9s} {'settle [ms]':>11s} "
        f"{'overshoot':>9s} {'lag [deg]':>9s} "
        f"{'spool peak [ms]':>15s}"
    )

    def ms(x):
        return f"{x * 1e3:9.2f}" if isinstance(x, float) else f"{'-':>9s}"

    for name, v in result["metrics"].items():
        ov = v.get("overshoot_percent")
        lag = v.get("phase_lag_deg")
        # the spool's time to its peak is an EHV step-response figure (thesis: about 10 ms)
        spool = v["spool_time_to_peak"] if ("current" in v or "rise_time" in v) else None
        print(
            f"{name:24s} {ms(v.get('rise_time'))} {ms(v.get('settling_time')):>11s} "
            f"{(f'{ov:8.2f}%' if ov is not None else '-'):>9s} "
            f"{(f'{lag:9.2f}' if lag is not None else '-'):>9s} "
            f"{ms(spool):>15s}"
        )
    files = result["files"]
    if not args.no_plots:
        print(f"plots:   {out}/*.png")
    print(f"csv:     {out}/<experiment>.csv, metrics.json, logs/*.h5")
    if "rrd" in files:
        print(f"rerun:   {Path(files['rrd']).resolve()}  (view: rerun {files['rrd']})")
    if "mp4" in files:
        print(f"video:   {Path(files['mp4']).resolve()}")
    return 0


def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:200] + "..."


def _load_state_log(path: str):
    import h5py
    import numpy as np

    from ffstwin.sim.recording import load_log

    check.input_file("state log", path)
    if not h5py.is_hdf5(path):
        raise ScenarioError(f"{path!r} is not an ffstwin state log (.h5): not an HDF5 file")
    try:
        log = load_log(path)
    except FfstwinError:
        raise
    except (
        Exception
    ) as exc:  # a damaged archive, a model MuJoCo cannot compile: the file, not ffstwin
        raise ScenarioError(
            f"{path!r} is not a readable ffstwin state log: {_one_line(exc)}"
        ) from None
    if len(log.states) == 0:
        raise ScenarioError(f"state log {path!r} holds no samples")
    t = log.time
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) >= 0)):
        raise ScenarioError(f"state log {path!r}: its time is not finite and increasing")
    return log


def _replay(args: argparse.Namespace) -> int:
    if args.rerun is None and args.video is None:
        raise ArgumentError("replay: give --rerun FILE.rrd and/or --video FILE.mp4")
    only_with("--camera", args.camera, "--video", args.video)
    only_with("--video-slowdown", args.video_slowdown, "--video", args.video)
    log = _load_state_log(args.log)
    name = log.meta.get("experiment", Path(args.log).stem)
    if args.video is not None:
        cameras = [log.model.cam(i).name for i in range(log.model.ncam)]
        if not cameras:
            raise ScenarioError(
                f"state log {args.log!r}: its model has no camera to render a video from"
            )
        video = log.meta.get("video") or {}  # what the run rendered, replayed alike
        camera = args.camera if args.camera is not None else video.get("camera", cameras[0])
        for cam in [camera] if isinstance(camera, str) else camera:
            if cam not in cameras:
                raise ArgumentError(
                    f"--camera {cam!r}: the logged model's cameras are {', '.join(cameras)}"
                )
        if args.camera is not None:
            video = {}  # a camera of one's choice: the default frame size
        from ffstwin.visualization.video_layers import LAYERS

        if video.get("layers") is not None and video["layers"] not in LAYERS:
            raise ScenarioError(
                f"state log {args.log!r}: its video layers {video['layers']!r} are none of "
                f"{', '.join(LAYERS)}"
            )
        slowdown = _video_slowdown(
            video.get("slowdown") if args.video_slowdown is None else args.video_slowdown,
            float(log.time[-1] - log.time[0]),
            "log",
        )
        check.output_file("--video", args.video, VIDEO)
    if args.rerun is not None:
        check.output_file("--rerun", args.rerun)
    # every argument checked: write
    if args.rerun is not None:
        from ffstwin.visualization.rerun_stream import write_rrd

        rrd = {}  # a motion or twin log: the poses at the viewing rate (its signals are not in it)
        signals = {}
        if log.meta.get("ehv_params") is not None and name:  # a Part A run: as part-a wrote it
            from ffstwin.cli.part_a import POSE_RATE_HZ, SERIES_GROUPS
            from ffstwin.sim.scenarios.part_a import experiment_table

            signals = experiment_table(log)
            rrd = {"series_groups": SERIES_GROUPS, "full_rate": signals, "view_rate": POSE_RATE_HZ}
        print(f"rerun: {write_rrd(args.rerun, {name: (log, signals)}, **rrd).resolve()}")
    if args.video is not None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

        from ffstwin.visualization.video import render_mp4

        # the run's own settings (frame size, layers: the twin's jack colours and caption)
        size = {k: video[k] for k in ("width", "height", "layers") if k in video}
        with Progress("video", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()) as bar:
            task = bar.add_task("video", total=None)
            path = render_mp4(args.log, args.video, camera, slowdown=slowdown, log=log,
                              progress=lambda n, total: bar.update(task, completed=n, total=total),
                              **size)  # fmt: skip
        print(f"video: {path.resolve()}")
    return 0


def _motion(args: argparse.Namespace) -> int:
    from ffstwin.cli.motion import run_motion
    from ffstwin.sim.scenarios.motion_profiles import check_profile_args, is_flight_profile

    check_profile_args(args.profile, args.amplitude, args.frequency, args.duration)
    csv_profile = is_flight_profile(args.profile)
    from ffstwin.washout.effects import EFFECTS

    effects = (
        None if args.effects is None else tuple(check.names("--effects", args.effects, EFFECTS,
                                                            "effect"))
    )  # fmt: skip
    _check_preset(args.preset)
    for opt, value in (("--washout", args.washout), ("--preset", args.preset),
                       ("--effects", args.effects)):  # fmt: skip
        if value is not None and not csv_profile:
            raise ArgumentError(
                f"{opt}: only for a flight profile (takeoff, engine-failure, turn, go-around, "
                "landing or FILE.csv)"
            )
    _outputs(args)
    result = run_motion(
        args.profile,
        args.out,
        amplitude=args.amplitude,
        frequency=args.frequency,
        duration=args.duration,
        washout=args.washout,
        preset=args.preset,
        effects=effects,
        rerun_path=args.rerun,
        video_path=args.video,
        plots=not args.no_plots,
    )
    m = result["metrics"]
    print(f"motion base, profile {args.profile} -> {Path(args.out).resolve()}")
    print(
        f"  loop-closure gap max {m['loop_gap_max_m'] * 1e3:.3f} mm, chamber pressures "
        f"{m['pressure_min_pa'] / 1e6:.2f}..{m['pressure_max_pa'] / 1e6:.2f} MPa, "
        f"final mode {m['final_mode']}"
    )
    if "gain_db" in m:
        print(
            f"  {m['dof']} {m['frequency_hz']:g} Hz: gain {m['gain_db']:+.2f} dB, "
            f"phase lag {m['phase_lag_deg']:.2f} deg, "
            f"tracking error {m['tracking_error_percent']:.2f} % of amplitude"
        )
    v, a, p = (
        m.get("leg_velocity_limited_fraction", 0.0),
        m.get("leg_acceleration_limited_fraction", 0.0),
        m.get("leg_pressure_limited_fraction", 0.0),
    )
    if v > 0 or a > 0 or p > 0:
        print(
            f"  warning: the cue was limited: a leg at its velocity limit "
            f"{m['leg_velocity_limit']:.2f} m/s in {v:.0%} of the ticks, at its acceleration "
            f"limit {m['leg_acceleration_limit']:.1f} m/s^2 in {a:.0%}, at a jack's pressure "
            f"budget in {p:.0%} (beyond what the jacks can do; see metrics.json)"
        )
    if "park_time" in m:
        print(
            f"  parked {m['park_time']:.2f} s after the power loss, "
            f"landing speed {m['landing_speed_max']:.3f} m/s, "
            f"supply >= {m['supply_pressure_min_pa'] / 1e6:.2f} MPa"
        )
    for key, path in result["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    return 0


def _check_preset(preset: str | None) -> None:
    """A hand preset's name or a readable tuned.json (one-line error before anything runs)."""
    from ffstwin.washout.classical import PRESETS

    if preset is None or preset in PRESETS:
        return
    if not preset.lower().endswith(".json"):
        raise ArgumentError(
            f"--preset: unknown {preset!r}; known: {', '.join(sorted(PRESETS))} or a tuned.json "
            "of ffstwin tune"
        )
    from ffstwin.sim.motion.washout_tuning import load_preset

    load_preset(preset)


def _tune(args: argparse.Namespace) -> int:
    from ffstwin.cli.tune import run_tune
    from ffstwin.washout.classical import PRESETS
    from ffstwin.washout.maneuvers import FLIGHT_PROFILES

    profiles = (
        tuple(p for p in FLIGHT_PROFILES if p != "circuit")  # the circuit repeats them
        if args.profiles is None
        else tuple(check.names("--profiles", args.profiles, FLIGHT_PROFILES, "flight profile"))
    )
    if args.start is not None and args.start not in PRESETS:
        raise ArgumentError(f"--start: unknown {args.start!r}; known: {', '.join(PRESETS)}")
    for opt, value, high in (("--iterations", args.iterations, 200),
                             ("--population", args.population, 50),
                             ("--workers", args.workers, 64)):  # fmt: skip
        if not 1 <= value <= high:
            raise ArgumentError(f"{opt}: must be in [1, {high}], got {value}")
    check.output_dir("--out", args.out)
    r = run_tune(args.out, profiles, args.start, args.iterations, args.population,
                 args.workers, twin=not args.no_twin, cluster=args.cluster)  # fmt: skip
    print(f"washout tuning over {', '.join(profiles)} -> {Path(args.out).resolve()}")
    print(f"  from {r['started_from']}, {r['evaluations']} evaluations; objective (mean "
          "perceived-error RMS / threshold, + cushion penalty; lower is better):")  # fmt: skip
    for name, value in r["objective"].items():
        line = f"    {name:7s} {value:8.3f}"
        if "twin" in r:
            tw = r["twin"][name]
            mean = sum(v["score"] for v in tw.values()) / len(tw)
            line += (f"   twin: score {mean:.3f}, legs' "
                     f"use max {max(v['leg_use'] for v in tw.values()):.2f}")  # fmt: skip
        print(line)
    print(f"  tuned preset: {Path(r['files']['json']).resolve()} (--preset for ffstwin motion)")
    return 0


def _run(args: argparse.Namespace) -> int:
    import dataclasses

    from ffstwin.cli.run import run_scenario, summary_rows
    from ffstwin.sim.scenarios.twin import DEFAULT, load_scenario

    scenario = DEFAULT if args.scenario is None else load_scenario(args.scenario)
    if args.no_video or args.no_rerun:
        scenario = dataclasses.replace(
            scenario,
            video=scenario.video and not args.no_video,
            rerun=scenario.rerun and not args.no_rerun,
        )
    if args.spawn and not scenario.rerun:
        raise ArgumentError("--spawn streams the rerun recording: drop --no-rerun (or the "
                            "scenario's outputs.rerun = false)")  # fmt: skip
    check.output_dir("--out", args.out)
    r = run_scenario(scenario, args.out, progress=sys.stderr.isatty(), spawn=args.spawn)
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"ffstwin run: {scenario.name} ({scenario.source})")
    table.add_column("quantity")
    table.add_column("value")
    for name, value in summary_rows(r["summary"]):
        table.add_row(name, value)
    Console().print(table)
    for key, path in r["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    for warning in r.get("warnings", []):
        print(f"ffstwin: warning: {warning}", file=sys.stderr)
    return 0


def _qtg_omct(args: argparse.Namespace) -> int:
    from ffstwin.cli.qtg_omct import run_omct, summary_lines

    _check_preset(args.preset)
    check.output_dir("--out", args.out)
    r = run_omct(args.out, args.preset, args.washout, twin=not args.no_twin)
    print(f"OMCT ({args.washout} washout, preset {args.preset}) -> {Path(args.out).resolve()}")
    print("  gain/phase [deg] at 0.1, 1 and 15.85 rad/s (units per response in omct.json):")
    for line in summary_lines(r):
        print(line)
    for key, path in r["files"].items():
        print(f"  {key:6s} {Path(path).resolve()}")
    return 0


def _qtg_motion(args: argparse.Namespace) -> int:
    from ffstwin.cli.qtg_motion import run_motion_qtg
    from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
    from ffstwin.sim.scenarios.motion_profiles import MAX_FREQUENCY, MIN_FREQUENCY

    dofs = None if args.dofs is None else check.names("--dofs", args.dofs, DOF_NAMES, "DOF")
    freqs = None
    if args.frequencies is not None:
        freqs = check.number_list(
            "--frequencies",
            args.frequencies,
            "Hz",
            MIN_FREQUENCY,
            MAX_FREQUENCY,
            MAX_QTG_FREQUENCIES,
            why=f"each is at least one steady-state sine run per DOF and amplitude, "
            f"{4 / MIN_FREQUENCY + 1:g} s or more at {MIN_FREQUENCY:g} Hz",
        )
    check.output_dir("--out", args.out)
    r = run_motion_qtg(args.out, dofs, freqs)
    fr, targets = r["frequency_response"], r["targets"]
    print(f"motion QTG -> {Path(args.out).resolve()}")
    print(
        "  steady-state fits (>= 4 periods, halves agree); design targets: peak <= +3 dB, "
        "+/-1 dB to 2 Hz, lag at 1 Hz < 10 deg"
    )
    for dof, s in fr["summary"].items():
        q = s.get("qtg")
        if not q:
            print(f"  {dof:6s} no point measured (every run failed)")
            continue
        f90 = q["phase_90_frequency_hz"]
        spread = s.get("amplitude_spread_db")
        tg = targets[dof]
        verdict = "met" if tg["passed"] else "NOT met"
        if not tg.get("full_band", True):
            verdict += f" ({tg['band_hz'][0]:g}-{tg['band_hz'][1]:g} Hz only)"
        print(
            f"  {dof:6s} peak {q['peak_gain_db']:+.1f} dB at {q['peak_frequency_hz']:.2f} Hz, "
            + (f"-90 deg at {f90:.2f} Hz, " if f90 else "no -90 deg, ")
            + (f"amplitude spread {spread:.1f} dB, " if spread is not None else "")
            + f"min chamber pressure {q['min_chamber_pressure_pa'] / 1e6:.1f} MPa"
            + ("" if q["all_settled"] else ", some points never settled")
            + f": targets {verdict}"
        )
    for failure in fr["failures"]:
        print(f"  run failed: {failure}")
    delays = r.get("transport_delay", {})
    if delays:
        shares = [v["share_of_budget"] for v in delays.values() if v["share_of_budget"] is not None]
        print(
            "  transport delay (a 3 mm or 3 mrad step at the motion command input to 5 % of it): "
            + ", ".join(
                f"{d} {v['transport_delay_ms']:.1f} ms"
                if v["transport_delay_ms"] is not None
                else f"{d} no onset within 0.5 s"
                for d, v in delays.items()
            )
            + (
                f" (at most {max(shares):.0%} of the Level C/D 100 ms budget)"
                if len(shares) == len(delays)
                else ""
            )
        )
    lb = r.get("leg_balance")
    if lb:
        print(
            f"  leg balance ({lb['dof']} {lb['frequency_hz']:g} Hz): extensions within "
            f"{lb['extension_amplitude_spread_percent']:.3f} % and "
            f"{lb['extension_phase_spread_deg']:.3f} deg, p_A - p_B within "
            f"{lb['pressure_difference_amplitude_spread_percent']:.3f} % of the mean"
        )
    ta, rp = r["turn_around"], r["repeatability"]
    print(
        f"  turn-around ({ta['dof']} {ta['frequency_hz']:g} Hz): "
        f"peak acceleration noise {ta['turnaround_peak_noise']:.3f} "
        f"{ta['unit']} at the reversals, rms {ta['rms_noise']:.3f}"
    )
    print(
        f"  repeatability ({rp['dof']} {rp['frequency_hz']:g} Hz x{rp['repeats']}): "
        f"max PRP deviation "
        f"{rp['max_deviation_g']:.4f} g (tolerance 0.05 g): {'PASS' if rp['passed'] else 'FAIL'}"
    )
    for key, path in r.get("files", {}).items():
        print(f"  {key:9s} {Path(path).resolve()}")
    passed = rp["passed"] and all(v["passed"] for v in targets.values())
    return 0 if passed else 1


def _analyze_motion(args: argparse.Namespace) -> int:
    from ffstwin.cli.analyze_motion import analyze_motion

    only_with("--evaluations", args.evaluations, "--design", args.design or None)
    evaluations = 200
    if args.evaluations is not None:
        evaluations = check.number(
            "--evaluations", args.evaluations, "", 1, 5000, why="linear-model evaluations"
        )
        if evaluations != int(evaluations):
            raise ArgumentError(f"--evaluations must be a whole number, got {evaluations:g}")
    check.output_dir("--out", args.out)
    print(f"motion base linearised -> {Path(args.out).resolve()}")
    r = analyze_motion(args.out, search=args.design, evaluations=int(evaluations))
    s = r["servo"]
    print(
        f"  servo: KP {s['position_gain']:.3g} A/m, KDP {s['pressure_gain']:.3g} A/Pa above "
        f"{s['pressure_highpass'] / (2 * math.pi):.3g} Hz, KV {s['velocity_gain']:.3g} A s/m, "
        f"KA {s['acceleration_gain']:.3g} A s^2/m"
    )
    for p in r["operating_points"]:
        modes = [m for m in p["modes"] if m["frequency"] <= 40.0]
        print(
            f"  heaving at {p['heave_velocity_m_s']:g} m/s: smallest damping "
            f"{p['min_damping_to_40hz']:.3f} (modes to 40 Hz), slowest decay above "
            f"{p['min_decay_above_40hz_per_s']:.0f} 1/s"
        )
        print(
            "    "
            + ", ".join(f"{m['frequency']:.1f} Hz/{m['damping']:.2f} {m['dof']}" for m in modes)
        )
        if p["heave_velocity_m_s"] != 0.0:
            print(
                "    peak "
                + ", ".join(
                    f"{d} {v['gain_db']:+.1f} dB@{v['frequency_hz']:.1f}"
                    for d, v in p["peak_db"].items()
                )
            )
    print(f"  design cost {r['cost']:+.3f}; {Path(r['files']['modes']).resolve()}")
    return 0


def _analyze_column(args: argparse.Namespace) -> int:
    from ffstwin.cli.analyze_column import analyze_column

    check.output_dir("--out", args.out)
    r = analyze_column(args.out)
    print(f"control-loading linear analysis (Appendix B) -> {Path(args.out).resolve()}")
    for name, ms in r["modes"].items():
        print(f"  {name:17s} " + ", ".join(f"{f:.2f} Hz/zeta {z:.3f}" for f, z in ms))
    mg = r["margins"]
    print(f"  linkage resonance sqrt(k a^2 Rb^2 / J): {mg['linkage_frequency_hz']:.2f} Hz")
    for name in ("rigid_open", "compliant_open"):
        m, g = mg[name], mg["with_gmax_equal_g"][name]
        print(
            f"  {name:17s} gain margin {m['gain_margin_db']:.1f} dB at the -180 deg crossing, "
            f"{m['phase_crossover_hz']:.1f} Hz (Gmax = 2G; with Gmax = G: "
            f"{g['gain_margin_db']:.1f} dB)"
        )
    if r.get("twin_modes"):
        print("  the twin linearised (least-damped modes 1-400 Hz):")
        for name, ms in r["twin_modes"].items():
            print(f"    {name:19s} " + ", ".join(f"{f:.1f} Hz/{z:.3f}" for f, z in ms[:3]))
    for key, path in r["files"].items():
        print(f"  {key:10s} {Path(path).resolve()}")
    return 0


def _free_response(option: str, path: str):
    from ffstwin.qtg.control_dynamics import analyse_free_response, read_response_csv

    try:
        return analyse_free_response(*read_response_csv(path))
    except ScenarioError as err:
        raise ScenarioError(f"{option}: {err}") from None


def _qtg_control_dynamics(args: argparse.Namespace) -> int:
    import json

    from ffstwin.qtg.control_dynamics import compare_free_responses

    check.input_file("--reference", args.reference)
    check.input_file("--response", args.response)
    if args.json is not None:
        check.output_file("--json", args.json)
    result = compare_free_responses(
        _free_response("--reference", args.reference), _free_response("--response", args.response)
    )
    print(result.table())
    if args.json is not None:
        Path(args.json).write_text(json.dumps(result.to_json(), indent=2))
        print(f"json: {Path(args.json).resolve()}")
    return 0 if result.passed else 1


def _qtg_control_static(args: argparse.Namespace) -> int:
    from ffstwin.cli.qtg_control import run_control_static

    scale = check.number("--spring-rate-scale", args.spring_rate_scale, "", 0.0, 10.0,
                         low_open=True)  # fmt: skip
    check.output_dir("--out", args.out)
    r = run_control_static(args.out, args.scheme, args.linkage, scale, args.feel)
    print(
        f"Part 60 static check, {args.scheme} follower, {args.linkage} linkage, {args.feel} feel"
        f", spring "
        f"rate x{scale:g} against the feel model -> {Path(args.out).resolve()}"
    )
    print(r["result"].table())
    for key, path in r["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    return 0 if r["result"].passed else 1


def _qtg_control_free(args: argparse.Namespace) -> int:
    from ffstwin.cli.qtg_control import run_control_free
    from ffstwin.sim.column.run import SCHEMES

    schemes = (
        None if args.schemes is None else check.names("--schemes", args.schemes, SCHEMES, "scheme")
    )
    check.output_dir("--out", args.out)
    r = run_control_free(args.out, schemes)
    print(f"Part 60 free response (release from 30 % of the throw) -> {Path(args.out).resolve()}")
    print(
        f"  {'scheme':9s} {'linkage':9s} {'judged on':22s} {'model':>8s} {'column':>8s} "
        f"{'dev':>7s} {'from release':>13s} {'dev':>7s} {'overshoot':>10s} {'damping':>9s}  result"
    )
    for row in r["rows"]:
        crit = row["kind"].startswith("critically")
        key = "time_90_to_10" if crit else "time_to_first_zero"
        since = "release_to_10" if crit else "release_to_first_zero"
        damping = next(
            (c["passed"] for c in row["criteria"] if c["name"].startswith("response crit")), None
        )
        model, column = row[f"{key}_model_s"], row[f"{key}_column_s"]
        rel_model, rel_column = row[f"{since}_model_s"], row[f"{since}_column_s"]
        print(
            f"  {row['scheme']:9s} {row['linkage']:9s} "
            f"{'0.9 -> 0.1 A_d' if crit else '0.9 A_d -> 1st zero':22s} "
            f"{_seconds(model):>8s} {_seconds(column):>8s} {_deviation(model, column):>7s} "
            f"{_seconds(rel_column):>13s} {_deviation(rel_model, rel_column):>7s} "
            f"{row['overshoot_column_fraction']:>9.1%} "
            f"{'n/a' if damping is None else ('ok' if damping else 'FAIL'):>9s}  "
            f"{'PASS' if row['passed'] else 'FAIL'}"
        )
    first = r["rows"][0]
    print(
        f"  model overshoot {first['overshoot_model_fraction']:.1%}; timings from the release "
        "reported, not judged"
    )
    for key, path in r["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    return 0 if all(row["passed"] for row in r["rows"]) else 1


def _qtg_report(args: argparse.Namespace) -> int:
    from ffstwin.cli.qtg_report import print_summary, run_qtg_report
    from ffstwin.qtg.report_config import MAX_GAIN_SCALE, MIN_GAIN_SCALE, SECTIONS

    why = "the gain times this; 1 is the default tuning"
    follower = check.number("--follower-gain-scale", args.follower_gain_scale, "",
                            MIN_GAIN_SCALE, MAX_GAIN_SCALE, why=why)  # fmt: skip
    servo = check.number("--servo-gain-scale", args.servo_gain_scale, "",
                         MIN_GAIN_SCALE, MAX_GAIN_SCALE, why=why)  # fmt: skip
    sections = (
        None
        if args.sections is None
        else check.names("--sections", args.sections, SECTIONS, "section")
    )
    if not 1 <= args.workers <= 64:
        raise ArgumentError(f"--workers: must be in [1, 64], got {args.workers}")
    check.output_dir("--out", args.out)
    print(f"QTG report (follower gain x{follower:g}, servo KP x{servo:g}) -> "
          f"{Path(args.out).resolve()}", flush=True)  # fmt: skip

    def progress(name: str, result: dict | None) -> None:
        if result is None:
            print(f"  {name} ...", end="", flush=True)
        else:
            word = "PASS" if result["passed"] else "FAIL"
            print(f" {word} ({result['wall_s']:.1f} s)", flush=True)

    r = run_qtg_report(args.out, follower, servo, sections, progress, workers=args.workers,
                       cluster=args.cluster)  # fmt: skip
    print_summary(r["report"], r["files"])
    return 0 if r["report"]["passed"] else 1


def _print_host(h: dict | None) -> None:
    if not h:
        return
    if "trim_rate_deg_s" in h:
        print(
            f"  trim follows {h['trim_command_deg']:g} deg at {h['measured_rate_deg_s']:.3f} "
            f"deg/s (trim rate {h['trim_rate_deg_s']:g}), within {h['lag_during_ramp_deg']:.3f} "
            f"deg while moving, {h['final_error_fraction']:+.2%} at the end"
        )
    elif "autopilot_command_deg" in h:
        when = (
            f"disengaged at t={h['disengaged_at_s']:.3f} s (pilot "
            f"{h['pilot_force_at_disengage_n']:.1f} N, override {h['override_force_n']:.1f} N)"
            if h["disengaged"]
            else "never disengaged"
        )
        print(
            f"  autopilot back-drove the column to {h['column_before_override_deg']:.3f} deg "
            f"(command {h['autopilot_command_deg']:g}); {when}"
        )
    else:
        print(
            f"  stick force per g {h['stick_force_per_g_n']:.1f} N/g (by hand "
            f"{h['stick_force_per_g_design_n']:.1f}: {h['error_fraction']:+.2%}), "
            f"{h['load_factor_per_rad']:g} g/rad, g-feel {h['g_feel_n_per_g']:g} N/g"
        )


def _seconds(v: float | None) -> str:
    return "none" if v is None else f"{v:.4f} s"


def _deviation(ref: float | None, value: float | None) -> str:
    return "" if ref is None or value is None or ref == 0 else f" ({(value - ref) / ref:+.1%})"


def _column(args: argparse.Namespace) -> int:
    from ffstwin.cli.column import run_column

    scale = check.number("--position-gain-scale", args.position_gain_scale, "", 0.0, 100.0,
                         low_open=True)  # fmt: skip
    if args.feel != "eq24" and args.input in ("trim-follow", "autopilot-override", "pull-up"):
        raise ArgumentError(f"--input {args.input} runs with --feel eq24 only")
    _outputs(args)
    r = run_column(
        args.scheme,
        args.input,
        args.linkage,
        args.out,
        rerun_path=args.rerun,
        video_path=args.video,
        feel=args.feel,
        plots=not args.no_plots,
        position_gain_scale=scale,
    )
    m = r["metrics"]
    print(
        f"control loading, {args.scheme} follower, {args.input}, {args.linkage} linkage -> "
        f"{Path(args.out).resolve()}"
    )
    if m.get("loadcell_ring_hz") is not None:
        print(
            f"  load cell rings at {m['loadcell_ring_hz']:.2f} Hz "
            f"({m['loadcell_ring_peak_to_peak_n']:.1f} N p-p)"
        )
    elif "loadcell_ring_hz" in m:
        print("  load cell: no ring (under 1 % of the load step)")
    _print_host(m.get("host"))
    trip = m.get("oscillation_trip") or {"tripped": False}
    if trip["tripped"]:
        print(
            f"  CONTROL-LOADING TRIP at t={trip['time_s']:.4f} s ({trip.get('cause')}): the "
            "monitor held the valve at null and opened the bypass"
        )
    lc = m.get("limit_cycle") or {"detected": False}
    if lc["detected"]:
        at = f" at {lc['frequency_hz']:.1f} Hz" if lc["frequency_hz"] is not None else ""
        print(
            f"  LIMIT CYCLE{at}: p_A - p_B swings {lc['ripple_fraction']:.1%} of supply peak to "
            f"peak over the last 0.5 s (bound 2 %)"
        )
    elif "ripple_fraction" in lc:
        print(
            f"  settled: p_A - p_B within {lc['ripple_fraction']:.2%} of supply over the last 0.5 s"
        )
    if "part60" in m:
        fr = m["free_response"]
        key = "time_90_to_10" if fr["kind"].startswith("critically") else "time_to_first_zero"
        label = "0.9 -> 0.1 A_d" if key == "time_90_to_10" else "0.9 A_d -> first zero"
        since = "release_to_10" if key == "time_90_to_10" else "release_to_first_zero"
        model, column = fr[f"{key}_model_s"], fr[f"{key}_column_s"]
        print(
            f"  free response ({fr['kind']}): {label} model {_seconds(model)}, column "
            f"{_seconds(column)}{_deviation(model, column)}; from the release model "
            f"{_seconds(fr[f'{since}_model_s'])}, column {_seconds(fr[f'{since}_column_s'])}"
            f"{_deviation(fr[f'{since}_model_s'], fr[f'{since}_column_s'])}; overshoot model "
            f"{fr['overshoot_model_fraction']:.1%}, column {fr['overshoot_column_fraction']:.1%}"
        )
        print(
            "  Part 60 free response: "
            f"{'PASS' if m['part60']['passed'] and not lc['detected'] else 'FAIL'}"
        )
    for key, path in r["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    failed = lc["detected"] or trip["tripped"] or ("part60" in m and not m["part60"]["passed"])
    return 1 if failed else 0


def _feel_study(args: argparse.Namespace) -> int:
    import math

    from ffstwin.cli.feel_study import run_end_stop_study
    from ffstwin.sim.studies.feel_study import DEFAULT_SWEEP, parse_sweep

    sweep = DEFAULT_SWEEP if args.sweep is None else args.sweep
    parse_sweep(sweep)
    if not 1 <= args.workers <= 64:
        raise ArgumentError(f"--workers: must be in [1, 64], got {args.workers}")
    check.output_dir("--out", args.out)
    r = run_end_stop_study(sweep, args.out, scheme=args.scheme, plots=not args.no_plots,
                           workers=args.workers, cluster=args.cluster,
                           platform=args.platform)  # fmt: skip
    given = "" if args.sweep is not None else f" (no --sweep: the default {DEFAULT_SWEEP})"
    print(f"end-stop feel study, sweep {r['sweep']}{given} -> {Path(args.out).resolve()}")
    print(
        f"  {'setting':>14s} {'platform':>8s} {'stop':>8s} {'peak load cell [N]':>19s} "
        f"{'penetration [deg]':>18s} {'rebound [deg]':>14s} {'contact peak [N]':>17s} "
        f"{'impulse [N s]':>14s} {'contact [ms]':>13s} {'depth [mm]':>11s}"
    )
    for row in r["summary"]:
        v = row["setting"][r["sweep"]]
        print(
            f"  {v:14.5g} {row['platform']:>8s} {row['stop']:>8s} {row['peak_loadcell_n']:19.1f} "
            f"{math.degrees(row['penetration_rad']):18.3f} "
            f"{math.degrees(row['rebound_rad']):14.3f} "
            f"{row['stop_contact_force_peak_n']:17.1f} {row['stop_contact_impulse_n_s']:14.2f} "
            f"{1e3 * row['stop_contact_time_s']:13.1f} {1e3 * row['stop_penetration_m']:11.3f}"
        )
    for key, path in r["files"].items():
        print(f"  {key:7s} {Path(path).resolve()}")
    return 0


def _analyze_linkage(args: argparse.Namespace) -> int:
    from ffstwin.sim.scenarios.linkage import (
        MAX_DURATION,
        MIN_DURATION,
        identify_linkage_from_chirp,
    )

    duration = check.number(
        "--duration",
        args.duration,
        "s",
        MIN_DURATION,
        MAX_DURATION,
        why="a shorter chirp gives too few coherent points to fit, a longer one no finer spectrum",
    )
    check.output_dir("--out", args.out)
    r = identify_linkage_from_chirp(args.out, duration=duration)
    print(
        f"linkage identification from a {r['duration']:g} s valve chirp -> "
        f"{Path(args.out).resolve()}"
    )
    print(
        f"  k = {r['stiffness']:.4g} N/m (model {r['model_stiffness']:.4g}, "
        f"{r['stiffness_error_percent']:+.2f} %)"
    )
    print(
        f"  c = {r['damping']:.4g} N s/m (model {r['model_damping']:.4g}, "
        f"{r['damping_error_percent']:+.2f} %)"
    )
    print(
        f"  resonance {r['resonance_hz']:.2f} Hz, damping ratio {r['damping_ratio']:.3f}, "
        f"{r['points']} coherent points"
    )
    for key, path in r["files"].items():
        print(f"  {key:6s} {Path(path).resolve()}")
    return 0


def _common(p: argparse.ArgumentParser, video: bool = True, plots: bool = True) -> None:
    """``--rerun``, ``--video`` and ``--no-plots`` of the run commands."""
    if video:
        p.add_argument("--rerun", help="also write a rerun recording (.rrd) here")
        p.add_argument("--video", help="also write a headless MP4 replay (.mp4) here")
    if plots:
        p.add_argument(
            "--no-plots",
            action="store_true",
            help="write no PNG plots (CSV, metrics, logs only: for sweeps)",
        )


def build_parser() -> argparse.ArgumentParser:
    """The ``ffstwin`` argument parser; its usage errors raise
    :class:`~ffstwin.cli.args.ArgumentError`."""
    p = check.Parser(
        prog="ffstwin",
        description="MuJoCo digital twin of a flight simulator's hydraulic motion "
        "base and control-loading column. Exit status: 0 ran, 1 ran and the test failed, "
        "2 could not run (one 'ffstwin: error:' line), 130 interrupted.",
    )
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("part-a", help="reproduce thesis Part A (EHV + position servo, Figs 12-16)")
    a.add_argument("--out", required=True, help="output directory")
    a.add_argument("--experiments", help="comma-separated subset (default: all)")
    _common(a)
    a.add_argument(
        "--video-experiment", help="the experiment the video shows (default position_step_pid)"
    )
    a.add_argument(
        "--video-slowdown",
        type=float,
        help=f"video seconds per simulated second (default {DEFAULT_VIDEO_SLOWDOWN:g})",
    )
    a.set_defaults(func=_part_a)
    mo = sub.add_parser("motion", help="run the hydraulic motion base on a profile")
    mo.add_argument(
        "--profile",
        required=True,
        help="engage, sine-<dof> (surge/sway/heave/roll/pitch/yaw), envelope, combined, "
        "power-loss; or a flight profile through the washout: takeoff, engine-failure, turn, "
        "go-around, landing (a 747 flown by the built-in aircraft model) or FILE.csv "
        "(t,f_x,f_y,f_z,omega_x,omega_y,omega_z, body axes, specific force at the PRP)",
    )
    mo.add_argument("--out", required=True)
    mo.add_argument(
        "--washout",
        choices=("classical", "adaptive"),
        help="flight profiles only (default classical)",
    )
    mo.add_argument(
        "--preset",
        help="flight profiles only: simona, jaxa or a tuned.json of ffstwin tune (default simona)",
    )
    mo.add_argument(
        "--effects",
        help="flight profiles only: comma-separated special effects added to the cue "
        "(rumble, buffet, turbulence, touchdown)",
    )
    mo.add_argument(
        "--amplitude",
        type=float,
        help="sine-<dof> only: amplitude [m or rad] (default 10 %% of the excursion)",
    )
    mo.add_argument(
        "--frequency", type=float, help="sine-<dof> only: frequency in [0.05, 50] Hz (default 0.5)"
    )
    mo.add_argument(
        "--duration",
        type=float,
        help="sine-<dof> only: seconds of sine after the fade-in (default: the ramp and 4 "
        "periods, or 2 s of periods above 2 Hz); the fit is over the last whole periods",
    )
    _common(mo)
    mo.set_defaults(func=_motion)
    q = sub.add_parser("qtg", help="qualification-style tests")
    qsub = q.add_subparsers(dest="qtg_command", required=True)
    qm = qsub.add_parser(
        "motion", help="motion system frequency response, turn-around, repeatability"
    )
    qm.add_argument("--out", required=True)
    qm.add_argument("--dofs", help="comma-separated DOFs (default all six)")
    qm.add_argument(
        "--frequencies",
        help="comma-separated frequencies in [0.05, 50] Hz (default 30 log-spaced 0.1-20 Hz; "
        "refined around peaks and the -90 deg crossing)",
    )
    qm.set_defaults(func=_qtg_motion)
    qo = qsub.add_parser(
        "omct",
        help="Objective Motion Cueing Test (ICAO 9625): 10 responses at 12 frequencies, the "
        "cueing algorithm alone and through the twin",
    )
    qo.add_argument("--out", required=True)
    qo.add_argument(
        "--preset", default="simona", help="simona, jaxa or a tuned.json of ffstwin tune"
    )
    qo.add_argument("--washout", choices=("classical", "adaptive"), default="classical")
    qo.add_argument(
        "--no-twin", action="store_true", help="the cueing algorithm alone (seconds, not minutes)"
    )
    qo.set_defaults(func=_qtg_omct)
    qc = qsub.add_parser(
        "control-dynamics", help="Part 60 free-response check of a control against reference data"
    )
    qc.add_argument(
        "--reference", required=True, help="CSV with columns t,position (airplane or model)"
    )
    qc.add_argument("--response", required=True, help="CSV with columns t,position (simulator)")
    qc.add_argument("--json", help="write the result (with an overall boolean 'passed') here")
    qc.set_defaults(func=_qtg_control_dynamics)
    qs = qsub.add_parser(
        "control-static",
        help="Part 60 static check of the column twin: force vs position in a slow sweep",
    )
    qs.add_argument("--out", required=True)
    qs.add_argument(
        "--scheme", choices=("position", "velocity", "digital", "lqr", "mrac"), default="velocity"
    )
    qs.add_argument("--linkage", choices=("compliant", "rigid"), default="compliant")
    qs.add_argument(
        "--spring-rate-scale",
        type=float,
        default=1.0,
        help="the twin's feel spring rate times this, in (0, 10] (default 1), against the "
        "unscaled feel model: 1.2 is a 20 %% steeper gradient",
    )
    qs.add_argument(
        "--feel",
        choices=("eq24", "forward-aft"),
        default="eq24",
        help="Eq 24/25 model, or the forward/aft-mass model with breakout, friction and stops",
    )
    qs.set_defaults(func=_qtg_control_static)
    qf = qsub.add_parser(
        "control-free",
        help="Part 60 free response of every follower on both linkages, as a table",
    )
    qf.add_argument("--out", required=True)
    qf.add_argument(
        "--schemes",
        help="comma-separated followers (default all: position, velocity, digital, lqr, mrac)",
    )
    qf.set_defaults(func=_qtg_control_free)
    qr = qsub.add_parser(
        "report",
        help="the QTG report: control dynamics and statics, motion frequency response, "
        "turn-around, repeatability, transport delay, OMCT as one HTML page + JSON",
        description="Run every QTG section on one configuration of the twin and write "
        "DIR/report.html "
        "(one self-contained page: summary, per-section criteria with the measured value, "
        "tolerance and reason, and plots) and DIR/report.json (the same). Exit 0 when every "
        "section run passes, 1 when one fails (the report is written), 2 when it cannot run. "
        "The defaults pass; the full report takes 4-6 minutes on 2 cores (measured 5.8 min "
        "with the cores shared: the frequency response and the OMCT ~3 min each, the other "
        "sections seconds). Mistune a loop to see the report catch it: --follower-gain-scale "
        "5 fails control-dynamics and control-statics (the rigid linkage's oscillation "
        "monitor trips, the release is 36 % fast and the static gradient under a third of the "
        "feel's); --servo-gain-scale 3 fails motion-frequency-response (gain peaks of 7-15 dB "
        "on every DOF against the +3 dB target) while turn-around, repeatability, transport "
        "delay and the OMCT, whose band ends at 2.5 Hz, still pass. --workers N or --cluster "
        "ADDR runs the sections side by side: the same report.",
    )
    qr.add_argument("--out", required=True, help="output directory (created)")
    qr.add_argument(
        "--follower-gain-scale",
        type=float,
        default=1.0,
        help="the column follower's position gain times this, in [0.01, 100] (default 1; 5 "
        "fails both control sections, 3 control-dynamics only)",
    )
    qr.add_argument(
        "--servo-gain-scale",
        type=float,
        default=1.0,
        help="the motion jack servos' position gain KP times this, in [0.01, 100] (default 1; "
        "3 fails the motion frequency response; 4 also cavitates the jacks in repeatability)",
    )
    qr.add_argument(
        "--sections",
        help="comma-separated sections (default all): control-dynamics, control-statics, "
        "motion-frequency-response, turn-around, repeatability, transport-delay, omct",
    )
    qr.add_argument(
        "--workers",
        type=int,
        default=1,
        help="local processes for the sections (default 1; the same report on any number)",
    )
    qr.add_argument(
        "--cluster",
        help="a Dask distributed scheduler's address (tcp://host:8786) to run the sections on",
    )
    qr.set_defaults(func=_qtg_report)
    ru = sub.add_parser(
        "run", help="the composed twin on a scenario (default: the built-in circuit)"
    )
    ru.add_argument("scenario", nargs="?", help="a scenario TOML file (default: the built-in one)")
    ru.add_argument("--out", default="out/demo", help="output directory (default out/demo)")
    ru.add_argument("--no-video", action="store_true", help="skip twin.mp4")
    ru.add_argument("--no-rerun", action="store_true", help="skip twin.rrd")
    ru.add_argument(
        "--spawn",
        action="store_true",
        help="also stream the rerun recording live to a rerun viewer it starts (port 9876)",
    )
    ru.set_defaults(func=_run)
    tu = sub.add_parser(
        "tune", help="tune the washout by optimisation over the built-in flight profiles"
    )
    tu.add_argument("--out", required=True)
    tu.add_argument(
        "--profiles",
        help="comma-separated built-in flight profiles (default all but the circuit)",
    )
    tu.add_argument("--start", help="the hand preset to start from (default: the best scoring)")
    tu.add_argument("--iterations", type=int, default=12, help="generations (default 12)")
    tu.add_argument("--population", type=int, default=5, help="per parameter (default 5)")
    tu.add_argument(
        "--workers",
        type=int,
        default=1,
        help="local processes for the evaluations and the twin's flights (default 1; the same "
        "tuned.json on any number)",
    )
    tu.add_argument(
        "--cluster",
        help="a Dask distributed scheduler's address (tcp://host:8786) to run them on instead",
    )
    tu.add_argument(
        "--no-twin", action="store_true", help="skip flying every preset on the twin at the end"
    )
    tu.set_defaults(func=_tune)
    co = sub.add_parser("column", help="run the elevator control-loading twin")
    co.add_argument(
        "--scheme", choices=("position", "velocity", "digital", "lqr", "mrac"), default="velocity"
    )
    co.add_argument(
        "--input",
        choices=(
            "trim-step", "pilot-step", "release", "trim-follow", "autopilot-override", "pull-up"
        ),
        default="release",
        help="open-loop inputs, or a host scenario: trim following at the trim rate, the "
        "autopilot back-driving the column until the pilot overrides it, a pull-up measuring "
        "the stick force per g (Eq 24 feel only)",
    )  # fmt: skip
    co.add_argument("--linkage", choices=("compliant", "rigid"), default="compliant")
    co.add_argument(
        "--feel",
        choices=("eq24", "forward-aft"),
        default="eq24",
        help="Eq 24/25 model, or the forward/aft-mass model with breakout, friction and stops",
    )
    co.add_argument("--out", required=True)
    co.add_argument(
        "--position-gain-scale",
        type=float,
        default=1.0,
        help="the follower's position gain times this, in (0, 100] (default 1; e.g. 3 "
        "mistunes the loop and provokes the oscillation trip)",
    )
    _common(co)
    co.set_defaults(func=_column)
    fs = sub.add_parser("feel-study", help="control-feel studies on the column twin")
    fssub = fs.add_subparsers(dest="study", required=True)
    es = fssub.add_parser("end-stop", help="push the column into its end stop, per setting")
    es.add_argument(
        "--sweep",
        help="NAME=v1,v2,... (at most 20 positive values, SI) with NAME a contact-stop "
        "(stop_timeconst [s], stop_dampratio, stop_width [m]), model-stop (hard_stop_stiffness "
        "[N m/rad], hard_stop_damping [N m s/rad], hard_stop_angle [rad]) or loop "
        "(linkage_stiffness [N/m], position_gain_scale) parameter (default "
        "stop_timeconst=0.002,0.01,0.03: the contact stop's time constant stiff to soft, "
        "around the column's 0.005 s)",
    )
    es.add_argument(
        "--scheme",
        choices=("position", "velocity", "digital", "lqr", "mrac"),
        default="velocity",
        help="the column's follower (default velocity)",
    )
    es.add_argument(
        "--out",
        required=True,
        help="output directory (created): end_stop_study.json (every setting's measures, "
        "loops and contact series), end_stop_loops.png (the loops, whole travel and zoomed at "
        "the stop), end_stop_contact.png (the stop's contact force and penetration against "
        "time; a contact stop only)",
    )
    es.add_argument(
        "--workers",
        type=int,
        default=1,
        help="local processes for the settings, 1 to 64 (default 1; the same numbers)",
    )
    es.add_argument(
        "--cluster",
        help="a Dask distributed scheduler's address (tcp://host:8786) to run the settings on",
    )
    es.add_argument(
        "--platform",
        choices=("none", "still", "moving", "both"),
        default="none",
        help="none: the column alone (default); still/moving: the column in the composed twin's "
        "cab, the base at neutral or riding heave 0.05 m at 1.5 Hz + pitch 0.03 rad at 1 Hz; "
        "both: each setting still and moving",
    )
    _common(es, video=False)
    es.set_defaults(func=_feel_study)
    an = sub.add_parser("analyze", help="linear analyses")
    ansub = an.add_subparsers(dest="analyze_command", required=True)
    ac = ansub.add_parser(
        "column", help="Appendix B state-space models of the elevator control-loading channel"
    )
    ac.add_argument("--out", required=True)
    ac.set_defaults(func=_analyze_column)
    am = ansub.add_parser(
        "motion",
        help="the motion base linearised: closed-loop modes per DOF, linear frequency response",
    )
    am.add_argument("--out", required=True)
    am.add_argument(
        "--design",
        action="store_true",
        help="first search the servo gains on the linear model (Nelder-Mead, minutes)",
    )
    am.add_argument(
        "--evaluations",
        type=float,
        help="--design only: linear-model evaluations in [1, 5000] (default 200)",
    )
    am.set_defaults(func=_analyze_motion)
    al = ansub.add_parser(
        "linkage", help="identify the linkage k and c from a chirp run of the column twin"
    )
    al.add_argument("--out", required=True)
    al.add_argument(
        "--duration", type=float, default=8.0, help="chirp length in [2, 120] s (default 8)"
    )
    al.set_defaults(func=_analyze_linkage)
    r = sub.add_parser(
        "replay", help="replay a state log (.h5) to rerun and/or MP4 without re-simulating"
    )
    r.add_argument("log")
    _common(r, plots=False)
    r.add_argument("--camera", help="camera of the logged model for the video (default its first)")
    r.add_argument(
        "--video-slowdown",
        type=float,
        help=f"video seconds per simulated second (default {DEFAULT_VIDEO_SLOWDOWN:g})",
    )
    r.set_defaults(func=_replay)
    for subparsers in (
        sub,
        qsub,
        fssub,
        ansub,
    ):  # "required: {column,linkage}" rather than the dest name
        subparsers.metavar = "{" + ",".join(subparsers.choices) + "}"
    return p


def _error_line(err: BaseException) -> str:
    if isinstance(err, OSError):
        where = f" on {err.filename!r}" if err.filename is not None else ""
        return f"file system error{where}: {err.strerror or err}"
    text = " ".join(str(err).split())
    recording = getattr(err, "recording", None)
    upto = "interrupt" if isinstance(err, RunInterrupted) else "failure"
    return f"{text} (the state log up to the {upto} is in {recording})" if recording else text


def _tolerant_output() -> None:
    """Print paths that are not valid text (undecodable bytes in a file name) escaped, not as a
    crash."""
    for stream in (sys.stdout, sys.stderr):
        try:
            stream.reconfigure(errors="backslashreplace")
        except (AttributeError, ValueError, OSError):
            pass


def _interrupted(args, err: BaseException | None) -> None:
    """Leave ``interrupted.json`` in the command's ``--out`` folder (if it has one): the command,
    when the run it was in stopped [s] (None: between runs), and the files it holds, so the
    outputs so far say they are what an interrupted command wrote."""
    import json

    out = getattr(args, "out", None)
    if out is None or not Path(out).is_dir():
        return
    try:
        files = sorted(str(p.relative_to(out)) for p in Path(out).rglob("*") if p.is_file())
        record = {"interrupted": True, "command": args.command_line,
                  "stopped_at_s": getattr(err, "time", None), "outputs": files}  # fmt: skip
        (Path(out) / "interrupted.json").write_text(json.dumps(record, indent=2))
    except OSError:  # nothing more to say than the exit status
        pass


def main(argv: list[str] | None = None) -> int:
    """Run ``ffstwin`` with ``argv`` (default ``sys.argv[1:]``); returns the exit status (module
    doc)."""
    _tolerant_output()
    args = None
    try:
        try:
            args = build_parser().parse_args(argv)
        except SystemExit as exc:  # --help printed the help
            return exc.code if isinstance(exc.code, int) else 0
        args.command_line = ["ffstwin", *(sys.argv[1:] if argv is None else map(str, argv))]
        from ffstwin.sim import interrupt  # (after parsing: --help imports no MuJoCo)

        with interrupt.install():  # a Ctrl-C stops every run at its chunk's end
            code = args.func(args)
            if interrupt.requested():  # a run on a worker thread stopped and was judged
                _interrupted(args, None)
                print("ffstwin: interrupted (Ctrl-C); the outputs are the runs' up to it",
                      file=sys.stderr)  # fmt: skip
                return 130
            return code
    except RunInterrupted as err:
        _interrupted(args, err)
        print(f"ffstwin: {_error_line(err)}", file=sys.stderr)
        return 130
    except (FfstwinError, OSError) as err:
        print(f"ffstwin: error: {_error_line(err)}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        _interrupted(args, None)
        print("ffstwin: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":
    sys.exit(main())
