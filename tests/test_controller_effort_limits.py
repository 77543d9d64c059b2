"""No effort limits, said out loud: a warning at construction, and `saturated` is None."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import hic
from hic.exceptions import UnlimitedEffortWarning


def _unlimited_robot() -> hic.RobotModel:
    model = hic.load_robot("planar_2link").model.copy()
    model.effortLimit[:] = np.inf
    return hic.RobotModel(model, "ee", "xy", name="unlimited")


@pytest.mark.parametrize("backend", ["python", "native"])
def test_a_robot_without_limits_warns_once_and_reports_no_saturation(backend):
    robot = _unlimited_robot()
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    with pytest.warns(UnlimitedEffortWarning, match="no finite effort limit"):
        controller = hic.HybridImpedanceController(robot, plane, backend=backend)
    q = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    reference = hic.TaskReference(np.array([0.39, 0.3]), np.zeros(2), np.zeros(2), 5.0)
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnlimitedEffortWarning)  # once, at construction
        output = controller.compute(q, np.zeros(2), np.zeros(2), reference)
    assert output.saturated is None
    assert np.abs(output.tau).max() > 0.0


def test_the_log_and_metrics_say_no_saturation_was_possible(tmp_path):
    robot = _unlimited_robot()
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    with pytest.warns(UnlimitedEffortWarning):
        controller = hic.HybridImpedanceController(robot, plane)
    q0 = hic.solve_position_ik(robot, [0.39, 0.08], [0.0, 1.5])
    plant = hic.Plant(robot, hic.SpringEnvironment(plane, 1e4), q0, substeps=5)
    start = robot.frame_position(q0)[:2]
    trajectory = hic.LineTrajectory(start, start + np.array([-0.02, 0.1]), 0.4, force_normal=5.0)
    log = hic.simulate(controller, plant, trajectory, 0.4)
    assert log.saturated is None
    assert hic.compute_metrics(log).saturated is None
    path = hic.save_log(log, tmp_path / "run.npz")
    assert hic.load_log(path).saturated is None
    streamed = hic.simulate(
        hic.HybridImpedanceController(robot, plane, effort_limit=np.inf),
        hic.Plant(robot, hic.SpringEnvironment(plane, 1e4), q0, substeps=5),
        trajectory,
        0.2,
        log_to=tmp_path / "streamed.npz",
    )
    assert streamed.saturated is None


def test_explicit_infinite_limits_are_the_users_choice_and_stay_quiet():
    robot = _unlimited_robot()
    with warnings.catch_warnings():
        warnings.simplefilter("error", UnlimitedEffortWarning)
        hic.HybridImpedanceController(robot, hic.Plane((5.0, 1.0, 0.0), -2.0), effort_limit=np.inf)
    limited = hic.HybridImpedanceController(
        hic.load_robot("planar_2link"), hic.Plane((5.0, 1.0, 0.0), -2.0)
    )
    assert limited.description.saturation_possible
