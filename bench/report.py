"""Shared output of the benchmarks: the result table, the machine facts and the JSON file."""

from __future__ import annotations

import json
import platform
from pathlib import Path

import mujoco
import numpy as np

__all__ = ["machine", "print_rows", "write_json"]


def machine() -> dict:
    return {"python": platform.python_version(), "mujoco": mujoco.__version__, "numpy": np.__version__,
            "processor": platform.processor() or platform.machine()}


def print_rows(rows: dict[str, dict]) -> None:
    """One line per variant: us/step, steps/s, real-time factor."""
    width = max(len(n) for n in rows) + 2
    print(f"{'variant':{width}s} {'us/step':>9s} {'steps/s':>10s} {'x real time':>12s}")
    for name, row in rows.items():
        print(f"{name:{width}s} {row['us_per_step']:9.3f} {1e6 / row['us_per_step']:10.0f} "
              f"{row['real_time_factor']:12.1f}")


def write_json(path: Path | None, result: dict) -> None:
    if path:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(result, indent=2))
        print(f"json: {path}")
