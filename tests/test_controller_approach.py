"""The guarded approach: contact made despite a ±30 % gravity error, gently; warnings when off."""

from __future__ import annotations

import functools
import warnings

import numpy as np
import pytest

import hic
from hic.exceptions import InvalidParameter, NoContactWarning, WorkspaceError

TABLE = hic.Plane.table(0.30)
CORNER = np.array([0.55, -0.10, 0.30])  # where the line starts, on the table [m]
NORMAL = TABLE.normal(CORNER)  # (0, 0, −1), into the table


@functools.cache
def _robot() -> hic.RobotModel:
    return hic.load_robot("kinova", "xyz", end_effector_frame="j2s6s200_end_effector")


def _run(law, gravity_scale, approach, duration=3.0, backend="auto"):
    """The Kinova of 'Your own robot': a line 3 mm into a table, the model's gravity scaled."""
    robot = _robot()
    gravity = np.array(robot.model.gravity.linear) * gravity_scale
    model = hic.RobotModel(robot.model, robot.end_effector_frame, "xyz", gravity=gravity)
    start = CORNER + 0.003 * NORMAL
    end = start + np.array([0.0, 0.2, 0.0])
    line = hic.LineTrajectory(start, end, 2.0, start_time=1.7, force_normal=20.0)
    above = CORNER - 0.03 * NORMAL
    trajectory = hic.approach_then(line, above, 1.5, start_time=0.2)
    q0 = hic.solve_position_ik(robot, above, robot.neutral_configuration())
    gains = hic.ImpedanceGains(damping_force=300.0 if law == "model_based" else 250.0)
    kwargs = {} if approach == "default" else {"approach": approach}
    controller = hic.HybridImpedanceController(
        model, TABLE, gains, law, posture=hic.NullSpacePosture(model, q0), backend=backend, **kwargs
    )
    plant = hic.Plant(robot, hic.SpringEnvironment(TABLE, 1e5), q0, substeps=10)
    log = hic.simulate(controller, plant, trajectory, duration)
    return controller, log


@functools.cache
def _nominal_contact(law):
    """The first contact with a perfect model (time [s], speed [m/s])."""
    return _first_contact(_run(law, 1.0, "default")[1])


def _first_contact(log):
    """(time [s], speed along n̂ just before it [m/s]) of the first contact, or None."""
    ticks = np.flatnonzero(log.in_contact)
    if not ticks.size:
        return None
    i = int(ticks[0])
    speed = float((log.position[i] - log.position[i - 1]) @ NORMAL) / log.control_period
    return float(log.time[i]), speed


@pytest.mark.parametrize("law", ["model_based", "dob"])
@pytest.mark.parametrize("gravity_scale", [0.7, 1.3])
def test_contact_is_made_soon_and_gently_with_a_gravity_error(law, gravity_scale):
    with warnings.catch_warnings():
        warnings.simplefilter("error", NoContactWarning)
        time_nominal, _ = _nominal_contact(law)
        _, log = _run(law, gravity_scale, "default")
    time, speed = _first_contact(log)
    assert time <= time_nominal + 0.5
    assert 0.0 < speed < 0.05
    assert log.in_contact[-50:].all()  # and it holds


def test_without_the_guard_the_arm_stays_short_and_it_is_said():
    with pytest.warns(NoContactWarning, match="inside the surface for 250 ms without contact"):
        _, log = _run("model_based", 1.3, None)
    assert not log.in_contact.any()
    assert TABLE.signed_distance(log.position[-1]) < -0.005  # hovering millimetres above
    with warnings.catch_warnings():
        warnings.simplefilter("error", NoContactWarning)
        guarded, log = _run("model_based", 1.3, "default", backend="python")
    assert log.in_contact.any() and guarded.approach_extra_m > 0.01


def test_at_the_end_of_its_travel_the_guard_warns_or_raises():
    short = hic.GuardedApproach(max_travel_m=0.004)
    with pytest.warns(NoContactWarning, match="4.0 mm beyond the path"):
        controller, log = _run("model_based", 1.3, short)
    assert not log.in_contact.any() and controller.approach_extra_m == pytest.approx(0.004)
    with pytest.raises(WorkspaceError, match="guarded approach"):
        _run("model_based", 1.3, hic.GuardedApproach(max_travel_m=0.004, at_limit="raise"))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("speed_m_s", 0.0),
        ("max_travel_m", -1.0),
        ("engage_after_s", 0.0),
        ("at_limit", "stop"),
        ("inside_warning_s", float("nan")),
    ],
)
def test_bad_settings_name_the_field(field, value):
    with pytest.raises(InvalidParameter, match=field):
        hic.GuardedApproach(**{field: value})
    with pytest.raises(hic.exceptions.InvalidInput, match="approach"):
        hic.HybridImpedanceController(_robot(), TABLE, approach="on")
