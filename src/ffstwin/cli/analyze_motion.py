"""``ffstwin analyze motion``: the motion base linearised at its operating points, the
closed-loop modes per DOF and the linear frequency response (``--design``: the servo search
of :mod:`ffstwin.sim.motion.servo_design` first)."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

from ffstwin.sim.motion.run import MotionBaseConfig
from ffstwin.sim.motion.servo_design import DesignTargets, cost, design, evaluate

__all__ = ["analyze_motion"]


def analyze_motion(out: str | Path, search: bool = False, evaluations: int = 200, log=print):
    """Write ``motion_modes.json`` (and ``servo_design.json`` with ``search``) into ``out``;
    returns the JSON content."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cfg = MotionBaseConfig()
    targets = DesignTargets()
    result: dict = {}
    if search:

        def progress(c, servo):
            log(
                f"  cost {c:+.3f}: KP {servo.position_gain:.3f} A/m, KDP "
                f"{servo.pressure_gain:.3g} A/Pa above "
                f"{servo.pressure_highpass / (2 * math.pi):.3f} Hz, KV "
                f"{servo.velocity_gain:.4f} A s/m, KA {servo.acceleration_gain:.3g} A s^2/m"
            )

        servo, c = design(cfg, targets, evaluations, progress)
        cfg = dataclasses.replace(cfg, servo=servo)
        result["design"] = {"cost": c, "servo": dataclasses.asdict(servo)}
        (out / "servo_design.json").write_text(json.dumps(result["design"], indent=2))
    points = evaluate(cfg)
    result["servo"] = dataclasses.asdict(cfg.servo)
    result["targets"] = dataclasses.asdict(targets)
    result["cost"] = cost(points, targets)
    result["operating_points"] = [p.to_json() for p in points]
    result["files"] = {"modes": str(out / "motion_modes.json")}
    (out / "motion_modes.json").write_text(json.dumps(result, indent=2))
    return result
