"""``ffstwin analyze``: the linear analyses (``column``, ``motion``, ``linkage``), their parsers and
jobs; the analyses are :mod:`ffstwin.cli.analyze_column`'s, :mod:`ffstwin.cli.analyze_motion`'s
and :mod:`ffstwin.sim.scenarios.linkage`'s.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError, only_with

__all__ = ["add_parser", "analyze_column", "analyze_linkage", "analyze_motion"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``analyze`` group and its analyses to ``sub``."""
    an = sub.add_parser("analyze", help="linear analyses")
    ansub = an.add_subparsers(dest="analyze_command", required=True)
    ac = ansub.add_parser(
        "column", help="Appendix B state-space models of the elevator control-loading channel"
    )
    ac.add_argument("--out", required=True)
    ac.set_defaults(func=analyze_column)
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
    am.set_defaults(func=analyze_motion)
    al = ansub.add_parser(
        "linkage", help="identify the linkage k and c from a chirp run of the column twin"
    )
    al.add_argument("--out", required=True)
    al.add_argument(
        "--duration", type=float, default=8.0, help="chirp length in [2, 120] s (default 8)"
    )
    al.set_defaults(func=analyze_linkage)
    ansub.metavar = "{" + ",".join(ansub.choices) + "}"


def analyze_column(args: argparse.Namespace) -> int:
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


def analyze_motion(args: argparse.Namespace) -> int:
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


def analyze_linkage(args: argparse.Namespace) -> int:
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
