"""The composed twin: the motion base with the elevator column in its cab
(:mod:`~ffstwin.sim.twin.run`)."""

from ffstwin.sim.twin.run import TwinConfig, TwinRecord, TwinSimulation

__all__ = ["TwinConfig", "TwinRecord", "TwinSimulation"]
