"""Injectable faults of the composed twin and the interlocks that answer them, as a real
simulator's motion computer and control loader do.

=====================  ==========================================  ===========================
fault (``kind``)       what fails at ``time``                      the interlock that answers
=====================  ==========================================  ===========================
``supply-loss``        the hydraulic supply (pump) stops           power-loss park on the
                                                                   accumulator
``host-freeze``        the host sends no new frames (cue and trim  host watchdog fade-out
                       hold; the pilot's hands keep acting)        after ``HOST_TIMEOUT``
``valve-null-bias``    jack ``jack``'s valve null shifts by        none needed: the servo
                       ``value`` x its rated current               holds it (measured error)
``valve-stuck``        jack ``jack``'s spool sticks at ``value``   tracking-error trip:
                       x its rated opening (its drive ignored)     dump park
``leg-sensor-failure`` jack ``jack``'s position transducer holds   tracking-error trip:
                       ``value`` [m of extension] (default: its    dump park
                       zero, the fully retracted end)
``loadcell-dropout``   the column's load cell reads 0 for          load-cell monitor trip
                       ``duration`` (0: to the end)                (agreement check)
``loadcell-spikes``    the load cell reads ``value`` [N] more on   load-cell monitor trip
                       one tick every ``period`` for ``duration``  (range check)
=====================  ==========================================  ===========================

The motion faults reach the jack servos (:mod:`ffstwin.controllers.jack_servo`: position scale
and offset, current scale and null offset) and the load-cell faults the column's loop
(``loadcell_gain``/``loadcell_offset``) as parameter changes the native loop applies at the
tick they fall in (:meth:`~ffstwin.sim.motion.run.MotionBaseSimulation.run`'s ``schedule``).
The interlocks are the twin's own: the tracking-error trip
(:mod:`ffstwin.controllers.motion_interlocks`), the power-loss park, the host watchdog and the
control loader's monitors (:mod:`ffstwin.controllers.loadcell_monitor`,
:mod:`ffstwin.controllers.oscillation_monitor`).
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import numpy as np

from ffstwin.errors import ScenarioError

__all__ = ["Fault", "FAULTS", "HOST_TIMEOUT", "inject", "schedule", "interlock_response"]

FAULTS = {
    "supply-loss": "power-loss park",
    "host-freeze": "host watchdog fade-out",
    "valve-null-bias": "none (the jack servo holds a null bias)",
    "valve-stuck": "tracking-error trip: dump park",
    "leg-sensor-failure": "tracking-error trip: dump park",
    "loadcell-dropout": "load-cell monitor trip",
    "loadcell-spikes": "load-cell monitor trip",
}
JACK_FAULTS = ("valve-null-bias", "valve-stuck", "leg-sensor-failure")
LOADCELL_FAULTS = ("loadcell-dropout", "loadcell-spikes")
# the default value of each fault that has one: a 5 % null bias, a spool stuck 20 % open, the
# transducer's zero (None: the fully retracted end), 20 kN spikes (beyond the cell's range)
DEFAULT_VALUE = {
    "valve-null-bias": 0.05,
    "valve-stuck": 0.20,
    "leg-sensor-failure": None,
    "loadcell-spikes": 20e3,
}
HOST_TIMEOUT = 0.1  # s without a new host frame before the watchdog fades the motion out


def _number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


@dataclass(frozen=True)
class Fault:
    """One injected fault (module doc). ``jack``: 0-5 for the jack faults; ``value``: the
    kind's size (None: its default); ``duration`` [s] (0: to the end) and ``period`` [s] for
    the load-cell faults."""

    kind: str
    time: float  # s
    jack: int = 0
    value: float | None = None
    duration: float = 0.0  # s
    period: float = 0.05  # s

    def __post_init__(self) -> None:
        if self.kind not in FAULTS:
            raise ScenarioError(f"fault kind {self.kind!r}: one of {', '.join(FAULTS)}")
        if not (_number(self.time) and self.time >= 0.0):
            raise ScenarioError(f"fault {self.kind!r}: time must be a number >= 0 s, got "
                                f"{self.time!r}")  # fmt: skip
        if not (isinstance(self.jack, int) and not isinstance(self.jack, bool)
                and 0 <= self.jack < 6):  # fmt: skip
            raise ScenarioError(f"fault {self.kind!r}: jack must be 0-5, got {self.jack!r}")
        if self.value is not None:
            limits = {"valve-null-bias": (-1.0, 1.0, "of the rated current"),
                      "valve-stuck": (-1.0, 1.0, "of the rated opening"),
                      "leg-sensor-failure": (-1.0, 1.0, "m"),
                      "loadcell-spikes": (-1e6, 1e6, "N")}  # fmt: skip
            if self.kind not in limits:
                raise ScenarioError(f"fault {self.kind!r} takes no value")
            low, high, unit = limits[self.kind]
            if not (_number(self.value) and low <= self.value <= high):
                raise ScenarioError(f"fault {self.kind!r}: value must be a number in "
                                    f"[{low:g}, {high:g}] {unit}, got {self.value!r}")  # fmt: skip
        if self.jack != 0 and self.kind not in JACK_FAULTS:
            raise ScenarioError(
                f"fault {self.kind!r} takes no jack (only {', '.join(JACK_FAULTS)})"
            )
        if (self.duration != 0.0 or self.period != 0.05) and self.kind not in LOADCELL_FAULTS:
            raise ScenarioError(f"fault {self.kind!r} takes no duration or period (only "
                                f"{', '.join(LOADCELL_FAULTS)})")  # fmt: skip
        if not (_number(self.duration) and self.duration >= 0.0):
            raise ScenarioError(f"fault {self.kind!r}: duration must be a number >= 0 s, got "
                                f"{self.duration!r}")  # fmt: skip
        if not (_number(self.period) and 0.004 <= self.period <= 60.0):
            raise ScenarioError(f"fault {self.kind!r}: period must be a number in [0.004, 60] "
                                f"s, got {self.period!r}")  # fmt: skip

    @property
    def size(self) -> float | None:
        return DEFAULT_VALUE.get(self.kind) if self.value is None else float(self.value)


def inject(profile, trim, faults: tuple[Fault, ...]):
    """The motion profile and the host's trim torque (a function of time) with ``faults``
    injected: their events, and inputs held from a host freeze on."""
    events = list(profile.events)
    cue, trim_in = profile.cue, trim
    for f in sorted(faults, key=lambda f: f.time):
        if f.kind == "supply-loss":
            events.append((f.time, "power_loss"))
        elif f.kind == "host-freeze":
            t0 = f.time

            def cue(t, _cue=cue, _t0=t0):
                return _cue(min(t, _t0))

            def trim_in(t, _trim=trim_in, _t0=t0):
                return _trim(min(t, _t0))

            events.append((t0 + HOST_TIMEOUT, "fade_out"))
    return dataclasses.replace(profile, cue=cue, events=tuple(sorted(events))), trim_in


def schedule(faults: tuple[Fault, ...], twin, duration: float) -> list[tuple]:
    """The parameter changes (time [s], actuator id, ``actuator_user`` column, value) of the
    jack and load-cell ``faults`` in ``twin`` (a :class:`~ffstwin.sim.twin.run.TwinSimulation`)
    over a run of ``duration`` [s]."""
    from ffstwin.sim.coupling import parameter_column

    m = twin.model
    mc = twin.config.motion
    rate = mc.motion_rate
    out: list[tuple] = []
    for f in faults:
        if f.kind in JACK_FAULTS:
            a = int(twin.motion._jack_u[f.jack])
            user = m.actuator_user[a]
            if mc.electric and f.kind != "leg-sensor-failure":
                raise ScenarioError(f"fault {f.kind}: the electric jacks have no servo valve")

            def col(name, servo="electric_servo" if mc.electric else "jack_servo"):
                return parameter_column(servo, name)

            rated = mc.jack_params.valve.saturation_current
            if f.kind == "valve-null-bias":
                old = user[col("valve_null_offset")]
                out.append((f.time, a, col("valve_null_offset"), old + f.size * rated))
            elif f.kind == "valve-stuck":  # the drive ignored: the spool held at the opening
                out.append((f.time, a, col("current_scale"), 0.0))
                out.append((f.time, a, col("valve_null_offset"), f.size * rated))
            else:
                reading = -mc.geometry.jack_stroke / 2 if f.size is None else f.size
                out.append((f.time, a, col("position_scale"), 0.0))
                out.append((f.time, a, col("position_offset"), reading))
        elif f.kind in LOADCELL_FAULTS:
            a = int(twin.channel.cylinder)
            end = duration if f.duration == 0.0 else min(duration, f.time + f.duration)

            def col(name):
                return parameter_column("column", name)

            if f.kind == "loadcell-dropout":
                out.append((f.time, a, col("loadcell_gain"), 0.0))
                out.append((end, a, col("loadcell_gain"), 1.0))
            else:
                for t in np.arange(f.time, end, f.period):
                    out.append((float(t), a, col("loadcell_offset"), f.size))
                    out.append((float(t) + 1.0 / rate, a, col("loadcell_offset"), 0.0))
    return out


def interlock_response(fault: Fault, record) -> dict:
    """What the interlock did, measured on the run (``TwinRecord``): when it acted after the
    fault, the mode the motion control ended in and the cab's pose at the end; for the jack
    faults the tracking-error trip's time and leg and the leg's largest error; for the load
    cell the control loader's trip, its cause and the column's motion after it."""
    m = record.motion
    after = m.t >= fault.time
    modes = [mode for mode, a in zip(m.mode, after, strict=True) if a]
    out = {
        "fault": fault.kind,
        "time_s": fault.time,
        "interlock": FAULTS[fault.kind],
        "final_mode": m.mode[-1],
        "final_pose": m.pose[-1].tolist(),
        "modes_after": sorted(set(modes)),
    }
    settled = np.flatnonzero((np.array(m.mode) == "settled") & after)
    parked = float(m.t[settled[0]] - fault.time) if settled.size else None
    if fault.kind == "supply-loss":
        out["parked_after_s"] = parked
    elif fault.kind == "host-freeze":
        weight_zero = np.flatnonzero(after & (np.abs(m.pose_cmd).max(axis=1) < 1e-9))
        out["faded_out_after_s"] = (
            float(m.t[weight_zero[0]] - fault.time) if weight_zero.size else None
        )
    elif fault.kind in JACK_FAULTS:
        out["jack"] = fault.jack
        out["value"] = fault.size
        out["tripped_after_s"] = None if m.trip_time is None else float(m.trip_time - fault.time)
        out["trip_leg"] = m.trip_leg
        out["parked_after_s"] = parked
        out["max_leg_error_m"] = float(np.max(np.abs(m.leg_error[after, fault.jack])))
        out["supply_at_end_pa"] = float(m.supply_pressure[-1])
    else:
        c = record.column
        tripped = np.flatnonzero((c.tripped > 0) & (c.t >= fault.time))
        out["tripped_after_s"] = float(c.t[tripped[0]] - fault.time) if tripped.size else None
        out["cause"] = c.trip_cause_name or "none"
        out["valve_current_at_end_a"] = float(c.valve_current[-1])
    return out
