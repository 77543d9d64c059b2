"""Bad parameters are refused at the door under one type policy (issue 8).

The policy of :mod:`hic._validation`: booleans and strings are not numbers,
a value beyond the float range is bad input (not an ``OverflowError``), NaN
and infinity are bad input, and forces are bounded: 0 <= λ_d <= MAX_FORCE,
since a unilateral contact cannot pull. Each case asserts the error class,
that the message starts with the argument's name, and that nothing was built
or no torque was produced.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic._validation import MAX_FORCE, as_force_vector
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains, ObserverParams
from hic.control.reference import TaskReference
from hic.exceptions import InvalidGains, InvalidInput, InvalidParameter
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.trajectory import CircleTrajectory, LineTrajectory, approach_then

ATOL = 1e-12
PLANE = Plane((5.0, 1.0, 0.0), -2.0)
Q = np.array([-0.6, 1.6])
HUGE_INT = 10**400
"""A Python int beyond the float range: ``float(HUGE_INT)`` raises OverflowError."""


def refused(error: type[Exception], match: str, build):
    """Assert that ``build()`` raises ``error`` matching ``match`` and built nothing."""
    built = None
    with pytest.raises(error, match=match):
        built = build()
    assert built is None


# ------------------------------------------------------------------- gains
@pytest.mark.parametrize("value", [True, False, "0.8", b"0.8", HUGE_INT, None, [0.8], 1j])
def test_alpha_must_be_a_real_number(value):
    refused(
        InvalidGains, r"^alpha: expected a finite number > 0", lambda: ImpedanceGains(alpha=value)
    )


@pytest.mark.parametrize("name", ["damping_position", "damping_force", "stiffness"])
@pytest.mark.parametrize(
    "value",
    [True, "400", [True, 1.0], [1.0, "2"], HUGE_INT, [HUGE_INT, 1.0], [[1.0], [2.0, 3.0]]],
    ids=[
        "bool",
        "string",
        "bool-in-list",
        "string-in-list",
        "overflow",
        "overflow-in-list",
        "ragged",
    ],
)
def test_gains_must_be_real_numbers(name, value):
    refused(InvalidGains, rf"^{name}:", lambda: ImpedanceGains(**{name: value}))


@pytest.mark.parametrize("value", [True, "1.0", HUGE_INT, -1.0, float("inf")])
def test_contact_threshold_must_be_a_finite_number_at_least_zero(value):
    refused(
        InvalidGains,
        r"^contact_threshold: expected a finite number >= 0 \[N\]",
        lambda: ImpedanceGains(contact_threshold=value),
    )


@pytest.mark.parametrize("value", [True, "60", HUGE_INT])
def test_observer_cutoff_must_be_a_real_number(value):
    refused(InvalidGains, r"^cutoff_hz:", lambda: ObserverParams(cutoff_hz=value))


def test_numbers_of_numpy_types_are_still_numbers():
    gains = ImpedanceGains(alpha=np.float32(0.5), stiffness=np.int64(300), contact_threshold=0)
    assert gains.alpha == 0.5 and gains.stiffness == 300.0 and gains.contact_threshold == 0.0
    assert ImpedanceGains(stiffness=np.array(250.0)).stiffness == 250.0
    assert ObserverParams(cutoff_hz=np.float64(30.0)).cutoff_hz == 30.0


# --------------------------------------------------- the controller's settings
@pytest.mark.parametrize("value", [True, "0.002", HUGE_INT])
def test_control_period_must_be_a_real_number(planar_robot, value):
    refused(
        InvalidParameter,
        r"^control_period:",
        lambda: HybridImpedanceController(planar_robot, PLANE, control_period=value),
    )


@pytest.mark.parametrize("value", [True, "45", [45.0, True], [HUGE_INT, 15.0], [45.0, 0.0]])
def test_effort_limit_must_be_positive_numbers(planar_robot, value):
    refused(
        InvalidParameter,
        r"^effort_limit:",
        lambda: HybridImpedanceController(planar_robot, PLANE, effort_limit=value),
    )


# ----------------------------------------------- the desired force λ_d per step
def _reference(robot, force_normal) -> TaskReference:
    return TaskReference(robot.frame_position(Q)[:2], np.zeros(2), np.zeros(2), force_normal)


@pytest.mark.parametrize(
    "force_normal",
    [-1.0, -1e-9, 1e12, 1e308, 2.0 * MAX_FORCE, True, "20", HUGE_INT, float("nan")],
    ids=["pull", "tiny-pull", "1e12", "1e308", "2-max", "bool", "string", "overflow", "nan"],
)
def test_a_bad_desired_force_gives_no_torque_and_changes_nothing(planar_robot, force_normal):
    controller = HybridImpedanceController(planar_robot, PLANE)
    fresh = HybridImpedanceController(planar_robot, PLANE)
    output = None
    with pytest.raises(InvalidParameter, match=r"^reference\.force_normal: expected a finite"):
        output = controller.compute(
            Q, np.zeros(2), np.zeros(2), _reference(planar_robot, force_normal)
        )
    assert output is None
    good = _reference(planar_robot, 20.0)
    np.testing.assert_allclose(
        controller.compute(Q, np.zeros(2), np.zeros(2), good).tau,
        fresh.compute(Q, np.zeros(2), np.zeros(2), good).tau,
        atol=ATOL,
    )


def test_forces_at_the_bounds_are_accepted(planar_robot):
    controller = HybridImpedanceController(planar_robot, PLANE)
    for force_normal in (0.0, MAX_FORCE, np.float64(20.0), 20):
        output = controller.compute(
            Q, np.zeros(2), np.zeros(2), _reference(planar_robot, force_normal)
        )
        assert np.isfinite(output.tau).all()


@pytest.mark.parametrize("force", [[1e308, 0.0], [0.0, -2.0 * MAX_FORCE], [8e5, 8e5]])
def test_measured_forces_beyond_the_bound_are_refused_by_the_helper(force):
    refused(
        InvalidParameter,
        r"^force: expected a force of magnitude",
        lambda: as_force_vector("force", force, 2),
    )
    np.testing.assert_array_equal(as_force_vector("force", [3.0, 4.0], 2), [3.0, 4.0])


# ------------------------------------------------------------- trajectories
@pytest.mark.parametrize("force_normal", [-5.0, 1e12, 1e308, True, "10", HUGE_INT])
def test_a_line_refuses_a_bad_desired_force(force_normal):
    refused(
        InvalidParameter,
        r"^force_normal: expected a finite force in \[0, 1e\+06\] N",
        lambda: LineTrajectory([0.0, 0.0], [0.1, 0.0], 1.0, force_normal=force_normal),
    )


@pytest.mark.parametrize("force_normal", [-1.0, 1e12])
def test_a_circle_refuses_a_bad_desired_force(force_normal):
    refused(
        InvalidParameter,
        r"^force_normal:",
        lambda: CircleTrajectory(
            [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, 1.0, force_normal=force_normal
        ),
    )
    refused(
        InvalidParameter,
        r"^force_normal:",
        lambda: CircleTrajectory.on_sphere(
            [0.0, 0.0, 0.0], 0.2, 1.0, 2.0, force_normal=force_normal
        ),
    )


@pytest.mark.parametrize(
    ("kwargs", "error", "argument"),
    [
        ({"duration": "1.0"}, InvalidParameter, "duration"),
        ({"duration": True}, InvalidParameter, "duration"),
        ({"duration": HUGE_INT}, InvalidParameter, "duration"),
        ({"start_time": True}, InvalidInput, "start_time"),
        ({"start_time": "0"}, InvalidInput, "start_time"),
        ({"start": [0.0, True]}, InvalidInput, "start"),
        ({"end": [HUGE_INT, 0.0]}, InvalidInput, "end"),
    ],
)
def test_a_line_refuses_arguments_that_are_not_numbers(kwargs, error, argument):
    arguments = {"start": [0.0, 0.0], "end": [0.1, 0.0], "duration": 1.0, **kwargs}
    refused(error, rf"^{argument}:", lambda: LineTrajectory(**arguments))


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"radius": True}, "radius"),
        ({"turns": "1"}, "turns"),
        ({"start_angle": True}, "start_angle"),
        ({"turns": HUGE_INT}, "turns"),
    ],
)
def test_a_circle_refuses_arguments_that_are_not_numbers(kwargs, argument):
    arguments = {"center": [0.0, 0.0, 0.0], "axis": [0.0, 0.0, 1.0], "radius": 0.1, "duration": 1.0}
    arguments.update(kwargs)
    refused(InvalidInput, rf"^{argument}:", lambda: CircleTrajectory(**arguments))


@pytest.mark.parametrize("time", [True, "0.5", HUGE_INT, float("nan")])
def test_sampling_at_a_time_that_is_not_a_number_is_refused(time):
    line = LineTrajectory([0.0, 0.0], [0.1, 0.0], 1.0)
    refused(InvalidInput, r"^time: expected a finite number", lambda: line.sample(time))


def test_an_approach_refuses_a_duration_that_is_not_a_number():
    path = LineTrajectory([0.0, 0.0], [0.1, 0.0], 1.0, start_time=1.0)
    refused(InvalidParameter, r"^approach_duration:", lambda: approach_then(path, [0.0, 0.1], "1"))


# ------------------------------------------------------------ IK settings
@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"max_iterations": True}, "max_iterations"),
        ({"max_iterations": HUGE_INT}, "max_iterations"),
        ({"max_iterations": 2.5}, "max_iterations"),
        ({"tolerance": "1e-9"}, "tolerance"),
        ({"damping": True}, "damping"),
        ({"restarts": -1}, "restarts"),
        ({"restarts": True}, "restarts"),
        ({"seed": "0"}, "seed"),
        ({"q_initial": [0.0, HUGE_INT]}, "q_initial"),
    ],
)
def test_ik_settings_must_be_numbers(planar_robot, kwargs, argument):
    refused(
        InvalidInput,
        rf"^{argument}:",
        lambda: solve_position_ik(planar_robot, [0.3, 0.1], **kwargs),
    )


@pytest.mark.parametrize("robot", ["planar_2link", None])
def test_ik_needs_a_robot_model(robot):
    refused(
        InvalidInput,
        r"^robot: expected a hic\.RobotModel",
        lambda: solve_position_ik(robot, [0.3, 0.1]),
    )
