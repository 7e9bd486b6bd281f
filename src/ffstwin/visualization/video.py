"""Headless MP4 of a recorded run with MuJoCo's offscreen renderer, rendered on processes.

Works without a display: set ``MUJOCO_GL=egl`` (done by ``ffstwin`` on import when no
display is present; Debian's libegl1, libegl-mesa0, libgl1-mesa-dri and libgbm1 give a
software llvmpipe context on a CPU-only machine).

The frames are cut into segments of ``FRAMES_PER_SEGMENT`` (a fixed count, whatever the
number of workers). Each segment is rendered and encoded on its own (H.264, by the ffmpeg that
imageio-ffmpeg ships) by a worker process that loads the log from its file and computes the
layers (:data:`ffstwin.visualization.video_layers.LAYERS`) itself; the segments are then
joined without re-encoding (ffmpeg's concat demuxer). So a video is the same frames, and the
same bytes, on 1 worker or N, and ``ffstwin replay`` of a log makes its run's video again.

What the renderer leaves out (:func:`render_model`), measured on llvmpipe (2 cores, a 960x360
frame of two 480x360 views): the 4x multisampling (about 2/3 of a frame's CPU time; what it
costs the eye is a 1-pixel stair-step along slanted silhouettes), half of the spheres' and
cylinders' stacks (per-vertex lighting: no visible change at 8), the plane's 0.1 m render grid
(every light directional: a plane lights uniformly, one quad per plane draws the same
pixels) and an offscreen buffer larger than the frame. The x264 preset is ``veryfast`` (half
the encoder time of ``medium``, about the same size at the same CRF).
"""

from __future__ import annotations

import copy
import multiprocessing
import os
import subprocess
import tempfile
from collections.abc import Callable, Sequence
from concurrent.futures import FIRST_EXCEPTION, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from pathlib import Path

import mujoco
import numpy as np

from ffstwin.errors import FfstwinError
from ffstwin.sim.recording import LoadedLog, frame_indices, load_log

__all__ = ["FRAMES_PER_SEGMENT", "frame_samples", "render_model", "render_mp4", "segments"]

FRAMES_PER_SEGMENT = 300  # 10 s of video at 30 frames/s: 21 segments for the 202 s demo
# CRF 15 = imageio's quality 7; no B-frames: each segment's stream then starts at DTS 0 and the
# concat demuxer joins them frame for frame (with B-frames it shifts the DTS at every join and a
# decoder shows a frame twice; 23 % larger at the same CRF)
X264 = ["-preset", "veryfast", "-crf", "15", "-bf", "0", "-threads", "1"]
# llvmpipe's raster threads in a worker: 0 rasterises in the worker's own thread. Its threads
# buy nothing at this frame size (one process, LP_NUM_THREADS 2: wall = CPU time per frame,
# 21 ms; 0, 1 and 2 threads cost the same CPU), so the workers fill the cores instead.
LP_THREADS_PER_WORKER = 0
STACKS = 8  # of spheres, capsules and cylinders (MuJoCo's default 16)
CAPTION_BAND = 23  # rows of the caption's dark band [px]


def frame_samples(time: np.ndarray, fps: int, slowdown: float) -> np.ndarray:
    """The logged sample each frame shows: frames every 1 / (fps * slowdown) simulated
    seconds from the first sample to the last, each the first sample at or after its time.

    Args:
        time: the log's sample times [s], shape (n,), non-decreasing.
    Returns:
        sample indices, shape (frames,).
    """
    return frame_indices(time, fps * slowdown)  # (the samples a streamed log keeps)


def segments(frames: int, size: int | None = None) -> list[tuple[int, int]]:
    """(start, stop) frame ranges of ``size`` frames (default ``FRAMES_PER_SEGMENT``; the last
    one shorter)."""
    size = FRAMES_PER_SEGMENT if size is None else size
    return [(s, min(s + size, frames)) for s in range(0, frames, size)]


def render_model(model: mujoco.MjModel, width: int, height: int) -> mujoco.MjModel:
    """A copy of ``model`` for the video's renderer, without what the viewer does not see
    (module doc): no multisampling, an offscreen buffer of the view's size, ``STACKS`` stacks,
    and, where every light is directional, one render quad per plane."""
    m = copy.copy(model)
    m.vis.global_.offwidth, m.vis.global_.offheight = width, height
    m.vis.quality.offsamples = 0
    m.vis.quality.numstacks = min(int(m.vis.quality.numstacks), STACKS)
    if np.all(m.light_type == mujoco.mjtLightType.mjLIGHT_DIRECTIONAL):
        planes = m.geom_type == mujoco.mjtGeom.mjGEOM_PLANE
        # size[2] is a plane's render-grid spacing [m]: one cell over the whole plane
        m.geom_size[planes, 2] = np.maximum(m.geom_size[planes, 0], m.geom_size[planes, 1])
    return m


@dataclass(frozen=True)
class _Job:
    """What a worker renders: the log's file, the views, the frame schedule, the layers."""

    log_path: str
    cameras: tuple[str, ...]
    fps: int
    slowdown: float
    width: int
    height: int
    layers: str | None


def _font():
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size=15)
    except TypeError:  # Pillow < 10.1
        return ImageFont.load_default()


class _FrameRenderer:
    """Renders the frames of one log: its views side by side, tinted and captioned."""

    def __init__(self, log: LoadedLog, job: _Job):
        from ffstwin.visualization.video_layers import LAYERS

        self.log, self.job = log, job
        self.model = render_model(log.model, job.width, job.height)
        self.data = mujoco.MjData(self.model)
        self.samples = frame_samples(log.time, job.fps, job.slowdown)
        self.tint, self.caption = LAYERS[job.layers](log) if job.layers else (None, None)
        self.font = _font() if self.caption is not None else None
        try:
            self.renderer = mujoco.Renderer(self.model, height=job.height, width=job.width)
        except (mujoco.FatalError, RuntimeError) as exc:
            raise FfstwinError(
                f"no OpenGL context to render the video ({' '.join(str(exc).split())}); "
                "headless rendering needs MUJOCO_GL=egl and libegl1 libegl-mesa0 "
                "libgl1-mesa-dri libgbm1"
            ) from None

    def frame(self, k: int) -> np.ndarray:
        """Frame ``k``, shape (height, width * cameras, 3), uint8."""
        m, d, i = self.model, self.data, int(self.samples[k])
        self.log.restore(d, i)
        if self.tint is not None:
            m.geom_rgba[self.tint[0]] = self.tint[1][i]
        mujoco.mj_kinematics(m, d)
        mujoco.mj_camlight(m, d)
        views = []
        for cam in self.job.cameras:
            self.renderer.update_scene(d, camera=cam)
            views.append(self.renderer.render())
        frame = views[0] if len(views) == 1 else np.hstack(views)
        if self.caption is not None:
            self._draw_caption(frame, self.caption(i))
        return frame

    def _draw_caption(self, frame: np.ndarray, text: str) -> None:
        """``text`` in white on a dark band across the frame's top (drawn on the band only)."""
        from PIL import Image, ImageDraw

        band = Image.new("RGB", (frame.shape[1], CAPTION_BAND), (0, 0, 0))
        ImageDraw.Draw(band).text((6, 3), text, fill=(255, 255, 255), font=self.font)
        frame[:CAPTION_BAND] = np.asarray(band)

    def encode(self, start: int, stop: int, path: Path, tick: Callable[[], None]) -> None:
        """Frames ``start .. stop`` into the MP4 ``path``; ``tick()`` after each frame."""
        import imageio_ffmpeg

        size = (self.job.width * len(self.job.cameras), self.job.height)
        writer = imageio_ffmpeg.write_frames(
            str(path), size, fps=self.job.fps, codec="libx264", quality=None,
            macro_block_size=8, ffmpeg_log_level="error", output_params=X264,
        )  # fmt: skip
        writer.send(None)
        try:
            for k in range(start, stop):
                writer.send(self.frame(k))
                tick()
        finally:
            writer.close()

    def close(self) -> None:
        self.renderer.close()


# One renderer per worker process, made on its first segment (so that a failure to make it
# reaches the caller as that segment's error) and kept for the next ones.
_WORKER: dict = {}


def _init_worker(job: _Job, counter) -> None:
    os.environ.setdefault("LP_NUM_THREADS", str(LP_THREADS_PER_WORKER))
    _WORKER.update(job=job, counter=counter, renderer=None)


def _render_segment(start: int, stop: int, path: str) -> None:
    if _WORKER["renderer"] is None:
        job = _WORKER["job"]
        _WORKER["renderer"] = _FrameRenderer(load_log(job.log_path), job)
    counter = _WORKER["counter"]

    def tick():
        with counter.get_lock():
            counter.value += 1

    _WORKER["renderer"].encode(start, stop, Path(path), tick)


def default_workers() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


def render_mp4(
    log_path: str | Path,
    path: str | Path,
    camera: str | Sequence[str],
    fps: int = 30,
    slowdown: float = 1.0,
    width: int = 640,
    height: int = 480,
    layers: str | None = None,
    workers: int | None = None,
    progress: Callable[[int, int], None] | None = None,
    log: LoadedLog | None = None,
) -> Path:
    """Render the state log saved at ``log_path`` to the MP4 ``path``, ``slowdown`` seconds
    of video per simulated second, on ``workers`` processes (default: the cores; 1 renders in
    this process), the same frames whatever their number (module doc).

    Args:
        camera: one camera, or several side by side (each ``width`` x ``height`` [px]).
        layers: a name of :data:`~ffstwin.visualization.video_layers.LAYERS` (the jacks
            tinted, a caption), computed from the log; None draws the model alone.
        progress: called with (frames done, frames in all) as the frames come.
        log: the log at ``log_path`` if the caller holds it already (spares reading it here).
    Returns:
        the written path.
    Raises:
        FfstwinError: no OpenGL context, a render worker died, or ffmpeg failed to join.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    log = log if log is not None else load_log(log_path)
    cameras = (camera,) if isinstance(camera, str) else tuple(camera)
    job = _Job(str(log_path), cameras, int(fps), float(slowdown), int(width), int(height), layers)
    frames = len(frame_samples(log.time, job.fps, job.slowdown))
    spans = segments(frames)
    workers = max(1, min(default_workers() if workers is None else int(workers), len(spans)))
    with tempfile.TemporaryDirectory(prefix=f".{path.stem}-segments-", dir=path.parent) as tmp:
        parts = [Path(tmp) / f"segment{k:05d}.mp4" for k in range(len(spans))]
        if workers == 1:
            _render_here(log, job, spans, parts, frames, progress)
        else:
            _render_on_workers(log, job, spans, parts, workers, frames, progress)
        _concat(parts, path)
    return path


def _render_here(log, job, spans, parts, frames, progress) -> None:
    done = [0]

    def tick():
        done[0] += 1
        if progress is not None:
            progress(done[0], frames)

    renderer = _FrameRenderer(log, job)
    try:
        for (start, stop), part in zip(spans, parts, strict=True):
            renderer.encode(start, stop, part, tick)
    finally:
        renderer.close()


def _render_on_workers(log, job, spans, parts, workers, frames, progress) -> None:
    """The segments on ``workers`` renderers: this process (which would otherwise only wait,
    its memory beside the workers') takes every ``workers``-th segment, ``workers - 1``
    processes the others; each segment is the same file whoever renders it."""
    # forkserver: workers fork from a clean server that imported this module (no MuJoCo, GL
    # or threads of this process inherited, no re-import per worker)
    context = multiprocessing.get_context("forkserver")
    context.set_forkserver_preload([__name__])
    counter = context.Value("q", 0)
    pool = ProcessPoolExecutor(workers - 1, mp_context=context, initializer=_init_worker,
                               initargs=(job, counter))  # fmt: skip
    mine = [k for k in range(len(spans)) if k % workers == 0]
    here = [0]
    renderer = None

    def tick():
        here[0] += 1
        if progress is not None and here[0] % 10 == 0:
            progress(counter.value + here[0], frames)

    def check(pending, timeout):
        done, pending = wait(pending, timeout=timeout, return_when=FIRST_EXCEPTION)
        for future in done:
            future.result()  # a worker's error, raised here
        if progress is not None:
            progress(counter.value + here[0], frames)
        return pending

    try:
        pending = {pool.submit(_render_segment, *spans[k], str(parts[k]))
                   for k in range(len(spans)) if k not in mine}  # fmt: skip
        os.environ.setdefault("LP_NUM_THREADS", str(LP_THREADS_PER_WORKER))  # (as a worker's)
        renderer = _FrameRenderer(log, job)
        for k in mine:
            renderer.encode(*spans[k], parts[k], tick)
            pending = check(pending, 0)
        while pending:
            pending = check(pending, 0.25)
    except BrokenProcessPool as exc:
        raise FfstwinError(f"a video render worker died ({exc})") from None
    except BaseException:  # an error or Ctrl-C: the segments still rendering are not wanted
        # (concurrent.futures has no public way to stop them before Python 3.14)
        for process in list(getattr(pool, "_processes", {}).values()):
            process.terminate()
        raise
    finally:
        if renderer is not None:
            renderer.close()
        pool.shutdown(wait=True, cancel_futures=True)


def _concat(parts: list[Path], path: Path) -> None:
    """Join the MP4 ``parts`` into ``path`` without re-encoding (ffmpeg's concat demuxer)."""
    import imageio_ffmpeg

    listing = parts[0].parent / "segments.txt"
    listing.write_text("".join(f"file '{p.name}'\n" for p in parts))
    command = [imageio_ffmpeg.get_ffmpeg_exe(), "-y", "-v", "error", "-f", "concat", "-safe",
               "0", "-i", str(listing), "-c", "copy", f"file:{path}"]  # fmt: skip
    result = subprocess.run(command, capture_output=True, text=True, errors="replace")
    if result.returncode != 0:
        reason = " ".join(result.stderr.split()[-30:]) or f"exit status {result.returncode}"
        raise FfstwinError(f"video {str(path)!r}: ffmpeg could not join the segments: {reason}")
