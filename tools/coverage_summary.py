"""Branch coverage per subpackage from the ``.coverage`` data ``make coverage`` wrote.

    python tools/coverage_summary.py [--json out/coverage.json]

Each figure is coverage.py's total for the subpackage's files: (lines run + branch arcs taken)
/ (lines + arcs). The issue-12 targets (>= 90 %) are marked. The compiled kernels run inside
the native library, where coverage.py cannot see them; their lines count as missed unless a
test calls them as Python.
"""

from __future__ import annotations

import argparse
import io
import json
from pathlib import Path

import coverage

GROUPS = {
    "sim/actuators": "*/ffstwin/sim/actuators/*",
    "sim/actuators/hydraulic": "*/ffstwin/sim/actuators/hydraulic/*",
    "sim/native": "*/ffstwin/sim/native/*",
    "sim (the rest)": "*/ffstwin/sim/*",
    "controllers": "*/ffstwin/controllers/*",
    "washout": "*/ffstwin/washout/*",
    "qtg": "*/ffstwin/qtg/*",
    "mjcf": "*/ffstwin/mjcf/*",
    "visualization": "*/ffstwin/visualization/*",
    "cli": "*/ffstwin/cli/*",
    "all": "*/ffstwin/*",
}
TARGETS = {"sim/actuators": 90.0, "qtg": 90.0, "controllers": 90.0, "washout": 90.0}


def summary(data_file: str = ".coverage") -> dict[str, float]:
    cov = coverage.Coverage(data_file=data_file)
    cov.load()
    out = {}
    for name, pattern in GROUPS.items():
        omit = None
        if name == "sim (the rest)":
            omit = [
                GROUPS["sim/actuators"],
                GROUPS["sim/actuators/hydraulic"],
                GROUPS["sim/native"],
            ]
        out[name] = cov.report(include=[pattern], omit=omit, file=io.StringIO())
    return out


def main() -> None:
    a = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    a.add_argument("--json")
    args = a.parse_args()
    figures = summary()
    for name, percent in figures.items():
        target = TARGETS.get(name)
        mark = "" if target is None else ("  (target >= 90 %: met)" if percent >= target
                                          else "  (target >= 90 %: NOT met)")  # fmt: skip
        print(f"  {name:16s} {percent:5.1f} %{mark}")
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps(figures, indent=2))


if __name__ == "__main__":
    main()
