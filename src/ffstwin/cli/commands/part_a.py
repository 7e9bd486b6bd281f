"""``ffstwin part-a``: thesis Part A reproduced (the EHV and the position servo, Figs
12-16), its parser and its job; the run is :mod:`ffstwin.cli.part_a`'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError, only_with
from ffstwin.cli.options import (
    DEFAULT_VIDEO_SLOWDOWN,
    add_output_options,
    check_outputs,
    video_slowdown,
)

__all__ = ["add_parser", "part_a"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``part-a`` to ``sub``."""
    a = sub.add_parser("part-a", help="reproduce thesis Part A (EHV + position servo, Figs 12-16)")
    a.add_argument("--out", required=True, help="output directory")
    a.add_argument("--experiments", help="comma-separated subset (default: all)")
    add_output_options(a)
    a.add_argument(
        "--video-experiment", help="the experiment the video shows (default position_step_pid)"
    )
    a.add_argument(
        "--video-slowdown",
        type=float,
        help=f"video seconds per simulated second (default {DEFAULT_VIDEO_SLOWDOWN:g})",
    )
    a.set_defaults(func=part_a)


def part_a(args: argparse.Namespace) -> int:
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
        video_slowdown(args.video_slowdown, EXPERIMENTS[shown].duration, f"experiment {shown}")
        if args.video is not None
        else DEFAULT_VIDEO_SLOWDOWN
    )
    check_outputs(args)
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
