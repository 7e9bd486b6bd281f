"""Designing the jack servo on the linearised motion base, and judging a design.

Method (reproduced by ``ffstwin analyze motion --design``):

1. the twin is linearised (:class:`~ffstwin.sim.motion.linear.MotionLinearModel`) at three
   operating points: holding at neutral, and heaving slowly at 0.03 and 0.1 m/s (the valve
   spools open beyond their clearance region, the flow gain a moving jack sees);
2. per point: the closed-loop modes (every complex pole pair up to a quarter of the physics
   rate), and, at the moving points, the pose frequency response of each DOF 0.1-20 Hz through
   the command low-pass, servos and base (its peak, its largest deviation from 0 dB to 2 Hz,
   its phase lag at 1 Hz);
3. Nelder-Mead over the logarithms of (KP, KDP, pressure high-pass corner, KV, KA) maximises
   the smallest damping ratio of the modes up to 40 Hz over the three points (counted up to
   0.3, with a steep penalty below ``min_damping``), with penalties for a peak above
   ``peak_db``, a deviation above ``flat_db``, a lag above ``lag_deg`` and a mode above 40 Hz
   decaying slower than ``min_decay``.

The result is confirmed on the nonlinear twin by ``ffstwin qtg motion`` (steady-state sines
at the QTG amplitudes) and by the ring-down of a force pulse (``tests/test_motion_servo_design``).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ffstwin.controllers.jack_servo import JackServoParams
from ffstwin.errors import RunInterrupted
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.sim.motion.linear import MotionLinearModel, NamedMode
from ffstwin.sim.motion.run import MotionBaseConfig

__all__ = ["DesignTargets", "OperatingPoint", "evaluate", "cost", "design", "OPERATING_POINTS"]

OPERATING_POINTS = (0.0, 0.03, 0.1)  # m/s of heave at which the base is linearised
FREQUENCIES = np.geomspace(0.1, 20.0, 30)  # Hz
MODE_BAND = 40.0  # Hz: the oil-column and loop modes; above it the valve's, judged by decay


@dataclass(frozen=True)
class DesignTargets:
    """What the design aims for (the motion-system targets, with margins for the twin)."""

    min_damping: float = 0.22  # of every mode up to MODE_BAND
    peak_db: float = 2.2  # largest closed-loop gain, 0.1-20 Hz (target +3 dB on the twin)
    flat_db: float = 0.7  # largest |gain| to 2 Hz (target 1 dB)
    lag_deg: float = 7.0  # phase lag at 1 Hz (target 10 deg)
    min_decay: float = 60.0  # 1/s: -Re(s) of every mode above MODE_BAND


@dataclass(frozen=True)
class OperatingPoint:
    """The linear model's verdict at one heave velocity."""

    heave_velocity: float  # m/s
    modes: tuple[NamedMode, ...]
    peak_db: dict[str, tuple[float, float]]  # dof -> (gain [dB], frequency [Hz])
    flat_db: dict[str, float]  # dof -> largest |gain| to 2 Hz [dB]
    lag_deg: dict[str, float]  # dof -> phase lag at 1 Hz [deg]

    @property
    def min_damping(self) -> float:
        return min((m.damping for m in self.modes if m.frequency <= MODE_BAND), default=1.0)

    @property
    def min_decay(self) -> float:
        return min((m.decay_rate for m in self.modes if m.frequency > MODE_BAND), default=math.inf)

    def to_json(self) -> dict:
        return {
            "heave_velocity_m_s": self.heave_velocity,
            "min_damping_to_40hz": self.min_damping,
            "min_decay_above_40hz_per_s": self.min_decay,
            "modes": [dataclasses.asdict(m) for m in self.modes],
            "peak_db": {d: {"gain_db": g, "frequency_hz": f} for d, (g, f) in self.peak_db.items()},
            "flat_to_2hz_db": self.flat_db,
            "lag_at_1hz_deg": self.lag_deg,
        }


def _point(config: MotionBaseConfig, velocity: float) -> OperatingPoint:
    lm = MotionLinearModel(config, heave_velocity=velocity)
    peak, flat, lag = {}, {}, {}
    for dof in DOF_NAMES:
        h = lm.frequency_response(dof, FREQUENCIES)
        g = 20 * np.log10(np.abs(h))
        ph = np.degrees(np.unwrap(np.angle(h)))
        k = int(np.argmax(g))
        peak[dof] = (float(g[k]), float(FREQUENCIES[k]))
        flat[dof] = float(np.abs(g[FREQUENCIES <= 2.0 + 1e-9]).max())
        lag[dof] = float(-np.interp(0.0, np.log(FREQUENCIES), ph))
    return OperatingPoint(velocity, tuple(lm.modes(0.5, 0.25 / lm.dt)), peak, flat, lag)


def evaluate(config: MotionBaseConfig | None = None, points=OPERATING_POINTS):
    """The linear verdict of ``config``'s servo at each operating point."""
    cfg = config or MotionBaseConfig()
    return [_point(cfg, v) for v in points]


def cost(points: list[OperatingPoint], targets: DesignTargets) -> float:
    """The design objective (lower is better; see the module doc)."""
    moving = [p for p in points if p.heave_velocity != 0.0]
    z = min(p.min_damping for p in points)
    peak = max(g for p in moving for g, _ in p.peak_db.values())
    flat = max(v for p in moving for v in p.flat_db.values())
    lag = max(v for p in moving for v in p.lag_deg.values())
    decay = min(p.min_decay for p in points)
    return (
        -min(z, 0.3)
        + 4.0 * max(0.0, targets.min_damping - z)
        + 0.3 * max(0.0, peak - targets.peak_db)
        + 1.0 * max(0.0, flat - targets.flat_db)
        + 0.2 * max(0.0, lag - targets.lag_deg)
        + 0.01 * max(0.0, targets.min_decay - decay)
    )


def design(
    config: MotionBaseConfig | None = None,
    targets: DesignTargets | None = None,
    evaluations: int = 200,
    progress=None,
) -> tuple[JackServoParams, float]:
    """Nelder-Mead from ``config``'s servo; returns the best servo found and its cost.

    ``progress(cost, servo)`` is called at each improvement.
    """
    from scipy.optimize import minimize

    cfg = config or MotionBaseConfig()
    targets = targets or DesignTargets()
    s0 = cfg.servo
    best: list = [math.inf, s0]

    def servo_of(x) -> JackServoParams:
        kp, kdp, hp, kv, ka = np.exp(x)
        return dataclasses.replace(
            s0,
            position_gain=float(kp),
            pressure_gain=float(kdp),
            pressure_highpass=float(2 * math.pi * hp),
            velocity_gain=float(kv),
            acceleration_gain=float(ka),
        )

    def objective(x) -> float:
        try:
            servo = servo_of(x)
            c = cost(evaluate(dataclasses.replace(cfg, servo=servo)), targets)
        except RunInterrupted:  # a Ctrl-C: the search stops
            raise
        except Exception:  # a gain set the twin cannot hold: the worst cost  # noqa: BLE001
            return 10.0
        c = c if math.isfinite(c) else 10.0
        if c < best[0]:
            best[:] = [c, servo]
            if progress is not None:
                progress(c, servo)
        return c

    start = (
        s0.position_gain,
        s0.pressure_gain,
        s0.pressure_highpass / (2 * math.pi),
        s0.velocity_gain,
        s0.acceleration_gain,
    )
    x0 = np.log([max(v, 1e-12) for v in start])  # a gain of 0 starts at a tiny one
    minimize(objective, x0, method="Nelder-Mead", options={"maxfev": evaluations, "xatol": 0.01})
    return best[1], best[0]
