"""The controller with a null-space posture: the task is untouched, the posture converges."""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.control.posture import NullSpacePosture
from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput, RedundancyWarning
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.loop import SimulationLog, simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

Q_READY = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
"""The Panda's ready pose [rad]."""

Q_UR5 = np.array([0.3, -1.2, 1.4, -1.0, 0.8, 0.3])
"""A UR5 configuration away from its singularities [rad]."""

FAR_PLANE = Plane((0.0, 0.0, -1.0), -5.0)
"""A floor 5 m below the base: free space."""

TASK_RTOL = 1e-9
"""Relative tolerance of J q̈ with and without the posture."""

EE_ATOL = 1e-3
"""The end effector stays within 1 mm of its target [m]."""

HOLD_S = 2.0
"""Simulated time of the free-space hold [s]."""


def quiet_controller(robot: RobotModel, **kwargs) -> HybridImpedanceController:
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RedundancyWarning)
        return HybridImpedanceController(robot, FAR_PLANE, ImpedanceGains(), **kwargs)


def task_acceleration(robot: RobotModel, q: np.ndarray, v: np.ndarray, tau: np.ndarray):
    """ẍ = J q̈ + J̇ q̇ of the true arm (here the controller's model) in free space, by ABA."""
    model = robot.model
    data = model.createData()
    ddq = pin.aba(model, data, q, v, tau)
    pin.forwardKinematics(model, data, q, v, ddq)
    acceleration = pin.getFrameClassicalAcceleration(
        model, data, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    ).vector
    rows = slice(0, robot.task_dimension)
    return acceleration[rows], ddq


@pytest.fixture(params=["panda_xyz", "panda_pose", "ur5_xyz"])
def redundant_robot(request, panda_robot, ur5_robot) -> RobotModel:
    return {
        "panda_xyz": panda_robot,
        "panda_pose": panda_robot.with_task_axes("pose"),
        "ur5_xyz": ur5_robot,
    }[request.param]


def test_posture_does_not_change_the_task_acceleration(redundant_robot):
    """Same state, with and without the posture: identical ẍ, different q̈."""
    robot = redundant_robot
    rng = np.random.default_rng(11)
    q_base = Q_READY if robot.nq == 7 else Q_UR5  # away from singular poses: W is exact
    q_posture = q_base + rng.uniform(-0.5, 0.5, robot.nq)
    posture = NullSpacePosture(robot, q_posture)
    with_posture = quiet_controller(robot, posture=posture, effort_limit=np.inf)
    without = quiet_controller(robot, effort_limit=np.inf)
    for _ in range(5):
        q = q_base + rng.uniform(-0.3, 0.3, robot.nq)
        v = rng.uniform(-0.5, 0.5, robot.nv)
        placement = robot.frame_placement(q)
        m = robot.task_dimension
        reference = TaskReference(
            position=placement.translation + rng.uniform(-0.02, 0.02, 3),
            velocity=rng.uniform(-0.1, 0.1, m),
            acceleration=rng.uniform(-0.5, 0.5, m),
            rotation=placement.rotation if m == 6 else None,
        )
        with_posture.reset()
        without.reset()
        posed = with_posture.compute(q, v, np.zeros(3), reference)
        plain = without.compute(q, v, np.zeros(3), reference)
        assert not posed.dynamics.inertia_regularized
        np.testing.assert_allclose(
            posed.tau_null, posture.compute_torque(posed.dynamics), rtol=0, atol=1e-12
        )
        np.testing.assert_allclose(
            posed.tau_unsaturated, plain.tau_unsaturated + posed.tau_null, atol=1e-12
        )
        np.testing.assert_array_equal(plain.tau_null, np.zeros(robot.nv))
        acceleration_posed, ddq_posed = task_acceleration(robot, q, v, posed.tau)
        acceleration_plain, ddq_plain = task_acceleration(robot, q, v, plain.tau)
        scale = np.abs(acceleration_plain).max() + 1.0
        np.testing.assert_allclose(acceleration_posed, acceleration_plain, atol=TASK_RTOL * scale)
        assert np.abs(ddq_posed - ddq_plain).max() > 1e-3  # the posture does act, in joint space


def test_square_task_posture_torque_vanishes(ur5_pose_robot):
    """m = nv: nothing is left to the posture (N = 0)."""
    q0 = Q_UR5
    posture = NullSpacePosture(ur5_pose_robot, q0 + 0.4)
    controller = HybridImpedanceController(ur5_pose_robot, FAR_PLANE, posture=posture)
    placement = ur5_pose_robot.frame_placement(q0)
    reference = TaskReference(
        position=placement.translation,
        velocity=np.zeros(6),
        acceleration=np.zeros(6),
        rotation=placement.rotation,
    )
    output = controller.compute(q0, np.full(6, 0.2), np.zeros(3), reference)
    assert np.abs(output.tau).max() > 1.0
    assert np.abs(output.tau_null).max() < 1e-9 * np.abs(output.tau).max()


# -------------------------------------------------------------- warnings, errors
def test_redundancy_warning_only_without_a_posture(panda_robot, ur5_pose_robot):
    with pytest.warns(RedundancyWarning, match=r"m = 3 < nv = 7"):
        HybridImpedanceController(panda_robot, FAR_PLANE)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        HybridImpedanceController(
            panda_robot, FAR_PLANE, posture=NullSpacePosture(panda_robot, Q_READY)
        )
        HybridImpedanceController(ur5_pose_robot, FAR_PLANE)  # m = nv: nothing to warn about


def test_posture_of_another_robot_is_rejected(panda_robot, ur5_robot):
    other = NullSpacePosture(ur5_robot, np.zeros(6))
    with pytest.raises(InvalidInput, match=r"^posture.*nq = 7"):
        HybridImpedanceController(panda_robot, FAR_PLANE, posture=other)
    with pytest.raises(InvalidInput, match=r"^posture"):
        HybridImpedanceController(panda_robot, FAR_PLANE, posture=Q_READY)  # type: ignore[arg-type]


# ------------------------------------------------------- closed loop: free-space hold
def perturbed_start(robot: RobotModel) -> np.ndarray:
    """A configuration with the end effector where it is at Q_READY, in another posture."""
    offset = np.zeros(7)
    offset[[0, 2, 4]] = [0.3, -0.4, 0.3]  # shoulder, upper-arm and forearm rotations
    q = solve_position_ik(robot, robot.frame_position(Q_READY), Q_READY + offset)
    assert np.linalg.norm(q - Q_READY) > 0.5
    return q


def hold(robot: RobotModel, start: np.ndarray, posture: bool) -> SimulationLog:
    """Hold the end effector at its Q_READY position for HOLD_S, from ``start``."""
    target = robot.frame_position(Q_READY)
    controller = quiet_controller(
        robot, posture=NullSpacePosture(robot, Q_READY) if posture else None
    )
    plant = Plant(robot, None, start, substeps=20)
    return simulate(controller, plant, LineTrajectory(target, target, 1.0), HOLD_S)


def posture_distance(log: SimulationLog) -> np.ndarray:
    return np.linalg.norm(log.q - Q_READY, axis=1)


def end_effector_error(robot: RobotModel, log: SimulationLog) -> np.ndarray:
    return np.linalg.norm(log.position - robot.frame_position(Q_READY), axis=1)


@pytest.fixture(scope="module")
def weightless_panda(panda_robot) -> RobotModel:
    """The Panda without gravity: nothing but the posture acts in the null space."""
    return RobotModel(
        panda_robot.model, panda_robot.end_effector_frame, "xyz", gravity=(0.0, 0.0, 0.0)
    )


def test_posture_converges_in_the_null_space(weightless_panda):
    robot = weightless_panda
    start = perturbed_start(robot)
    log = hold(robot, start, posture=True)
    distance = posture_distance(log)
    assert distance[-1] < distance[0] / 5.0
    assert end_effector_error(robot, log).max() < EE_ATOL


def test_without_a_posture_the_null_space_does_not_converge(weightless_panda):
    robot = weightless_panda
    log = hold(robot, perturbed_start(robot), posture=False)
    distance = posture_distance(log)
    assert distance.min() > 0.9 * distance[0]
    assert end_effector_error(robot, log).max() < EE_ATOL


def test_under_gravity_the_posture_keeps_the_arm_from_falling(panda_robot):
    """Without a posture the null space falls under gravity (rad); with one it stays near q_0."""
    start = perturbed_start(panda_robot)
    posed, falling = hold(panda_robot, start, True), hold(panda_robot, start, False)
    assert posture_distance(falling)[-1] > posture_distance(falling)[0] + 1.0
    assert posture_distance(posed).max() < posture_distance(posed)[0] + 0.01
    assert end_effector_error(panda_robot, posed).max() < EE_ATOL


@pytest.mark.parametrize("start", ["perturbed", "at_posture"])
def test_under_gravity_the_posture_converges(panda_robot, start):
    q_start = perturbed_start(panda_robot) if start == "perturbed" else Q_READY
    log = hold(panda_robot, q_start, posture=True)
    distance = posture_distance(log)
    assert distance[-1] < max(distance[0] / 5.0, 0.02)
    assert end_effector_error(panda_robot, log).max() < EE_ATOL
