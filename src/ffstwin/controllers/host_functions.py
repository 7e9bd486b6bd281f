"""The host computer's control-loading functions (issue 9): trim following at the trim rate,
autopilot back-drive with pilot override, and stick force per g, called once per host tick.

They act through the trim channel, the way a control loader's host drives the feel: the loop's
trim torque T [N m] moves the feel model's neutral to T / G, so commanding T = G theta_trim
puts the column, unloaded, at theta_trim (the feel model, its inertia and the follower do the
rest, at their own dynamics).

* :class:`TrimFollower`: the trim angle follows a command at no more than the trim rate
  (``trim_rate``, 1 deg/s: a pitch-trim motor's order of speed);
* :class:`AutopilotBackdrive`: while engaged, the column is back-driven toward the autopilot's
  command at ``backdrive_rate`` (the trim channel's own rate limit); the pilot's force at the
  grip, read from the load cell (R_p F = alpha R_b F_lc away from the model's neutral), above
  ``override_force`` for ``override_time`` disengages it (latched; the time is kept) and the
  trim stays where the autopilot left it;
* :class:`StickForcePerG`: a g-feel (bobweight): the host's load factor n adds
  ``force_per_g`` (n - 1) at the grip against the pull, on top of the spring's share.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.validation import check_range

__all__ = ["TrimFollower", "AutopilotParams", "AutopilotBackdrive", "StickForcePerG"]


class TrimFollower:
    """Trim angle [rad] rate-limited toward its command; the trim torque G theta_trim [N m]."""

    def __init__(self, spring_rate: float, trim_rate: float = math.radians(1.0)):
        self.spring_rate = check_range(
            "TrimFollower", "spring_rate", spring_rate, "N m/rad", 0.0, None, low_open=True
        )
        self.trim_rate = check_range(
            "TrimFollower", "trim_rate", trim_rate, "rad/s", 0.0, 10.0, low_open=True
        )
        self.angle = 0.0

    def __call__(self, command: float, dt: float) -> float:
        """One host tick of ``dt`` [s] toward ``command`` [rad]; returns the trim torque."""
        if not math.isfinite(command):
            raise ValueError(f"trim command must be finite, got {command}")
        step = self.trim_rate * dt
        self.angle += max(-step, min(step, command - self.angle))
        return self.spring_rate * self.angle


@dataclass(frozen=True)
class AutopilotParams:
    """Autopilot back-drive and override (SI)."""

    backdrive_rate: float = math.radians(5.0)  # rad/s of the column's neutral
    override_force: float = 25.0 * 4.4482216  # N at the grip (25 lb)
    override_time: float = 0.1  # s the pilot must hold it

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "backdrive_rate", self.backdrive_rate, "rad/s", 0.0, 10.0, low_open=True)
        check_range(o, "override_force", self.override_force, "N", 0.0, 1e4, low_open=True)
        check_range(o, "override_time", self.override_time, "s", 0.0, 10.0)


class AutopilotBackdrive:
    """Back-drives the column to the autopilot's angle until the pilot overrides it."""

    def __init__(self, spring_rate: float, params: AutopilotParams | None = None):
        self.params = params or AutopilotParams()
        self.trim = TrimFollower(spring_rate, self.params.backdrive_rate)
        self.engaged = True
        self.disengaged_at: float | None = None
        self._held = 0.0

    def __call__(self, t: float, command: float, grip_force: float, dt: float) -> float:
        """One host tick at time ``t`` [s]: the autopilot's column ``command`` [rad], the
        pilot's ``grip_force`` [N] (from the load cell); returns the trim torque [N m]."""
        p = self.params
        if self.engaged:
            self._held = self._held + dt if abs(grip_force) > p.override_force else 0.0
            if self._held >= p.override_time:
                self.engaged = False
                self.disengaged_at = t
        target = command if self.engaged else self.trim.angle
        return self.trim(target, dt)


@dataclass(frozen=True)
class StickForcePerG:
    """g-feel: ``force_per_g`` [N per g at the grip] of (n - 1) against the pull."""

    force_per_g: float = 0.0

    def __post_init__(self) -> None:
        check_range("StickForcePerG", "force_per_g", self.force_per_g, "N/g", 0.0, 1e4)

    def torque(self, load_factor: float, pilot_lever: float) -> float:
        """The trim-channel torque [N m] of load factor ``load_factor`` [g]: F/g (n - 1) R_p,
        forward positive (a pull, aft, raises n: the torque pushes the column forward)."""
        return self.force_per_g * (load_factor - 1.0) * pilot_lever
