"""Benchmark: the twin's video (the demo's settings: two 480x360 views, 30 frames/s, the twin
layers) on a 20 s twin log. Seconds per frame rendered as the model is logged (4x
multisampling, 16 stacks, the floor's 0.1 m render grid, a 1280x720 buffer) against
``render_model``'s cuts, interleaved, medians, in this process; then the whole 20 s video
(600 frames, 2 segments) on 1 process against N (the CPU count), the files checked identical.

    python bench/bench_video.py [--json out/bench/video.json] [--pairs 3]
"""

from __future__ import annotations

import copy
import os
import statistics
import tempfile
import time
from pathlib import Path

from ffstwin.cli.run import VIDEO, run_scenario
from ffstwin.sim.recording import load_log
from ffstwin.sim.scenarios.twin import DEFAULT
from ffstwin.visualization import video
from report import bench_arguments, machine, write_json

FRAMES = 60  # per timed sample, from t = 100 s of the circuit's log


def _twin_log(folder: Path) -> Path:
    """The circuit's first 20 s (no video, no rerun), its state log."""
    import dataclasses

    scenario = dataclasses.replace(DEFAULT, duration=20.0, video=False, rerun=False)
    return Path(run_scenario(scenario, folder, progress=False)["files"]["log"])


def _seconds_per_frame(log, cut: bool) -> float:
    job = video._Job("", tuple(VIDEO["camera"]), 30, 1.0, VIDEO["width"], VIDEO["height"], "twin")
    keep = video.render_model
    if not cut:  # the model as logged (what render_mp4 rendered before the cuts)
        video.render_model = lambda m, w, h: copy.copy(m)
    try:
        r = video._FrameRenderer(log, job)
    finally:
        video.render_model = keep
    try:
        r.frame(0)  # warm-up: textures, page faults
        start = time.perf_counter()
        for k in range(FRAMES):
            r.frame(300 + k)
        return (time.perf_counter() - start) / FRAMES
    finally:
        r.close()


def run(pairs: int = 3) -> dict:
    workers = max(2, os.cpu_count() or 1)
    with tempfile.TemporaryDirectory(prefix="ffstwin-bench-video-") as folder:
        path = _twin_log(Path(folder))
        log = load_log(path)
        per_frame: dict[str, list[float]] = {"as_logged": [], "cut": []}
        for _ in range(pairs):
            for key in per_frame:
                per_frame[key].append(_seconds_per_frame(log, key == "cut"))
        walls: dict[str, list[float]] = {"1_process": [], f"{workers}_processes": []}
        files = {}
        for _ in range(pairs):
            for key, n in (("1_process", 1), (f"{workers}_processes", workers)):
                out = Path(folder) / f"{key}.mp4"
                start = time.perf_counter()
                video.render_mp4(path, out, VIDEO["camera"], width=VIDEO["width"],
                                 height=VIDEO["height"], layers="twin", workers=n,
                                 log=log)  # fmt: skip
                walls[key].append(time.perf_counter() - start)
                files[key] = out.read_bytes()
        frames = len(video.frame_samples(log.time, 30, 1.0))
    med = {k: statistics.median(v) for k, v in per_frame.items()}
    wall = {k: statistics.median(v) for k, v in walls.items()}
    return {
        "render_s_per_frame": med,  # render, pixels, layers, caption; no encoding
        "render_cost_ratio": med["cut"] / med["as_logged"],
        "video": {
            "frames": frames,
            "wall_s": wall,
            "speedup": wall["1_process"] / wall[f"{workers}_processes"],
            "identical_files": len(set(files.values())) == 1,
        },  # fmt: skip
        "machine": machine(),
    }


def main() -> None:
    a = bench_arguments(__doc__)
    r = run(a.pairs)
    for key, s in r["render_s_per_frame"].items():
        print(f"one frame (2 views + layers + caption), {key:9s}: {s * 1e3:6.1f} ms")
    print(f"  cost ratio cut / as logged: {r['render_cost_ratio']:.2f}")
    v = r["video"]
    for key, wall in v["wall_s"].items():
        print(f"20 s video ({v['frames']} frames), {key:12s}: {wall:6.1f} s "
              f"({wall / v['frames'] * 1e3:.1f} ms/frame)")  # fmt: skip
    print(f"  speed-up {v['speedup']:.2f}x, files identical: {v['identical_files']}")
    write_json(a.json, r)


if __name__ == "__main__":
    main()
