"""``ffstwin qtg motion``: frequency response (Bode, steady state, two amplitudes), transport
delay, turn-around and repeatability, as JSON + PNG + the fitted time histories (npz)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from ffstwin.qtg.motion_frequency_response import GRID, design_targets, frequency_response
from ffstwin.qtg.motion_tests import leg_balance, repeatability, transport_delay, turn_around
from ffstwin.visualization.qtg_plots import plot_bode

__all__ = ["run_motion_qtg"]


def run_motion_qtg(out: str | Path, dofs=None, frequencies=None,
                   actuators: str = "hydraulic") -> dict:  # fmt: skip
    """The motion QTG of the base on ``actuators`` into ``out`` (module doc)."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
    from ffstwin.sim.motion.run import MotionBaseConfig

    config = MotionBaseConfig(actuators=actuators)
    histories: dict = {}
    fr = frequency_response(dofs or DOF_NAMES, frequencies or GRID, config, histories=histories)
    result = {
        "actuators": actuators,
        "frequency_response": fr.to_json(),
        "targets": design_targets(fr),
        "transport_delay": {d: transport_delay(d, config=config) for d in (dofs or DOF_NAMES)},
        "leg_balance": leg_balance(config=config),
        "turn_around": turn_around(config=config),
        "repeatability": repeatability(config=config),
        "files": {
            "json": str(out / "motion_qtg.json"),
            "plot": str(out / "motion_frequency_response.png"),
            "histories": str(out / "motion_frequency_response.npz"),
        },
    }
    np.savez_compressed(out / "motion_frequency_response.npz", **histories)
    (out / "motion_qtg.json").write_text(json.dumps(result, indent=2))
    plot_bode(fr, out / "motion_frequency_response.png")
    return result
