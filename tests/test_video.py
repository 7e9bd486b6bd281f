"""The parallel MP4 renderer: the run's video and the replay's are the same frames (the same
function, the same segments), whatever the number of workers; the frame schedule and the
segments by hand; what the render model leaves out; the error paths."""

from __future__ import annotations

import json

import imageio.v2 as imageio
import mujoco
import numpy as np
import pytest

from ffstwin.cli import main
from ffstwin.errors import FfstwinError
from ffstwin.visualization import video

# small frames, several segments: the run and the replay below render 7 frames in 3 segments
SMALL = {"width": 64, "height": 48}
SEGMENT = 3


@pytest.fixture(scope="module")
def twin_run(tmp_path_factory):
    """A 0.2 s twin run (the run's own path: ``ffstwin run``) with small frames."""
    out = tmp_path_factory.mktemp("twin") / "o"
    scenario = out.parent / "short.toml"
    scenario.write_text('name = "short"\nduration = 0.2\n[outputs]\nrerun = false\n')
    with pytest.MonkeyPatch.context() as mp:
        from ffstwin.cli import run

        mp.setattr(run, "VIDEO", {**run.VIDEO, **SMALL})
        mp.setattr(video, "FRAMES_PER_SEGMENT", SEGMENT)
        assert main(["run", str(scenario), "--out", str(out)]) == 0
    return out


def _frames(path):
    return imageio.mimread(path, memtest=False)


def test_the_replay_makes_the_runs_frames_exactly(twin_run, tmp_path, monkeypatch):
    """0 .. 0.2 s at 30 frames/s: 7 frames (by hand: t = 0, 1/30, .., 6/30 <= 0.2), two views
    side by side at the logged size, decoded identical to the last bit (no tolerance: the same
    pixels through the same encoder settings and segments)."""
    monkeypatch.setattr(video, "FRAMES_PER_SEGMENT", SEGMENT)
    assert main(["replay", str(twin_run / "twin.h5"), "--video", str(tmp_path / "r.mp4")]) == 0
    a, b = _frames(twin_run / "twin.mp4"), _frames(tmp_path / "r.mp4")
    assert len(a) == len(b) == 7
    assert a[0].shape == (48, 128, 3)
    assert np.mean(a[3][30:]) > 5  # rendered below the caption band, not black
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))


def test_any_number_of_workers_makes_the_same_file(twin_run, tmp_path, monkeypatch):
    """In this process, on 2 and on 3 workers: the same MP4, byte for byte (segments fixed by
    frame count, each encoded alike, joined without re-encoding), and the run's frames."""
    monkeypatch.setattr(video, "FRAMES_PER_SEGMENT", SEGMENT)
    settings = {"camera": ("replay", "cab"), "layers": "twin", **SMALL}
    paths = []
    for workers in (1, 2, 3):
        seen: list[tuple[int, int]] = []
        paths.append(
            video.render_mp4(
                twin_run / "twin.h5",
                tmp_path / f"w{workers}.mp4",
                workers=workers,
                progress=lambda n, t, seen=seen: seen.append((n, t)),
                **settings,
            )
        )
        assert seen[-1] == (7, 7)  # the progress counts every frame
    data = [p.read_bytes() for p in paths]
    assert data[0] == data[1] == data[2]
    run = _frames(twin_run / "twin.mp4")
    assert all(np.array_equal(x, y) for x, y in zip(run, _frames(paths[0]), strict=True))
    assert not list(tmp_path.glob(".*segments*"))  # the segments are cleaned up


def test_the_summary_times_the_run(twin_run):
    """summary.json's timing_s: every part measured, the total their sum (to print rounding)."""
    timing = json.loads((twin_run / "summary.json").read_text())["timing_s"]
    parts = ("flight_and_washout", "twin_setup", "physics", "summary", "log", "video")
    assert set(timing) == {*parts, "total"}  # no rerun part: the scenario writes none
    assert all(timing[k] > 0 for k in parts)
    assert timing["total"] == pytest.approx(sum(timing[k] for k in parts), rel=1e-9)


def test_frame_schedule_and_segments_by_hand():
    t = np.arange(0, 1001) * 0.002  # 2 s logged at 500 Hz
    idx = video.frame_samples(t, fps=30, slowdown=1.0)
    assert len(idx) == 61  # 0, 1/30, .., 60/30 = 2 s
    assert idx[1] == 17  # first sample at or after 1/30 s = 0.0333: 17 * 0.002 = 0.034
    assert idx[-1] == 1000
    assert len(video.frame_samples(t, fps=30, slowdown=10.0)) == 601
    assert video.segments(7, 3) == [(0, 3), (3, 6), (6, 7)]
    assert video.segments(6, 3) == [(0, 3), (3, 6)]
    assert video.segments(6060) == [(s, min(s + 300, 6060)) for s in range(0, 6060, 300)]


def test_the_render_model_leaves_out_only_what_is_not_seen():
    xml = """<mujoco><visual><global offwidth="1280" offheight="720"/>
      <quality offsamples="4" numstacks="16"/></visual><worldbody>
      <light directional="true" dir="0 0 -1"/><geom name="floor" type="plane" size="8 6 0.1"/>
      <geom type="sphere" size="0.1" pos="0 0 1"/></worldbody></mujoco>"""
    model = mujoco.MjModel.from_xml_string(xml)
    m = video.render_model(model, 480, 360)
    assert (m.vis.global_.offwidth, m.vis.global_.offheight) == (480, 360)
    assert m.vis.quality.offsamples == 0 and m.vis.quality.numstacks == video.STACKS
    assert m.geom_size[0, 2] == 8.0  # one render-grid cell over the 16 x 12 m plane
    # the original is untouched
    assert model.vis.quality.offsamples == 4 and model.geom_size[0, 2] == pytest.approx(0.1)
    spot = mujoco.MjModel.from_xml_string(xml.replace('directional="true"', 'pos="0 0 3"'))
    assert video.render_model(spot, 480, 360).geom_size[0, 2] == pytest.approx(0.1)  # kept


def test_no_gl_context_is_one_clear_error(twin_run, tmp_path, monkeypatch):
    def no_gl(*args, **kwargs):
        raise mujoco.FatalError("gladLoadGL error")

    monkeypatch.setattr(mujoco, "Renderer", no_gl)
    with pytest.raises(FfstwinError, match=r"no OpenGL context to render the video \(gladLoad"):
        video.render_mp4(twin_run / "twin.h5", tmp_path / "x.mp4", "replay", workers=1, **SMALL)
    assert not (tmp_path / "x.mp4").exists() and not list(tmp_path.glob(".*"))


def test_segments_that_do_not_join_are_one_clear_error(tmp_path):
    parts = [tmp_path / "segment00000.mp4", tmp_path / "segment00001.mp4"]
    for p in parts:
        p.write_bytes(b"not a video")
    with pytest.raises(FfstwinError, match="ffmpeg could not join the segments"):
        video._concat(parts, tmp_path / "out.mp4")


def test_a_log_naming_unknown_layers_is_refused(twin_run, tmp_path, capsys):
    from ffstwin.sim.recording import StateLog, load_log

    log = load_log(twin_run / "twin.h5")
    meta = {**log.meta, "video": {**log.meta["video"], "layers": "cockpit"}}
    other = StateLog(log.model, log.model_xml, meta)
    for i in range(3):
        data = mujoco.MjData(log.model)
        log.restore(data, i)
        other.append(data)
    path = other.save(tmp_path / "other.h5")
    assert main(["replay", str(path), "--video", str(tmp_path / "r.mp4")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"ffstwin: error: state log {str(path)!r}: its video layers 'cockpit' are "
                   "none of twin"]  # fmt: skip
    assert not (tmp_path / "r.mp4").exists()


def test_a_ctrl_c_stops_the_render_workers_at_once(twin_run, tmp_path, monkeypatch):
    """A Ctrl-C while segments render: the workers are stopped, not waited for (a segment of
    300 frames takes seconds), and the interrupt goes on to the caller."""
    import multiprocessing
    import time

    calls = []

    def interrupted_wait(*args, **kwargs):
        calls.append(time.perf_counter())
        raise KeyboardInterrupt

    monkeypatch.setattr(video, "wait", interrupted_wait)
    start = time.perf_counter()
    with pytest.raises(KeyboardInterrupt):  # 0.2 s at 100x: 600 frames, two segments
        video.render_mp4(twin_run / "twin.h5", tmp_path / "x.mp4", "replay", slowdown=100.0,
                         workers=2, **SMALL)  # fmt: skip
    # stopped within 0.5 s of the interrupt (the workers' own start-up before it)
    assert time.perf_counter() - calls[0] < 0.5
    assert not [p for p in multiprocessing.active_children() if p.is_alive()]
    assert not (tmp_path / "x.mp4").exists()
    assert time.perf_counter() - start < 30.0
