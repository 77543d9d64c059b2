"""The controller's held tangent: R stays put when ẋ_d stops, Eqs. (3)-(5).

When ẋ_d vanishes Eq. (3) is degenerate and the constraint frame keeps the
last valid tangent (:class:`hic.control.constraint_frame.ConstraintFrame`). The
controller must commit the tangent of every successful step, or R jumps to
the fallback tangent when the motion stops: a torque step with per-axis
tangential gains or on pose tasks, and a sign flip of t̂ on the planar arm.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from hic.control.constraint_frame import fallback_tangent
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.control.reference import TaskReference
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane, Surface
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import Plant
from hic.sim.sensing import IdealSensor
from hic.trajectory import LineTrajectory

ATOL = 1e-12
"""R is held exactly, up to round-off."""

PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)
TABLE = Plane((0.0, 0.0, -1.0), -0.05)
"""A table at z = −0.05 m, normal −z (into the table)."""

Q_UR5 = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])


def quiet_controller(robot: RobotModel, surface: Surface, **kwargs) -> HybridImpedanceController:
    """A controller without the RedundancyWarning of an arm with m < nv."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return HybridImpedanceController(robot, surface, **kwargs)


def reference_at(robot: RobotModel, q: np.ndarray, velocity_translational, offset=0.01):
    m, k = robot.task_dimension, robot.task_axes.translation_dimension
    placement = robot.frame_placement(q)
    velocity = np.zeros(m)
    velocity[:k] = velocity_translational
    return TaskReference(
        position=placement.translation[:k] + offset,
        velocity=velocity,
        acceleration=np.zeros(m),
        rotation=placement.rotation if m == 6 else None,
    )


CASES = {
    # robot fixture, surface, q, a desired velocity whose tangent is not the fallback one
    "planar": ("planar_robot", PAPER_PLANE, np.array([-0.6, 1.6]), [-0.1, 0.5]),
    "ur5_xyz": ("ur5_robot", TABLE, Q_UR5, [0.0, 0.1, 0.0]),
    "ur5_pose": ("ur5_pose_robot", TABLE, Q_UR5, [0.05, -0.1, 0.0]),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_r_stays_put_when_the_desired_velocity_stops(case, request):
    fixture, surface, q, velocity = CASES[case]
    robot = request.getfixturevalue(fixture)
    controller = quiet_controller(robot, surface)
    v = np.zeros(robot.nv)
    k = robot.task_axes.translation_dimension
    moving = controller.compute(q, v, np.zeros(k), reference_at(robot, q, velocity))
    normal = moving.rotation[k - 1, :k]
    # The moving frame is not the fallback one, so a lost tangent would show.
    tangent = moving.rotation[0 if k == 2 else 1, :k]
    assert np.abs(tangent - fallback_tangent(normal)).max() > 0.1
    for _ in range(3):  # and it stays held, step after step
        stopped = controller.compute(q, v, np.zeros(k), reference_at(robot, q, np.zeros(k)))
        np.testing.assert_allclose(stopped.rotation, moving.rotation, atol=ATOL)


def test_r_holds_through_the_stop_of_the_papers_path(planar_robot):
    """The study's line ends at rest on the plane: t̂ keeps the sign it had while moving."""
    start, end = np.array([0.38, -0.03]), np.array([0.37, 0.23])
    q0 = solve_position_ik(planar_robot, start, [0.0, 1.5])
    controller = HybridImpedanceController(planar_robot, PAPER_PLANE)
    plant = Plant(planar_robot, SpringEnvironment(PAPER_PLANE), q0, substeps=10)
    trajectory = LineTrajectory(start, end, 0.5, force_normal=20.0)
    sensor = IdealSensor(force_dimension=2)
    moving, stopped = [], []
    for _ in range(400):
        state = plant.state
        measurement = sensor.measure(state)
        reference = trajectory.sample(state.time)
        output = controller.compute(measurement.q, measurement.v, measurement.force, reference)
        if np.linalg.norm(reference.velocity) > 1e-3:
            moving.append(output.rotation)
        elif state.time > trajectory.end_time:
            stopped.append(output.rotation)
        plant.step(output.tau)
    assert len(moving) > 100 and len(stopped) > 100
    direction = (end - start) / np.linalg.norm(end - start)
    assert moving[-1][0] @ direction > 0.9  # t̂ points along the motion
    for rotation in stopped:
        np.testing.assert_allclose(rotation, moving[-1], atol=1e-9)


def test_stopping_does_not_step_the_torque_with_per_axis_tangential_gains(ur5_robot):
    """ẋ_d = 0 and ẋ_d = ε along the old motion give the same R, hence nearly the same τ."""
    gains = ImpedanceGains(stiffness=(100.0, 900.0, 400.0), damping_position=(10.0, 60.0, 40.0))
    controllers = [quiet_controller(ur5_robot, TABLE, gains=gains) for _ in range(2)]
    q, v = Q_UR5, np.full(6, 0.05)
    direction = np.array([0.0, 1.0, 0.0])
    for controller in controllers:  # the same history: moving along +y
        controller.compute(q, v, np.zeros(3), reference_at(ur5_robot, q, 0.1 * direction))
    creeping = reference_at(ur5_robot, q, 1e-4 * direction)
    stopped = reference_at(ur5_robot, q, np.zeros(3))
    tau_creeping = controllers[0].compute(q, v, np.zeros(3), creeping).tau
    tau_stopped = controllers[1].compute(q, v, np.zeros(3), stopped).tau
    # The only difference left is B_pd ṙ_d with ṙ_d = 1e-4 m/s: well under 0.1 N m.
    np.testing.assert_allclose(tau_stopped, tau_creeping, atol=0.05)
    # With the fallback frame (t̂1, t̂2 swapped) the anisotropic gains would differ by newtons.
    fresh = quiet_controller(ur5_robot, TABLE, gains=gains)
    assert np.abs(fresh.compute(q, v, np.zeros(3), stopped).tau - tau_stopped).max() > 1.0


def test_reset_forgets_the_held_tangent(ur5_robot):
    controller = quiet_controller(ur5_robot, TABLE)
    v = np.zeros(6)
    controller.compute(Q_UR5, v, np.zeros(3), reference_at(ur5_robot, Q_UR5, [0.0, 0.1, 0.0]))
    controller.reset()
    output = controller.compute(Q_UR5, v, np.zeros(3), reference_at(ur5_robot, Q_UR5, np.zeros(3)))
    normal = TABLE.normal(np.zeros(3))
    np.testing.assert_allclose(output.rotation[1], fallback_tangent(normal), atol=ATOL)
    np.testing.assert_allclose(output.rotation[2], normal, atol=ATOL)
