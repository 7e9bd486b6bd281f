"""JSBSim flying the twin in closed loop: the column's position flies the aircraft.

:class:`JsbsimHost` is a host of :func:`ffstwin.sim.twin.fly.fly`. Each frame it

1. sets JSBSim's elevator command from the twin's column (the readback of the last frame):
   ``fcs/elevator-cmd-norm`` = column angle / the column's throw (the stop angle: full forward
   is +1, nose down; JSBSim's -1 is nose up), clipped to [-1, 1];
2. reads the aircraft at the frame's time (:class:`~ffstwin.host.jsbsim_aircraft.AircraftFrame`:
   the pilot-eye-point specific force, body rates, attitude, dynamic pressure) into the
   :class:`~ffstwin.host.frames.HostFrame`, with the feel the host computes - G and B of Eq 24
   from the flight's dynamic pressure and true airspeed through the hinge-moment relations Eq
   20-23 (:class:`~ffstwin.host.feel_schedule.HingeMomentFeel`) - and the pilot's grip force;
3. steps JSBSim to the next frame's time (at its own rate; one step a frame at 120 Hz).

The aircraft answers the column one frame later (8.3 ms at 120 Hz), as a host that computes
its frame from the control positions it last read.

**One trim.** The start is JSBSim's trimmed cruise (:class:`JsbsimAircraft`); its pitch trim is
moved into the control loader: JSBSim's ``fcs/pitch-trim-cmd-norm`` is set to 0 and the
loader's trim angle to the trimmed elevator command times the throw, so the unloaded column
sits where the trimmed elevator wants it (the trim torque G x trim angle follows G).

**Release.** The twin starts with its column at neutral; for the first ``release`` s (2 s) the
aircraft is held in its trimmed state - JSBSim is not stepped and takes no column -, as a
simulator holds its aircraft frozen after a reset while the control loader drives the column
to the trim, then released (the pilot and the force schedule count time from 0 all the same).

**The pilot.** ``pilot``: a :class:`~ffstwin.host.pilot.CrossoverPilot` tracking target pitch
attitudes (``pitch_targets``: [(t [s], theta [rad]), ...], linear between, held at the ends;
none: the trimmed attitude) from the measured attitude with its lead on the measured pitch
rate; its plant gain K_c (pitch rate per newton at the grip) and lag are measured at the start
on a second copy of the trimmed aircraft (an elevator step, :func:`pitch_response`). ``force``:
a :class:`~ffstwin.host.pilot.ForceSchedule` of grip force added to it (+ push). Neither: hands
off.
"""

from __future__ import annotations

import math

from ffstwin.host.feel_schedule import HingeMomentFeel
from ffstwin.host.frames import HostFrame, HostReadback
from ffstwin.host.jsbsim_aircraft import JsbsimAircraft
from ffstwin.host.pilot import CrossoverPilot, ForceSchedule, PilotParams
from ffstwin.mjcf.column import ColumnGeometry
from ffstwin.validation import check_range

__all__ = ["JsbsimHost", "pitch_response", "STEP_NORM", "TRANSPORT_PILOT"]

# the crossover pilot on a transport's pitch attitude: 1.5 rad/s (McRuer's crossover model;
# at 2.5 rad/s the loop through the column, the short period and the pilot's 0.2 s delay rings
# on JSBSim's 737 at FL300, measured: tests/test_jsbsim_loop.py)
TRANSPORT_PILOT = PilotParams(crossover_frequency=1.5)

STEP_NORM = -0.02  # the elevator step of the plant measurement (nose up) [-]
STEP_TIME = 3.0  # s it is flown


def pitch_response(aircraft: str, altitude, speed, rate: float = 120.0) -> tuple[float, float]:
    """(pitch rate per elevator command [rad/s per unit of elevator-cmd-norm], its lag [s]) of
    the trimmed ``aircraft`` in the crossover region: a ``STEP_NORM`` step flown ``STEP_TIME`` s
    on its own copy; the rate is the peak of the short-period response (the attitude acts as
    K / s there; the steady pitch rate of a held elevator decays with the flight path), the lag
    the time to 63 % of it."""
    ac = JsbsimAircraft(aircraft, altitude, speed, rate=rate)
    trim = ac.trim_elevator_norm
    ac.set_pitch_trim(0.0)
    ac.set_elevator_cmd(trim + STEP_NORM)
    t, q = [], []
    try:
        for _ in range(int(round(STEP_TIME * rate))):
            ac.step(1.0 / rate)
            a = ac.read()
            t.append(a.time)
            q.append(float(a.rates[1]))
    finally:
        ac.release_log()
    t0 = t[0] - 1.0 / rate
    peak = max(q, key=abs)
    lag = next((tt - t0 for tt, qq in zip(t, q, strict=True) if qq / peak >= 1 - math.exp(-1)),
               STEP_TIME)  # fmt: skip
    return peak / STEP_NORM, lag


class JsbsimHost:
    """JSBSim's ``aircraft`` as the twin's host, in closed loop (module doc).

    Args:
        aircraft, altitude, speed: :class:`JsbsimAircraft`'s (a trimmed cruise start).
        rate: the host frame rate [Hz] (JSBSim runs at it).
        column: the twin's column geometry (its throw and pilot lever).
        feel: the host's hinge-moment feel (None: the loader's own G and B, fixed).
        pilot: the model pilot's parameters (None: no model pilot).
        pitch_targets: the model pilot's target pitch attitudes [(t [s], theta [rad])].
        force: the scenario's grip force breakpoints [(t [s], N)], added (+ push).
        design_spring_rate: the feel's G [N m/rad] the pilot's gain is designed for (None: the
            feel's at the start).
        release: s the aircraft is held trimmed while the column goes to the trim.
    """

    def __init__(
        self, aircraft: str = "737", altitude=None, speed=None, rate: float = 120.0,
        column: ColumnGeometry | None = None, feel: HingeMomentFeel | None = None,
        pilot: PilotParams | None = None, pitch_targets=(), force=(),
        design_spring_rate: float | None = None, release: float = 2.0,
    ):  # fmt: skip
        self.rate = float(rate)
        self.release = check_range("JsbsimHost", "release", release, "s", 0.0, 60.0)
        self.ac = JsbsimAircraft(aircraft, altitude, speed, rate=self.rate)
        self.column = column or ColumnGeometry()
        self.throw = self.column.stop_angle
        self.feel = feel
        self.trim_norm = self.ac.trim_elevator_norm
        self.trim_angle = self.trim_norm * self.throw  # the loader's trim: one trim
        self.ac.set_pitch_trim(0.0)
        self.ac.set_elevator_cmd(self.trim_norm)
        start = self.ac.read()
        self.start = start
        self.schedule = ForceSchedule(tuple(force)) if force else None
        self.targets = tuple((float(t), float(v)) for t, v in pitch_targets)
        self.model = None
        if pilot is not None:
            g = design_spring_rate
            if g is None:
                g = (feel.column_gains(start.dynamic_pressure, start.true_airspeed)[0]
                     if feel is not None else 1626.98)  # fmt: skip
            per_norm, lag = pitch_response(aircraft, altitude, speed, self.rate)
            k_c = per_norm * self.column.pilot_lever / (g * self.throw)  # rad/s per N
            self.pitch_rate_per_newton, self.plant_lag = k_c, lag
            self.model = CrossoverPilot(k_c, 1.0 / self.rate, pilot, plant_lag=lag)
        self._last = start
        self._column = self.trim_angle

    def target(self, t: float) -> float:
        """The pilot's target pitch attitude at ``t`` [rad]."""
        pts = self.targets
        if not pts:
            return float(self.start.euler[1])
        if t <= pts[0][0]:
            return pts[0][1]
        for (t0, v0), (t1, v1) in zip(pts, pts[1:], strict=False):
            if t <= t1:
                return v0 + (v1 - v0) * (t - t0) / (t1 - t0)
        return pts[-1][1]

    def frame(self, n: int, readback: HostReadback | None) -> HostFrame:
        """Frame ``n`` (module doc: the column in, the aircraft read, JSBSim stepped on)."""
        t = n / self.rate
        held = t < self.release
        if readback is not None and not held:
            self._column = readback.column_angle
            self.ac.set_elevator_cmd(min(1.0, max(-1.0, readback.column_angle / self.throw)))
        a = self._last = self.ac.read()
        force = 0.0
        if self.model is not None:
            force += self.model.step(self.target(t), float(a.euler[1]), float(a.rates[1]))
        if self.schedule is not None:
            force += self.schedule(t)
        g = b = None
        if self.feel is not None:
            g, b = self.feel.column_gains(a.dynamic_pressure, a.true_airspeed)
        frame = HostFrame(
            time=t, specific_force=tuple(a.specific_force.tolist()),
            rates=tuple(a.rates.tolist()), euler=tuple(a.euler.tolist()),
            dynamic_pressure=a.dynamic_pressure, spring_rate=g, damping=b,
            trim_angle=self.trim_angle, pilot_force=force,
        )  # fmt: skip
        if not held:
            self.ac.step(1.0 / self.rate)
        return frame

    def hands(self, t: float) -> float:
        return 0.0  # (JSBSim always sends a frame)

    def end(self) -> None:
        """The flight is over (``fly`` calls it): JSBSim's logging backend put back."""
        self.ac.release_log()

    def elevator(self, t: float, readback: HostReadback) -> float:
        """The elevator JSBSim flew at the frame [rad, + trailing edge down]."""
        return float(self._last.elevator)

    @property
    def aircraft_frame(self):
        """The aircraft as last read (:class:`~ffstwin.host.jsbsim_aircraft.AircraftFrame`)."""
        return self._last
