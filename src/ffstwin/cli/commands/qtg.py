"""``ffstwin qtg``: the qualification-style tests, the group's parser and the motion ones' jobs
(``motion``, ``omct``, ``report``); the control-loading ones are
:mod:`ffstwin.cli.commands.qtg_control`'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError
from ffstwin.cli.commands import qtg_control
from ffstwin.cli.options import check_preset

__all__ = ["add_parser", "qtg_motion", "qtg_omct", "qtg_report"]

MAX_QTG_FREQUENCIES = 40  # each frequency is a steady-state sine run per DOF and amplitude


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``qtg`` group and its tests to ``sub``."""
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
    qm.add_argument(
        "--actuators",
        choices=("hydraulic", "electric"),
        default="hydraulic",
        help="the motion base's jacks (default hydraulic)",
    )
    qm.set_defaults(func=qtg_motion)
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
    qo.set_defaults(func=qtg_omct)
    qtg_control.add_parsers(qsub)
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
        "--actuators",
        choices=("hydraulic", "electric"),
        default="hydraulic",
        help="the motion base's jacks for the motion sections and the OMCT (default "
        "hydraulic; the control sections run on the column's hydraulic loader)",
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
    qr.set_defaults(func=qtg_report)
    qsub.metavar = "{" + ",".join(qsub.choices) + "}"


def qtg_motion(args: argparse.Namespace) -> int:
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
    r = run_motion_qtg(args.out, dofs, freqs, args.actuators)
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
            + (
                f"min chamber pressure {q['min_chamber_pressure_pa'] / 1e6:.1f} MPa"
                if q["min_chamber_pressure_pa"] is not None
                else "no chambers (electric jacks)"
            )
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
        load, key = (("jack force", "jack_force") if "jack_force_amplitude_spread_percent" in lb
                     else ("p_A - p_B", "pressure_difference"))  # fmt: skip
        print(
            f"  leg balance ({lb['dof']} {lb['frequency_hz']:g} Hz): extensions within "
            f"{lb['extension_amplitude_spread_percent']:.3f} % and "
            f"{lb['extension_phase_spread_deg']:.3f} deg, {load} within "
            f"{lb[f'{key}_amplitude_spread_percent']:.3f} % of the mean"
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


def qtg_omct(args: argparse.Namespace) -> int:
    from ffstwin.cli.qtg_omct import run_omct, summary_lines

    check_preset(args.preset)
    check.output_dir("--out", args.out)
    r = run_omct(args.out, args.preset, args.washout, twin=not args.no_twin)
    print(f"OMCT ({args.washout} washout, preset {args.preset}) -> {Path(args.out).resolve()}")
    print("  gain/phase [deg] at 0.1, 1 and 15.85 rad/s (units per response in omct.json):")
    for line in summary_lines(r):
        print(line)
    for key, path in r["files"].items():
        print(f"  {key:6s} {Path(path).resolve()}")
    return 0


def qtg_report(args: argparse.Namespace) -> int:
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
    print(f"QTG report (follower gain x{follower:g}, servo KP x{servo:g}, {args.actuators} "
          f"jacks) -> {Path(args.out).resolve()}", flush=True)  # fmt: skip

    def progress(name: str, result: dict | None) -> None:
        if result is None:
            print(f"  {name} ...", end="", flush=True)
        else:
            word = "PASS" if result["passed"] else "FAIL"
            print(f" {word} ({result['wall_s']:.1f} s)", flush=True)

    r = run_qtg_report(args.out, follower, servo, sections, progress, workers=args.workers,
                       cluster=args.cluster, actuators=args.actuators)  # fmt: skip
    print_summary(r["report"], r["files"])
    return 0 if r["report"]["passed"] else 1
