"""The control-loading channel's load-cell monitor: a failed force transducer trips the channel
before the feel model flies the column on a force nobody applies (issue 11's faults).

Two checks, every physics step (2 kHz), on the reading the loop is about to use:

1. **range**: a reading beyond ``range_force`` (1.25 x the force the cell carries when the
   actuator stalls at full supply, 15.7 kN by default: no healthy reading is above it) is
   rejected - the loop keeps the last good reading - and counted; each good reading takes
   ``reject_leak`` off the count. ``reject_limit`` (20) counts trip the channel: an isolated
   spike (a tick's worth, 4 samples) is ridden through, a burst of spikes faster than one per
   4 / 0.02 = 200 samples (0.1 s), or a reading that stays out of range (an open bridge driving
   its amplifier to the rail), trips it within 10 ms;
2. **agreement with the actuator**: the cell sits in the linkage that carries the cylinder's
   force, so in every steady state its torque about the pivot alpha R_b F equals minus the
   cylinder's, dx_p/dtheta A (p_A - p_B) (measured: the same to 1e-9 of the 120 N m a 150 N
   grip force makes, every follower, both linkages). Their sum, low-passed at ``filter_hz``
   (5 Hz: the linkage's ring and a step's transient, up to 48 N m unfiltered, average out),
   beyond ``disagreement_torque`` (40 N m, 50 N at the grip) for ``persistence`` (0.1 s)
   trips the channel: a cell that drops out (reads 0) while the pilot holds 150 N disagrees
   by 120 N m; one that drops out hands-off reads what the actuator carries anyway and is
   harmless until the pilot pushes.

A trip is the oscillation monitor's (:mod:`~ffstwin.controllers.oscillation_monitor`): the
valve current to null, the bypass open, latched; the loop's ``trip_cause`` says which check
fired (``TRIP_CAUSES``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.validation import check_range

__all__ = ["LoadCellMonitorParams", "TRIP_CAUSES"]

TRIP_CAUSES = {
    0: "none",
    1: "oscillation",
    2: "load cell out of range",
    3: "load cell disagrees with the actuator",
}


@dataclass(frozen=True)
class LoadCellMonitorParams:
    """Settings of the load-cell monitor (module doc), SI.

    ``range_force`` None: 1.25 x the stall force at the cell (dx_p/dtheta A P_S / (alpha R_b)).
    """

    enabled: bool = True
    range_force: float | None = None  # N at the cell
    reject_leak: float = 0.02  # counts a good reading takes off
    reject_limit: float = 20.0  # counts that trip
    disagreement_torque: float = 40.0  # N m about the pivot
    filter_hz: float = 5.0  # Hz, the agreement check's low-pass
    persistence: float = 0.1  # s beyond the threshold, to trip

    def __post_init__(self) -> None:
        o = type(self).__name__
        if self.range_force is not None:
            check_range(o, "range_force", self.range_force, "N", 0.0, 1e7, low_open=True)
        check_range(o, "reject_leak", self.reject_leak, "-", 0.0, 1e3)
        check_range(o, "reject_limit", self.reject_limit, "-", 1.0, 1e6)
        check_range(
            o, "disagreement_torque", self.disagreement_torque, "N m", 0.0, 1e6, low_open=True
        )
        check_range(o, "filter_hz", self.filter_hz, "Hz", 0.0, 1e3, low_open=True)
        check_range(o, "persistence", self.persistence, "s", 0.0, 60.0)

    def coefficients(self, dt: float, stall_force: float) -> dict[str, float]:
        """The native loop's parameters at step ``dt`` [s]; ``stall_force`` [N] at the cell."""
        w = 2 * math.pi * self.filter_hz
        return {
            "cell_monitor_on": 1.0 if self.enabled else 0.0,
            "cell_range": self.range_force if self.range_force is not None else 1.25 * stall_force,
            "cell_reject_leak": self.reject_leak,
            "cell_reject_limit": self.reject_limit,
            "cell_filter": w * dt / (1.0 + w * dt),
            "cell_threshold": self.disagreement_torque,
            "cell_persistence": self.persistence,
        }
