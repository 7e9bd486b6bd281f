"""``ffstwin run``: the composed twin on a scenario, its parser and its job; the run is
:mod:`ffstwin.cli.run`'s.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``run`` to ``sub``."""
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
    ru.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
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
