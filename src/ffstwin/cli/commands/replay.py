"""``ffstwin replay``: a state log (.h5) replayed to rerun and/or MP4 without re-simulating, its
parser and its job, and the state log's reading with its one-line errors.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from ffstwin.cli import args as check
from ffstwin.cli.args import ArgumentError, only_with
from ffstwin.cli.options import DEFAULT_VIDEO_SLOWDOWN, VIDEO, add_output_options, video_slowdown
from ffstwin.errors import FfstwinError, ScenarioError

__all__ = ["add_parser", "load_state_log", "one_line", "replay"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add ``replay`` to ``sub``."""
    r = sub.add_parser(
        "replay", help="replay a state log (.h5) to rerun and/or MP4 without re-simulating"
    )
    r.add_argument("log")
    add_output_options(r, plots=False)
    r.add_argument("--camera", help="camera of the logged model for the video (default its first)")
    r.add_argument(
        "--video-slowdown",
        type=float,
        help=f"video seconds per simulated second (default {DEFAULT_VIDEO_SLOWDOWN:g})",
    )
    r.set_defaults(func=replay)


def replay(args: argparse.Namespace) -> int:
    if args.rerun is None and args.video is None:
        raise ArgumentError("replay: give --rerun FILE.rrd and/or --video FILE.mp4")
    only_with("--camera", args.camera, "--video", args.video)
    only_with("--video-slowdown", args.video_slowdown, "--video", args.video)
    log = load_state_log(args.log)
    name = log.meta.get("experiment", Path(args.log).stem)
    if args.video is not None:
        cameras = [log.model.cam(i).name for i in range(log.model.ncam)]
        if not cameras:
            raise ScenarioError(
                f"state log {args.log!r}: its model has no camera to render a video from"
            )
        video = log.meta.get("video") or {}  # what the run rendered, replayed alike
        camera = args.camera if args.camera is not None else video.get("camera", cameras[0])
        for cam in [camera] if isinstance(camera, str) else camera:
            if cam not in cameras:
                raise ArgumentError(
                    f"--camera {cam!r}: the logged model's cameras are {', '.join(cameras)}"
                )
        if args.camera is not None:
            video = {}  # a camera of one's choice: the default frame size
        from ffstwin.visualization.video_layers import LAYERS

        if video.get("layers") is not None and video["layers"] not in LAYERS:
            raise ScenarioError(
                f"state log {args.log!r}: its video layers {video['layers']!r} are none of "
                f"{', '.join(LAYERS)}"
            )
        slowdown = video_slowdown(
            video.get("slowdown") if args.video_slowdown is None else args.video_slowdown,
            float(log.time[-1] - log.time[0]),
            "log",
        )
        check.output_file("--video", args.video, VIDEO)
    if args.rerun is not None:
        check.output_file("--rerun", args.rerun)
    # every argument checked: write
    if args.rerun is not None:
        from ffstwin.visualization.rerun_stream import write_rrd

        rrd = {}  # a motion or twin log: the poses at the viewing rate (its signals are not in it)
        signals = {}
        if log.meta.get("ehv_params") is not None and name:  # a Part A run: as part-a wrote it
            from ffstwin.cli.part_a import POSE_RATE_HZ, SERIES_GROUPS
            from ffstwin.sim.scenarios.part_a import experiment_table

            signals = experiment_table(log)
            rrd = {"series_groups": SERIES_GROUPS, "full_rate": signals, "view_rate": POSE_RATE_HZ}
        print(f"rerun: {write_rrd(args.rerun, {name: (log, signals)}, **rrd).resolve()}")
    if args.video is not None:
        from rich.progress import BarColumn, MofNCompleteColumn, Progress, TimeElapsedColumn

        from ffstwin.visualization.video import render_mp4

        # the run's own settings (frame size, layers: the twin's jack colours and caption)
        size = {k: video[k] for k in ("width", "height", "layers") if k in video}
        with Progress("video", BarColumn(), MofNCompleteColumn(), TimeElapsedColumn()) as bar:
            task = bar.add_task("video", total=None)
            path = render_mp4(args.log, args.video, camera, slowdown=slowdown, log=log,
                              progress=lambda n, total: bar.update(task, completed=n, total=total),
                              **size)  # fmt: skip
        print(f"video: {path.resolve()}")
    return 0


def load_state_log(path: str):
    import h5py
    import numpy as np

    from ffstwin.sim.recording import load_log

    check.input_file("state log", path)
    if not h5py.is_hdf5(path):
        raise ScenarioError(f"{path!r} is not an ffstwin state log (.h5): not an HDF5 file")
    try:
        log = load_log(path)
    except FfstwinError:
        raise
    except (
        Exception
    ) as exc:  # a damaged archive, a model MuJoCo cannot compile: the file, not ffstwin
        raise ScenarioError(
            f"{path!r} is not a readable ffstwin state log: {one_line(exc)}"
        ) from None
    if len(log.states) == 0:
        raise ScenarioError(f"state log {path!r} holds no samples")
    t = log.time
    if not (np.all(np.isfinite(t)) and np.all(np.diff(t) >= 0)):
        raise ScenarioError(f"state log {path!r}: its time is not finite and increasing")
    return log


def one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 200 else text[:200] + "..."
