"""Inverse kinematics within the joint limits, with wrapping of angles (issue 8)."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from hic.exceptions import (
    InvalidInput,
    InverseKinematicsFailed,
    OutsideJointLimits,
    WorkspaceError,
)
from hic.model.inverse_kinematics import DEFAULT_RESTARTS, solve_pose_ik, solve_position_ik
from hic.model.joint_limits import (
    JointLimits,
    joint_limits,
    project_to_limits,
    sample_configuration,
    wrap_to_limits,
)
from hic.model.loading import load_robot
from hic.model.robot import RobotModel

POSITION_ATOL = 1e-8
"""Position reached by the IK [m] (its tolerance is 1e-9 m)."""

POSE_ATOL = 1e-6
"""Pose reached by the pose IK [m, rad]."""

LIMIT_ATOL = 0.0
"""Configurations are projected onto the limits exactly."""


def within(q: np.ndarray, limits: JointLimits) -> bool:
    return bool(np.all(q >= limits.lower - LIMIT_ATOL) and np.all(q <= limits.upper + LIMIT_ATOL))


@pytest.fixture(scope="module")
def z1() -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load_robot("z1", end_effector_frame="gripperMover")


@pytest.fixture(scope="module")
def kinova() -> RobotModel:
    return load_robot("kinova", end_effector_frame="j2s6s200_end_effector")


def arm(tmp_path: Path, joint1: str, joint2: str = "revolute", limit2: str | None = None) -> Path:
    """A two-link planar arm with joint1's <limit> and joint2's type and limit given."""
    if limit2 is None:
        limit2 = '<limit lower="-3.14159" upper="3.14159" effort="15" velocity="10"/>'
    text = f"""<robot name="arm">
  <link name="base_link"/>
  <joint name="joint1" type="revolute"><parent link="base_link"/><child link="link1"/>
    <axis xyz="0 0 1"/>{joint1}</joint>
  <link name="link1"><inertial><origin xyz="0.175 0 0"/><mass value="2.0"/>
    <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial></link>
  <joint name="joint2" type="{joint2}"><parent link="link1"/><child link="link2"/>
    <origin xyz="0.35 0 0"/><axis xyz="0 0 1"/>{limit2}</joint>
  <link name="link2"><inertial><origin xyz="0.1 0 0"/><mass value="1.0"/>
    <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="0.0033"/></inertial></link>
  <joint name="ee_joint" type="fixed"><parent link="link2"/><child link="ee"/>
    <origin xyz="0.2 0 0"/></joint>
  <link name="ee"/>
</robot>"""
    path = tmp_path / "arm.urdf"
    path.write_text(text)
    return path


# --------------------------------------------------------- wrapping, projection
def _limits(lower, upper, angle) -> JointLimits:
    n = len(lower)
    return JointLimits(
        np.array(lower, dtype=float),
        np.array(upper, dtype=float),
        np.array(angle, dtype=bool),
        np.zeros(n, dtype=bool),
        np.arange(n),
        np.arange(n),
        tuple(f"j{i}" for i in range(n)),
    )


def test_an_angle_outside_its_limits_is_wrapped_to_its_equivalent_inside():
    limits = _limits([0.0, -6.0, -1.0], [2.97, 6.0, 1.0], [True, True, False])
    q = np.array([7.3, 20.0, 5.0])
    wrapped = wrap_to_limits(q, limits)
    np.testing.assert_allclose(wrapped[:2], [7.3 - 2 * math.pi, 20.0 - 6 * math.pi], atol=1e-12)
    assert wrapped[2] == 5.0  # a prismatic coordinate is not an angle
    np.testing.assert_allclose(project_to_limits(q, limits)[2], 1.0, atol=0.0)


def test_an_angle_with_no_equivalent_inside_goes_to_the_nearer_limit_on_the_circle():
    limits = _limits([0.82], [5.46], [True])  # the Kinova's elbow: a gap of 1.64 rad
    np.testing.assert_allclose(project_to_limits(np.array([6.5]), limits), [0.82], atol=0.0)
    np.testing.assert_allclose(project_to_limits(np.array([5.8]), limits), [5.46], atol=0.0)
    np.testing.assert_allclose(project_to_limits(np.array([0.5]), limits), [0.82], atol=0.0)
    # -0.2 rad is 6.08 rad on the circle: 0.62 rad past the upper limit, 1.02 short of the lower.
    np.testing.assert_allclose(project_to_limits(np.array([-0.2]), limits), [5.46], atol=0.0)


def test_continuous_joints_are_unbounded_and_pinocchios_cos_sin_limits_ignored(kinova):
    model = kinova.model
    limits = joint_limits(model)
    continuous = [j for j in range(1, model.njoints) if model.joints[j].nq == 2]
    assert continuous  # the Kinova has (cos θ, sin θ) joints
    for joint_id in continuous:
        start = model.joints[joint_id].idx_q
        assert np.all(np.isinf(limits.lower[start : start + 2]))
        assert model.upperPositionLimit[start] == pytest.approx(1.01)


# ----------------------------------------------------------- IK within limits
@pytest.mark.parametrize("robot_name", ["z1", "kinova"])
def test_position_ik_stays_within_the_limits(robot_name, request):
    robot = request.getfixturevalue(robot_name)
    limits = joint_limits(robot.model)
    rng = np.random.default_rng(5)
    for _ in range(6):
        target = robot.frame_position(sample_configuration(robot.model, rng, limits))
        q = solve_position_ik(robot, target)  # from the neutral pose, as in the issue
        assert within(q, limits)
        np.testing.assert_allclose(robot.frame_position(q), target, atol=POSITION_ATOL)


@pytest.mark.parametrize("robot_name", ["z1", "kinova", "ur5_pose_robot"])
def test_pose_ik_stays_within_the_limits(robot_name, request):
    robot = request.getfixturevalue(robot_name)
    limits = joint_limits(robot.model)
    rng = np.random.default_rng(6)
    for _ in range(4):
        placement = robot.frame_placement(sample_configuration(robot.model, rng, limits))
        q = solve_pose_ik(robot, placement.translation, placement.rotation)
        assert within(q, limits)
        reached = robot.frame_placement(q)
        np.testing.assert_allclose(reached.translation, placement.translation, atol=POSE_ATOL)
        np.testing.assert_allclose(reached.rotation, placement.rotation, atol=POSE_ATOL)


def test_a_start_outside_the_limits_is_wrapped_into_them_first(z1):
    limits = joint_limits(z1.model)
    q_target = sample_configuration(z1.model, np.random.default_rng(7), limits)
    target = z1.frame_position(q_target)
    q_start = q_target + 0.05
    q_start[1] += 2.0 * math.pi  # like the 7.3 rad of the issue, on joint2 limited to [0, 2.97]
    q = solve_position_ik(z1, target, q_start)  # a given start: no restarts, the same branch
    assert within(q, limits)
    np.testing.assert_allclose(z1.frame_position(q), target, atol=POSITION_ATOL)


def test_restarts_find_a_solution_from_a_start_on_a_branch_beyond_the_limits(z1):
    limits = joint_limits(z1.model)
    q_start = z1.neutral_configuration()
    q_start[1] = 7.3
    target = z1.frame_position(sample_configuration(z1.model, np.random.default_rng(7), limits))
    q = solve_position_ik(z1, target, q_start, restarts=DEFAULT_RESTARTS)
    assert within(q, limits)
    np.testing.assert_allclose(z1.frame_position(q), target, atol=POSITION_ATOL)


def test_continuous_joint_coordinates_stay_on_the_unit_circle(kinova):
    target = kinova.frame_position(
        sample_configuration(kinova.model, np.random.default_rng(8), joint_limits(kinova.model))
    )
    q = solve_position_ik(kinova, target)
    for joint_id in range(1, kinova.model.njoints):
        joint = kinova.model.joints[joint_id]
        if joint.nq == 2:
            assert np.hypot(*q[joint.idx_q : joint.idx_q + 2]) == pytest.approx(1.0, abs=1e-12)


def test_a_planar_continuous_joint_and_huge_limits_are_handled(tmp_path):
    huge = '<limit lower="-1e30" upper="1e30" effort="45" velocity="10"/>'
    robot = RobotModel.from_urdf(arm(tmp_path, huge, "continuous", ""), "ee", "xy")
    assert (robot.nq, robot.nv) == (3, 2)
    limits = joint_limits(robot.model)
    assert limits.turn[0] and not limits.angle[0] and np.isinf(limits.lower[0])
    start = np.array([0.1, 1.0, 0.0])
    for target in ([0.1, 0.4], [-0.3, -0.2], [0.0, -0.45]):
        q = solve_position_ik(robot, target, start)
        np.testing.assert_allclose(robot.frame_position(q)[:2], target, atol=POSITION_ATOL)
        assert abs(q[0] - start[0]) <= math.pi  # no full turns wound up
        assert np.hypot(q[1], q[2]) == pytest.approx(1.0, abs=1e-12)


def test_an_angle_is_never_wrapped_across_a_gap_in_its_limits(tmp_path):
    """From a start, a solution across the gap is another branch: refused, not jumped to."""
    limit = '<limit lower="-3.1" upper="2.9" effort="45" velocity="10"/>'
    robot = RobotModel.from_urdf(arm(tmp_path, limit), "ee", "xy")
    target = robot.frame_position([3.3, 0.5])[:2]  # the same point as (3.3 - 2π, 0.5)
    with pytest.raises(
        OutsideJointLimits, match=r"joint 'joint1' at 3\.3 .*same angle as -2\.98.*another branch"
    ):
        solve_position_ik(robot, target, [2.8, 0.5])
    q = solve_position_ik(robot, target)  # no start: random restarts within the limits
    assert within(q, joint_limits(robot.model))
    np.testing.assert_allclose(robot.frame_position(q)[:2], target, atol=POSITION_ATOL)


def test_the_solution_is_the_unconstrained_one_when_no_limit_is_active(planar_robot):
    """Backward compatibility: the same branch and the same numbers as before limits."""
    target, start = np.array([0.38, -0.03]), np.array([0.0, 1.5])
    model, data = planar_robot.model, planar_robot.model.createData()
    q_old = start.copy()
    for _ in range(200):  # the damped least squares of earlier versions
        pin.forwardKinematics(model, data, q_old)
        error = (
            target - pin.updateFramePlacement(model, data, planar_robot.frame_id).translation[:2]
        )
        if np.linalg.norm(error) < 1e-9:
            break
        jacobian = pin.computeFrameJacobian(
            model, data, q_old, planar_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
        )[:2]
        q_old = q_old + jacobian.T @ np.linalg.solve(
            jacobian @ jacobian.T + 1e-6 * np.eye(2), error
        )
    np.testing.assert_allclose(solve_position_ik(planar_robot, target, start), q_old, atol=1e-12)


# ------------------------------------------------------------------ failures
def test_a_target_reachable_only_outside_the_limits_names_the_joint(tmp_path):
    path = arm(tmp_path, '<limit lower="0" upper="0.2" effort="45" velocity="10"/>')
    robot = RobotModel.from_urdf(path, "ee", "xy")
    target = robot.frame_position([-1.0, 0.5])[:2]  # both elbow solutions need joint1 < 0
    q = None
    with pytest.raises(
        OutsideJointLimits, match=r"not reached within the joint limits.*joint1"
    ) as info:
        q = solve_position_ik(robot, target, [0.1, 0.5])
    assert q is None
    error = info.value
    assert isinstance(error, InverseKinematicsFailed) and isinstance(error, WorkspaceError)
    assert "joint1" in error.joints
    assert error.residual > 1e-3


def test_an_unreachable_target_is_a_plain_ik_failure(planar_robot):
    with pytest.raises(InverseKinematicsFailed, match=r"outside the workspace") as info:
        solve_position_ik(planar_robot, [0.9, 0.0], restarts=2)
    assert not isinstance(info.value, OutsideJointLimits)


@pytest.mark.parametrize(
    ("q_initial", "match"),
    [
        (
            lambda robot: np.zeros(robot.nq),
            r"^q_initial: expected a configuration whose continuous joint 'j2s6s200_joint_1'",
        ),
        (lambda robot: np.zeros(robot.nq + 1), r"^q_initial: expected shape"),
        (lambda robot: [True] * robot.nq, r"^q_initial:"),
    ],
    ids=["zero-cos-sin", "wrong-shape", "bools"],
)
def test_a_bad_start_is_refused(kinova, q_initial, match):
    q = None
    with pytest.raises(InvalidInput, match=match):
        q = solve_position_ik(kinova, [0.3, 0.1, 0.4], q_initial(kinova))
    assert q is None
