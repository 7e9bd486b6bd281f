"""The ``ffstwin`` command."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ffstwin.errors import FfstwinError

__all__ = ["main"]


def _part_a(args: argparse.Namespace) -> int:
    from ffstwin.sim.scenarios.part_a import EXPERIMENTS
    from ffstwin.visualization.part_a_report import reproduce_part_a

    names = args.experiments.split(",") if args.experiments else None
    for n in names or ():
        if n not in EXPERIMENTS:
            raise FfstwinError(f"--experiments: unknown experiment {n!r}; known: {', '.join(EXPERIMENTS)}")
    result = reproduce_part_a(args.out, names, rerun_path=args.rerun, video_path=args.video,
                              video_experiment=args.video_experiment, video_slowdown=args.video_slowdown,
                              plots=not args.no_plots)
    m = result["metrics"]
    print(f"Part A reproduction -> {Path(args.out).resolve()}")
    print(f"{'experiment':24s} {'rise [ms]':>9s} {'settle [ms]':>11s} {'overshoot':>9s} {'lag [deg]':>9s} "
          f"{'spool peak [ms]':>15s}")
    def ms(x):
        return f"{x * 1e3:9.2f}" if isinstance(x, float) else f"{'-':>9s}"

    for name, v in m.items():
        ov = v.get("overshoot_percent")
        lag = v.get("phase_lag_deg")
        # the spool's time to its peak is an EHV step-response figure (thesis: about 10 ms)
        spool = v["spool_time_to_peak"] if ("current" in v or "rise_time" in v) else None
        print(f"{name:24s} {ms(v.get('rise_time'))} {ms(v.get('settling_time')):>11s} "
              f"{(f'{ov:8.2f}%' if ov is not None else '-'):>9s} {(f'{lag:9.2f}' if lag is not None else '-'):>9s} "
              f"{ms(spool):>15s}")
    files = result["files"]
    if not args.no_plots:
        print(f"plots:   {Path(args.out).resolve()}/*.png")
    print(f"csv:     {Path(args.out).resolve()}/<experiment>.csv, metrics.json, logs/*.npz")
    if "rrd" in files:
        print(f"rerun:   {Path(files['rrd']).resolve()}  (view: rerun {files['rrd']})")
    if "mp4" in files:
        print(f"video:   {Path(files['mp4']).resolve()}")
    return 0


def _replay(args: argparse.Namespace) -> int:
    from ffstwin.sim.recording import load_log

    log = load_log(args.log)
    if args.rerun is None and args.video is None:
        raise FfstwinError("replay: give --rerun FILE.rrd and/or --video FILE.mp4")
    name = log.meta.get("experiment", Path(args.log).stem)
    if args.rerun is not None:
        from ffstwin.visualization.rerun_stream import write_rrd

        signals = {}
        if log.meta.get("ehv_params") is not None and name:
            from ffstwin.sim.scenarios.part_a import experiment_table

            signals = experiment_table(log)
        print(f"rerun: {write_rrd(args.rerun, {name: (log, signals)}).resolve()}")
    if args.video is not None:
        from ffstwin.visualization.video import render_mp4

        camera = args.camera or log.model.cam(0).name
        print(f"video: {render_mp4(log, args.video, camera=camera, slowdown=args.video_slowdown).resolve()}")
    return 0


def _motion(args: argparse.Namespace) -> int:
    from ffstwin.visualization.motion_report import run_motion

    result = run_motion(args.profile, args.out, amplitude=args.amplitude, frequency=args.frequency,
                        rerun_path=args.rerun, video_path=args.video, plots=not args.no_plots)
    m = result["metrics"]
    print(f"motion base, profile {args.profile} -> {Path(args.out).resolve()}")
    print(f"  loop-closure gap max {m['loop_gap_max_m'] * 1e3:.3f} mm, chamber pressures "
          f"{m['pressure_min_pa'] / 1e6:.2f}..{m['pressure_max_pa'] / 1e6:.2f} MPa, final mode {m['final_mode']}")
    if "gain_db" in m:
        print(f"  {m['dof']} {m['frequency_hz']:g} Hz: gain {m['gain_db']:+.2f} dB, phase lag {m['phase_lag_deg']:.2f} deg, "
              f"tracking error {m['tracking_error_percent']:.2f} % of amplitude")
    if "park_time" in m:
        print(f"  parked {m['park_time']:.2f} s after the power loss, landing speed {m['landing_speed_max']:.3f} m/s, "
              f"supply >= {m['supply_pressure_min_pa'] / 1e6:.2f} MPa")
    for key, path in result["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    return 0


def _qtg_motion(args: argparse.Namespace) -> int:
    from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
    from ffstwin.visualization.qtg_report import run_motion_qtg

    dofs = args.dofs.split(",") if args.dofs else None
    for d in dofs or ():
        if d not in DOF_NAMES:
            raise FfstwinError(f"--dofs: unknown DOF {d!r}; use {', '.join(DOF_NAMES)}")
    try:
        freqs = [float(x) for x in args.frequencies.split(",")] if args.frequencies else None
    except ValueError as exc:
        raise FfstwinError(f"--frequencies must be comma-separated numbers in Hz: {exc}") from exc
    if freqs and any(not 0 < f <= 50 for f in freqs):
        raise FfstwinError(f"--frequencies must lie in (0, 50] Hz, got {freqs}")
    r = run_motion_qtg(args.out, dofs, freqs)
    fr = r["frequency_response"]
    print(f"motion QTG -> {Path(args.out).resolve()}/motion_qtg.json, motion_frequency_response.png")
    for dof in fr["gain_db"]:
        gains = ", ".join(f"{f:g} Hz {g:+.1f} dB/{p:.0f} deg" for f, g, p in
                          zip(fr["frequencies_hz"][dof], fr["gain_db"][dof], fr["phase_deg"][dof]))
        f90 = fr["phase_90_frequency_hz"][dof]
        print(f"  {dof:6s} -90 deg at {f90:.2f} Hz | {gains}" if f90 else f"  {dof:6s} | {gains}")
    ta, rp = r["turn_around"], r["repeatability"]
    print(f"  turn-around ({ta['dof']} {ta['frequency_hz']:g} Hz): peak acceleration noise {ta['turnaround_peak_noise']:.3f} "
          f"{ta['unit']} at the reversals, rms {ta['rms_noise']:.3f}")
    print(f"  repeatability ({rp['dof']} {rp['frequency_hz']:g} Hz x{rp['repeats']}): max PRP deviation "
          f"{rp['max_deviation_g']:.4f} g (tolerance 0.05 g): {'PASS' if rp['passed'] else 'FAIL'}")
    return 0


def _analyze_column(args: argparse.Namespace) -> int:
    from ffstwin.visualization.column_analysis_report import analyze_column

    r = analyze_column(args.out)
    print(f"control-loading linear analysis (Appendix B) -> {Path(args.out).resolve()}")
    for name, ms in r["modes"].items():
        print(f"  {name:17s} " + ", ".join(f"{f:.2f} Hz/zeta {z:.3f}" for f, z in ms))
    mg = r["margins"]
    print(f"  linkage resonance sqrt(k a^2 Rb^2 / J): {mg['linkage_frequency_hz']:.2f} Hz")
    for name in ("rigid_open", "compliant_open"):
        m = mg[name]
        print(f"  {name:17s} gain margin {m['gain_margin_db']:.1f} dB at the -180 deg crossing, "
              f"{m['phase_crossover_hz']:.1f} Hz")
    for key, path in r["files"].items():
        print(f"  {key:10s} {Path(path).resolve()}")
    return 0


def _qtg_control_dynamics(args: argparse.Namespace) -> int:
    import json

    from ffstwin.qtg.control_dynamics import analyse_free_response, compare_free_responses, read_response_csv

    ref = analyse_free_response(*read_response_csv(args.reference))
    resp = analyse_free_response(*read_response_csv(args.response))
    result = compare_free_responses(ref, resp)
    print(result.table())
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(result.to_json(), indent=2))
        print(f"json: {Path(args.json).resolve()}")
    return 0 if result.passed else 1


def _column(args: argparse.Namespace) -> int:
    from ffstwin.visualization.column_report import run_column

    r = run_column(args.scheme, args.input, args.linkage, args.out, rerun_path=args.rerun, video_path=args.video,
                   feel=args.feel, plots=not args.no_plots)
    m = r["metrics"]
    print(f"control loading, {args.scheme} follower, {args.input}, {args.linkage} linkage -> {Path(args.out).resolve()}")
    if "loadcell_ring_hz" in m:
        print(f"  load cell rings at {m['loadcell_ring_hz']:.2f} Hz ({m['loadcell_ring_peak_to_peak_n']:.1f} N p-p)")
    if "part60" in m:
        print(f"  time to first zero: model {m['time_to_first_zero_model_s']:.4f} s, column "
              f"{m['time_to_first_zero_column_s']:.4f} s; Part 60 free response: "
              f"{'PASS' if m['part60']['passed'] else 'FAIL'}")
    for key, path in r["files"].items():
        print(f"  {key:8s} {Path(path).resolve()}")
    return 0


def _feel_study(args: argparse.Namespace) -> int:
    import math

    from ffstwin.visualization.feel_study_report import run_end_stop_study

    r = run_end_stop_study(args.sweep, args.out, scheme=args.scheme, plots=not args.no_plots)
    print(f"end-stop feel study, sweep {r['sweep']} -> {Path(args.out).resolve()}")
    print(f"  {'setting':>14s} {'stop':>8s} {'peak load cell [N]':>19s} {'penetration [deg]':>18s} {'rebound [deg]':>14s}")
    for row in r["summary"]:
        v = row["setting"][r["sweep"]]
        print(f"  {v:14.5g} {row['stop']:>8s} {row['peak_loadcell_n']:19.1f} {math.degrees(row['penetration_rad']):18.3f} "
              f"{math.degrees(row['rebound_rad']):14.3f}")
    for key, path in r["files"].items():
        print(f"  {key:6s} {Path(path).resolve()}")
    return 0


def _analyze_linkage(args: argparse.Namespace) -> int:
    from ffstwin.sim.scenarios.linkage import identify_linkage_from_chirp

    r = identify_linkage_from_chirp(args.out, duration=args.duration)
    print(f"linkage identification from a {r['duration']:g} s valve chirp -> {Path(args.out).resolve()}")
    print(f"  k = {r['stiffness']:.4g} N/m (model {r['model_stiffness']:.4g}, {r['stiffness_error_percent']:+.2f} %)")
    print(f"  c = {r['damping']:.4g} N s/m (model {r['model_damping']:.4g}, {r['damping_error_percent']:+.2f} %)")
    print(f"  resonance {r['resonance_hz']:.2f} Hz, damping ratio {r['damping_ratio']:.3f}, {r['points']} coherent points")
    for key, path in r["files"].items():
        print(f"  {key:6s} {Path(path).resolve()}")
    return 0


def _no_plots_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--no-plots", action="store_true", help="write no PNG plots (CSV, metrics, logs only: for sweeps)")


def build_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="ffstwin", description=__doc__)
    sub = p.add_subparsers(dest="command", required=True)
    a = sub.add_parser("part-a", help="reproduce thesis Part A (EHV + position servo, Figs 12-16)")
    a.add_argument("--out", required=True, help="output directory")
    a.add_argument("--experiments", help="comma-separated subset (default: all)")
    a.add_argument("--rerun", help="write a rerun recording (.rrd)")
    a.add_argument("--video", help="write a headless MP4 replay")
    a.add_argument("--video-experiment", default="position_step_pid")
    a.add_argument("--video-slowdown", type=float, default=10.0, help="video seconds per simulated second")
    _no_plots_option(a)
    a.set_defaults(func=_part_a)
    mo = sub.add_parser("motion", help="run the hydraulic motion base on a profile")
    mo.add_argument("--profile", required=True,
                    help="engage, sine-<dof> (surge/sway/heave/roll/pitch/yaw), envelope, power-loss")
    mo.add_argument("--out", required=True)
    mo.add_argument("--amplitude", type=float, help="sine amplitude [m or rad] (default 10 %% of the excursion)")
    mo.add_argument("--frequency", type=float, help="sine frequency [Hz] (default 0.5)")
    mo.add_argument("--rerun")
    mo.add_argument("--video")
    _no_plots_option(mo)
    mo.set_defaults(func=_motion)
    q = sub.add_parser("qtg", help="qualification-style tests")
    qsub = q.add_subparsers(dest="qtg_command", required=True)
    qm = qsub.add_parser("motion", help="motion system frequency response, turn-around, repeatability")
    qm.add_argument("--out", required=True)
    qm.add_argument("--dofs", help="comma-separated DOFs (default all six)")
    qm.add_argument("--frequencies", help="comma-separated frequencies in Hz (default 0.1-20 Hz, 11 points)")
    qm.set_defaults(func=_qtg_motion)
    qc = qsub.add_parser("control-dynamics", help="Part 60 free-response check of a control against reference data")
    qc.add_argument("--reference", required=True, help="CSV with columns t,position (airplane or model)")
    qc.add_argument("--response", required=True, help="CSV with columns t,position (simulator)")
    qc.add_argument("--json", help="write the result (with an overall boolean 'passed') here")
    qc.set_defaults(func=_qtg_control_dynamics)
    co = sub.add_parser("column", help="run the elevator control-loading twin")
    co.add_argument("--scheme", choices=("position", "velocity", "digital", "lqr"), default="velocity")
    co.add_argument("--input", choices=("trim-step", "pilot-step", "release"), default="release")
    co.add_argument("--linkage", choices=("compliant", "rigid"), default="compliant")
    co.add_argument("--feel", choices=("eq24", "forward-aft"), default="eq24",
                    help="Eq 24/25 model, or the forward/aft-mass model with breakout, friction and stops")
    co.add_argument("--out", required=True)
    co.add_argument("--rerun")
    co.add_argument("--video")
    _no_plots_option(co)
    co.set_defaults(func=_column)
    fs = sub.add_parser("feel-study", help="control-feel studies on the column twin")
    fssub = fs.add_subparsers(dest="study", required=True)
    es = fssub.add_parser("end-stop", help="push the column into its end stop, per setting")
    es.add_argument("--sweep", required=True,
                    help="NAME=v1,v2,... with NAME a contact-stop (stop_timeconst, stop_dampratio, stop_width) "
                         "or model-stop (hard_stop_stiffness, hard_stop_damping, hard_stop_angle) parameter")
    es.add_argument("--scheme", choices=("position", "velocity", "digital", "lqr"), default="velocity")
    es.add_argument("--out", required=True)
    _no_plots_option(es)
    es.set_defaults(func=_feel_study)
    an = sub.add_parser("analyze", help="linear analyses")
    ansub = an.add_subparsers(dest="analyze_command", required=True)
    ac = ansub.add_parser("column", help="Appendix B state-space models of the elevator control-loading channel")
    ac.add_argument("--out", required=True)
    ac.set_defaults(func=_analyze_column)
    al = ansub.add_parser("linkage", help="identify the linkage k and c from a chirp run of the column twin")
    al.add_argument("--out", required=True)
    al.add_argument("--duration", type=float, default=8.0)
    al.set_defaults(func=_analyze_linkage)
    r = sub.add_parser("replay", help="replay a state log (.npz) to rerun and/or MP4 without re-simulating")
    r.add_argument("log")
    r.add_argument("--rerun")
    r.add_argument("--video")
    r.add_argument("--camera")
    r.add_argument("--video-slowdown", type=float, default=10.0)
    r.set_defaults(func=_replay)
    return p


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except FfstwinError as err:
        print(f"ffstwin: error: {err}", file=sys.stderr)
        rec = getattr(err, "recording", None)
        if rec:
            print(f"ffstwin: the state log up to the failure is in {rec}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
