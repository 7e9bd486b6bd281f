"""The pose interface is the cab's aerospace convention, tested physically on the twin: a
command moves the platform's bodies the way a pilot would name it."""

import math

import mujoco
import numpy as np
import pytest

from ffstwin.controllers.motion_control import quintic
from ffstwin.mjcf.stewart_kinematics import DOF_NAMES, cab_pose, world_pose
from ffstwin.sim.motion.run import MotionBaseSimulation, MotionProfile
from ffstwin.sim.recording import STATE_SPEC


def _step(dof: str, size: float) -> MotionProfile:
    k = DOF_NAMES.index(dof)

    def cue(t):
        pose = np.zeros(6)
        pose[k] = size * quintic(t - 0.5)  # 0 -> size over 0.5-1.5 s
        return pose

    return MotionProfile(f"step-{dof}", 2.5, cue, events=((0.0, "fade_in"),))


@pytest.fixture(scope="module")
def base():
    with MotionBaseSimulation() as mb:
        yield mb


def _world_point(mb, states, body_point):
    """A point fixed in the platform (its frame at neutral: x forward, y left, z up) in world
    coordinates at the end of the run, relative to where it was at the start."""
    m = mb.model
    d = mujoco.MjData(m)
    out = []
    for row in (states[0], states[-1]):
        mujoco.mj_setState(m, d, row, STATE_SPEC)
        mujoco.mj_kinematics(m, d)
        b = m.body("platform").id
        out.append(d.xpos[b] + d.xmat[b].reshape(3, 3) @ np.asarray(body_point, float))
    return out[1] - out[0]


@pytest.mark.parametrize(
    "dof, size, point, axis, sign, what",
    [
        ("surge", 0.05, (0, 0, 0), 0, +1, "+surge moves the cab forward (+x world)"),
        ("sway", 0.05, (0, 0, 0), 1, -1, "+sway moves it right (-y world)"),
        ("heave", 0.05, (0, 0, 0), 2, -1, "+heave moves it down"),
        ("roll", 0.05, (0, -1.0, 0), 2, -1, "+roll puts the right side down"),
        ("pitch", 0.05, (1.0, 0, 0), 2, +1, "+pitch raises the nose"),
        ("yaw", 0.05, (1.0, 0, 0), 1, -1, "+yaw turns the nose right"),
    ],
)
def test_a_command_moves_the_cab_as_named(base, dof, size, point, axis, sign, what):
    from ffstwin.sim import StateLog

    log = StateLog(base.model, "")
    rec = base.run(_step(dof, size), log=log)
    moved = _world_point(base, log.states, point)
    # a 0.05 m step moves the point ~0.05 m; a 0.05 rad turn moves a point 1 m out ~0.05 m
    assert sign * moved[axis] == pytest.approx(0.05, rel=0.1), what
    k = DOF_NAMES.index(dof)
    assert rec.pose[-1, k] == pytest.approx(size, rel=0.05)  # and the record says so
    others = np.delete(rec.pose[-1], k)
    assert np.max(np.abs(others)) < 0.05 * size  # nothing else moves much


def test_the_conversion_is_an_exact_half_turn_about_x():
    # S Rz(psi) Ry(theta) Rx(phi) S = Rz(-psi) Ry(-theta) Rx(phi), S = diag(1, -1, -1)
    from ffstwin.mjcf.stewart_kinematics import rotation

    rng = np.random.default_rng(3)
    s = np.diag([1.0, -1.0, -1.0])
    for pose in rng.uniform(-1.0, 1.0, size=(20, 6)):
        w = world_pose(pose)
        np.testing.assert_allclose(s @ rotation(*w[3:]) @ s, rotation(*pose[3:]), atol=1e-14)
        np.testing.assert_allclose(s @ w[:3], pose[:3], atol=0)
        np.testing.assert_array_equal(cab_pose(w), pose)
    assert math.isclose(world_pose([0, 0, 0, 0, 0.1, 0])[4], -0.1)
