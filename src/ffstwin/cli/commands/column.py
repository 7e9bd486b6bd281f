"""``ffstwin column``: the elevator control-loading twin, its parser and its job; the run is
:mod:`ffstwin.cli.column`'s. Its free-response figures' format (:func:`seconds`,
:func:`deviation`) is shared with ``qtg control-free``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError
from ffstwin.cli.options import add_output_options, check_outputs

__all__ = ["add_parser", "column", "deviation", "seconds"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``column`` to ``sub``."""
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
    add_output_options(co)
    co.set_defaults(func=column)


def column(args: argparse.Namespace) -> int:
    from ffstwin.cli.column import run_column

    scale = check.number("--position-gain-scale", args.position_gain_scale, "", 0.0, 100.0,
                         low_open=True)  # fmt: skip
    if args.feel != "eq24" and args.input in ("trim-follow", "autopilot-override", "pull-up"):
        raise ArgumentError(f"--input {args.input} runs with --feel eq24 only")
    check_outputs(args)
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
    print_host(m.get("host"))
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
            f"  free response ({fr['kind']}): {label} model {seconds(model)}, column "
            f"{seconds(column)}{deviation(model, column)}; from the release model "
            f"{seconds(fr[f'{since}_model_s'])}, column {seconds(fr[f'{since}_column_s'])}"
            f"{deviation(fr[f'{since}_model_s'], fr[f'{since}_column_s'])}; overshoot model "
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


def print_host(h: dict | None) -> None:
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


def seconds(v: float | None) -> str:
    return "none" if v is None else f"{v:.4f} s"


def deviation(ref: float | None, value: float | None) -> str:
    return "" if ref is None or value is None or ref == 0 else f" ({(value - ref) / ref:+.1%})"
