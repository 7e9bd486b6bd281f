"""Qualification-style tests (14 CFR Part 60 style) producing pass/fail data and plots."""

from ffstwin.qtg.control_dynamics import (
    analyse_free_response,
    compare_free_responses,
    read_response_csv,
)
from ffstwin.qtg.motion_frequency_response import frequency_response
from ffstwin.qtg.motion_tests import repeatability, turn_around

__all__ = [
    "frequency_response",
    "turn_around",
    "repeatability",
    "analyse_free_response",
    "compare_free_responses",
    "read_response_csv",
]
