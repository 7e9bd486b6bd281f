"""A motion-base run in progress, advanced a few ticks at a time: how every run is driven.

:class:`MotionSession` owns what the native loop (:func:`ffstwin.sim.native.loops.run_motion`)
carries from one call to the next - the motion control's state, the accumulator, the
tracking-error trip, the events and parameter changes still to come - and the state log. Its
:meth:`~MotionSession.advance` runs any number of ticks on the cues (and the other actuators'
inputs) it is handed, in one native call whose arguments were packed once
(:class:`~ffstwin.sim.native.loader.PreparedCall`): a host frame's four or five ticks cost one
ctypes call. The record is derived from the states a chunk (``chunk`` ticks) at a time, and
the log streamed at the same boundaries, whatever the calls' sizes: the same ticks give the same
bits in chunks of 250 (the offline run, :meth:`MotionBaseSimulation.run`) or frame by frame
(:mod:`ffstwin.sim.twin.host_loop`).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np

from ffstwin.controllers.motion_layout import EVENT_CODES, MODE_CODES
from ffstwin.errors import FfstwinError, SimulationError
from ffstwin.sim import interrupt, native
from ffstwin.sim.actuators.electric.bus import BUS_SIZE, bus_vector
from ffstwin.sim.coupling import parameter_column
from ffstwin.sim.motion import electric_base
from ffstwin.sim.native_loop import ACCUMULATOR, TRIP
from ffstwin.sim.recording import STATE_SPEC, StateLog
from ffstwin.sim.runner import native_arguments
from ffstwin.sim.simulation import mark_first_step

__all__ = ["MotionSession"]

_TRIP_TICK = TRIP["tick"]
# the loop's per-tick outputs: name -> row width (0: a scalar per tick)
_OUTPUTS = {"weights": 0, "extensions": 6, "modes": 0, "supplies": 0, "sensors": 6,
            "gaps": 0, "leg_errors": 6}  # fmt: skip


class MotionSession:
    """One run of ``base`` (an entered :class:`~ffstwin.sim.motion.run.MotionBaseSimulation`)
    from ``start_mode``, advanced by :meth:`advance` and ended by :meth:`finish`.

    Args:
        events: (time [s], action) mode events, any order (more with :meth:`add_event`).
        schedule: (time [s], actuator id, ``actuator_user`` column, value) parameter changes.
        input_ids: the other actuators whose ctrl each tick's ``inputs`` row sets.
        log: an empty state log (default: one held in memory).
        observe, keep_record, chunk: as :meth:`MotionBaseSimulation.run`'s.
        capacity: ticks to make room for in a new in-memory log.
        washout, frame_ticks: the washout (a :class:`~ffstwin.sim.motion.washout_engine.Washout`,
            its state carried on) run online by :meth:`advance_frame`, at most ``frame_ticks``
            ticks a frame (None: :meth:`advance` only, on cues computed ahead).
    """

    def __init__(
        self,
        base,
        start_mode: str = "neutral",
        events=(),
        schedule=(),
        input_ids=(),
        log: StateLog | None = None,
        observe: Callable | None = None,
        keep_record: bool = True,
        chunk: int | None = None,
        capacity: int = 0,
        washout=None,
        frame_ticks: int = 0,
    ):
        self.base = base
        c = base.config
        sim, m, d = base.sim, base.model, base.sim.data
        self.rate = c.motion_rate
        self.chunk = max(1, int(chunk or interrupt.MOTION_CHUNK_TICKS))
        self.input_ids = np.array(list(input_ids), dtype=np.int64)
        changes = sorted(schedule, key=lambda ch: ch[0])
        self._change_ticks = np.array(
            [max(0, math.ceil(t * self.rate - 1e-9)) for t, *_ in changes], dtype=np.int64
        )
        self._change_rel = self._change_ticks.copy()  # relative to a call's first tick
        cells = np.array([(a, col) for _, a, col, _ in changes], dtype=np.int64)
        self._change_cells = cells.reshape(len(changes), 2)
        self._change_values = np.array([v for *_, v in changes], dtype=float)
        self.mc = mc = base.start(start_mode)
        self._user_before = m.actuator_user.copy()
        trip = self.trip = np.zeros(len(TRIP))
        tt = c.tracking_trip
        tick = base.steps_per_tick * m.opt.timestep
        trip[TRIP["limit"]] = tt.limit
        trip[TRIP["persistence"]] = tt.ticks(tick)
        trip[TRIP["tick"]] = -1.0
        trip[TRIP["leg"]] = -1.0
        servo = "electric_servo" if c.electric else "jack_servo"
        trip[TRIP["scale_column"]] = parameter_column(servo, "position_scale")
        trip[TRIP["offset_column"]] = parameter_column(servo, "position_offset")
        trip[TRIP["decay"]] = math.exp(-tick / tt.dump_time)
        # tripped, the hydraulic jacks' anti-cavitation check valves go in, the electric ones'
        # brakes are applied (and either supply decays: the accumulator dumped, the bus off)
        trip[TRIP["anti_cavitation_column"]] = (
            electric_base.BRAKE_COLUMN if c.electric
            else parameter_column("ehv", "anti_cavitation")
        )  # fmt: skip
        self.trip_time: float | None = None
        acc = c.accumulator
        ps0 = (c.electric_jack.nominal_bus_voltage if c.electric
               else c.jack_params.supply.supply_pressure)  # fmt: skip
        self.accumulator = np.array([acc.precharge_pressure, acc.volume, acc.leakage_flow,
                                     acc.volume * acc.precharge_pressure / ps0, ps0])  # fmt: skip
        assert len(self.accumulator) == len(ACCUMULATOR)
        self.bus = np.zeros(BUS_SIZE)  # an electric base's DC bus and drive sequence
        if c.electric:
            cp = sim.coupling
            self.bus = bus_vector(c.electric_jack, cp.act_adr[base._jk], cp.block_adr[base._jk],
                                  base.hold_current, d.act,
                                  "running" if start_mode == "neutral" else "parked")  # fmt: skip
        self._events: list[tuple[float, int]] = []
        self._event_times = np.zeros(0)
        self._event_codes = np.zeros(0, dtype=np.int64)
        self._next_event = 0
        self._next_change = 0
        self.log = log if log is not None else StateLog(m, "", capacity=capacity + 1)
        if self.log.count:
            raise FfstwinError("MotionSession needs an empty state log")
        self.log.append(d)
        self.observe, self.keep_record = observe, keep_record
        self._frame_room = int(frame_ticks) if washout is not None else 0
        size = self.chunk + self._frame_room
        self._out = {n: np.zeros((size, w) if w else size) for n, w in _OUTPUTS.items()}
        self._cues = np.zeros((size, 6))
        self._inputs = np.zeros((size, self.input_ids.size))
        self._start = {  # the values of row 0, the start state
            "weights": np.zeros(1),
            "extensions": mc.extension.copy()[None],
            "modes": np.array([float(MODE_CODES[start_mode])]),
            "supplies": np.array([ps0]),
            "sensors": d.sensordata[base._acc_adr].copy()[None],
            "gaps": np.array([base._loop_gap_now()]),
            "leg_errors": np.zeros((1, 6)),
            "cues": np.zeros((1, 6)),
        }
        self._parts: list[dict] = []
        self._guess = [np.zeros(6)]  # the forward kinematics' start, carried from row to row
        self.ticks = 0  # ticks done
        self._k0 = 0  # the first tick of the chunk in progress
        self._j = 0  # its ticks done
        self._rows: np.ndarray | None = None  # its state rows (row 0: its start)
        # a full chunk left open for settle() (a live host's slack) rather than closed at once
        self.defer_chunks = False
        self._full = False
        self._failed = False
        self._finished = False
        fns, maddr, daddr, ctrl, act, status, warnings, fatal = native_arguments(sim)
        motion_args = (
            fns, maddr, daddr, ctrl, base._jack_u, act, status, warnings, fatal,
            np.zeros((2, self.log.size)), int(STATE_SPEC), mc.packed, mc.platform_anchors,
            mc.base_anchors, mc.neutral, mc.state, self._cues, self._event_times,
            self._event_codes, base.steps_per_tick, d.qvel, base._jack_v,
            c.jack_params.cylinder.piston_area, self.accumulator, m.actuator_user,
            electric_base.BUS_COLUMN if c.electric else sim.coupling.supply_column,
            d.sensordata, base._acc_adr, d.site_xpos,
            base._gap_sites, self._out["weights"], self._out["extensions"], self._out["modes"],
            self._out["supplies"], self._out["sensors"], self._out["gaps"], base._load_u,
            base.leg_inertia, np.zeros(6),
            c.load_pressure_limit * c.jack_params.supply.supply_pressure, self.input_ids,
            self._inputs, d.qpos, np.ascontiguousarray(base._jack_q, dtype=np.int64),
            self._change_rel, self._change_cells, self._change_values, trip,
            self._out["leg_errors"], self.bus,
        )  # fmt: skip
        from ffstwin.washout.layout import WO_OUT

        rows = size if washout is not None else 0
        self._wo_f, self._wo_w = np.zeros((rows, 3)), np.zeros((rows, 3))
        self._wo_out = np.zeros((rows, len(WO_OUT)))
        self._effects = np.zeros(6)
        self._effects_on = False
        if washout is not None:
            w = washout
            online = (w.packed, w.state, w._cache, w._work, self._wo_f, self._wo_w,
                      *w._anchors)  # fmt: skip
        else:  # (never read: the cues are computed ahead)
            online = (np.zeros(0), np.zeros(0), np.zeros((0, 16)), np.zeros((0, 16)),
                      self._wo_f, self._wo_w, np.zeros((0, 3)), np.zeros((0, 3)),
                      np.zeros(0))  # fmt: skip
        self._call = native.prepare("run_motion", *motion_args, 0, *online, self._wo_out,
                                    self._effects)  # fmt: skip
        self._online_slot = self._call._slots["online"]
        self._calls = {"motion": self._call, "frame": self._call}  # (two sets of windows)
        self._online = washout is not None
        self._event_window = -1  # the event rows the call's argv points at (-1: re-point)
        self._change_window = -1
        self._windows: dict = {}
        for t, action in events:
            self.add_event(t, action)
        mark_first_step()

    @property
    def time(self) -> float:
        """The time of the state now [s] (the next tick's start)."""
        return float(self.base.sim.data.time)

    def add_event(self, time: float, action: str) -> None:
        """A mode event (``EVENTS``) due at ``time`` [s] (at the first tick starting then or
        later; one already past is due at the next tick)."""
        self._events.append((float(time), EVENT_CODES[action]))
        pending = sorted(self._events[self._next_event :], key=lambda e: e[0])
        self._events[self._next_event :] = pending
        self._event_times = np.array([e[0] for e in self._events], dtype=float)
        self._event_codes = np.array([e[1] for e in self._events], dtype=np.int64)
        self._call.bind("event_times", self._event_times)
        self._call.bind("event_codes", self._event_codes)
        self._event_window = -1  # re-pointed at the next call

    def advance(self, cues: np.ndarray, inputs: np.ndarray | None = None) -> None:
        """Run one tick per row of ``cues`` ((k, 6) cab poses), with ``inputs`` ((k, n) ctrl
        of ``input_ids``) set at each tick start.

        Raises:
            SimulationError: a failure (then only :meth:`finish` may follow; it raises the
                error with the record up to it).
        """
        k = cues.shape[0]
        done = 0
        while done < k and not self._failed:
            n = min(k - done, self.chunk - self._j)
            self._run(cues[done : done + n], None if inputs is None else inputs[done : done + n])
            done += n
        if self._failed:
            self.finish()

    def _begin(self) -> None:
        """The chunk's state rows, reserved in the log if the chunk is new (both calls see
        them); a full chunk still open (``defer_chunks``) is closed first."""
        if self._full:
            self._close_chunk()
        if self._rows is not None:
            return
        self._rows = self.log.reserve(self.chunk + self._frame_room, with_last=True)
        extra = (1,) + (0,) * (2 + len(_OUTPUTS))
        self._windows = {}
        self._call.bind("states", self._rows)
        for name, call in self._calls.items():
            names = ("states", "cues", "inputs", *_OUTPUTS)
            more = ("wo_f", "wo_w", "wo_out") if name == "frame" else ()
            self._windows[name] = call.windows(names + more, extra=extra + (0,) * len(more))

    def _run(self, cues: np.ndarray, inputs) -> None:
        n, j = cues.shape[0], self._j
        self._begin()
        self._cues[j : j + n] = cues
        if self.input_ids.size:
            self._inputs[j : j + n] = inputs
        self._go("motion", j, n)

    def frame_rows(self, ticks: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The next ``ticks`` rows to fill before :meth:`advance_frame`: the washout's inputs
        (specific force, body rates: (ticks, 3) each) and the other actuators' inputs."""
        self._begin()
        j = self._j
        return self._wo_f[j : j + ticks], self._wo_w[j : j + ticks], self._inputs[j : j + ticks]

    def advance_frame(self, ticks: int, effects=None) -> np.ndarray:
        """Run ``ticks`` ticks on the rows :meth:`frame_rows` handed out: the washout online
        and the motion base in one native call (a frame never splits across chunks: a chunk
        ends after the frame that fills it). ``effects``: a cab pose (6,) added to every
        tick's. Returns the washout's output rows of the ticks ((ticks, ``WO_OUT``)).

        Raises:
            FfstwinError: a washout input that is not finite (nothing ran).
            SimulationError: a failure (the run has ended: :meth:`finish` raised it).
        """
        if not self._online:
            raise FfstwinError("MotionSession.advance_frame: the session has no washout")
        if ticks > self._frame_room:
            raise FfstwinError(f"MotionSession.advance_frame: {ticks} ticks, at most "
                               f"{self._frame_room}")  # fmt: skip
        self._begin()
        j = self._j
        if effects is not None or self._effects_on:
            self._effects[:] = 0.0 if effects is None else effects
            self._effects_on = effects is not None
        self._go("frame", j, ticks)
        if self._failed:
            self.finish()
        return self._wo_out[j : j + ticks]

    def _go(self, which: str, j: int, n: int) -> None:
        """The native call ``which`` ("motion", "frame") on rows j .. j + n of the chunk."""
        call = self._call
        call.argv[self._online_slot] = 1 if which == "frame" else 0
        self._windows[which].set(j, n)
        pending = len(self._events) - self._next_event
        if pending != self._event_window:
            call.rows("event_times", self._next_event, pending)
            call.rows("event_codes", self._next_event, pending)
            self._event_window = pending
        m = self._change_ticks.shape[0] - self._next_change
        if m or self._change_window:
            self._change_rel[:m] = self._change_ticks[self._next_change :] - self.ticks
            call.rows("schedule_ticks", 0, m)
            call.rows("schedule_cells", self._next_change, m)
            call.rows("schedule_values", self._next_change, m)
            self._change_window = m
        trip = self.trip
        tripped = trip[_TRIP_TICK] >= 0
        ticks = call()
        if ticks < 0:  # the washout's input (the frame path): nothing ran
            k = -ticks - 1
            raise FfstwinError(
                f"washout input at tick {k} of the frame (t = {self.time:.6g} s) is not "
                f"finite: f = {self._wo_f[j + k].tolist()}, w = {self._wo_w[j + k].tolist()}"
            )
        if not tripped and trip[_TRIP_TICK] >= 0:
            self.trip_time = float(self._rows[j + int(trip[_TRIP_TICK]) + 1, 0])
            trip[_TRIP_TICK] += self.ticks
        self.log.count += ticks
        self._j += ticks
        self.ticks += ticks
        if ticks < n:  # a failure: finish() has sim.check() name it
            self._failed = True
            return
        # the events due by the last tick start, the changes by the last tick
        if pending:
            last_start = self._rows[j + ticks - 1, 0] + 1e-12
            self._next_event += int(np.searchsorted(self._event_times[self._next_event :],
                                                    last_start, side="right"))  # fmt: skip
        if m:
            self._next_change += int(np.searchsorted(self._change_ticks[self._next_change :],
                                                     self.ticks - 1, side="right"))  # fmt: skip
        if self._j >= self.chunk:
            if self.defer_chunks:
                self._full = True  # (closed by settle(), or by the next call's _begin)
            else:
                self._close_chunk()

    def _close_chunk(self) -> None:
        """The full chunk's record taken, its states flushed, the next chunk's rows due."""
        self._take(self._j)
        self.log.flush()
        self._rows, self._k0, self._j = None, self.ticks, 0
        self._full = False

    def settle(self) -> None:
        """Close a full chunk now (its record and the log's flush, ~3 ms of Python on this
        host for 250 ticks): a live host calls this in a frame's slack, after the frame's step
        and before the wait for the next, so the chunk's work does not lengthen a step
        (``defer_chunks``). A no-op if no chunk is full."""
        if self._full:
            self._close_chunk()

    def _take(self, ticks: int) -> None:
        """The record's rows of the chunk's first ``ticks`` ticks (the start row first)."""
        values = {name: a[:ticks] for name, a in self._out.items()}
        values["cues"] = self._cues[:ticks]
        rows = self._rows
        if self._k0 == 0:
            values = {k: np.concatenate([self._start[k], v]) for k, v in values.items()}
            rows = rows[: ticks + 1]
        else:
            rows = rows[1 : ticks + 1]
        part = self.base._record_rows(rows, values, self._guess)
        if self.keep_record or not self._parts:
            self._parts.append(part)  # (not kept: the first only, for the record's shape)
        if self.observe is not None:
            self.observe(rows, self.base._record([part], self.trip_time, None))

    def record(self):
        """The record of the chunks completed so far."""
        return self.base._record(self._parts, self.trip_time, self.trip_leg)

    @property
    def trip_leg(self) -> int | None:
        return int(self.trip[TRIP["leg"]]) if self.trip[TRIP["tick"]] >= 0 else None

    def finish(self, stopped: BaseException | None = None):
        """End the run: the last chunk's record, the model's parameters restored; returns the
        :class:`~ffstwin.sim.motion.run.MotionRecord`.

        Raises:
            SimulationError: the failure that stopped it, or ``stopped`` (a
                :class:`~ffstwin.errors.RunInterrupted`), with the record so far as
                ``partial``.
        """
        if self._finished:
            raise FfstwinError("MotionSession.finish: the run has ended")
        self.settle()
        self._finished = True
        base = self.base
        base.model.actuator_user[:] = self._user_before
        try:
            base.sim.check()
            if stopped is not None:
                raise stopped
        except SimulationError as err:
            if self._failed and err.time is not None:
                self.log.truncate_after(err.time)
                ticks = self.log.count - 1 - self._k0
            else:
                ticks = self._j
            if ticks > 0 and self._rows is not None:
                self._take(ticks)
            err.partial = self.record()
            raise
        if self._j or not self._parts:  # (a run of no tick: its record is the start row)
            self._begin()
            self._take(self._j)
        return self.record()
