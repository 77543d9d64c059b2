"""W_nn along a pose path in one call (issue 21, item 4): solve_pose_path, normal_inertia_along."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from hic.control.stability import effective_normal_inertia
from hic.exceptions import InvalidInput, InvalidShape, InverseKinematicsFailed
from hic.model.joint_limits import joint_limits, sample_configuration
from hic.model.loading import load_robot
from hic.model.pose_ik import normal_inertia_along, solve_pose_ik, solve_pose_path
from hic.model.robot import RobotModel

SAME_RTOL = 1e-12
"""One call and the per-pose computations do the same arithmetic."""

BRANCH_RTOL = 1e-4
"""W_nn at the IK solution and at the configuration that made the pose (6 joints, one branch)."""

PATH_POSES = 12
"""Poses along each path."""

FRAMES = {
    "panda": "panda_hand_tcp",
    "ur5": "tool0",
    "kinova": "j2s6s200_end_effector",
    "xarm7": "link_eef",
}

NORMAL = np.array([0.0, 0.0, 1.0])
"""A table's normal, world frame."""


@pytest.fixture(scope="module", params=sorted(FRAMES))
def arm(request: pytest.FixtureRequest) -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot(request.param, "pose", end_effector_frame=FRAMES[request.param])


def joint_path(robot: RobotModel, seed: int) -> list[np.ndarray]:
    """A short straight joint path within the limits (0.4 rad from end to end at most)."""
    limits = joint_limits(robot.model)
    rng = np.random.default_rng(seed)
    start = sample_configuration(robot.model, rng, limits)
    end = np.clip(
        pin.integrate(robot.model, start, rng.uniform(-0.4, 0.4, robot.nv)),
        limits.lower,
        limits.upper,
    )
    return [pin.interpolate(robot.model, start, end, s) for s in np.linspace(0, 1, PATH_POSES)]


def per_pose(robot: RobotModel, poses: list[pin.SE3], normals: np.ndarray, q_initial: np.ndarray):
    """The per-pose computation: IK from the previous solution, then 1 / (n̂ᵀ W⁻¹ n̂)."""
    q, configurations, inertias = q_initial, [], []
    for pose, normal in zip(poses, normals, strict=True):
        q = solve_pose_ik(robot, pose.translation, pose.rotation, q)
        configurations.append(q)
        inertia = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
        inertias.append(effective_normal_inertia(inertia, normal))
    return np.array(configurations), np.array(inertias)


def test_one_call_equals_the_per_pose_computations(arm):
    path = joint_path(arm, seed=21)
    poses = [arm.frame_placement(q) for q in path]
    expected_q, expected_w = per_pose(arm, poses, np.tile(NORMAL, (PATH_POSES, 1)), path[0])
    np.testing.assert_allclose(solve_pose_path(arm, poses, path[0]), expected_q, rtol=SAME_RTOL)
    inertias = normal_inertia_along(arm, poses, NORMAL, path[0])
    assert inertias.shape == (PATH_POSES,)
    np.testing.assert_allclose(inertias, expected_w, rtol=SAME_RTOL)
    assert np.all(inertias > 0.0)


def test_one_normal_per_pose(arm):
    path = joint_path(arm, seed=22)
    poses = [arm.frame_placement(q) for q in path]
    angles = np.linspace(0.0, 1.2, PATH_POSES)  # the normal turns along the path
    normals = np.column_stack([np.sin(angles), np.zeros(PATH_POSES), np.cos(angles)])
    _, expected = per_pose(arm, poses, normals, path[0])
    got = normal_inertia_along(arm, poses, 3.0 * normals, path[0])  # any length: normalised
    np.testing.assert_allclose(got, expected, rtol=SAME_RTOL)


@pytest.mark.parametrize("name", ["ur5", "kinova"])
def test_six_joint_arms_stay_on_the_branch_of_the_path(name):
    """With six joints the solution is the configuration that made the pose: same W_nn."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        robot = load_robot(name, "pose", end_effector_frame=FRAMES[name])
    path = joint_path(robot, seed=23)
    poses = [robot.frame_placement(q) for q in path]
    at_path = [
        effective_normal_inertia(robot.compute_task_dynamics(q, np.zeros(6)).inertia, NORMAL)
        for q in path
    ]
    got = normal_inertia_along(robot, poses, NORMAL, path[0])
    np.testing.assert_allclose(got, at_path, rtol=BRANCH_RTOL)


def test_poses_as_pairs_equal_poses_as_se3(ur5_pose_robot):
    path = joint_path(ur5_pose_robot, seed=24)
    poses = [ur5_pose_robot.frame_placement(q) for q in path]
    pairs = [(pose.translation.tolist(), pose.rotation.tolist()) for pose in poses]
    np.testing.assert_allclose(
        normal_inertia_along(ur5_pose_robot, pairs, NORMAL, path[0]),
        normal_inertia_along(ur5_pose_robot, poses, NORMAL, path[0]),
        rtol=SAME_RTOL,
    )


def test_every_configuration_of_a_path_is_within_the_limits(arm):
    limits = joint_limits(arm.model)
    path = joint_path(arm, seed=25)
    start = pin.integrate(arm.model, path[0], np.full(arm.nv, 0.05))  # the path's branch
    configurations = solve_pose_path(arm, [arm.frame_placement(q) for q in path], start)
    assert configurations.shape == (PATH_POSES, arm.nq)
    assert np.all(configurations >= limits.lower)
    assert np.all(configurations <= limits.upper)


def test_an_unreachable_pose_on_the_path_fails_cleanly(ur5_pose_robot):
    path = joint_path(ur5_pose_robot, seed=26)
    poses = [ur5_pose_robot.frame_placement(q) for q in path]
    poses[5] = pin.SE3(np.eye(3), np.array([3.0, 0.0, 0.0]))
    with pytest.raises(InverseKinematicsFailed, match=r"\[3\.0, 0\.0, 0\.0\]"):
        normal_inertia_along(ur5_pose_robot, poses, NORMAL, path[0])


def test_bad_arguments_are_named(ur5_pose_robot):
    pose = ur5_pose_robot.frame_placement(np.zeros(6) + 0.3)
    with pytest.raises(InvalidInput, match=r"^poses"):
        normal_inertia_along(ur5_pose_robot, [], NORMAL)
    with pytest.raises(InvalidInput, match=r"^poses"):
        normal_inertia_along(ur5_pose_robot, pose, NORMAL)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match=r"^poses\[1\]"):
        solve_pose_path(ur5_pose_robot, [pose, "pose"])  # type: ignore[list-item]
    with pytest.raises(InvalidInput, match=r"^poses\[0\] rotation"):
        solve_pose_path(ur5_pose_robot, [(pose.translation, 2.0 * np.eye(3))])
    with pytest.raises(InvalidShape, match=r"^normal"):
        normal_inertia_along(ur5_pose_robot, [pose, pose], np.ones((3, 3)))
    with pytest.raises(InvalidInput, match=r"^normal"):
        normal_inertia_along(ur5_pose_robot, [pose], np.zeros(3))
