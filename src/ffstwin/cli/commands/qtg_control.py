"""``ffstwin qtg control-dynamics``, ``control-static`` and ``control-free``: the Part 60
control-loading checks, their parsers and jobs; the runs are :mod:`ffstwin.cli.qtg_control`'s.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.commands.column import deviation, seconds
from ffstwin.errors import ScenarioError

__all__ = ["add_parsers", "qtg_control_dynamics", "qtg_control_free", "qtg_control_static"]


def add_parsers(qsub: argparse._SubParsersAction) -> None:
    """Add ``control-dynamics``, ``control-static`` and ``control-free`` to the ``qtg``
    group's ``qsub``."""
    qc = qsub.add_parser(
        "control-dynamics", help="Part 60 free-response check of a control against reference data"
    )
    qc.add_argument(
        "--reference", required=True, help="CSV with columns t,position (airplane or model)"
    )
    qc.add_argument("--response", required=True, help="CSV with columns t,position (simulator)")
    qc.add_argument("--json", help="write the result (with an overall boolean 'passed') here")
    qc.set_defaults(func=qtg_control_dynamics)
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
    qs.set_defaults(func=qtg_control_static)
    qf = qsub.add_parser(
        "control-free",
        help="Part 60 free response of every follower on both linkages, as a table",
    )
    qf.add_argument("--out", required=True)
    qf.add_argument(
        "--schemes",
        help="comma-separated followers (default all: position, velocity, digital, lqr, mrac)",
    )
    qf.set_defaults(func=qtg_control_free)


def qtg_control_dynamics(args: argparse.Namespace) -> int:
    import json

    from ffstwin.qtg.control_dynamics import compare_free_responses

    check.input_file("--reference", args.reference)
    check.input_file("--response", args.response)
    if args.json is not None:
        check.output_file("--json", args.json)
    result = compare_free_responses(
        free_response("--reference", args.reference), free_response("--response", args.response)
    )
    print(result.table())
    if args.json is not None:
        Path(args.json).write_text(json.dumps(result.to_json(), indent=2))
        print(f"json: {Path(args.json).resolve()}")
    return 0 if result.passed else 1


def free_response(option: str, path: str):
    from ffstwin.qtg.control_dynamics import analyse_free_response, read_response_csv

    try:
        return analyse_free_response(*read_response_csv(path))
    except ScenarioError as err:
        raise ScenarioError(f"{option}: {err}") from None


def qtg_control_static(args: argparse.Namespace) -> int:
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


def qtg_control_free(args: argparse.Namespace) -> int:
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
            f"{seconds(model):>8s} {seconds(column):>8s} {deviation(model, column):>7s} "
            f"{seconds(rel_column):>13s} {deviation(rel_model, rel_column):>7s} "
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
