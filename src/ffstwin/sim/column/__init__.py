"""The control-loading column: the elevator channel's runs (:mod:`~ffstwin.sim.column.run`),
the channel as a part of a bigger model (:mod:`~ffstwin.sim.column.channel`), the host
functions stepped tick by tick (:mod:`~ffstwin.sim.column.host`), the twin linearised
(:mod:`~ffstwin.sim.column.linear`) and the linkage identified from a chirp
(:mod:`~ffstwin.sim.column.identification`)."""

from ffstwin.sim.column.run import ColumnConfig, ColumnRecord, ColumnSimulation

__all__ = ["ColumnConfig", "ColumnRecord", "ColumnSimulation"]
