"""``ffstwin feel-study``: the control-feel studies on the column twin (``end-stop``), their
parser and job; the study is :mod:`ffstwin.cli.feel_study`'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError
from ffstwin.cli.options import add_output_options

__all__ = ["add_parser", "feel_study"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``feel-study`` group and its studies to ``sub``."""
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
    add_output_options(es, video=False)
    es.set_defaults(func=feel_study)
    fssub.metavar = "{" + ",".join(fssub.choices) + "}"


def feel_study(args: argparse.Namespace) -> int:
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
