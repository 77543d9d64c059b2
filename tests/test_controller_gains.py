"""The controller's use of the gains: per-axis values on the rows of Σ^c, and σ's threshold.

Gains are diagonal in the constraint frame, ordered as the rows of R
(t̂1, t̂2, n̂[, rotational rows]); B_pd acts on the position-controlled rows
and B_fd on the force-controlled one in contact, Eq. (10). On a tilted
plane R is neither the identity nor a permutation, so gains applied in the
wrong frame or order show.
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from hic.control.contact import ContactDetection
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.control.reference import TaskReference
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane, Surface

ATOL = 1e-9
"""Forces of one step against a hand computation [N]."""

TILTED = Plane((0.0, np.sin(0.4), -np.cos(0.4)), 0.1)
"""A plane tilted by 0.4 rad about x."""

Q_UR5 = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])


def quiet_controller(robot: RobotModel, surface: Surface, **kwargs) -> HybridImpedanceController:
    """A controller without the RedundancyWarning of an arm with m < nv."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return HybridImpedanceController(robot, surface, **kwargs)


@pytest.mark.parametrize("in_contact", [False, True])
@pytest.mark.parametrize("robot_fixture", ["ur5_robot", "ur5_pose_robot"])
def test_per_axis_gains_act_on_the_rows_of_the_constraint_frame(robot_fixture, in_contact, request):
    """Eq. (14) minus η_c and f^c is the bracket of Eq. (12) with the per-row gains."""
    robot = request.getfixturevalue(robot_fixture)
    m = robot.task_dimension
    stiffness = (100.0, 700.0, 300.0, 5.0, 9.0, 13.0)[:m]
    damping_position = (10.0, 50.0, 30.0, 0.5, 0.9, 1.3)[:m]
    damping_force = (200.0, 150.0, 120.0, 2.0, 3.0, 4.0)[:m]
    alpha = 0.7
    gains = ImpedanceGains(
        alpha=alpha,
        damping_position=damping_position,
        damping_force=damping_force,
        stiffness=stiffness,
    )
    controller = quiet_controller(
        robot, TILTED, gains=gains, law="model_based", contact_detection=ContactDetection.paper()
    )
    rng = np.random.default_rng(21)
    v = rng.uniform(-0.3, 0.3, 6)
    placement = robot.frame_placement(Q_UR5)
    velocity_desired = rng.uniform(-0.2, 0.2, m)
    reference = TaskReference(
        position=placement.translation + np.array([0.01, -0.02, 0.015]),
        velocity=velocity_desired,
        acceleration=np.zeros(m),  # with a fixed n̂ and ẍ_d = 0, Ṙ = 0 and r̈_d = 0
        force_normal=20.0,
        rotation=pin.exp3(np.array([0.05, -0.03, 0.02])) @ placement.rotation if m == 6 else None,
    )
    normal = TILTED.normal(np.zeros(3))
    force = (12.0 if in_contact else 0.0) * normal
    output = controller.compute(Q_UR5, v, force, reference)
    assert output.in_contact == in_contact
    rotation, dynamics = output.rotation, output.dynamics
    force_world = np.zeros(m)
    force_world[:3] = force
    force_c = rotation @ force_world
    position_rows = np.ones(m)
    if in_contact:
        position_rows[2] = 0.0
    damping = np.where(position_rows == 1.0, damping_position, damping_force)
    bracket = (
        damping * (position_rows * (rotation @ velocity_desired) - rotation @ dynamics.velocity)
        + np.asarray(stiffness) * position_rows * (rotation @ output.error_world)
        + alpha * ((1.0 - position_rows) * 20.0 * np.eye(m)[2] - force_c)
    )
    np.testing.assert_allclose(
        output.task_force_c - rotation @ dynamics.bias_force - force_c, bracket, atol=ATOL
    )


PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)


@pytest.fixture
def on_the_plane(planar_robot) -> np.ndarray:
    """A configuration with the tip on the paper's plane, at (0.35, 0.25) m."""
    return solve_position_ik(planar_robot, [0.35, 0.25], [0.0, 1.5])


@pytest.mark.parametrize(
    ("force_normal", "expected"), [(3.0, False), (4.9, False), (5.1, True), (30.0, True)]
)
@pytest.mark.parametrize("detection", ["default", "paper"])
def test_contact_threshold_sets_the_step_of_eq_11(
    planar_robot, on_the_plane, force_normal, expected, detection
):
    """σ(λ) = 1 above 5 N: ``gains.contact_threshold`` is the default detector's floor."""
    if detection == "default":
        controller = HybridImpedanceController(
            planar_robot, PAPER_PLANE, ImpedanceGains(contact_threshold=5.0)
        )
    else:
        controller = HybridImpedanceController(
            planar_robot, PAPER_PLANE, contact_detection=ContactDetection.paper(5.0)
        )
    q = on_the_plane
    normal = PAPER_PLANE.normal(np.zeros(3))[:2]
    reference = TaskReference(
        planar_robot.frame_position(q)[:2], np.zeros(2), np.zeros(2), force_normal=20.0
    )
    output = controller.compute(q, np.zeros(2), force_normal * normal, reference)
    assert output.in_contact == expected
    np.testing.assert_array_equal(output.selection.force, [0.0, 1.0 if expected else 0.0])
    if expected:
        assert output.force_normal == pytest.approx(force_normal)
