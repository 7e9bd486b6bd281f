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

The sections are independent runs of the one configuration: :func:`qtg_report` maps them on a
:class:`ffstwin.sim.studies.sweep.SweepPool` - this process, ``workers`` local processes or a Dask
cluster - and every way gives the same report (its wall times and generation time aside;
tested). The two long sections (the frequency response and the OMCT, about 2 min each on the
full grids) then run side by side on free cores (on this project's saturated 2-core host two
processes measured no faster than one: the README's sweeps section).

On the defaults every section passes. With the follower's position gain x5 both control
sections fail (on the rigid linkage the oscillation monitor trips, the release reads 0.092 s
from 0.9 to 0.1 A_d against the model's 0.144 s and the static gradient 10.3 N/deg against
35.6); with the jack servos' KP x3 the frequency response fails (gain peaks of 7.4-15.1 dB on
all six DOFs against +3 dB) and the other motion sections still pass.
"""

from __future__ import annotations

import contextlib
import datetime
import importlib
import math
import time
from collections.abc import Callable

import numpy as np

from ffstwin.errors import RunInterrupted, SimulationError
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
    except RunInterrupted:  # a Ctrl-C: the report stops, not this section alone
        raise
    except SimulationError as err:
        return section_result(
            name, [], {}, "the section's run failed", [" ".join(str(err).split())]
        )


def _timed_section(name: str, config: ReportConfig) -> dict:
    """Section ``name``'s JSON with its ``wall_s`` [s] (where it ran: a worker's, for a
    mapped report)."""
    t0 = time.perf_counter()
    result = _jsonable(_run_section(name, config))
    result["wall_s"] = time.perf_counter() - t0
    return result


def qtg_report(
    config: ReportConfig | None = None,
    progress: Callable[[str, dict | None], None] | None = None,
    workers: int = 1,
    cluster: str | None = None,
) -> dict:
    """Run ``config``'s sections (default: all, on the default twin) and judge them, here, on
    ``workers`` local processes or on the Dask cluster at ``cluster`` (module doc).

    Args:
        progress: called with (section, None) before each section and (section, its result)
            after it; a mapped report calls them in the sections' order as each result is
            awaited (the sections running meanwhile).

    Returns:
        The report (module doc), strict-JSON-able: ``passed``, ``configuration``,
        ``summary`` (one row per section: ``passed``, criteria judged and failed, ``wall_s``),
        ``sections`` (by name), ``wall_s`` [s] and ``generated_utc``.

    Raises:
        FfstwinError: ``cluster`` not reachable (before any section runs).
    """
    from ffstwin.sim.studies.sweep import SweepPool

    config = config or ReportConfig()
    sections = {}
    start = time.perf_counter()
    names = config.sections
    with (
        SweepPool(min(workers, len(names)), cluster, preload=[__name__]) as pool,
        contextlib.closing(pool.imap(_timed_section, [(n, config) for n in names])) as results,
    ):
        for name in names:
            if progress is not None:
                progress(name, None)
            sections[name] = next(results)
            if progress is not None:
                progress(name, sections[name])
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
