"""The rerun writer: a small recording written and read back with rerun's own reader
(``rerun.chunk.RrdReader``) - entity paths, row counts, timestamps and values of a full-rate
signal exactly, the decimation of a viewing-rate one, the poses, the blueprint."""

import mujoco
import numpy as np
import pytest
from rerun.chunk import RrdReader

from ffstwin.visualization.rerun_stream import VIEW_RATE_HZ, decimation_step, entity_name, write_rrd

DT = 0.002  # the 500 Hz motion tick [s]
N = 201  # 0.4 s of ticks
SLIDE_START = np.array([0.1, 0.2, 0.3])  # the slider body's position at q = 0 [m]


class _Log:
    """A log's read side as the writer uses it (``model``, ``time``, ``restore``): a box on a
    slide joint along x at q(t) = 0.5 t, and a box welded to the world."""

    def __init__(self, dt=DT, n=N):
        spec = mujoco.MjSpec()
        fixed = spec.worldbody.add_body(name="fixed", pos=[0, 0, 1])
        fixed.add_geom(name="fixed_box", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.1, 0.1])
        slider = spec.worldbody.add_body(name="slider", pos=SLIDE_START)
        slider.add_joint(name="slide", type=mujoco.mjtJoint.mjJNT_SLIDE, axis=[1, 0, 0])
        slider.add_geom(name="slider_box", type=mujoco.mjtGeom.mjGEOM_BOX, size=[0.1, 0.2, 0.3])
        self.model = spec.compile()
        self.time = np.empty(n)  # MuJoCo's clock: time += dt each step, rounding as it goes
        clock = 0.0
        for k in range(n):
            self.time[k] = clock
            clock += dt
        self.slide = 0.5 * self.time

    def restore(self, data, i):
        data.qpos[0] = self.slide[i]


def _chunks(path):
    out = {}
    for c in RrdReader(str(path)).stream():
        out.setdefault(c.entity_path, []).append(c)
    return out


def _timed(chunks):
    """The entity's one non-static chunk as a record batch."""
    (timed,) = [c for c in chunks if not c.is_static]
    return timed.to_record_batch()


def _ns(batch):
    return np.asarray(batch.column("sim_time").cast("int64").to_numpy(), dtype=np.int64)


@pytest.fixture(scope="module")
def recording(tmp_path_factory):
    log = _Log()
    t = log.time
    signals = {
        "t": t,
        "fast": np.sin(2 * np.pi * 25 * t) * 1e7 + 1e7,  # a 25 Hz chatter in a pressure [Pa]
        "slow_a": 0.1 * t,
        "slow_b": np.cos(t),
        "extra": t**2,  # in no plot
    }
    groups = {"fast one [Pa]": ("fast",), "slow pair [m]": ("slow_a", "slow_b", "absent")}
    path = tmp_path_factory.mktemp("rrd") / "r.rrd"
    write_rrd(path, {"r": (log, signals)}, series_groups=groups, full_rate=("fast",))
    return path, log, signals


def test_entity_paths_and_row_counts(recording):
    path, _, _ = recording
    chunks = _chunks(path)
    assert {
        "/r/world/fixed",
        "/r/world/fixed/fixed_box",
        "/r/world/slider",
        "/r/world/slider/slider_box",
        "/r/signals/fast_one",
        "/r/signals/slow_pair",
        "/r/signals/extra",
    } <= set(chunks)
    assert not any("absent" in e or e == "/r/signals/t" for e in chunks)
    step = decimation_step(recording[1].time, VIEW_RATE_HZ)
    assert step == 20  # 500 Hz / 25 Hz
    assert _timed(chunks["/r/signals/fast_one"]).num_rows == N
    assert _timed(chunks["/r/signals/slow_pair"]).num_rows == len(range(0, N, step)) == 11
    assert _timed(chunks["/r/signals/extra"]).num_rows == 11
    assert _timed(chunks["/r/world/slider"]).num_rows == 11
    assert all(c.is_static for c in chunks["/r/world/fixed"])  # never moves: one static pose


def test_a_full_rate_signal_is_every_sample_exactly(recording):
    path, log, signals = recording
    batch = _timed(_chunks(path)["/r/signals/fast_one"])
    # timestamps: each tick's time to its nearest nanosecond, exactly (k * 2 ms)
    assert np.array_equal(_ns(batch), np.arange(N, dtype=np.int64) * 2_000_000)
    values = np.array(batch.column("Scalars:scalars").to_pylist())
    assert values.shape == (N, 1)
    assert np.array_equal(values[:, 0], signals["fast"])  # float64 end to end: bit for bit


def test_timestamps_are_the_nearest_nanosecond(tmp_path):
    """A 10 kHz clock (Part A's) accumulated step by step sits a hair below k * 0.1 ms at 130 of
    its first 201 samples; rerun's own float conversion truncates those to 1 ns early, the
    writer's lands each on k * 100 000 ns."""
    log = _Log(dt=1e-4)
    assert np.sum((log.time * 1e9).astype(np.int64) != np.arange(N) * 100_000) == 130
    path = write_rrd(tmp_path / "c.rrd", {"r": (log, {"x": log.time})}, full_rate=("x",))
    batch = _timed(_chunks(path)["/r/signals/x"])
    assert np.array_equal(_ns(batch), np.arange(N, dtype=np.int64) * 100_000)


def test_a_viewing_rate_plot_is_every_20th_sample(recording):
    path, log, signals = recording
    chunks = _chunks(path)
    batch = _timed(chunks["/r/signals/slow_pair"])
    assert np.array_equal(_ns(batch), np.arange(0, N, 20, dtype=np.int64) * 2_000_000)
    values = np.array(batch.column("Scalars:scalars").to_pylist())
    assert np.array_equal(
        values, np.column_stack([signals["slow_a"][::20], signals["slow_b"][::20]])
    )
    (names,) = [c.to_record_batch() for c in chunks["/r/signals/slow_pair"] if c.is_static]
    assert names.column("SeriesLines:names").to_pylist() == [["slow_a", "slow_b"]]


def test_poses_are_the_slide_joint_hand_computed(recording):
    """The slider's world translation is its body position plus q along x, to 1e-7 m: rerun
    keeps it in float32 (``Translation3D``), whose resolution at 0.3 m is 3e-8 m."""
    path, log, _ = recording
    batch = _timed(_chunks(path)["/r/world/slider"])
    got = np.array(batch.column("Transform3D:translation").to_pylist()).reshape(-1, 3)
    want = SLIDE_START + np.outer(log.slide[::20], [1.0, 0.0, 0.0])
    assert np.allclose(got, want, rtol=0, atol=1e-7)
    quat = np.array(batch.column("Transform3D:quaternion").to_pylist()).reshape(-1, 4)
    assert np.array_equal(quat, np.tile([0.0, 0.0, 0.0, 1.0], (11, 1)))  # xyzw, unrotated


def test_the_blueprint_draws_each_plot_from_its_entity(recording):
    path, _, _ = recording
    reader = RrdReader(str(path))
    (blueprint,) = reader.blueprints()
    names, queries = set(), set()
    for c in reader.stream(store=blueprint):
        batch = c.to_record_batch()
        if "ViewBlueprint:display_name" in batch.schema.names:
            names.update(v[0] for v in batch.column("ViewBlueprint:display_name").to_pylist())
        if "ViewContents:query" in batch.schema.names:
            queries.update(q for v in batch.column("ViewContents:query").to_pylist() for q in v)
    assert names == {"r: rig", "fast one [Pa]", "slow pair [m]"}  # "extra" is in no plot
    assert {"/r/signals/fast_one", "/r/signals/slow_pair"} <= queries


def test_without_groups_each_signal_is_its_own_plot(tmp_path):
    log = _Log()
    path = write_rrd(tmp_path / "g.rrd", {"r": (log, {"x": log.time, "y": -log.time})})
    chunks = _chunks(path)
    assert {"/r/signals/x", "/r/signals/y"} <= set(chunks)
    assert _timed(chunks["/r/signals/x"]).num_rows == 11  # nothing full rate: viewing rate


@pytest.mark.parametrize(
    "title, name",
    [
        ("pressures A [Pa]", "pressures_a"),
        ("legs' use of the usable stroke [-]", "legs_use_of_the_usable_stroke"),
        ("column actuator p_A - p_B [Pa]", "column_actuator_p_a_p_b"),
        ("specific force x [m/s^2]", "specific_force_x"),
        ("[-]", "signal"),
    ],
)
def test_entity_name(title, name):
    assert entity_name(title) == name


@pytest.mark.parametrize(
    "t, rate, step",
    [
        (np.arange(101) * 0.002, 25.0, 20),
        (np.arange(101) * 0.002, 60.0, 8),  # 62.5 Hz: the nearest whole step
        (np.arange(101) * 1e-4, 2000.0, 5),
        (np.arange(101) * 0.002, 1000.0, 1),  # never finer than the log
        (np.zeros(1), 25.0, 1),
    ],
)
def test_decimation_step(t, rate, step):
    assert decimation_step(t, rate) == step


def test_bad_arguments_are_refused(tmp_path):
    log = _Log()
    with pytest.raises(ValueError, match="view_rate must be > 0 Hz, got 0"):
        write_rrd(tmp_path / "a.rrd", {"r": (log, {})}, view_rate=0.0)
    with pytest.raises(ValueError, match="share the entity name"):
        write_rrd(tmp_path / "b.rrd", {"r": (log, {"a": log.time})},
                  series_groups={"a [m]": ("a",), "A [s]": ("a",)})  # fmt: skip
