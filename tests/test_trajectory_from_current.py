"""Tests of paths that start where the arm is: nothing steps at the start time."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from test_trajectory_orientation import check_pose_derivatives

from hic.control.impedance import compute_task_error
from hic.exceptions import InvalidInput, InvalidParameter, InvalidShape
from hic.model.task_space import TaskAxes
from hic.trajectory import (
    CircleTrajectory,
    LineTrajectory,
    SplineTrajectory,
    approach_from_current,
    approach_then,
    current_pose,
)

ATOL = 1e-12
"""Tolerance of the start state against the arm's."""

START_TIME = 0.7
"""Time the paths begin [s]."""


def _configuration(robot, seed: int = 21) -> np.ndarray:
    rng = np.random.default_rng(seed)
    return pin.neutral(robot.model) + rng.uniform(-0.4, 0.4, robot.nq)


def _assert_starts_at_the_arm(robot, q, path) -> None:
    """At START_TIME and before: the current pose, zero velocity; the controller sees no error."""
    state = robot.compute_task_dynamics(q, np.zeros(robot.nv))
    for time in (START_TIME - 1.0, START_TIME):
        reference = path.sample(time)
        error = compute_task_error(
            robot.task_axes, state.position, state.rotation, reference.position, reference.rotation
        )
        np.testing.assert_allclose(error, np.zeros(robot.task_dimension), atol=ATOL)
        np.testing.assert_allclose(reference.velocity, np.zeros(robot.task_dimension), atol=ATOL)
        assert reference.velocity.shape == (robot.task_dimension,)
    # No step just after the start either: the reference moves continuously.
    later = path.sample(START_TIME + 1e-6)
    start = path.sample(START_TIME)
    np.testing.assert_allclose(later.position, start.position, atol=1e-9)
    np.testing.assert_allclose(later.velocity, start.velocity, atol=1e-5)


def test_current_pose(any_robot):
    q = _configuration(any_robot)
    pose = current_pose(any_robot, q)
    placement = any_robot.frame_placement(q)
    k = any_robot.task_axes.translation_dimension
    np.testing.assert_allclose(pose.position, placement.translation[:k], atol=0.0)
    if any_robot.task_axes is TaskAxes.POSE:
        np.testing.assert_allclose(pose.rotation, placement.rotation, atol=0.0)
    else:
        assert pose.rotation is None


@pytest.mark.parametrize("profile", ["min_jerk", "trapezoid", "s_curve"])
def test_line_from_current(any_robot, profile):
    q = _configuration(any_robot)
    pose = current_pose(any_robot, q)
    end = pose.position + 0.05
    line = LineTrajectory.from_current(
        any_robot, q, end, 2.0, start_time=START_TIME, force_normal=5.0, profile=profile
    )
    assert line.task_dimension == any_robot.task_dimension
    _assert_starts_at_the_arm(any_robot, q, line)
    np.testing.assert_allclose(line.sample(START_TIME + 2.0).position, end, atol=ATOL)
    assert line.sample(START_TIME).force_normal == 5.0


def test_pose_line_from_current_turns_to_the_end_orientation(ur5_pose_robot):
    q = _configuration(ur5_pose_robot)
    pose = current_pose(ur5_pose_robot, q)
    end_rotation = pin.exp3(np.array([0.0, 0.3, 0.0])) @ pose.rotation
    line = LineTrajectory.from_current(
        ur5_pose_robot,
        q,
        pose.position + np.array([0.0, 0.0, -0.1]),
        1.5,
        end_rotation=end_rotation,
        start_time=START_TIME,
        profile="s_curve",
    )
    _assert_starts_at_the_arm(ur5_pose_robot, q, line)
    np.testing.assert_allclose(line.sample(START_TIME + 1.5).rotation, end_rotation, atol=ATOL)
    check_pose_derivatives(line, np.linspace(START_TIME + 0.01, START_TIME + 1.49, 31))
    # Without end_rotation the current orientation is kept.
    kept = LineTrajectory.from_current(ur5_pose_robot, q, pose.position, 1.0)
    np.testing.assert_allclose(kept.sample(0.5).rotation, pose.rotation, atol=ATOL)
    np.testing.assert_allclose(kept.sample(0.5).velocity[3:], np.zeros(3), atol=ATOL)


@pytest.mark.parametrize("boundary", ["rest", "clamped"])
def test_spline_from_current(any_robot, boundary):
    q = _configuration(any_robot)
    pose = current_pose(any_robot, q)
    k = pose.position.shape[0]
    waypoints = pose.position + np.array([[0.03, 0.0, 0.01], [0.05, 0.04, 0.0]])[:, :k]
    spline = SplineTrajectory.from_current(
        any_robot,
        q,
        waypoints,
        [START_TIME + 1.0, START_TIME + 2.5],
        start_time=START_TIME,
        boundary=boundary,
    )
    _assert_starts_at_the_arm(any_robot, q, spline)
    np.testing.assert_allclose(spline.sample(START_TIME + 1.0).position, waypoints[0], atol=ATOL)
    if boundary == "rest":  # not even the acceleration steps
        np.testing.assert_allclose(
            spline.sample(START_TIME).acceleration, np.zeros(any_robot.task_dimension), atol=ATOL
        )
    by_speed = SplineTrajectory.from_current(any_robot, q, waypoints, speed=0.05, start_time=1.0)
    assert by_speed.start_time == 1.0
    np.testing.assert_allclose(by_speed.sample(1.0).position, pose.position, atol=ATOL)


def test_pose_spline_from_current_with_rotations(ur5_pose_robot):
    q = _configuration(ur5_pose_robot)
    pose = current_pose(ur5_pose_robot, q)
    waypoints = pose.position + np.array([[0.03, 0.0, 0.0], [0.05, 0.04, 0.0], [0.0, 0.04, 0.0]])
    rotations = [
        pin.exp3(np.array(v)) @ pose.rotation for v in ((0, 0.2, 0), (0.2, 0.2, 0), (0, 0, 0))
    ]
    spline = SplineTrajectory.from_current(
        ur5_pose_robot, q, waypoints, [1.7, 2.9, 4.0], start_time=START_TIME, rotations=rotations
    )
    _assert_starts_at_the_arm(ur5_pose_robot, q, spline)
    for time, rotation in zip((1.7, 2.9, 4.0), rotations, strict=True):
        np.testing.assert_allclose(spline.sample(time).rotation, rotation, atol=1e-12)
    check_pose_derivatives(spline, np.linspace(START_TIME + 0.01, 3.99, 41))


def test_approach_from_current_removes_the_step_at_the_start(ur5_pose_robot):
    # The situation of issue 21: the arm starts 7° tilted from the path's
    # orientation. approach_then from the arm's position still steps the
    # orientation at t = 0; approach_from_current does not.
    q = _configuration(ur5_pose_robot)
    pose = current_pose(ur5_pose_robot, q)
    tilt = pin.exp3(np.array([np.radians(7.0), 0.0, 0.0]))
    circle = CircleTrajectory(
        pose.position + np.array([0.0, 0.0, -0.05]),
        [0, 0, 1],
        0.03,
        4.0,
        start_time=2.0,
        rotation=tilt @ pose.rotation,
        profile="trapezoid",
    )
    stepped = approach_then(circle, pose.position, 1.5)
    state = ur5_pose_robot.compute_task_dynamics(q, np.zeros(ur5_pose_robot.nv))
    first = stepped.sample(0.0)
    step = compute_task_error(
        TaskAxes.POSE, state.position, state.rotation, first.position, first.rotation
    )
    np.testing.assert_allclose(np.linalg.norm(step[3:]), np.radians(7.0), atol=1e-9)
    smooth = approach_from_current(ur5_pose_robot, q, circle, 1.5, start_time=START_TIME - 0.7)
    sequence_start = smooth.sample(START_TIME - 0.7)
    error = compute_task_error(
        TaskAxes.POSE,
        state.position,
        state.rotation,
        sequence_start.position,
        sequence_start.rotation,
    )
    np.testing.assert_allclose(error, np.zeros(6), atol=ATOL)
    np.testing.assert_allclose(smooth.sample(2.0).rotation, tilt @ pose.rotation, atol=ATOL)
    check_pose_derivatives(smooth, np.linspace(0.01, 1.49, 23))


def test_approach_from_current_planar(planar_robot):
    q = _configuration(planar_robot)
    pose = current_pose(planar_robot, q)
    path = LineTrajectory(
        pose.position + 0.02, pose.position + np.array([0.1, 0.02]), 2.0, start_time=1.0
    )
    sequence = approach_from_current(planar_robot, q, path, 1.0, profile="trapezoid")
    np.testing.assert_allclose(sequence.sample(0.0).position, pose.position, atol=ATOL)
    np.testing.assert_allclose(sequence.sample(0.0).velocity, np.zeros(2), atol=ATOL)


def test_bad_from_current_arguments(ur5_robot, ur5_pose_robot, planar_robot):
    q = _configuration(ur5_robot)
    with pytest.raises(InvalidInput, match="robot"):
        LineTrajectory.from_current("ur5", q, [0, 0, 0], 1.0)
    with pytest.raises(InvalidShape, match="q"):
        LineTrajectory.from_current(ur5_robot, q[:3], [0, 0, 0], 1.0)
    with pytest.raises(InvalidShape, match="end"):
        LineTrajectory.from_current(ur5_robot, q, [0, 0], 1.0)
    with pytest.raises(InvalidInput, match="end_rotation"):
        LineTrajectory.from_current(ur5_robot, q, [0, 0, 0], 1.0, end_rotation=np.eye(3))
    with pytest.raises(InvalidParameter, match="duration"):
        LineTrajectory.from_current(ur5_robot, q, [0, 0, 0], 0.0)
    with pytest.raises(InvalidShape, match="waypoints"):
        SplineTrajectory.from_current(ur5_robot, q, [[0.0, 0.0]], [1.0])
    with pytest.raises(InvalidShape, match="waypoints"):
        SplineTrajectory.from_current(ur5_robot, q, np.zeros((0, 3)), [])
    with pytest.raises(InvalidParameter, match="times"):
        SplineTrajectory.from_current(ur5_robot, q, [[0, 0, 0]], [0.5], start_time=1.0)
    with pytest.raises(InvalidInput, match="times"):
        SplineTrajectory.from_current(ur5_robot, q, [[0, 0, 0]], [2.0], speed=0.1)
    with pytest.raises(InvalidParameter, match="boundary"):
        SplineTrajectory.from_current(ur5_robot, q, [[0, 0, 0]], [2.0], boundary="natural")
    with pytest.raises(InvalidInput, match="rotations"):
        SplineTrajectory.from_current(ur5_robot, q, [[0, 0, 0]], [2.0], rotations=[np.eye(3)])
    with pytest.raises(InvalidShape, match="rotations"):
        SplineTrajectory.from_current(
            ur5_pose_robot, q, [[0, 0, 0]], [2.0], rotations=[np.eye(3)] * 2
        )
    with pytest.raises(InvalidInput, match=r"rotations\[0\]"):
        SplineTrajectory.from_current(
            ur5_pose_robot, q, [[0, 0, 0]], [2.0], rotations=[np.zeros((3, 3))]
        )
    path = LineTrajectory([0, 0, 0], [0.1, 0, 0], 1.0, start_time=2.0)
    with pytest.raises(InvalidInput, match="path"):
        approach_from_current(ur5_pose_robot, q, path, 1.0)
    with pytest.raises(InvalidInput, match="path"):
        approach_from_current(planar_robot, _configuration(planar_robot), path, 1.0)
