"""Controllers: pure, small, stateful only where a controller has state."""

from ffstwin.controllers.pid import SIMPLE_FEEDBACK, TUNED_PID, PidController, PidGains

__all__ = ["PidGains", "PidController", "SIMPLE_FEEDBACK", "TUNED_PID"]
