"""The motion computer's tracking-error trip (issue 11's interlocks).

After every motion tick with the power on and the base off its cushions, the motion computer
compares each jack's command with its position as the jack's own transducer reports it (the
servo's measurement: a failed transducer shows as a huge error at once). An error beyond
``limit`` for ``persistence`` trips the motion: the power-loss park with the accumulator
dumped - the pump stops and the dump valve vents the supply (time constant ``dump_time``), so
no leg can be driven up any more, and the motion control's park command meters the healthy
legs down onto their cushions under the platform's weight; a leg whose valve is stuck or
whose transducer lies settles under the weight through its own valve, as the others do once
their supply is gone. The settle circuit's check valves refill a chamber the descent draws
below the return pressure (``EhvActuatorParams.anti_cavitation``, switched in at the trip: in
normal running such a chamber is the twin's cavitation error, a cue beyond the jacks).

The default limit (30 mm for 20 ms) is 6 x the largest error measured in healthy runs: 4.9 mm
(single-DOF sines at the full rated amplitude, 0.1-20 Hz: roll at 1 Hz; the command leads
the leg by the servo's tracking lag), 2.2 mm over the default circuit. A spool stuck 20 %
open trips it 0.11-0.14 s after the fault, a failed transducer after the 20 ms persistence
(``tests/test_faults.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ffstwin.validation import check_range

__all__ = ["TrackingTripParams"]


@dataclass(frozen=True)
class TrackingTripParams:
    """Settings of the tracking-error trip (module doc), SI."""

    enabled: bool = True
    limit: float = 0.030  # m of leg error
    persistence: float = 0.020  # s beyond the limit, to trip
    dump_time: float = 0.2  # s, the supply's decay time constant once dumped

    def __post_init__(self) -> None:
        o = type(self).__name__
        check_range(o, "limit", self.limit, "m", 0.0, 2.0, low_open=True)
        check_range(o, "persistence", self.persistence, "s", 0.0, 60.0)
        check_range(o, "dump_time", self.dump_time, "s", 0.0, 600.0, low_open=True)

    def ticks(self, tick: float) -> float:
        """The persistence in ticks of ``tick`` [s] (at least one; inf when disabled)."""
        if not self.enabled:
            return math.inf
        return max(1.0, math.ceil(self.persistence / tick - 1e-9))
