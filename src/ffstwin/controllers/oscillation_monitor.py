"""The control-loading channel's oscillation monitor (issue 9): trips the channel on a sustained
oscillation, as real control loaders do before a ringing loop damages the linkage or the pilot.

On the actuator's pressure difference p_A - p_B, every step (2 kHz):

1. a first-order high-pass at ``highpass_hz`` (20 Hz) takes out the load and the feel model's
   own motion (its free response is 2-3 Hz);
2. each half cycle of what is left (between sign changes) has a peak; a half cycle whose peak
   is above ``threshold`` (a share of supply, 1 %) and at least ``persistence`` (0.9) of the
   last one's counts, any other resets the count: a ring that decays (a step's transient, the
   linkage's 12 Hz ring losing 20-40 % a half cycle) never counts long, a limit cycle or a
   growing oscillation counts every half cycle;
3. ``half_cycles`` (6, three cycles) in a row trip the channel: the valve current goes to null
   and stays there, and the bypass valve opens between the chambers (their pressure
   difference decays with ``bypass_time``, 5 ms), so the column is free under the pilot's
   hand. The trip is latched; the loop's states log when it fired (``trip_time``).

Three cycles are 30 ms of a 100 Hz oscillation: an unstable loop that cavitates a chamber
within ~50 ms of its first swing is caught first. Sized against the default runs (every
scheme on both linkages, release, trim and pilot steps): none trips (tested).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.validation import check_range

__all__ = ["OscillationMonitorParams"]


@dataclass(frozen=True)
class OscillationMonitorParams:
    """Settings of the oscillation monitor (module doc), SI."""

    enabled: bool = True
    highpass_hz: float = 20.0  # Hz
    threshold: float = 0.01  # of the supply pressure: a half cycle's peak of p_A - p_B
    persistence: float = 0.9  # a counting half cycle's peak over the last one's, at least
    half_cycles: int = 6  # in a row, to trip
    bypass_time: float = 0.005  # s, the chambers' equalising time constant once tripped

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "highpass_hz", self.highpass_hz, "Hz", 0.0, 1e3, low_open=True)
        check_range(o, "threshold", self.threshold, "-", 0.0, 2.0, low_open=True)
        check_range(o, "persistence", self.persistence, "-", 0.0, 10.0)
        check_range(o, "half_cycles", self.half_cycles, "-", 1, 10_000)
        check_range(o, "bypass_time", self.bypass_time, "s", 0.0, 10.0, low_open=True)

    def coefficients(self, dt: float, supply_pressure: float) -> dict[str, float]:
        """The native loop's parameters at step ``dt`` [s]: the high-pass coefficient, the
        threshold [Pa], the persistence and count, the bypass decay per step."""
        w = 2 * math.pi * self.highpass_hz
        return {
            "monitor_on": 1.0 if self.enabled else 0.0,
            "monitor_highpass": 1.0 / (1.0 + w * dt),
            "monitor_threshold": self.threshold * supply_pressure,
            "monitor_persistence": self.persistence,
            "monitor_half_cycles": float(self.half_cycles),
            "bypass_decay": math.exp(-dt / self.bypass_time),
        }
