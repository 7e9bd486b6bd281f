"""``ffstwin qtg report``: every QTG section on one configuration of the twin, judged, written
as ``report.html`` (one self-contained page: summary, per-section criteria and plots) and
``report.json`` (the same content) in ``--out``.

Wall time of the full default report on this project's 2-core machine, measured while another
job shared the cores (the report got ~1.1 of them): 5.7 and 5.9 min, of which the motion
frequency response 2.7-2.9 min and the OMCT 2.8 min; the other five sections take 5 s together.
Run alone on freer cores the two long sections took 106 s and 122 s (about 4 min in all).
``--workers 2`` (or ``--cluster``) runs the sections side by side (the same report).
"""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

__all__ = ["run_qtg_report", "print_summary"]


def run_qtg_report(
    out: str | Path,
    follower_gain_scale: float = 1.0,
    servo_gain_scale: float = 1.0,
    sections: Sequence[str] | None = None,
    progress: Callable[[str, dict | None], None] | None = None,
    workers: int = 1,
    cluster: str | None = None,
    actuators: str = "hydraulic",
) -> dict:
    """Run the report (:func:`ffstwin.qtg.report.qtg_report`) with the follower's position gain
    and the jack servos' KP times the scales, on ``sections`` (default all), its sections on
    ``workers`` local processes or the Dask cluster at ``cluster`` (the same report every way),
    the motion base on ``actuators``, and write ``out/report.json`` and ``out/report.html``.

    Returns:
        {"report": the report dict, "files": {"html": path, "json": path}}.
    """
    from ffstwin.qtg.report import SECTIONS, ReportConfig, qtg_report
    from ffstwin.visualization.report_html import write_report_html

    config = ReportConfig(
        follower_gain_scale=follower_gain_scale,
        servo_gain_scale=servo_gain_scale,
        sections=tuple(s for s in SECTIONS if sections is None or s in sections),
        actuators=actuators,
    )
    report = qtg_report(config, progress, workers, cluster)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.json").write_text(json.dumps(report, indent=1, allow_nan=False))
    html = write_report_html(report, out / "report.html")
    return {"report": report, "files": {"html": str(html), "json": str(out / "report.json")}}


def print_summary(report: dict, files: dict) -> None:
    """The summary table (section, result, criteria failed of judged, wall time) and the
    files."""
    from rich.console import Console
    from rich.table import Table

    table = Table(title=f"QTG report: {'PASS' if report['passed'] else 'FAIL'}")
    table.add_column("section")
    table.add_column("result")
    table.add_column("failed / judged", justify="right")
    table.add_column("wall (s)", justify="right")
    for s in report["summary"]:
        word = "PASS" if s["passed"] else "FAIL"
        runs = f", {s['runs_failed']} run(s) failed" if s["runs_failed"] else ""
        table.add_row(
            s["section"],
            f"[{'green' if s['passed'] else 'red'}]{word}[/]",
            f"{s['criteria_failed']} / {s['criteria_judged']}{runs}",
            f"{s['wall_s']:.1f}",
        )
    table.add_row("overall", "PASS" if report["passed"] else "FAIL", "", f"{report['wall_s']:.1f}")
    Console().print(table)
    for s in report["sections"].values():
        failed = [c for c in s["criteria"] if c["judged"] and not c["passed"]]
        for c in failed[:4]:
            print(f"  FAIL {s['name']}: {c['name']}: {_shown(c['measured'])} ({c['tolerance']})")
        if len(failed) > 4:
            print(f"  ... and {len(failed) - 4} more in {s['name']}")
        for m in s["errors"][:2]:
            print(f"  run failed in {s['name']}: {m[:160]}")
    for key, path in files.items():
        print(f"  {key:5s} {Path(path).resolve()}")


def _shown(value) -> str:
    from ffstwin.visualization.report_html import format_value

    return format_value(value)
