"""Inverse kinematics used to set up runs (position and full pose)."""

from __future__ import annotations

import numpy as np
import pytest

from hic.exceptions import InvalidInput, InverseKinematicsFailed
from hic.model.inverse_kinematics import solve_pose_ik, solve_position_ik


def test_pose_ik_reaches_poses_of_random_configurations(ur5_pose_robot):
    robot = ur5_pose_robot
    rng = np.random.default_rng(2)
    model = robot.model
    for _ in range(5):
        q_target = rng.uniform(model.lowerPositionLimit, model.upperPositionLimit)
        target = robot.frame_placement(q_target)
        q = solve_pose_ik(
            robot, target.translation, target.rotation, q_target + 0.1 * rng.normal(size=6)
        )
        reached = robot.frame_placement(q)
        np.testing.assert_allclose(reached.translation, target.translation, atol=1e-6)
        np.testing.assert_allclose(reached.rotation, target.rotation, atol=1e-6)


def test_pose_ik_fails_out_of_reach(ur5_pose_robot):
    with pytest.raises(InverseKinematicsFailed, match="not reached"):
        solve_pose_ik(ur5_pose_robot, [3.0, 0.0, 0.0], np.eye(3), max_iterations=50)


def test_pose_ik_rejects_a_non_rotation(ur5_pose_robot):
    with pytest.raises(InvalidInput, match=r"^rotation"):
        solve_pose_ik(ur5_pose_robot, [0.4, 0.1, 0.3], 2.0 * np.eye(3))


def test_position_ik_leaves_the_orientation_free(panda_robot):
    q_ready = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
    q = solve_position_ik(panda_robot, [0.45, 0.1, 0.4], q_ready)
    np.testing.assert_allclose(panda_robot.frame_position(q), [0.45, 0.1, 0.4], atol=1e-8)
