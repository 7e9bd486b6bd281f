"""The end-stop feel study plots: the force-position loops per setting, over the whole travel
and zoomed at the stop, and the stop's contact force and penetration against time.

Each draws the results of :func:`ffstwin.sim.studies.feel_study.end_stop_study` as it is handed them
(their ``"loop"`` and ``"contact"`` series); one colour per swept value, the moving cab
dashed.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from ffstwin.visualization.plots import pyplot, save_figure

__all__ = ["plot_end_stop_loops", "plot_end_stop_contact", "zoom_window", "impact_window"]

MS = 1e3
MM = 1e3
MIN_ZOOM = math.radians(0.02)  # rad: the zoom's smallest span (a stop the column barely enters)
MIN_IMPACT = 0.01  # s: the impact panels' shortest span after the first contact


def _label(name: str, unit: str, r: dict) -> str:
    """``name = value unit`` (no unit for a dimensionless one) and the platform, if any."""
    value = f"{name} = {r['setting'][name]:g}" + ("" if unit in ("", "-") else f" {unit}")
    platform = r.get("platform", "none")
    return value if platform == "none" else f"{value}, {platform} cab"


def _styles(name: str, results: list[dict]) -> list[dict]:
    """Matplotlib line styles per result: the colour of its value, dashed in a moving cab."""
    values = list(dict.fromkeys(r["setting"][name] for r in results))
    return [
        {
            "color": f"C{values.index(r['setting'][name]) % 10}",
            "ls": "--" if r.get("platform") == "moving" else "-",
        }
        for r in results
    ]


def zoom_window(results: list[dict]) -> tuple[float, float]:
    """Column-angle limits [rad] of the loops at the stop: from half the deepest penetration
    before the (lowest) stop to a quarter of it past the deepest peak; at least ``MIN_ZOOM``
    deep, so a stop the column barely enters still shows the approach."""
    stop = min(r["stop_angle_rad"] for r in results)
    peak = max(r["peak_angle_rad"] for r in results)
    span = max(peak - stop, MIN_ZOOM)
    return stop - 0.5 * span, max(peak, stop + span) + 0.25 * span


def impact_window(results: list[dict]) -> tuple[float, float] | None:
    """Time limits [s from the push] of the impact panels: from 3 ms before the first contact
    to twice the longest time from a setting's first contact to its deepest penetration (at
    least ``MIN_IMPACT``); None without any contact."""
    starts, reach = [], [MIN_IMPACT]
    for r in results:
        c = r["contact"]
        if not c["contact_force_n"]:
            continue
        force = np.asarray(c["contact_force_n"])
        first = int(np.flatnonzero(force > 0.0)[0])
        starts.append(c["t0_s"] + first * c["dt_s"])
        reach.append(2.0 * (int(np.argmax(c["penetration_m"])) - first) * c["dt_s"])
    if not starts:
        return None
    return min(starts) - 0.003, min(starts) + max(reach)


def _stop_lines(axes, results: list[dict], styles: list[dict], angle_scale: float) -> None:
    """The stop angle: one black dotted line, or one per setting (a swept model-stop angle)."""
    stops = {r["stop_angle_rad"] for r in results}
    kind = results[0]["stop"]
    for a in axes:
        if len(stops) == 1:
            (stop,) = stops
            a.axvline(stop * angle_scale, color="k", ls=":", lw=1.0,
                      label=f"{kind} stop {math.degrees(stop):.2f} deg")  # fmt: skip
            continue
        for stop, color in dict(
            (r["stop_angle_rad"], st["color"]) for r, st in zip(results, styles, strict=True)
        ).items():
            a.axvline(stop * angle_scale, color=color, ls=":", lw=1.0,
                      label=f"{kind} stop {math.degrees(stop):.2f} deg")  # fmt: skip


def plot_end_stop_loops(name: str, results: list[dict], path: Path, unit: str = "") -> Path:
    """Pilot-force and load-cell loops over the column angle, one curve per setting, as PNG:
    above over the whole travel, below zoomed at the stop (:func:`zoom_window`; the axes' force
    range that of the samples there while the pilot pushes), each setting's penetration past
    the stop in its legend.

    Args:
        name: the swept parameter; ``unit`` its unit (for the legends).
        results: :func:`~ffstwin.sim.studies.feel_study.end_stop_study`'s, loops included.
        path: the PNG to write.
    """
    from matplotlib.patches import Rectangle

    fig, ax = pyplot().subplots(2, 2, figsize=(13, 9.5))
    styles = _styles(name, results)
    lo, hi = zoom_window(results)
    keys = (("pilot_force", "pilot force at the grip [N]"), ("loadcell_force", "load cell [N]"))
    for r, st in zip(results, styles, strict=True):
        a = np.degrees(np.asarray(r["loop"]["angle"]))
        label = _label(name, unit, r)
        deep = f"{label}: {math.degrees(r['penetration_rad']):.3f} deg past the stop"
        for col, (key, _) in enumerate(keys):
            ax[0, col].plot(a, r["loop"][key], lw=1.2, label=label, **st)
            ax[1, col].plot(a, r["loop"][key], lw=1.4, marker=".", ms=3, label=deep, **st)
            k = int(np.argmax(a))
            ax[1, col].plot(a[k], r["loop"][key][k], "o", color=st["color"], ms=5)
    _stop_lines(ax.ravel(), results, styles, math.degrees(1.0))
    for col, (key, ylabel) in enumerate(keys):
        near = np.concatenate([
            np.asarray(r["loop"][key])[
                (np.asarray(r["loop"]["angle"]) >= lo)
                & (np.asarray(r["loop"]["angle"]) <= hi)
                & (np.asarray(r["loop"]["pilot_force"]) > 0.0)
            ]
            for r in results
        ])  # fmt: skip
        f_lo, f_hi = (near.min(), near.max()) if near.size else ax[0, col].get_ylim()
        pad = 0.1 * max(f_hi - f_lo, 1.0)
        f_lo, f_hi = f_lo - pad, f_hi + pad
        ax[0, col].add_patch(Rectangle((math.degrees(lo), f_lo), math.degrees(hi - lo),
                                       f_hi - f_lo, fill=False, ec="0.4", ls="--", lw=0.8,
                                       label="zoomed below"))  # fmt: skip
        z = ax[1, col]
        z.set_xlim(math.degrees(lo), math.degrees(hi))
        z.set_ylim(f_lo, f_hi)
        z.axvspan(min(r["stop_angle_rad"] for r in results) * math.degrees(1.0),
                  math.degrees(hi), color="0.5", alpha=0.08, lw=0)  # fmt: skip
        for row in range(2):
            a = ax[row, col]
            a.set_xlabel("column angle [deg]")
            a.set_ylabel(ylabel)
            a.grid(alpha=0.3)
            a.legend(fontsize=7.5, loc="upper left" if row == 0 else "best")
    ax[1, 0].set_title("zoomed at the stop: shaded past it, a dot at the deepest sample")
    ax[1, 1].set_title("zoomed at the stop: the load cell")
    push = max(r["peak_pilot_n"] for r in results)
    ax[0, 0].set_title(f"whole travel: the pilot pushes to {push:.0f} N, holds, lets go")
    ax[0, 1].set_title("whole travel: the load cell in the linkage")
    fig.suptitle(f"end-stop feel study ({results[0]['stop']} stop): force-position loops per "
                 f"{name}")  # fmt: skip
    return save_figure(fig, path)


def plot_end_stop_contact(name: str, results: list[dict], path: Path, unit: str = "") -> Path:
    """The stop's contact force and penetration against time, one curve per setting, as PNG:
    left the impact (:func:`impact_window`), right the whole contact to the release; the
    peak force and deepest penetration of each setting in the legends.

    Args:
        name: the swept parameter; ``unit`` its unit (for the legends).
        results: :func:`~ffstwin.sim.studies.feel_study.end_stop_study`'s; one at least with
            contact.
        path: the PNG to write.

    Raises:
        ValueError: no result has a contact (a model-stop sweep): nothing to draw.
    """
    window = impact_window(results)
    if window is None:
        raise ValueError("no setting touched the contact stop: no contact to plot")
    fig, ax = pyplot().subplots(2, 2, figsize=(13, 8.5), sharex="col")
    styles = _styles(name, results)
    for r, st in zip(results, styles, strict=True):
        c = r["contact"]
        if not c["contact_force_n"]:  # named in the legend all the same
            ax[0, 0].plot([], [], lw=1.3, label=f"{_label(name, unit, r)}: no contact", **st)
            continue
        t = (c["t0_s"] + c["dt_s"] * np.arange(len(c["contact_force_n"]))) * MS
        force = np.asarray(c["contact_force_n"])
        depth = np.asarray(c["penetration_m"]) * MM
        label = _label(name, unit, r)
        peak = f"{label}: peak {r['stop_contact_force_peak_n']:.0f} N"
        deep = f"{label}: deepest {r['stop_penetration_m'] * MM:.3f} mm"
        long = f"{label}: {r['stop_contact_time_s'] * MS:.1f} ms in contact"
        for col in range(2):
            ax[0, col].plot(t, force, lw=1.3, label=(peak, long)[col], **st)
            ax[1, col].plot(t, depth, lw=1.3, label=(deep, label)[col], **st)
        k = int(np.argmax(force))
        ax[0, 0].plot(t[k], force[k], "o", color=st["color"], ms=5)
        k = int(np.argmax(depth))
        ax[1, 0].plot(t[k], depth[k], "o", color=st["color"], ms=5)
    ax[0, 0].set_xlim(window[0] * MS, window[1] * MS)
    ax[0, 0].set_title("the impact: the column meets the contact stop (dot: the peak)")
    ax[0, 1].set_title("the whole contact: impact, hold, release")
    for a in ax.ravel():
        a.grid(alpha=0.3)
        a.legend(fontsize=7.5, loc="best")
    for col in range(2):
        ax[0, col].set_ylabel("stop contact normal force [N]")
        ax[1, col].set_ylabel("stop penetration [mm]")
        ax[1, col].set_xlabel("time from the pilot's push [ms]")
    ax[1, 0].set_title("penetration of the stop pad into its block (dot: the deepest)")
    fig.suptitle(f"end-stop feel study: MuJoCo's stop contact per {name} "
                 "(every physics step)")  # fmt: skip
    return save_figure(fig, path)
