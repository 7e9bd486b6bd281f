"""``ffstwin qtg motion``: frequency response (Bode), turn-around and repeatability, as JSON +
PNG."""

from __future__ import annotations

import json
from pathlib import Path

from ffstwin.qtg.motion_tests import (
    FREQUENCIES,
    frequency_response,
    repeatability,
    turn_around,
)
from ffstwin.visualization.qtg_plots import plot_bode

__all__ = ["run_motion_qtg"]


def run_motion_qtg(out: str | Path, dofs=None, frequencies=None) -> dict:
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    from ffstwin.mjcf.stewart_kinematics import DOF_NAMES

    fr = frequency_response(dofs or DOF_NAMES, frequencies or FREQUENCIES)
    result = {
        "frequency_response": fr.to_json(),
        "turn_around": turn_around(),
        "repeatability": repeatability(),
    }
    (out / "motion_qtg.json").write_text(json.dumps(result, indent=2))
    plot_bode(fr, out / "motion_frequency_response.png")
    return result
