"""Pose IK within the joint limits (issue 21, item 4), on four arms of example-robot-data."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from hic.exceptions import InvalidInput, InverseKinematicsFailed, OutsideJointLimits
from hic.model.inverse_kinematics import solve_pose_ik as solve_pose_ik_reexported
from hic.model.joint_limits import JointLimits, joint_limits, sample_configuration
from hic.model.loading import load_robot
from hic.model.pose_ik import solve_pose_ik
from hic.model.robot import RobotModel

POSITION_TOL_M = 1e-6
"""Position the pose IK must reach [m] (issue 21)."""

ROTATION_TOL_RAD = 1e-5
"""Orientation the pose IK must reach [rad] (issue 21)."""

START_NOISE_RAD = 0.1
"""Distance of a warm start from the configuration that made the target [rad]."""

FRAMES = {
    "panda": "panda_hand_tcp",
    "ur5": "tool0",
    "kinova": "j2s6s200_end_effector",
    "xarm7": "link_eef",
}
"""The four arms and their end-effector frames."""


@pytest.fixture(scope="module", params=sorted(FRAMES))
def arm(request: pytest.FixtureRequest) -> RobotModel:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # meshes and URDF remarks of the example arms
        return load_robot(request.param, "pose", end_effector_frame=FRAMES[request.param])


def within(q: np.ndarray, limits: JointLimits) -> bool:
    return bool(np.all(q >= limits.lower) and np.all(q <= limits.upper))


def pose_errors(robot: RobotModel, q: np.ndarray, target: pin.SE3) -> tuple[float, float]:
    reached = robot.frame_placement(q)
    position = float(np.linalg.norm(reached.translation - target.translation))
    rotation = float(np.linalg.norm(pin.log3(reached.rotation.T @ target.rotation)))
    return position, rotation


def targets(robot: RobotModel, seed: int, count: int) -> list[tuple[np.ndarray, pin.SE3]]:
    """Reachable targets: forward kinematics of seeded random configurations within the limits."""
    rng = np.random.default_rng(seed)
    limits = joint_limits(robot.model)
    configurations = [sample_configuration(robot.model, rng, limits) for _ in range(count)]
    return [(q, robot.frame_placement(q)) for q in configurations]


def tightened(robot: RobotModel, centre: np.ndarray, half_width: float) -> RobotModel:
    """The robot with every bounded joint limited to ``centre ± half_width`` (within its own)."""
    limits = joint_limits(robot.model)
    model = pin.Model(robot.model)  # a copy: the shared robot stays as it is
    lower, upper = model.lowerPositionLimit.copy(), model.upperPositionLimit.copy()
    index = limits.q_index
    lower[index] = np.maximum(lower[index], centre[index] - half_width)
    upper[index] = np.minimum(upper[index], centre[index] + half_width)
    model.lowerPositionLimit, model.upperPositionLimit = lower, upper
    return RobotModel(model, robot.end_effector_frame, "pose")


# ------------------------------------------------------------------ accuracy
def test_reaches_random_poses_from_no_start(arm):
    limits = joint_limits(arm.model)
    for _, target in targets(arm, seed=11, count=6):
        q = solve_pose_ik(arm, target.translation, target.rotation)
        assert within(q, limits)
        position, rotation = pose_errors(arm, q, target)
        assert position < POSITION_TOL_M
        assert rotation < ROTATION_TOL_RAD


def test_reaches_random_poses_from_a_nearby_start(arm):
    limits = joint_limits(arm.model)
    rng = np.random.default_rng(12)
    for q_target, target in targets(arm, seed=13, count=8):
        start = pin.integrate(arm.model, q_target, START_NOISE_RAD * rng.normal(size=arm.nv))
        q = solve_pose_ik(arm, target.translation, target.rotation, start)
        assert within(q, limits)
        position, rotation = pose_errors(arm, q, target)
        assert position < POSITION_TOL_M
        assert rotation < ROTATION_TOL_RAD


def test_a_start_outside_the_limits_still_gives_a_configuration_within_them(panda_robot):
    panda = panda_robot.with_task_axes("pose")
    limits = joint_limits(panda.model)
    start = panda.neutral_configuration()  # joint 4 at 0, outside [-3.07, -0.07]
    assert not within(start, limits)
    for _, target in targets(panda, seed=14, count=3):
        q = solve_pose_ik(panda, target.translation, target.rotation, start, restarts=5)
        assert within(q, limits)
        position, rotation = pose_errors(panda, q, target)
        assert position < POSITION_TOL_M
        assert rotation < ROTATION_TOL_RAD


@pytest.mark.parametrize(("tolerance_m", "tolerance_rad"), [(1e-3, 1e-1), (1e-4, 1e-6)])
def test_both_tolerances_hold_at_once(ur5_pose_robot, tolerance_m, tolerance_rad):
    rng = np.random.default_rng(15)
    for q_target, target in targets(ur5_pose_robot, seed=16, count=4):
        start = pin.integrate(ur5_pose_robot.model, q_target, 0.2 * rng.normal(size=6))
        q = solve_pose_ik(
            ur5_pose_robot,
            target.translation,
            target.rotation,
            start,
            tolerance_m=tolerance_m,
            tolerance_rad=tolerance_rad,
        )
        position, rotation = pose_errors(ur5_pose_robot, q, target)
        assert position < tolerance_m
        assert rotation < tolerance_rad


def test_the_combined_tolerance_of_earlier_versions_still_works(ur5_pose_robot):
    (q_target, target), *_ = targets(ur5_pose_robot, seed=17, count=1)
    q = solve_pose_ik(
        ur5_pose_robot, target.translation, target.rotation, q_target + 0.05, tolerance=1e-7
    )
    position, rotation = pose_errors(ur5_pose_robot, q, target)
    assert np.hypot(position, rotation) < 1e-7


def test_the_pose_ik_is_the_one_inverse_kinematics_exports():
    assert solve_pose_ik_reexported is solve_pose_ik


# -------------------------------------------------------------------- failure
def test_an_unreachable_pose_fails_cleanly(arm):
    with pytest.raises(InverseKinematicsFailed, match="not reached") as caught:
        solve_pose_ik(arm, [3.0, 0.0, 0.0], np.eye(3), restarts=3)
    assert not isinstance(caught.value, OutsideJointLimits)  # out of reach, limits or not
    assert caught.value.residual > 1.0  # [m]: 3 m away from the base


@pytest.mark.parametrize("moved", ["first", "last"], ids=["position", "orientation"])
def test_a_pose_reachable_only_outside_the_limits_is_refused(arm, moved):
    """Limits of ±0.3 rad around a configuration; the pose needs one joint 0.8 rad past them."""
    limits = joint_limits(arm.model)
    centre = sample_configuration(arm.model, np.random.default_rng(18), limits)
    robot = tightened(arm, centre, 0.3)
    joint = limits.q_index[0 if moved == "first" else -1]
    beyond = centre.copy()
    beyond[joint] += 0.8
    target = robot.frame_placement(beyond)
    with pytest.raises(OutsideJointLimits, match="not reached within the joint limits") as caught:
        solve_pose_ik(robot, target.translation, target.rotation, centre)
    assert limits.names[joint] in caught.value.joints
    assert isinstance(caught.value, InverseKinematicsFailed)


def test_bad_tolerances_are_named(ur5_pose_robot):
    with pytest.raises(InvalidInput, match="tolerance_rad"):
        solve_pose_ik(ur5_pose_robot, [0.4, 0.1, 0.3], np.eye(3), tolerance_rad=0.0)
    with pytest.raises(InvalidInput, match="tolerance_m"):
        solve_pose_ik(ur5_pose_robot, [0.4, 0.1, 0.3], np.eye(3), tolerance_m=-1.0)
    with pytest.raises(InvalidInput, match=r"^robot"):
        solve_pose_ik("ur5", [0.4, 0.1, 0.3], np.eye(3))  # type: ignore[arg-type]
