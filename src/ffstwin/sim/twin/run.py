"""The composed twin: the motion base with the elevator column in its cab (one MuJoCo model,
:mod:`ffstwin.mjcf.twin`), all seven EHV actuators through one coupling, stepped by the native
motion-base loop - the six jacks under the motion control and their servos, the column's
cylinder under its own native loop (load cell, feel model, follower) inside every physics
step."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from ffstwin.errors import SimulationError
from ffstwin.mjcf.twin import PREFIX, ColumnMount, attach_column
from ffstwin.sim import interrupt
from ffstwin.sim.column.channel import ColumnChannel
from ffstwin.sim.column.run import ColumnConfig, ColumnRecord
from ffstwin.sim.motion.run import (
    MotionBaseConfig,
    MotionBaseSimulation,
    MotionProfile,
    MotionRecord,
    sample,
)
from ffstwin.sim.recording import StateLog

__all__ = ["TwinConfig", "TwinRecord", "TwinSimulation"]


@dataclass(frozen=True)
class TwinConfig:
    motion: MotionBaseConfig = field(default_factory=MotionBaseConfig)
    column: ColumnConfig = field(default_factory=ColumnConfig)
    mount: ColumnMount = field(default_factory=ColumnMount)


@dataclass
class TwinRecord:
    """A run's motion-base and column signals (both at the motion rate)."""

    motion: MotionRecord
    column: ColumnRecord


def concatenate(records: list):
    """One record (a dataclass of per-sample arrays) of consecutive ``records``' samples."""
    first = records[0]
    values = {}
    for f in dataclasses.fields(first):
        v = getattr(first, f.name)
        values[f.name] = (np.concatenate([getattr(r, f.name) for r in records])
                          if isinstance(v, np.ndarray) else v)  # fmt: skip
    return type(first)(**values)


class TwinSimulation:
    """The composed twin; a context manager owning the MuJoCo callbacks while open."""

    def __init__(self, config: TwinConfig | None = None):
        self.config = cfg = config or TwinConfig()
        channel: list[ColumnChannel] = []

        def extend(spec) -> None:
            attach_column(spec, cfg.column.geometry, cfg.column.linkage, cfg.mount)
            channel.append(ColumnChannel(spec, cfg.column, prefix=PREFIX))

        self.motion = MotionBaseSimulation(cfg.motion, extend=extend)
        self.channel = channel[0]
        self.channel.bind(self.motion.model)
        self.model = self.motion.model

    def __enter__(self) -> TwinSimulation:
        self.motion.__enter__()
        return self

    def __exit__(self, *exc) -> None:
        self.motion.__exit__(*exc)

    @property
    def sim(self):
        return self.motion.sim

    @interrupt.guarded
    def run(
        self, profile: MotionProfile, pilot_force=0.0, trim_torque=0.0,
        log: StateLog | None = None, faults=(),
    ) -> TwinRecord:  # fmt: skip
        """Fly ``profile`` on the base with the pilot's force on the grip [N] and the host's
        trim torque [N m] on the column: each a constant or a function of time [s], sampled
        at every motion tick start. ``faults``: the jack and load-cell faults
        (:class:`~ffstwin.sim.faults.Fault`) to inject (the profile and trim carry the
        others: :func:`ffstwin.sim.faults.inject`). A Ctrl-C stops it at a check (the
        sampling, each chunk), as :class:`~ffstwin.errors.RunInterrupted`."""
        from ffstwin.sim.faults import schedule

        rate = self.config.motion.motion_rate
        t = np.arange(int(round(profile.duration * rate))) / rate

        def sampled(u):
            return sample(u, t, 1)[:, 0] if callable(u) else float(u)

        log = log if log is not None else StateLog(self.model, "")
        inputs = {self.channel.pilot: sampled(pilot_force),
                  self.channel.cylinder: sampled(trim_torque)}  # fmt: skip
        changes = schedule(tuple(faults), self, profile.duration)
        columns = []  # the column's record, chunk by chunk, from the same states

        def observe(rows, motion):
            columns.append(self.channel.record_states(rows))

        try:
            motion = self.motion.run(profile, log=log, inputs=inputs, schedule=changes,
                                     observe=observe)  # fmt: skip
        except SimulationError as err:
            if getattr(err, "partial", None) is not None:
                err.partial = TwinRecord(err.partial, concatenate(columns))
            raise
        return TwinRecord(motion, concatenate(columns))
