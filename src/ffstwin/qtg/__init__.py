"""Qualification-style tests (14 CFR Part 60 style) producing pass/fail data and plots."""

from ffstwin.qtg.motion_tests import frequency_response, repeatability, turn_around

__all__ = ["frequency_response", "turn_around", "repeatability"]
