"""Motion control module (thesis section 9.5, Fig 28): from cue pose to jack commands.

Runs at the motion rate (an integer multiple of the physics step). Each tick:

1. **mode logic**: ``settled`` (on the bottom cushions) -> ``engaging`` (a smooth
   quintic lift to neutral over ``engage_time``) -> ``neutral`` -> cueing inputs faded in
   over ``fade_time`` -> ... ``parking`` (a controlled descent at ``park_speed``, each leg's
   rate turned to it at ``park_acceleration``, onto the end-stop cushions - or
   ``park_margin`` above the stops: the electric base's brakes - past the stop margin
   neutral keeps, slowing to 5 % of it in the last ``cushion_length``: 0.005 m/s at the
   stop by default; a park in the air stops at its floor at ``park_acceleration``) ->
   ``settled``. :meth:`power_loss` / :meth:`emergency_stop` fade the cue
   out at once and park on the accumulator's pressure (the electric base: on its DC bus);
2. **low-pass** of the faded cue (2nd order, ``lowpass_frequency``), against stepping from a
   host running slower than the motion rate;
3. **geometric transformation**: inverse kinematics to six jack extensions;
4. **leg limits**: a smooth end-of-stroke cushion (soft limit over ``cushion_length`` that
   never passes ``stroke/2 - stop_margin``), then per-leg velocity and acceleration limits:
   deadbeat inside them, and a leg that falls behind closes its gap on a braking curve
   (``leg_braking_acceleration``) instead of overshooting
   (:func:`~ffstwin.controllers.motion_kernels.limit_legs`).

Outputs are jack extensions from mid-stroke [m] and their rates [m/s] for the jack servos.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ffstwin.controllers.motion_layout import EVENT_CODES, MC_PARAM, MC_STATE, MODE_CODES
from ffstwin.errors import FfstwinError
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES
from ffstwin.validation import check_range

__all__ = ["MotionControlParams", "MotionControl", "MODES", "quintic", "pack_motion_params"]

MODES = ("settled", "engaging", "neutral", "parking")


@dataclass(frozen=True)
class MotionControlParams:
    """Limits and timing of the motion control module (SI)."""

    engage_time: float = 5.0  # s
    fade_time: float = 2.0  # s
    park_speed: float = 0.10  # m/s of jack retraction
    lowpass_frequency: float = 2 * math.pi * 30.0  # rad/s
    lowpass_damping: float = 0.7
    leg_velocity_limit: float = 1.5  # m/s (the jacks' capability may hold it lower)
    leg_acceleration_limit: float = 10.0  # m/s^2 (the pressure check is the tighter bound)
    leg_braking_acceleration: float = 4.0  # m/s^2 a lagging leg plans to stop its gap with
    # (at most leg_acceleration_limit: the tick uses the smaller)
    cushion_length: float = 0.10  # m
    stop_margin: float = 0.02  # m from the end stop the command never passes
    # m above the bottom end stop where a park ends (0: on the stops' cushions, the hydraulic
    # base; the electric base parks above its cushions on its brakes), at most stop_margin
    park_margin: float = 0.0
    # m/s^2: a park turns each leg's rate to its descent no harder (a power loss mid-cue
    # included: 0.2 g, where the legs' own limit would stop a 1 m/s leg in a tick or two)
    park_acceleration: float = 2.0

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "engage_time", self.engage_time, "s", 0.0, 600.0, low_open=True)
        check_range(o, "fade_time", self.fade_time, "s", 0.0, 600.0, low_open=True)
        check_range(o, "park_speed", self.park_speed, "m/s", 0.0, 2.0, low_open=True)
        check_range(
            o, "lowpass_frequency", self.lowpass_frequency, "rad/s", 0.0, 1e4, low_open=True
        )
        check_range(o, "lowpass_damping", self.lowpass_damping, "-", 0.0, 5.0, low_open=True)
        check_range(
            o, "leg_velocity_limit", self.leg_velocity_limit, "m/s", 0.0, 10.0, low_open=True
        )
        check_range(
            o,
            "leg_acceleration_limit",
            self.leg_acceleration_limit,
            "m/s^2",
            0.0,
            1000.0,
            low_open=True,
        )
        check_range(
            o,
            "leg_braking_acceleration",
            self.leg_braking_acceleration,
            "m/s^2",
            0.0,
            1000.0,
            low_open=True,
        )
        check_range(o, "cushion_length", self.cushion_length, "m", 0.0, 1.0, low_open=True)
        check_range(o, "stop_margin", self.stop_margin, "m", 0.0, 1.0)
        check_range(o, "park_margin", self.park_margin, "m", 0.0, self.stop_margin)
        check_range(o, "park_acceleration", self.park_acceleration, "m/s^2", 0.0, 1000.0,
                    low_open=True)  # fmt: skip


def quintic(s: float) -> float:
    """Smooth 0 -> 1 step with zero rate and acceleration at both ends, s in [0, 1]."""
    s = min(max(s, 0.0), 1.0)
    return s * s * s * (10.0 - 15.0 * s + 6.0 * s * s)


def pack_motion_params(
    geometry: StewartGeometry,
    params: MotionControlParams,
    dt: float,
    leg_pressure=None,
    pressure_available=None,
) -> np.ndarray:
    """The parameter vector (``MC_PARAM``) of :func:`motion_tick`; ``leg_pressure`` (6, 6)
    [Pa per m/s^2] and ``pressure_available`` (6,) [Pa] bound the legs' accelerations by the
    dynamic pressure they need (none if not given)."""
    row = np.zeros(len(MC_PARAM))
    if leg_pressure is not None:
        lp = MC_PARAM["leg_pressure00"]
        row[lp : lp + 36] = np.asarray(leg_pressure, dtype=float).reshape(36)
        pa = MC_PARAM["pressure_available0"]
        row[pa : pa + 6] = np.asarray(pressure_available, dtype=float).reshape(6)
    for name in MC_PARAM:
        if hasattr(params, name):
            row[MC_PARAM[name]] = getattr(params, name)
    row[MC_PARAM["leg_braking_acceleration"]] = min(
        params.leg_braking_acceleration, params.leg_acceleration_limit
    )
    row[MC_PARAM["dt"]] = dt
    row[MC_PARAM["half_stroke"]] = geometry.jack_stroke / 2
    row[MC_PARAM["neutral_height"]] = geometry.neutral_height
    return row


def _event(state: np.ndarray, name: str) -> None:
    from ffstwin.controllers.motion_kernels import motion_event

    motion_event(state, EVENT_CODES[name])


class MotionControl:
    """Stateful motion control module; call :meth:`update` once per motion tick.

    The tick is the compiled :func:`~ffstwin.controllers.motion_kernels.motion_tick` on the
    state vector ``state`` (``MC_STATE``); the native motion-base loop runs the same.

    Args:
        geometry: the base; params: limits; dt: motion tick [s];
        start_mode: "settled" (on the cushions) or "neutral" (already engaged).
        initial_extension: the jacks' present extensions [m] (default: the mode's nominal).
        leg_pressure, pressure_available: the legs' inertia over the piston area (6, 6)
            [Pa per m/s^2] and each leg's dynamic pressure margin (6,) [Pa]: the leg
            accelerations are scaled down together to stay within it (default: no check).
    """

    def __init__(
        self,
        geometry: StewartGeometry,
        params: MotionControlParams | None = None,
        dt: float = 2e-3,
        start_mode: str = "settled",
        initial_extension=None,
        leg_pressure=None,
        pressure_available=None,
    ):
        if start_mode not in ("settled", "neutral"):
            raise FfstwinError(
                f"MotionControl start_mode must be 'settled' or 'neutral', got {start_mode!r}"
            )
        self.geometry = geometry
        self.params = params or MotionControlParams()
        self.dt = check_range(type(self).__name__, "dt", dt, "s", 0.0, 0.1, low_open=True)
        self.half = geometry.jack_stroke / 2
        self.neutral_length = geometry.neutral_leg_length
        self.bottom = -self.half + self.params.stop_margin
        self.packed = pack_motion_params(
            geometry, self.params, self.dt, leg_pressure, pressure_available
        )
        self.platform_anchors = np.ascontiguousarray(geometry.platform_anchors, dtype=float)
        self.base_anchors = np.ascontiguousarray(geometry.base_anchors, dtype=float)
        self.neutral = np.ascontiguousarray(geometry.neutral_leg_length, dtype=float)
        self.state = np.zeros(len(MC_STATE))
        self.state[MC_STATE["mode"]] = MODE_CODES[start_mode]
        if initial_extension is not None:
            # start from where the jacks are (e.g. resting on their stops), never with a jump
            ext = np.array(initial_extension, dtype=float).reshape(6)
        else:
            ext = np.full(6, self.bottom) if start_mode == "settled" else np.zeros(6)
        e0 = MC_STATE["extension0"]
        self.state[e0 : e0 + 6] = ext
        f0 = MC_STATE["engage_from0"]
        self.state[f0 : f0 + 6] = ext
        self._cue = np.zeros(6)
        self.weight = 0.0

    # -- commands ---------------------------------------------------------------------------
    def engage(self) -> None:
        _event(self.state, "engage")

    def fade_in(self) -> None:
        """Fade the cue in (from now if engaged, else once neutral is reached)."""
        _event(self.state, "fade_in")

    def fade_out(self) -> None:
        _event(self.state, "fade_out")

    def park(self) -> None:
        """Fade out and descend to the cushions at ``park_speed``."""
        _event(self.state, "park")

    def power_loss(self) -> None:
        """Hydraulic power lost: drop the cue and park on the accumulator."""
        _event(self.state, "power_loss")

    emergency_stop = power_loss

    # -- state ------------------------------------------------------------------------------
    @property
    def mode(self) -> str:
        return MODES[int(self.state[MC_STATE["mode"]])]

    @property
    def fade(self) -> float:
        """Cue fade factor in [0, 1] (before the quintic shaping)."""
        return float(self.state[MC_STATE["fade"]])

    @property
    def power_lost(self) -> bool:
        return bool(self.state[MC_STATE["power_lost"]])

    @property
    def extension(self) -> np.ndarray:
        """Jack extension commands [m], shape (6,), a view of the state."""
        e0 = MC_STATE["extension0"]
        return self.state[e0 : e0 + 6]

    @property
    def rate(self) -> np.ndarray:
        r0 = MC_STATE["rate0"]
        return self.state[r0 : r0 + 6]

    @property
    def pose_command(self) -> np.ndarray:
        """The faded, low-passed pose the legs are commanded to (before leg limits)."""
        x0 = MC_STATE["lowpass_x0"]
        return self.state[x0 : x0 + 6].copy()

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
            raise FfstwinError(
                f"cue pose must be 6 finite numbers, got {cue.tolist()} (bad: {bad})"
            )
        from ffstwin.controllers.motion_kernels import motion_tick

        self.weight = motion_tick(
            self.packed, self.platform_anchors, self.base_anchors, self.neutral, self.state, cue
        )
        return self.extension.copy(), self.rate.copy()

    def _cushion(self, e: np.ndarray) -> np.ndarray:
        """Soft end-of-stroke limit: identity inside the cushions, tanh-compressed in them."""
        out = np.array(e, dtype=float)
        from ffstwin.controllers.motion_kernels import cushion

        cushion(out, self.half - self.params.stop_margin, self.params.cushion_length)
        return out
