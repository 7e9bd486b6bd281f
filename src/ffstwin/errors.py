"""The one error hierarchy of ffstwin: every error is a ``ValueError`` subclass."""

from __future__ import annotations

__all__ = ["FfstwinError", "ParameterError", "SimulationError", "ScenarioError", "RunInterrupted"]


class FfstwinError(ValueError):
    """Base class of every error ffstwin raises on purpose."""


class ParameterError(FfstwinError):
    """A parameter object was built with an invalid value (names field, value, unit)."""


class ScenarioError(FfstwinError):
    """A scenario, profile or data file is malformed (names the field or row)."""


class SimulationError(FfstwinError):
    """A run stopped because the model left its valid domain (names time and state).

    Attributes:
        time: simulation time of the failure [s], or None if unknown.
        recording: path of the state log written up to the failure, if any.
    """

    def __init__(self, message: str, time: float | None = None, recording: str | None = None):
        super().__init__(message)
        self.time = time
        self.recording = recording

    def as_summary(self) -> dict:
        """What a run's summary / metrics file says of the stop: the message, whether the user
        interrupted it, and when [s]."""
        return {"failure": str(self), "interrupted": isinstance(self, RunInterrupted),
                "stopped_at_s": self.time}  # fmt: skip


class RunInterrupted(SimulationError):
    """A run stopped on the user's interrupt (Ctrl-C, SIGINT) at ``time`` [s]: everything up to
    then is kept (the state log, the record as ``partial``), as for any other stop; ``ffstwin``
    exits 130 on it."""
