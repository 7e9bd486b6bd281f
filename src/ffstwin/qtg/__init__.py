"""Qualification-style tests (14 CFR Part 60 style) producing pass/fail data and plots.

The names below are imported on first use: a run that needs one metric module does not
load the others (the motion frequency response pulls in the thread pool and every runner).
"""

import importlib

_NAMES = {
    "analyse_free_response": "ffstwin.qtg.control_dynamics",
    "compare_free_responses": "ffstwin.qtg.control_dynamics",
    "read_response_csv": "ffstwin.qtg.control_dynamics",
    "frequency_response": "ffstwin.qtg.motion_frequency_response",
    "qtg_report": "ffstwin.qtg.report",
    "repeatability": "ffstwin.qtg.motion_tests",
    "transport_delay": "ffstwin.qtg.motion_tests",
    "turn_around": "ffstwin.qtg.motion_tests",
}
__all__ = sorted(_NAMES)


def __getattr__(name: str):
    if name in _NAMES:
        return getattr(importlib.import_module(_NAMES[name]), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
