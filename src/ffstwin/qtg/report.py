"""The QTG report: every qualification test of the twin on one configuration, judged.

:func:`qtg_report` runs the selected sections (:data:`~ffstwin.qtg.report_config.SECTIONS`:
control dynamics and statics, the motion system's frequency response, turn-around,
repeatability and transport delay, the OMCT) on a :class:`ReportConfig` and returns one
JSON-able dict: per section its ``passed``, the ``criteria`` (each with the measured value, the
reference where there is one, the tolerance and why it is that) and the ``data`` its plots are
drawn from; the report ``passed`` when every section did. ``ffstwin.visualization.report_html``
writes it as one self-contained HTML page; ``ffstwin qtg report`` writes both.

What each section judges, and on what grounds, is in :mod:`ffstwin.qtg.report_control`,
:mod:`ffstwin.qtg.report_motion` and :mod:`ffstwin.qtg.report_omct`. A section whose run left
the model's domain (a mistuned loop can empty a chamber) fails with the error in its
``errors``; the remaining sections still run.

On the defaults every section passes. With the follower's position gain x5 both control
sections fail (on the rigid linkage the oscillation monitor trips, the release reads 0.092 s
from 0.9 to 0.1 A_d against the model's 0.144 s and the static gradient 10.3 N/deg against
35.6); with the jack servos' KP x3 the frequency response fails (gain peaks of 7.4-15.1 dB on
all six DOFs against +3 dB) and the other motion sections still pass.
"""

from __future__ import annotations

import datetime
import importlib
import math
import time
from collections.abc import Callable

import numpy as np

from ffstwin.errors import SimulationError
from ffstwin.qtg.report_config import SECTIONS, TITLES, ReportConfig, section_result

__all__ = ["qtg_report", "ReportConfig", "SECTIONS", "RUNNERS"]

RUNNERS = {
    "control-dynamics": ("ffstwin.qtg.report_control", "control_dynamics"),
    "control-statics": ("ffstwin.qtg.report_control", "control_statics"),
    "motion-frequency-response": ("ffstwin.qtg.report_motion", "motion_frequency_response"),
    "turn-around": ("ffstwin.qtg.report_motion", "turn_around"),
    "repeatability": ("ffstwin.qtg.report_motion", "repeatability"),
    "transport-delay": ("ffstwin.qtg.report_motion", "transport_delay"),
    "omct": ("ffstwin.qtg.report_omct", "omct_section"),
}


def _jsonable(value):
    """``value`` with numpy scalars and arrays as Python ones and non-finite floats as None
    (strict JSON)."""
    if isinstance(value, dict):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_jsonable(v) for v in value]
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def _run_section(name: str, config: ReportConfig) -> dict:
    module, function = RUNNERS[name]
    try:
        return getattr(importlib.import_module(module), function)(config)
    except SimulationError as err:
        return section_result(
            name, [], {}, "the section's run failed", [" ".join(str(err).split())]
        )


def qtg_report(
    config: ReportConfig | None = None, progress: Callable[[str, dict | None], None] | None = None
) -> dict:
    """Run ``config``'s sections (default: all, on the default twin) and judge them.

    Args:
        progress: called with (section, None) before each section and (section, its result)
            after it.

    Returns:
        The report (module doc), strict-JSON-able: ``passed``, ``configuration``,
        ``summary`` (one row per section: ``passed``, criteria judged and failed, ``wall_s``),
        ``sections`` (by name), ``wall_s`` [s] and ``generated_utc``.
    """
    config = config or ReportConfig()
    sections = {}
    start = time.perf_counter()
    for name in config.sections:
        if progress is not None:
            progress(name, None)
        t0 = time.perf_counter()
        result = _jsonable(_run_section(name, config))
        result["wall_s"] = time.perf_counter() - t0
        sections[name] = result
        if progress is not None:
            progress(name, result)
    summary = []
    for name, s in sections.items():
        judged = [c for c in s["criteria"] if c["judged"]]
        summary.append(
            {
                "section": name,
                "title": TITLES[name],
                "passed": s["passed"],
                "criteria_judged": len(judged),
                "criteria_failed": sum(not c["passed"] for c in judged),
                "runs_failed": len(s["errors"]),
                "wall_s": s["wall_s"],
            }
        )
    from ffstwin import __version__

    return {
        "title": "ffstwin QTG report",
        "passed": all(s["passed"] for s in sections.values()),
        "configuration": _jsonable(config.to_json()),
        "summary": summary,
        "sections": sections,
        "wall_s": time.perf_counter() - start,
        "generated_utc": datetime.datetime.now(datetime.UTC).strftime("%Y-%m-%d %H:%M:%S UTC"),
        "ffstwin_version": __version__,
    }
