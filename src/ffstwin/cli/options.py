"""The options several ``ffstwin`` commands share: the output flags they add (``--rerun``,
``--video``, ``--no-plots``) and the checks of those outputs, of ``--video-slowdown`` and of a
washout ``--preset``.

Light on imports (argparse and the argument checks): every command's parser is built from here
for ``ffstwin --help``, which imports no MuJoCo.
"""

from __future__ import annotations

import argparse

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError

__all__ = [
    "VIDEO",
    "DEFAULT_VIDEO_SLOWDOWN",
    "MAX_VIDEO_LENGTH",
    "add_output_options",
    "check_outputs",
    "check_preset",
    "video_slowdown",
]

VIDEO = (".mp4",)
DEFAULT_VIDEO_SLOWDOWN = 10.0  # video seconds per simulated second
MAX_VIDEO_LENGTH = 1800.0  # s of video (30 min at 30 frames/s: 54 000 rendered frames)


def add_output_options(p: argparse.ArgumentParser, video: bool = True, plots: bool = True) -> None:
    """``--rerun``, ``--video`` and ``--no-plots`` of the run commands."""
    if video:
        p.add_argument("--rerun", help="also write a rerun recording (.rrd) here")
        p.add_argument("--video", help="also write a headless MP4 replay (.mp4) here")
    if plots:
        p.add_argument(
            "--no-plots",
            action="store_true",
            help="write no PNG plots (CSV, metrics, logs only: for sweeps)",
        )


def video_slowdown(slowdown: float | None, span: float, what: str) -> float:
    """``--video-slowdown`` (default 10), checked against the length of video it makes of
    ``span`` [s]."""
    if slowdown is None:
        slowdown = DEFAULT_VIDEO_SLOWDOWN
    s = check.number(
        "--video-slowdown",
        slowdown,
        "",
        0.0,
        None,
        low_open=True,
        why="video seconds per simulated second",
    )
    if s * span > MAX_VIDEO_LENGTH * (1 + 1e-9):  # (the tolerance: a span of summed time steps)
        raise ArgumentError(
            f"--video-slowdown {s:g} makes {s * span / 60:.4g} min of video "
            f"of the {span:g} s {what}; "
            f"at most {MAX_VIDEO_LENGTH / 60:g} min, so at most {MAX_VIDEO_LENGTH / span:.6g}"
        )
    return s


def check_outputs(args: argparse.Namespace) -> None:
    """Check ``--out`` (a directory) and the optional ``--rerun`` / ``--video`` files of
    ``args``."""
    check.output_dir("--out", args.out)
    if getattr(args, "rerun", None) is not None:
        check.output_file("--rerun", args.rerun)
    if getattr(args, "video", None) is not None:
        check.output_file("--video", args.video, VIDEO)


def check_preset(preset: str | None) -> None:
    """A hand preset's name or a readable tuned.json (one-line error before anything runs)."""
    from ffstwin.washout.classical import PRESETS

    if preset is None or preset in PRESETS:
        return
    if not preset.lower().endswith(".json"):
        raise ArgumentError(
            f"--preset: unknown {preset!r}; known: {', '.join(sorted(PRESETS))} or a tuned.json "
            "of ffstwin tune"
        )
    from ffstwin.sim.motion.washout_tuning import load_preset

    load_preset(preset)
