"""The controller's Ṙ on a flat surface: zero only when ẋ_d does not turn.

On a plane n̂ is constant, but R of Eqs. (3)-(5) still turns with ẋ_d (a
circle on a table): Ṙ then comes from ẍ_d alone, and the controller must
report it and give the laws ``r̈_d = R ẍ_d + Ṙ ẋ_d``. Each check compares
``output.rotation_rate`` with the central difference of the controller's own
R along the reference.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from hic.control.controller import HybridImpedanceController
from hic.control.laws import LawInputs, ModelBasedLaw
from hic.control.reference import TaskReference
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane, Surface
from hic.trajectory import CircleTrajectory, LineTrajectory

ATOL = 1e-12
"""Quantities equal up to round-off."""

FD_STEP = 1e-6
"""Time step of the central differences [s]."""

FD_ATOL = 1e-6
"""Ṙ against the central difference of R [1/s]."""

TABLE = Plane((0.0, 0.0, -1.0), -0.05)
"""A table at z = −0.05 m."""

TILTED = Plane((0.0, np.sin(0.3), -np.cos(0.3)), 0.1)
"""A plane tilted by 0.3 rad about x."""


class RecordingLaw(ModelBasedLaw):
    """The model-based law, keeping the inputs of the last step."""

    def compute_task_force(self, inputs: LawInputs) -> np.ndarray:
        self.inputs = inputs
        return super().compute_task_force(inputs)


def quiet_controller(robot: RobotModel, surface: Surface, **kwargs) -> HybridImpedanceController:
    """A controller without the RedundancyWarning of an arm with m < nv."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return HybridImpedanceController(robot, surface, **kwargs)


def rotation_of(controller, q, v, reference: TaskReference) -> np.ndarray:
    """R of a fresh step (no held tangent) at this reference."""
    controller.reset()
    k = controller.translation_dimension
    return controller.compute(q, v, np.zeros(k), reference).rotation


def shifted(reference: TaskReference, time: float) -> TaskReference:
    """The reference with ẋ_d advanced by ``time`` along ẍ_d."""
    return TaskReference(
        position=reference.position,
        velocity=reference.velocity + time * reference.acceleration,
        acceleration=reference.acceleration,
        force_normal=reference.force_normal,
        rotation=reference.rotation,
    )


def assert_reported_rate_is_the_derivative(controller, law, q, v, reference, expected):
    controller.reset()
    k = controller.translation_dimension
    output = controller.compute(q, v, np.zeros(k), reference)
    np.testing.assert_allclose(output.rotation_rate, expected, atol=FD_ATOL)
    np.testing.assert_allclose(
        law.inputs.acceleration_desired_c,
        output.rotation @ reference.acceleration + output.rotation_rate @ reference.velocity,
        atol=ATOL,
    )
    np.testing.assert_allclose(
        law.inputs.frame_rate_velocity, output.rotation_rate @ output.dynamics.velocity, atol=ATOL
    )
    return output


@pytest.mark.parametrize("robot_fixture", ["ur5_robot", "ur5_pose_robot", "panda_robot"])
@pytest.mark.parametrize("surface", [TABLE, TILTED], ids=["table", "tilted"])
def test_rotation_rate_on_a_plane_is_the_derivative_when_the_desired_velocity_turns(
    robot_fixture, surface, request
):
    robot = request.getfixturevalue(robot_fixture)
    law = RecordingLaw()
    controller = quiet_controller(robot, surface, law=law, effort_limit=np.inf)
    m, k = robot.task_dimension, robot.task_axes.translation_dimension
    rng = np.random.default_rng(12)
    for _ in range(4):
        q = rng.uniform(-1.0, 1.0, robot.nq)
        v = rng.uniform(-1.0, 1.0, robot.nv)
        placement = robot.frame_placement(q)
        reference = TaskReference(
            position=placement.translation[:k] + 0.01,
            velocity=rng.uniform(-0.5, 0.5, m),
            acceleration=rng.uniform(-2.0, 2.0, m),
            rotation=placement.rotation if m == 6 else None,
        )
        expected = (
            rotation_of(controller, q, v, shifted(reference, FD_STEP))
            - rotation_of(controller, q, v, shifted(reference, -FD_STEP))
        ) / (2.0 * FD_STEP)
        assert np.abs(expected).max() > 0.01  # ẋ_d turns: R does rotate
        assert_reported_rate_is_the_derivative(controller, law, q, v, reference, expected)


def test_circle_on_a_table_reports_the_rate_of_its_turning_frame(ur5_robot):
    """A 5 cm circle on the table in 2 s: t̂ turns at θ̇, Ṙ = dR/dt along the samples."""
    law = RecordingLaw()
    controller = quiet_controller(ur5_robot, TABLE, law=law, effort_limit=np.inf)
    q = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])
    v = np.zeros(6)
    circle = CircleTrajectory((0.4, 0.1, -0.05), (0.0, 0.0, 1.0), 0.05, 2.0)
    for time in (0.3, 0.8, 1.0, 1.6):
        expected = (
            rotation_of(controller, q, v, circle.sample(time + FD_STEP))
            - rotation_of(controller, q, v, circle.sample(time - FD_STEP))
        ) / (2.0 * FD_STEP)
        reference = circle.sample(time)
        output = assert_reported_rate_is_the_derivative(controller, law, q, v, reference, expected)
        # |Ṙ| is the turning rate of the path, θ̇ = |ẋ_d| / r, on the tangential rows.
        angular_rate = np.linalg.norm(reference.velocity) / circle.radius
        np.testing.assert_allclose(
            np.linalg.norm(output.rotation_rate[:2], axis=1), angular_rate, rtol=1e-6
        )
        np.testing.assert_allclose(output.rotation_rate[2], 0.0, atol=ATOL)


@pytest.mark.parametrize("robot_fixture", ["ur5_robot", "ur5_pose_robot"])
def test_straight_path_on_a_plane_keeps_the_frame_still(robot_fixture, request):
    robot = request.getfixturevalue(robot_fixture)
    law = RecordingLaw()
    controller = quiet_controller(robot, TILTED, law=law, effort_limit=np.inf)
    q = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])
    v = np.full(6, 0.1)
    rotation = robot.frame_placement(q).rotation if robot.task_dimension == 6 else None
    line = LineTrajectory([0.4, 0.0, 0.1], [0.5, 0.2, 0.15], 1.0, rotation=rotation)
    reference = line.sample(0.3)  # ẍ_d ∥ ẋ_d: the direction does not turn
    expected = (
        rotation_of(controller, q, v, line.sample(0.3 + FD_STEP))
        - rotation_of(controller, q, v, line.sample(0.3 - FD_STEP))
    ) / (2.0 * FD_STEP)
    np.testing.assert_allclose(expected, 0.0, atol=FD_ATOL)
    assert_reported_rate_is_the_derivative(controller, law, q, v, reference, expected)
