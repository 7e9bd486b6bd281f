"""The QTG report as one self-contained HTML page: inline CSS, the plots as base64 PNG
``data:`` URIs, no script and no external link, so the file can be mailed or archived alone.

The page is drawn from the report dict alone (:func:`ffstwin.qtg.report.qtg_report`, the
same that ``report.json`` holds): a summary table (PASS/FAIL per section and overall), then
per section what it measures, any run that failed, its table of criteria (measured value,
reference, tolerance, result, why) and its figures. Every number shown is the measured one, to
4 significant digits.
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path

from ffstwin.visualization.plots import pyplot
from ffstwin.visualization.report_plots import section_figures

__all__ = ["render_html", "write_report_html", "format_value"]

DPI = 90  # the figures are 8-18 in wide: 700-1600 px, sharp on a screen, ~100 kB each
CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1200px; color: #222; }
h1 { margin-bottom: 0.2em; } h2 { margin-top: 2em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; margin: 0.8em 0; font-size: 0.9em; }
th, td { border: 1px solid #ccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.verdict { display: inline-block; padding: 0.05em 0.5em; border-radius: 0.3em; color: #fff; }
.verdict.pass { background: #2e7d32; } .verdict.fail { background: #c62828; }
td.pass { color: #2e7d32; font-weight: bold; } td.fail { color: #c62828; font-weight: bold; }
td.info { color: #777; } tr.overall td { font-weight: bold; border-top: 2px solid #888; }
td.why { color: #555; font-size: 0.9em; max-width: 28em; }
.errors { background: #fdecea; border: 1px solid #c62828; padding: 0.5em 1em; }
.meta, .basis, figcaption { color: #555; } figure { margin: 1em 0; }
img { max-width: 100%; height: auto; border: 1px solid #eee; }
"""


def format_value(value) -> str:
    """A measured value as the page shows it: numbers to 4 significant digits, None as '-'."""
    if value is None:
        return "-"
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, (int, float)):
        return f"{value:.4g}"
    return str(value)


def _verdict(passed: bool) -> str:
    return f'<span class="verdict {"pass" if passed else "fail"}">{_word(passed)}</span>'


def _word(passed: bool) -> str:
    return "PASS" if passed else "FAIL"


def _png(fig) -> str:
    fig.tight_layout()
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=DPI)
    pyplot().close(fig)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def _config_value(value) -> str:
    if isinstance(value, list) and len(value) > 8:
        return f"{len(value)} values, {min(value):g} to {max(value):g}"
    if isinstance(value, list):
        return ", ".join(format_value(v) if not isinstance(v, str) else v for v in value)
    return format_value(value)


def _summary(report: dict) -> list[str]:
    e = html.escape
    rows = [
        '<table class="summary"><tr><th>section</th><th>result</th><th>criteria judged</th>'
        "<th>failed</th><th>runs failed</th><th>wall time [s]</th></tr>"
    ]
    for s in report["summary"]:
        word = _word(s["passed"])
        rows.append(
            f'<tr data-section="{e(s["section"])}" data-passed="{str(s["passed"]).lower()}">'
            f'<td><a href="#{e(s["section"])}">{e(s["title"])}</a></td>'
            f'<td class="{word.lower()}">{word}</td><td class="num">{s["criteria_judged"]}</td>'
            f'<td class="num">{s["criteria_failed"]}</td><td class="num">{s["runs_failed"]}</td>'
            f'<td class="num">{s["wall_s"]:.1f}</td></tr>'
        )
    word = _word(report["passed"])
    rows.append(
        f'<tr class="overall" data-section="overall" data-passed="{str(report["passed"]).lower()}">'
        f'<td>overall</td><td class="{word.lower()}">{word}</td><td colspan="3"></td>'
        f'<td class="num">{report["wall_s"]:.1f}</td></tr></table>'
    )
    return rows


def _section(s: dict) -> list[str]:
    e = html.escape
    out = [
        f'<section id="{e(s["name"])}" data-passed="{str(s["passed"]).lower()}">',
        f"<h2>{e(s['title'])} {_verdict(s['passed'])}</h2>",
        f'<p class="basis">{e(s["basis"])}</p>',
    ]
    if s["errors"]:
        out.append('<div class="errors"><p>Runs that left the model\'s domain (each fails the '
                   "section):</p><ul>")  # fmt: skip
        out += [f"<li>{e(m)}</li>" for m in s["errors"]]
        out.append("</ul></div>")
    if s["criteria"]:
        out.append(
            '<table class="criteria"><tr><th>criterion</th><th>measured</th><th>reference</th>'
            "<th>tolerance</th><th>result</th><th>why</th></tr>"
        )
        for c in s["criteria"]:
            result = _word(c["passed"]) if c["judged"] else "info"
            out.append(
                f'<tr class="criterion" data-judged="{str(c["judged"]).lower()}" '
                f'data-passed="{str(c["passed"]).lower()}"><td>{e(c["name"])}</td>'
                f'<td class="num">{e(format_value(c["measured"]))}</td>'
                f'<td class="num">{e(format_value(c["reference"]))}</td>'
                f'<td>{e(c["tolerance"])}</td><td class="{result.lower()}">{result}</td>'
                f'<td class="why">{e(c["why"])}</td></tr>'
            )
        out.append("</table>")
    for caption, fig in section_figures(s):
        out.append(f'<figure><img alt="{e(caption)}" src="{_png(fig)}">'
                   f"<figcaption>{e(caption)}</figcaption></figure>")  # fmt: skip
    out.append("</section>")
    return out


def render_html(report: dict) -> str:
    """The page (module doc) of ``report``, as text."""
    e = html.escape
    title = f"{report['title']}: {_word(report['passed'])}"
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        f"<title>{e(title)}</title><style>{CSS}</style></head><body>",
        f"<h1>{e(report['title'])} {_verdict(report['passed'])}</h1>",
        f'<p class="meta">Generated {e(report["generated_utc"])} by ffstwin '
        f"{e(report['ffstwin_version'])}; {report['wall_s']:.0f} s of runs. The figures are "
        "those measured; report.json beside this page holds the same numbers.</p>",
        "<h2>Configuration</h2>",
        '<table class="config">',
    ]
    for key, value in report["configuration"].items():
        parts.append(f"<tr><th>{e(key)}</th><td>{e(_config_value(value))}</td></tr>")
    parts += ["</table>", "<h2>Summary</h2>", *_summary(report)]
    for s in report["sections"].values():
        parts += _section(s)
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def write_report_html(report: dict, path: Path) -> Path:
    """Write :func:`render_html` of ``report`` to ``path`` (UTF-8); returns ``path``."""
    path = Path(path)
    path.write_text(render_html(report), encoding="utf-8")
    return path
