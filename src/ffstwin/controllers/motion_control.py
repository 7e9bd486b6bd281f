"""Motion control module (thesis section 9.5, Fig 28): from cue pose to jack commands.

Runs at the motion rate (an integer multiple of the physics step). Each tick:

1. **mode logic**: ``settled`` (on the bottom cushions) -> ``engaging`` (a smooth
   quintic lift to neutral over ``engage_time``) -> ``neutral`` -> cueing inputs faded in
   over ``fade_time`` -> ... ``parking`` (a controlled descent at ``park_speed`` to the
   cushions) -> ``settled``. :meth:`power_loss` / :meth:`emergency_stop` fade the cue out
   at once and park on the accumulator's pressure;
2. **low-pass** of the faded cue (2nd order, ``lowpass_frequency``), against stepping from a
   host running slower than the motion rate;
3. **geometric transformation**: inverse kinematics to six jack extensions;
4. **leg limits**: a smooth end-of-stroke cushion (soft limit over ``cushion_length`` that
   never passes ``stroke/2 - stop_margin``), then per-leg velocity and acceleration limits.

Outputs are jack extensions from mid-stroke [m] and their rates [m/s] for the jack servos.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ffstwin.errors import FfstwinError
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.controllers.motion_kernels import cushion, leg_extensions, limit_legs
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.validation import check_range

__all__ = ["MotionControlParams", "MotionControl", "MODES", "quintic"]

MODES = ("settled", "engaging", "neutral", "parking")


@dataclass(frozen=True)
class MotionControlParams:
    """Limits and timing of the motion control module (SI)."""

    engage_time: float = 5.0  # s
    fade_time: float = 2.0  # s
    park_speed: float = 0.10  # m/s of jack retraction
    lowpass_frequency: float = 2 * math.pi * 30.0  # rad/s
    lowpass_damping: float = 0.7
    leg_velocity_limit: float = 0.9  # m/s
    leg_acceleration_limit: float = 8.0  # m/s^2 (0.8 g: the base is rated for 0.6 g)
    cushion_length: float = 0.10  # m
    stop_margin: float = 0.02  # m from the end stop the command never passes

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "engage_time", self.engage_time, "s", 0.0, 600.0, low_open=True)
        check_range(o, "fade_time", self.fade_time, "s", 0.0, 600.0, low_open=True)
        check_range(o, "park_speed", self.park_speed, "m/s", 0.0, 2.0, low_open=True)
        check_range(o, "lowpass_frequency", self.lowpass_frequency, "rad/s", 0.0, 1e4, low_open=True)
        check_range(o, "lowpass_damping", self.lowpass_damping, "-", 0.0, 5.0, low_open=True)
        check_range(o, "leg_velocity_limit", self.leg_velocity_limit, "m/s", 0.0, 10.0, low_open=True)
        check_range(o, "leg_acceleration_limit", self.leg_acceleration_limit, "m/s^2", 0.0, 1000.0, low_open=True)
        check_range(o, "cushion_length", self.cushion_length, "m", 0.0, 1.0, low_open=True)
        check_range(o, "stop_margin", self.stop_margin, "m", 0.0, 1.0)


def quintic(s: float) -> float:
    """Smooth 0 -> 1 step with zero rate and acceleration at both ends, s in [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


class MotionControl:
    """Stateful motion control module; call :meth:`update` once per motion tick.

    Args:
        geometry: the base; params: limits; dt: motion tick [s];
        start_mode: "settled" (on the cushions) or "neutral" (already engaged).
        initial_extension: the jacks' present extensions [m] (default: the mode's nominal).
    """

    def __init__(self, geometry: StewartGeometry, params: MotionControlParams | None = None, dt: float = 2e-3,
                 start_mode: str = "settled", initial_extension=None):
        if start_mode not in ("settled", "neutral"):
            raise FfstwinError(f"MotionControl start_mode must be 'settled' or 'neutral', got {start_mode!r}")
        self.geometry = geometry
        self.params = params or MotionControlParams()
        self.dt = check_range(type(self).__name__, "dt", dt, "s", 0.0, 0.1, low_open=True)
        self.half = geometry.jack_stroke / 2
        self.neutral_length = geometry.neutral_leg_length
        self.bottom = -self.half + self.params.stop_margin
        self.mode = start_mode
        if initial_extension is not None:
            # start from where the jacks are (e.g. resting on their stops), never with a jump
            self.extension = np.array(initial_extension, dtype=float).reshape(6)
        else:
            self.extension = np.full(6, self.bottom) if start_mode == "settled" else np.zeros(6)
        self.rate = np.zeros(6)
        self.extension = np.ascontiguousarray(self.extension, dtype=float)
        self._mode_time = 0.0
        self._fade = 0.0
        self._fade_target = 0.0
        self._lp = np.zeros((2, 6))  # low-pass state (value, rate) of the pose
        self._target = np.zeros(6)
        self._platform = np.ascontiguousarray(geometry.platform_anchors)
        self._base = np.ascontiguousarray(geometry.base_anchors)
        self._neutral = np.ascontiguousarray(geometry.neutral_leg_length)
        self._engage_from = self.extension.copy()
        self.power_lost = False

    # -- commands ---------------------------------------------------------------------------
    def engage(self) -> None:
        if self.mode == "settled":
            self._set_mode("engaging")
            self._engage_from = self.extension.copy()

    def fade_in(self) -> None:
        """Fade the cue in (from now if engaged, else once neutral is reached)."""
        self._fade_target = 1.0

    def fade_out(self) -> None:
        self._fade_target = 0.0

    def park(self) -> None:
        """Fade out and descend to the cushions at ``park_speed``."""
        self._fade_target = 0.0
        if self.mode != "settled":
            self._set_mode("parking")

    def power_loss(self) -> None:
        """Hydraulic power lost: drop the cue and park on the accumulator."""
        self.power_lost = True
        self._fade = 0.0
        self.park()

    emergency_stop = power_loss

    def _set_mode(self, mode: str) -> None:
        self.mode = mode
        self._mode_time = 0.0

    @property
    def fade(self) -> float:
        """Cue fade factor in [0, 1] (before the quintic shaping)."""
        return self._fade

    @property
    def pose_command(self) -> np.ndarray:
        """The faded, low-passed pose the legs are commanded to (before leg limits)."""
        return self._lp[0].copy()

    # -- tick ---------------------------------------------------------------------------------
    def update(self, cue_pose) -> tuple[np.ndarray, np.ndarray]:
        """One tick: returns (jack extensions [m], rates [m/s]), shape (6,) each.

        Args:
            cue_pose: (x, y, z, roll, pitch, yaw) relative to neutral from the cueing
                algorithm or a test profile; faded by the module, never raises for an
                unreachable pose (the leg limits clip it) but rejects non-finite values.
        """
        cue = np.asarray(cue_pose, dtype=float)
        if cue.shape != (6,) or not np.all(np.isfinite(cue)):
            bad = [DOF_NAMES[i] for i in range(min(6, cue.size)) if not np.isfinite(cue.ravel()[i])]
            raise FfstwinError(f"cue pose must be 6 finite numbers, got {cue.tolist()} (bad: {bad})")
        p = self.params
        dt = self.dt
        self._mode_time += dt
        step = dt / p.fade_time
        goal = self._fade_target if self.mode == "neutral" else 0.0  # cue only when engaged
        self._fade += max(-step, min(step, goal - self._fade))
        w = quintic(self._fade)
        # 2nd-order low-pass of the faded cue (semi-implicit Euler at the motion rate)
        wn, z = p.lowpass_frequency, p.lowpass_damping
        x, v = self._lp
        acc = wn * wn * (w * cue - x) - 2 * z * wn * v
        v += dt * acc
        x += dt * v
        self._lp[:] = (x, v)
        target = self._target
        leg_extensions(x, self._platform, self._base, self.geometry.neutral_height, self._neutral, target)
        if self.mode == "settled":
            self.rate[:] = 0.0  # hold where the jacks rest (on their stops or parked)
            return self.extension.copy(), self.rate.copy()
        if self.mode == "engaging":
            s = quintic(self._mode_time / p.engage_time)
            target = self._engage_from + (target - self._engage_from) * s
            if self._mode_time >= p.engage_time:
                self._set_mode("neutral")
        elif self.mode == "parking":
            # descend at park_speed, slowing over the last cushion length to 5 % of it
            height = self.extension - self.bottom
            speed = p.park_speed * np.clip(height / p.cushion_length, 0.05, 1.0)
            target = np.maximum(self.extension - speed * dt, self.bottom)
            if np.all(self.extension <= self.bottom + 1e-6):
                self._set_mode("settled")
        if self.mode == "neutral":
            target = self._cushion(target)  # the engage and park paths are planned inside the stroke
        return self._limit(target)

    def _cushion(self, e: np.ndarray) -> np.ndarray:
        """Soft end-of-stroke limit: identity inside the cushions, tanh-compressed in them."""
        out = np.array(e, dtype=float)
        cushion(out, self.half - self.params.stop_margin, self.params.cushion_length)
        return out

    def _limit(self, target: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        p = self.params
        low = min(-self.half + p.stop_margin, float(self.extension.min()))  # a start below it is kept
        limit_legs(np.ascontiguousarray(target, dtype=float), self.extension, self.rate, self.dt,
                   p.leg_acceleration_limit, p.leg_velocity_limit, low, self.half - p.stop_margin)
        return self.extension.copy(), self.rate.copy()
