"""Every field of a simulation log is the quantity its docstring names, tick by tick.

``test_simulation.py`` compares a hand-written loop with :func:`simulate`;
both go through :class:`LogRecorder`, so a field recorded from the wrong
source (the commanded torque as the applied one, λ_d as λ, the wrong row of
R) would pass there. Here each row is compared with the tick's own state,
reference and controller output, and the plant is replayed from the logged
torques.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.control.controller import HybridImpedanceController
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

ATOL = 1e-12
"""Logged values are copies: equal up to round-off."""

PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)

CONTROLLER_LIMITS = np.array([10.0, 4.0])
"""Below the plant's 45/15 N m, so the applied and the commanded torques differ [N m]."""


def run(robot: RobotModel, controller, plant, trajectory, duration):
    ticks = []
    log = simulate(controller, plant, trajectory, duration, on_tick=ticks.append)
    return log, ticks


@pytest.fixture(scope="module")
def planar_run(planar_robot):
    start, end = np.array([0.38, -0.03]), np.array([0.37, 0.23])
    q0 = solve_position_ik(planar_robot, start, [0.0, 1.5])
    controller = HybridImpedanceController(
        planar_robot, PAPER_PLANE, effort_limit=CONTROLLER_LIMITS
    )
    plant = Plant(planar_robot, SpringEnvironment(PAPER_PLANE), q0, substeps=10)
    trajectory = LineTrajectory(start, end, 0.4, force_normal=20.0)
    log, ticks = run(planar_robot, controller, plant, trajectory, 0.6)
    return log, ticks, trajectory, q0


def assert_rows_are_the_ticks(log, ticks, normal_row: int, k: int) -> None:
    assert len(ticks) == len(log.time)
    for i, tick in enumerate(ticks):
        state, output, reference = tick.state, tick.output, tick.reference
        assert tick.index == i
        np.testing.assert_allclose(log.time[i], state.time, atol=ATOL)
        np.testing.assert_allclose(log.q[i], state.q, atol=ATOL)
        np.testing.assert_allclose(log.v[i], state.v, atol=ATOL)
        np.testing.assert_allclose(log.position[i], state.position, atol=ATOL)
        np.testing.assert_allclose(log.position_desired[i], reference.position, atol=ATOL)
        np.testing.assert_allclose(log.error_world[i], output.error_world, atol=ATOL)
        np.testing.assert_allclose(log.normal[i], output.rotation[normal_row, :k], atol=ATOL)
        np.testing.assert_allclose(log.constraint_rotation[i], output.rotation[:k, :k], atol=ATOL)
        np.testing.assert_allclose(log.force[i], state.contact_force[:k], atol=ATOL)
        np.testing.assert_allclose(log.force_normal[i], output.force_normal, atol=ATOL)
        np.testing.assert_allclose(log.force_desired[i], reference.force_normal, atol=ATOL)
        assert log.in_contact[i] == output.in_contact
        np.testing.assert_allclose(log.tau[i], output.tau, atol=ATOL)
        np.testing.assert_allclose(log.tau_unsaturated[i], output.tau_unsaturated, atol=ATOL)
        assert log.saturated[i] == output.saturated


def test_planar_log_rows_are_the_ticks(planar_run):
    log, ticks, trajectory, _ = planar_run
    assert_rows_are_the_ticks(log, ticks, normal_row=1, k=2)
    # The run exercises what the fields distinguish.
    assert log.saturated.any() and not log.saturated.all()
    assert log.in_contact.any() and not log.in_contact[0]
    assert np.abs(log.tau - log.tau_unsaturated).max() > 1.0
    np.testing.assert_allclose(log.normal, np.tile([5.0, 1.0], (len(log.time), 1)) / np.sqrt(26))
    # The reference is sampled at the tick's time.
    for time, desired in zip(log.time, log.position_desired, strict=True):
        np.testing.assert_allclose(desired, trajectory.sample(float(time)).position, atol=ATOL)
    np.testing.assert_allclose(log.force_desired, 20.0, atol=ATOL)


def test_the_plant_gets_the_applied_torque(planar_run, planar_robot):
    """Replaying the logged τ (not τ before saturation) reproduces the logged states."""
    log, _, _, q0 = planar_run
    plant = Plant(planar_robot, SpringEnvironment(PAPER_PLANE), q0, substeps=10)
    for i in range(len(log.time) - 1):
        state = plant.step(log.tau[i])
        np.testing.assert_allclose(state.q, log.q[i + 1], atol=ATOL)
        np.testing.assert_allclose(state.v, log.v[i + 1], atol=ATOL)


def test_pose_log_takes_the_normal_from_the_translational_block(ur5_pose_robot):
    robot = ur5_pose_robot
    table = Plane((0.0, 0.3, -1.0), -0.05)
    q0 = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])
    placement = robot.frame_placement(q0)
    start = placement.translation
    trajectory = LineTrajectory(
        start, start + np.array([0.05, 0.02, -0.03]), 0.1, rotation=placement.rotation
    )
    controller = HybridImpedanceController(robot, table)
    plant = Plant(robot, None, q0, substeps=2)
    log, ticks = run(robot, controller, plant, trajectory, 0.04)
    assert_rows_are_the_ticks(log, ticks, normal_row=2, k=3)
    assert log.error_world.shape == (20, 6)
    np.testing.assert_allclose(log.normal, np.tile(table.normal(start), (20, 1)), atol=ATOL)
