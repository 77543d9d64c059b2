"""The closed-loop runner."""

from __future__ import annotations

import numpy as np
import pytest

from hic.control.controller import HybridImpedanceController
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import LogRecorder, simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)


def _setup(control_period=1 / 500):
    robot = load_robot("planar_2link")
    q0 = solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])
    controller = HybridImpedanceController(robot, PLANE, control_period=control_period)
    plant = Plant(robot, SpringEnvironment(PLANE), q0, substeps=10)
    trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
    return controller, plant, trajectory


def test_log_shapes_and_time_base():
    controller, plant, trajectory = _setup()
    log = simulate(controller, plant, trajectory, 0.1)
    assert log.time.shape == (50,)
    np.testing.assert_allclose(np.diff(log.time), 1 / 500)
    assert log.q.shape == (50, 2) and log.tau.shape == (50, 2)
    assert log.position_desired.shape == (50, 2) and log.normal.shape == (50, 2)
    np.testing.assert_allclose(log.position_desired[0], [0.38, -0.03])
    np.testing.assert_allclose(np.linalg.norm(log.normal, axis=1), 1.0)


def test_mismatched_periods_are_rejected():
    controller, plant, trajectory = _setup(control_period=1 / 1000)
    with pytest.raises(InvalidInput, match="control_period"):
        simulate(controller, plant, trajectory, 0.1)


def test_duration_shorter_than_a_period_is_rejected():
    controller, plant, trajectory = _setup()
    with pytest.raises(InvalidParameter, match="duration"):
        simulate(controller, plant, trajectory, 1e-4)


def test_log_recorder_of_a_hand_written_loop_equals_simulate(planar_robot, paper_plane):
    trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
    q0 = solve_position_ik(planar_robot, [0.38, -0.03], [0.0, 1.5])

    def parts():
        controller = HybridImpedanceController(planar_robot, paper_plane, law="dob")
        plant = Plant(planar_robot, SpringEnvironment(paper_plane), q0, substeps=10)
        return controller, plant

    controller, plant = parts()
    expected = simulate(controller, plant, trajectory, 0.6)
    controller, plant = parts()
    recorder = LogRecorder(controller)
    for _ in range(300):
        state = plant.state
        reference = trajectory.sample(state.time)
        output = controller.compute(state.q, state.v, state.contact_force[:2], reference)
        recorder.append(state.time, reference, output, state.contact_force[:2])
        plant.step(output.tau)
    log = recorder.log()
    assert len(recorder) == 300
    assert log.in_contact.any()
    for name in ("time", "q", "v", "position", "force", "force_normal", "tau", "in_contact"):
        np.testing.assert_allclose(getattr(log, name), getattr(expected, name), atol=1e-12)
    np.testing.assert_allclose(log.constraint_rotation, expected.constraint_rotation, atol=1e-12)


def test_empty_log_recorder_is_an_error(planar_robot, paper_plane):
    recorder = LogRecorder(HybridImpedanceController(planar_robot, paper_plane))
    with pytest.raises(InvalidParameter, match="LogRecorder"):
        recorder.log()
    with pytest.raises(InvalidInput, match=r"^controller"):
        LogRecorder("not a controller")
