"""The twin in the simulator loop: advanced one host frame at a time.

:class:`HostLoop` drives the composed twin (:class:`~ffstwin.sim.twin.run.TwinSimulation`) or the
motion base alone (:class:`~ffstwin.sim.motion.run.MotionBaseSimulation`) at the host's frame
rate (60-500 Hz, default 120 Hz): :meth:`~HostLoop.step` takes a
:class:`~ffstwin.host.frames.HostFrame`, runs the washout online on the frame's motion ticks (the
compiled kernel), then the motion control, the jack servos, the column's loop and the physics
over those ticks, all in one native call (:meth:`~ffstwin.sim.motion.session.MotionSession.
advance_frame`), and returns the
:class:`~ffstwin.host.frames.HostReadback` a real host reads. Python runs once per frame, never
per tick.

**Frames to motion ticks.** Frame n is due at t_n = n / frame_rate and covers the motion ticks
starting in [t_n, t_n+1) (at 120 Hz over a 500 Hz motion rate: 5, 4, 4, 4, 4, 4 ticks). Two
ways to hold a frame's inputs over its ticks (``hold``):

* ``"hold"`` (default): every tick takes the frame's values (a zero-order hold): the cue lags the
  host's signal by the ticks' mean lag behind their frame, about half a frame (4.0 ms at 120
  Hz, 8.0 ms at 60 Hz, 1.0 ms at 250 Hz), and steps at the frame rate;
* ``"interpolate"``: the ticks interpolate linearly between the previous frame and this one,
  which delays the cue by one whole frame (8.3 ms at 120 Hz) and removes the steps.

Measured against the washout driven at every 500 Hz tick (the phase of a steady 1.5 Hz surge
cue, ``tests/test_host_loop.py``): hold 3.96 ms at 120 Hz (7.91 at 60, 0.99 at 250),
interpolate 8.24 ms at 120 Hz (16.47 at 60, 3.95 at 250).

**A late or missing frame** (``step(None)``) holds the last frame; the host watchdog fades the
motion out once no new frame has come for ``watchdog`` s (:data:`ffstwin.sim.faults.HOST_TIMEOUT`,
0.1 s), as a real motion computer does (latched: the host requests ``fade_in`` to resume, which
re-arms the watchdog). The pilot's force and the trim hold as well.

**Determinism.** The same frames give the same bits; a :class:`~ffstwin.host.frames.FrameLog`
keeps them and :class:`~ffstwin.host.frames.RecordedFrames` feeds them back.
"""

from __future__ import annotations

import math

import numpy as np

from ffstwin.controllers.column_loop import COLUMN_STATE
from ffstwin.controllers.motion_control import MODES
from ffstwin.controllers.motion_layout import MC_STATE
from ffstwin.errors import FfstwinError, SimulationError
from ffstwin.host.frames import HostFrame, HostReadback
from ffstwin.mjcf.stewart_kinematics import CAB_SIGNS
from ffstwin.sim.column.host import LoaderInputs
from ffstwin.sim.coupling import actuator_block
from ffstwin.sim.faults import HOST_TIMEOUT
from ffstwin.sim.motion.session import MotionSession
from ffstwin.sim.motion.washout_engine import Washout, WashoutOutput
from ffstwin.sim.native_loop import TRIP
from ffstwin.sim.runner import rate_ratio
from ffstwin.sim.twin.run import TwinRecord, concatenate

__all__ = ["HostLoop", "HOLDS", "FRAME_RATES"]

HOLDS = ("hold", "interpolate")
FRAME_RATES = (60.0, 500.0)  # Hz, the host frame rates taken
_LEVEL = HostFrame(time=0.0)
_MODE = MC_STATE["mode"]
_TRIP_TICK = TRIP["tick"]
_CAB_SIGNS = tuple(float(s) for s in CAB_SIGNS)


class HostLoop:
    """``target`` (an entered twin or motion base) driven frame by frame (module doc).

    Args:
        target: a :class:`~ffstwin.sim.twin.run.TwinSimulation` (motion base and column) or a
            :class:`~ffstwin.sim.motion.run.MotionBaseSimulation`.
        washout: the motion cueing (a :class:`~ffstwin.sim.motion.washout_engine.Washout` at
            the motion rate; its state carries on from where it is).
        frame_rate: the host's rate [Hz], 60-500 and at most the motion rate.
        hold: ``HOLDS``. watchdog: s without a new frame before the motion fades out.
        start_mode, events, schedule, log, observe, keep_record: as
            :class:`~ffstwin.sim.motion.session.MotionSession`'s (``events`` default: fade in
            at 0); ``observe(rows, motion_part)`` sees each chunk.
        frame_log: a :class:`~ffstwin.host.frames.FrameLog` the frames are written to.
        duration: the run's expected length [s] (room for its states in an in-memory log).
        keep_washout: keep the washout's output of every tick (:meth:`washout_output`).
        defer_chunks: a full chunk's record (250 ticks' Python, ~3 ms here) waits for
            :meth:`idle` (or the next step) rather than lengthen the step that filled it: a
            live host calls :meth:`idle` in the frame's slack. The results are the same.
    """

    def __init__(
        self, target, washout: Washout, frame_rate: float = 120.0, hold: str = "hold",
        watchdog: float = HOST_TIMEOUT, start_mode: str = "neutral",
        events=((0.0, "fade_in"),), schedule=(), log=None, observe=None,
        keep_record: bool = True, frame_log=None, duration: float = 0.0,
        keep_washout: bool = False, defer_chunks: bool = False,
    ):  # fmt: skip
        self.twin = target if hasattr(target, "channel") else None
        base = self.base = target.motion if self.twin is not None else target
        rate = base.config.motion_rate
        if not (isinstance(frame_rate, (int, float)) and FRAME_RATES[0] <= frame_rate
                <= min(FRAME_RATES[1], rate)):  # fmt: skip
            raise FfstwinError(
                f"host frame rate {frame_rate!r} Hz: must be in [{FRAME_RATES[0]:g}, "
                f"{min(FRAME_RATES[1], rate):g}] Hz (the motion rate is {rate:g} Hz)"
            )
        if hold not in HOLDS:
            raise FfstwinError(f"host frame hold {hold!r}: one of {', '.join(HOLDS)}")
        if abs(washout.dt * rate - 1.0) > 1e-9:
            raise FfstwinError(f"the washout's tick {washout.dt:g} s is not the motion tick "
                               f"{1 / rate:g} s")  # fmt: skip
        self.frame_rate, self.hold, self.watchdog = float(frame_rate), hold, float(watchdog)
        self.motion_rate = rate
        # ticks per frame (not an integer in general: 25/6 at 120 Hz), exact
        self._per = rate_ratio(rate, self.frame_rate)
        per = self._per
        self._pattern = [math.ceil(per * (n + 1)) - math.ceil(per * n)
                         for n in range(per.denominator)]  # fmt: skip
        most = math.ceil(self._per) + 1
        self.washout = washout
        self._f3, self._w3 = np.zeros(3), np.zeros(3)
        self.frame_log = frame_log
        self._washout_rows: list | None = [] if keep_washout else None
        input_ids = ()
        self._columns: list = []
        if self.twin is not None:
            ch = self.twin.channel
            input_ids = (ch.pilot, ch.cylinder)
            geometry = self.twin.config.column.geometry
            self._grip_per_loadcell = (
                geometry.gear_ratio * geometry.base_lever / geometry.pilot_lever
            )
            self._loader = LoaderInputs(base.model, ch.cylinder, self.twin.config.column.feel)
            self._grip = 0.0

        def seen(rows, part):
            if self.twin is not None:
                self._columns.append(self.twin.channel.record_states(rows))
            if observe is not None:
                observe(rows, part)

        self.session = MotionSession(base, start_mode, events, schedule, input_ids, log, seen,
                                     keep_record, capacity=int(duration * rate),
                                     washout=washout, frame_ticks=most)  # fmt: skip
        self.session.defer_chunks = bool(defer_chunks)
        d = base.sim.data
        self._d = d
        # the arrays the readback reads, as views held once (each attribute read of MjData
        # makes a new one)
        self._qpos, self._qvel, self._act = d.qpos, d.qvel, d.act
        if self.twin is not None:
            ctrl = actuator_block(base.model, self.twin.channel.cylinder).controller_adr
            self._lc = ctrl + COLUMN_STATE["loadcell_force"]
            self._model = ctrl + COLUMN_STATE["feel_angle"]
            self._trip = ctrl + COLUMN_STATE["tripped"]
            self._col_q, self._col_v = self.twin.channel.column_q, self.twin.channel.column_v
        self._free = int(base._free_q)
        self._mc_state = self.session.mc.state
        self._trip_state = self.session.trip
        self._height = base.config.geometry.neutral_height
        self.frames = 0  # frames stepped
        self.missing = 0  # of them, missing (held)
        self._last = _LEVEL
        self._previous = _LEVEL
        self._last_fresh = 0.0
        self._faded = False

    # ------------------------------------------------------------------ stepping
    def ticks_of(self, n: int) -> int:
        """The motion ticks frame ``n`` covers (the pattern repeats every denominator of the
        ticks per frame: 6 frames at 120 Hz)."""
        pattern = self._pattern
        return pattern[n % len(pattern)]

    def step(self, frame: HostFrame | None, hands: float | None = None) -> HostReadback:
        """Advance the twin over frame ``frame`` (None: none came; the last one holds, but for
        the pilot's force when ``hands`` [N] gives it: the pilot is no part of the host).

        Raises:
            FfstwinError: a frame that is not finite or out of range (names time and field;
                nothing ran).
            SimulationError: a failure of the twin (:meth:`finish` then raises it with the
                record so far).
        """
        n = self.frames
        t_n = n / self.frame_rate
        if frame is not None:
            frame.check()
            self._previous, self._last = self._last, frame
            self._last_fresh = t_n
            if frame.mode is not None:
                self.session.add_event(t_n, frame.mode)
                if frame.mode == "fade_in":  # the host resumes: the watchdog watches again
                    self._faded = False
        else:
            self.missing += 1
            self._previous = self._last
            due = self._last_fresh + self.watchdog
            if not self._faded and due < t_n + 1.0 / self.frame_rate:
                self.session.add_event(due, "fade_out")
                self._faded = True
        if self.frame_log is not None:
            self.frame_log.add(frame, t_n, hands)
        k = self.ticks_of(n)
        f, now = self._last, self._last
        f_rows, w_rows, in_rows = self.session.frame_rows(k)
        if self.hold == "hold" or self._previous is now:
            fs, ws = self._f3, self._w3
            fs[0], fs[1], fs[2] = f.specific_force
            ws[0], ws[1], ws[2] = f.rates
            f_rows[:] = fs
            w_rows[:] = ws
        else:
            p = self._previous
            first = math.ceil(self._per * n)
            s = ((first + np.arange(k)) / self.motion_rate - t_n) * self.frame_rate
            s = s[:, None]
            df = np.subtract(now.specific_force, p.specific_force)
            f_rows[:] = np.add(p.specific_force, s * df)
            w_rows[:] = np.add(p.rates, s * np.subtract(now.rates, p.rates))
        if self.twin is not None:
            held = None if frame is not None else hands
            pilot, trim = self._loader(f, held, self._grip, t_n, 1.0 / self.frame_rate)
            in_rows[:, 0] = pilot
            in_rows[:, 1] = trim
        try:
            out = self.session.advance_frame(k, f.effects)
        except SimulationError as err:
            self._wrap(err)
            raise
        if self._washout_rows is not None:
            self._washout_rows.append(out.copy())
        self.frames = n + 1
        return self.readback()

    def idle(self) -> None:
        """The work a step left for the frame's slack (``defer_chunks``): done now."""
        self.session.settle()

    def readback(self) -> HostReadback:
        """What the host reads now (:class:`~ffstwin.host.frames.HostReadback`)."""
        time = self._d.time
        mode = MODES[int(self._mc_state[_MODE])]
        pose = self._pose()
        tripped = bool(self._trip_state[_TRIP_TICK] >= 0.0)
        if self.twin is None:
            return HostReadback(time, 0.0, 0.0, 0.0, 0.0, 0.0, mode, pose, tripped, self._faded)
        act = self._act
        lc, model, loader_trip = act[self._lc], act[self._model], bool(act[self._trip] != 0.0)
        grip = self._grip = lc * self._grip_per_loadcell
        return HostReadback(time, self._qpos[self._col_q], self._qvel[self._col_v], model, lc,
                            grip, mode, pose, tripped, self._faded, loader_trip,
                            self._loader.engaged)  # fmt: skip

    def washout_output(self):
        """The washout's output of every tick so far
        (:class:`~ffstwin.sim.motion.washout_engine.WashoutOutput`; ``keep_washout`` runs)."""
        from ffstwin.washout.layout import WO_OUT

        if self._washout_rows is None:
            raise FfstwinError("HostLoop.washout_output: the loop keeps no washout output")
        out = (np.concatenate(self._washout_rows) if self._washout_rows
               else np.zeros((0, len(WO_OUT))))  # fmt: skip
        return WashoutOutput(
            pose=out[:, :6], leg_use=out[:, WO_OUT["leg_use"]],
            adaptation=out[:, WO_OUT["adaptation"]],
            tilt_rate_limited=out[:, WO_OUT["tilt_rate_limited"]] > 0.5,
            tilt=out[:, WO_OUT["tilt_roll"] : WO_OUT["tilt_pitch"] + 1],
        )  # fmt: skip

    def _pose(self) -> tuple:
        """The platform's cab pose now, from its free joint (``MotionBaseSimulation.poses``
        for one row, in scalars)."""
        x, y, z, w, qx, qy, qz = self._qpos[self._free : self._free + 7].tolist()
        roll = math.atan2(2 * (qy * qz + w * qx), 1 - 2 * (qx * qx + qy * qy))
        pitch = -math.asin(min(1.0, max(-1.0, 2 * (qx * qz - w * qy))))
        yaw = math.atan2(2 * (qx * qy + w * qz), 1 - 2 * (qy * qy + qz * qz))
        sx, sy, sz, sr, sp, sw = _CAB_SIGNS
        return (sx * x, sy * y, sz * (z - self._height), sr * roll, sp * pitch, sw * yaw)

    def finish(self, stopped: BaseException | None = None):
        """End the run: the :class:`~ffstwin.sim.twin.run.TwinRecord` (or the motion base's
        :class:`~ffstwin.sim.motion.run.MotionRecord`); the model's parameters restored.

        Raises:
            SimulationError: the failure or ``stopped``, with the record so far as ``partial``.
        """
        try:
            motion = self.session.finish(stopped)
        except SimulationError as err:
            self._wrap(err)
            raise
        if self.twin is None:
            return motion
        return TwinRecord(motion, concatenate(self._columns))

    def _wrap(self, err: SimulationError) -> None:
        """The twin's record so far on ``err`` (the session left the motion base's)."""
        partial = getattr(err, "partial", None)
        if self.twin is not None and partial is not None and not isinstance(partial, TwinRecord):
            err.partial = TwinRecord(partial, concatenate(self._columns))
