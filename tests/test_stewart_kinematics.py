"""Stewart geometry and kinematics: round trips, MuJoCo site agreement, workspace, errors."""

import math

import mujoco
import numpy as np
import pytest

from ffstwin.errors import ParameterError
from ffstwin.mjcf.stewart import build_stewart_spec, hinge_angles, pose_qpos
from ffstwin.mjcf.stewart_geometry import StewartGeometry
from ffstwin.mjcf.stewart_kinematics import (
    DOF_NAMES,
    WorkspaceError,
    check_workspace,
    forward_kinematics,
    leg_jacobian,
    leg_lengths,
    rotation,
)

G = StewartGeometry()
REQUIRED = {
    "surge": 0.8,
    "sway": 0.8,
    "heave": 0.5,
    "roll": math.radians(20),
    "pitch": math.radians(20),
    "yaw": math.radians(25),
}


def random_poses(rng, n):
    lo = np.array([-0.4, -0.4, -0.3, -0.15, -0.15, -0.2])
    return rng.uniform(lo, -lo, size=(n, 6))


def test_anchor_shapes_and_symmetry():
    b, a = G.base_anchors, G.platform_anchors
    assert b.shape == a.shape == (6, 3)
    np.testing.assert_allclose(np.linalg.norm(b[:, :2], axis=1), 2.0)
    np.testing.assert_allclose(np.linalg.norm(a[:, :2], axis=1), 1.4)
    assert np.ptp(G.neutral_leg_length) < 1e-12  # three-fold symmetric layout


def test_inverse_forward_round_trip_1e9():
    rng = np.random.default_rng(3)
    for pose in random_poses(rng, 300):
        back = forward_kinematics(G, leg_lengths(G, pose))
        # Newton stops at 1e-12 m of leg length: 1e-9 leaves the Jacobian's conditioning room
        assert np.max(np.abs(leg_lengths(G, back) - leg_lengths(G, pose))) < 1e-9
        np.testing.assert_allclose(back, pose, atol=1e-9)


def test_mujoco_sites_agree_with_leg_lengths():
    model = build_stewart_spec().compile()
    data = mujoco.MjData(model)
    rng = np.random.default_rng(4)
    for pose in random_poses(rng, 20):
        data.qpos[:] = pose_qpos(G, pose)
        mujoco.mj_kinematics(model, data)
        for i in range(6):
            bottom, top = data.site(f"leg{i}_bottom").xpos, data.site(f"leg{i}_top").xpos
            plat = data.site(f"platform_joint{i}").xpos
            # exact kinematics (measured 1.4e-15 and 4.4e-16 m): 1e-12 m is rounding of ~3 m
            assert np.linalg.norm(top - plat) < 1e-12  # the loop closes at the posed qpos
            assert abs(np.linalg.norm(plat - bottom) - leg_lengths(G, pose)[i]) < 1e-12


def test_jacobian_matches_finite_differences():
    pose = np.array([0.1, -0.05, 0.1, 0.05, -0.04, 0.08])
    jac = leg_jacobian(G, pose)
    r = rotation(*pose[3:])
    eps = 1e-6
    for k in range(3):
        d = np.zeros(6)
        d[k] = eps
        np.testing.assert_allclose(
            (leg_lengths(G, pose + d) - leg_lengths(G, pose - d)) / (2 * eps), jac[:, k], atol=1e-8
        )  # central differences at eps 1e-6: O(eps^2) truncation, ~1e-10 of rounding
    for k in range(3):  # small world-frame rotation about axis k
        w = np.zeros(3)
        w[k] = eps
        lengths = []
        for s in (1, -1):
            kx = np.array([[0, -w[2], w[1]], [w[2], 0, -w[0]], [-w[1], w[0], 0]]) * s
            rr = (np.eye(3) + kx) @ r
            from ffstwin.mjcf.stewart_kinematics import euler_from_rotation

            lengths.append(leg_lengths(G, np.concatenate([pose[:3], euler_from_rotation(rr)])))
        # as above; the first-order rotation's eps^2 terms cancel in the central difference
        np.testing.assert_allclose((lengths[0] - lengths[1]) / (2 * eps), jac[:, 3 + k], atol=1e-8)


@pytest.mark.parametrize("dof", DOF_NAMES)
def test_required_single_axis_excursions_reachable(dof):
    for sign in (-1, 1):
        pose = np.zeros(6)
        pose[DOF_NAMES.index(dof)] = sign * REQUIRED[dof]
        check_workspace(G, pose, margin=0.1)  # with 0.1 m of cushion to spare at each end


def test_unreachable_pose_names_leg_and_limit():
    with pytest.raises(WorkspaceError, match=r"leg \d length .* exceeds the extended limit"):
        check_workspace(G, [0, 0, 0.8, 0, 0, 0])
    with pytest.raises(WorkspaceError, match=r"below the retracted limit"):
        check_workspace(G, [0, 0, -0.8, 0, 0, 0])
    with pytest.raises(WorkspaceError, match=r"non-finite roll"):
        leg_lengths(G, [0, 0, 0, math.nan, 0, 0])
    with pytest.raises(WorkspaceError, match="did not converge"):
        forward_kinematics(G, [1.0, 5.0, 1.0, 5.0, 1.0, 5.0])


def test_geometry_that_cannot_be_assembled():
    with pytest.raises(ParameterError, match="cannot hold a jack of stroke"):
        StewartGeometry(neutral_height=1.2)
    with pytest.raises(ParameterError, match="rod_diameter"):
        StewartGeometry(rod_diameter=0.13)
    with pytest.raises(ParameterError, match="triangle inequality"):
        StewartGeometry(payload_inertia=(1.0, 1.0, 5.0))


def test_hinge_angles_zero_at_neutral_and_settled_keyframe_consistent():
    np.testing.assert_allclose(hinge_angles(G, np.zeros(6)), 0.0, atol=1e-12)  # rounding only
    model = build_stewart_spec().compile()
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("settled").id)
    mujoco.mj_kinematics(model, data)
    jacks = [data.joint(f"jack{i}").qpos[0] for i in range(6)]
    np.testing.assert_allclose(jacks, -G.jack_stroke / 2, atol=1e-9)  # the keyframe's IK: rounding
    gaps = [
        np.linalg.norm(data.site(f"leg{i}_top").xpos - data.site(f"platform_joint{i}").xpos)
        for i in range(6)
    ]
    assert max(gaps) < 1e-9  # as above
