"""Tests of hic.trajectory: line and circle with minimum-jerk timing, sequences."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hic.exceptions import (
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)
from hic.trajectory import (
    CircleTrajectory,
    LineTrajectory,
    SequenceTrajectory,
    Trajectory,
    approach_then,
    quintic_time_scaling,
)

ATOL = 1e-12
"""Tolerance of closed-form values."""

FD_STEP = 1e-6
"""Central-difference step in time [s]."""

FD_ATOL = 1e-6
"""Tolerance of a central difference in time."""

START = np.array([0.2, 0.4])
END = np.array([0.45, -0.1])
DURATION = 2.0
START_TIME = 0.5


@pytest.fixture
def line() -> LineTrajectory:
    return LineTrajectory(START, END, DURATION, start_time=START_TIME, force_normal=20.0)


def test_quintic_scaling_values():
    assert quintic_time_scaling(0.0) == (0.0, 0.0, 0.0)
    np.testing.assert_allclose(quintic_time_scaling(1.0), (1.0, 0.0, 0.0), atol=ATOL)
    # s(½) = ½, ds/dτ(½) = 30/16, d²s/dτ²(½) = 0.
    np.testing.assert_allclose(quintic_time_scaling(0.5), (0.5, 1.875, 0.0), atol=ATOL)
    # τ = ¼: 10/64 − 15/256 + 6/1024; 30 (1/16)(9/16); 60 (1/4)(3/4)(1/2).
    np.testing.assert_allclose(
        quintic_time_scaling(0.25),
        (10 / 64 - 15 / 256 + 6 / 1024, 30 * 9 / 256, 60 * 3 / 32),
        atol=ATOL,
    )
    # Clipped outside [0, 1].
    assert quintic_time_scaling(-1.0) == (0.0, 0.0, 0.0)
    np.testing.assert_allclose(quintic_time_scaling(2.0), (1.0, 0.0, 0.0), atol=ATOL)


def test_quintic_scaling_derivatives_match_finite_differences():
    for phase in np.linspace(0.05, 0.95, 19):
        s_plus, ds_plus, _ = quintic_time_scaling(phase + FD_STEP)
        s_minus, ds_minus, _ = quintic_time_scaling(phase - FD_STEP)
        _, ds, dds = quintic_time_scaling(phase)
        np.testing.assert_allclose(ds, (s_plus - s_minus) / (2 * FD_STEP), atol=FD_ATOL)
        np.testing.assert_allclose(dds, (ds_plus - ds_minus) / (2 * FD_STEP), atol=FD_ATOL)


def test_line_starts_and_ends_at_rest(line):
    for time, point in ((START_TIME, START), (START_TIME + DURATION, END)):
        reference = line.sample(time)
        np.testing.assert_allclose(reference.position, point, atol=ATOL)
        np.testing.assert_allclose(reference.velocity, np.zeros(2), atol=ATOL)
        np.testing.assert_allclose(reference.acceleration, np.zeros(2), atol=ATOL)
        assert reference.force_normal == 20.0
        assert reference.rotation is None


def test_line_rests_outside_the_motion(line):
    for time, point in ((0.0, START), (START_TIME - 1e-3, START), (10.0, END)):
        reference = line.sample(time)
        np.testing.assert_allclose(reference.position, point, atol=ATOL)
        np.testing.assert_allclose(reference.velocity, np.zeros(2), atol=0.0)
        np.testing.assert_allclose(reference.acceleration, np.zeros(2), atol=0.0)


def test_line_midpoint_and_peak_speed(line):
    reference = line.sample(START_TIME + 0.5 * DURATION)
    np.testing.assert_allclose(reference.position, 0.5 * (START + END), atol=ATOL)
    np.testing.assert_allclose(reference.velocity, 1.875 / DURATION * (END - START), atol=ATOL)
    np.testing.assert_allclose(reference.acceleration, np.zeros(2), atol=ATOL)


def test_line_stays_on_the_segment(line):
    direction = (END - START) / np.linalg.norm(END - START)
    for time in np.linspace(0.0, 3.0, 31):
        reference = line.sample(time)
        offset = reference.position - START
        # No component across the line, and between the end points.
        np.testing.assert_allclose(offset - (offset @ direction) * direction, 0.0, atol=ATOL)
        assert -ATOL <= offset @ direction <= np.linalg.norm(END - START) + ATOL


def test_line_derivatives_match_finite_differences(line):
    for time in np.linspace(START_TIME + 0.01, START_TIME + DURATION - 0.01, 25):
        plus, minus = line.sample(time + FD_STEP), line.sample(time - FD_STEP)
        reference = line.sample(time)
        np.testing.assert_allclose(
            reference.velocity, (plus.position - minus.position) / (2 * FD_STEP), atol=FD_ATOL
        )
        np.testing.assert_allclose(
            reference.acceleration,
            (plus.velocity - minus.velocity) / (2 * FD_STEP),
            atol=FD_ATOL,
        )


def test_line_with_rotation_is_a_pose_reference():
    rotation = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])
    line = LineTrajectory([0, 0, 0], [0.1, 0.2, 0.3], 1.0, rotation=rotation)
    assert line.task_dimension == 6
    reference = line.sample(0.5)
    assert reference.velocity.shape == reference.acceleration.shape == (6,)
    np.testing.assert_allclose(reference.velocity[3:], 0.0, atol=0.0)
    np.testing.assert_allclose(reference.velocity[:3], 1.875 * np.array([0.1, 0.2, 0.3]), atol=ATOL)
    np.testing.assert_allclose(reference.rotation, rotation, atol=0.0)
    # The trajectory stores a copy of the rotation.
    rotation[0, 0] = 5.0
    assert line.sample(0.5).rotation[0, 0] == 0.0
    assert LineTrajectory([0, 0, 0], [1, 1, 1], 1.0).task_dimension == 3
    assert LineTrajectory([0, 0], [1, 1], 1.0).task_dimension == 2


@pytest.mark.parametrize(
    ("kwargs", "error", "argument"),
    [
        ({"start": [0.0, 0.0, 0.0, 0.0]}, InvalidShape, "start"),
        ({"start": [0.0]}, InvalidShape, "start"),
        ({"start": [[0.0, 0.0]]}, InvalidShape, "start"),
        ({"start": [np.nan, 0.0]}, NonFiniteInput, "start"),
        ({"end": [1.0, 1.0, 1.0]}, InvalidShape, "end"),
        ({"end": [1.0, np.inf]}, NonFiniteInput, "end"),
        ({"duration": 0.0}, InvalidParameter, "duration"),
        ({"duration": -1.0}, InvalidParameter, "duration"),
        ({"duration": np.nan}, InvalidParameter, "duration"),
        ({"force_normal": np.nan}, InvalidInput, "force_normal"),
        ({"rotation": np.eye(2)}, InvalidShape, "rotation"),
    ],
)
def test_invalid_line_arguments_raise(kwargs, error, argument):
    arguments = {"start": [0.0, 0.0], "end": [1.0, 1.0], "duration": 1.0, **kwargs}
    with pytest.raises(error, match=rf"^{argument}"):
        LineTrajectory(**arguments)


def test_planar_line_with_rotation_raises():
    with pytest.raises(InvalidInput, match=r"^rotation"):
        LineTrajectory([0.0, 0.0], [1.0, 1.0], 1.0, rotation=np.eye(3))


def test_non_finite_rotation_raises():
    with pytest.raises(NonFiniteInput, match=r"^rotation"):
        LineTrajectory([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 1.0, rotation=np.full((3, 3), np.nan))


def test_non_orthonormal_rotation_raises():
    with pytest.raises(InvalidInput, match=r"^rotation"):
        LineTrajectory([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 1.0, rotation=2.0 * np.eye(3))
    with pytest.raises(InvalidInput, match=r"^rotation"):
        LineTrajectory([0.0, 0.0, 0.0], [1.0, 1.0, 1.0], 1.0, rotation=-np.eye(3))


def test_rotation_must_be_a_rotation_and_is_returned_as_a_copy():
    with pytest.raises(InvalidInput, match=r"^rotation"):
        LineTrajectory([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0, rotation=2.0 * np.eye(3))
    line = LineTrajectory([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], 1.0, rotation=np.eye(3))
    sample = line.sample(0.5)
    sample.rotation[0, 0] = 5.0
    np.testing.assert_array_equal(line.sample(0.5).rotation, np.eye(3))


def test_line_copies_its_points_and_rejects_bad_times():
    start = np.array([0.0, 0.0])
    line = LineTrajectory(start, [1.0, 0.0], 1.0)
    start[:] = 5.0
    np.testing.assert_allclose(line.sample(2.0).position, [1.0, 0.0])
    with pytest.raises(InvalidInput, match=r"^start_time"):
        LineTrajectory([0.0, 0.0], [1.0, 0.0], 1.0, start_time=None)
    with pytest.raises(InvalidInput, match=r"^time"):
        line.sample(float("nan"))
    with pytest.raises(InvalidShape, match=r"^start"):
        LineTrajectory("ab", [1.0, 0.0], 1.0)


def test_line_end_time():
    line = LineTrajectory(START, END, DURATION, start_time=START_TIME)
    assert line.end_time == START_TIME + DURATION


# --- CircleTrajectory -------------------------------------------------------

CENTER = np.array([0.4, -0.1, 0.3])
AXIS = np.array([1.0, 2.0, 2.0]) / 3.0
RADIUS = 0.15
TURNS = 1.25
CIRCLE_START_ANGLE = 0.7
ROTATION = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])


@pytest.fixture
def circle() -> CircleTrajectory:
    return CircleTrajectory(
        CENTER,
        3.0 * AXIS,  # normalised by the constructor
        RADIUS,
        DURATION,
        start_angle=CIRCLE_START_ANGLE,
        turns=TURNS,
        start_time=START_TIME,
        force_normal=15.0,
    )


def _assert_on_circle(position, center, axis, radius):
    offset = position - center
    np.testing.assert_allclose(offset @ axis, 0.0, atol=ATOL)
    np.testing.assert_allclose(np.linalg.norm(offset), radius, atol=ATOL)


def test_circle_basis_is_orthonormal_and_right_handed(circle):
    basis = np.stack([circle.reference_direction, circle.orthogonal_direction, circle.axis])
    np.testing.assert_allclose(basis @ basis.T, np.eye(3), atol=ATOL)
    np.testing.assert_allclose(np.linalg.det(basis), 1.0, atol=ATOL)
    np.testing.assert_allclose(circle.axis, AXIS, atol=ATOL)
    assert circle.task_dimension == 3
    assert circle.end_time == START_TIME + DURATION


def test_circle_default_reference_direction_for_the_z_axis():
    circle = CircleTrajectory([0.0, 0.0, 0.2], [0.0, 0.0, 5.0], 0.1, 1.0)
    np.testing.assert_allclose(circle.reference_direction, [1.0, 0.0, 0.0], atol=ATOL)
    np.testing.assert_allclose(circle.orthogonal_direction, [0.0, 1.0, 0.0], atol=ATOL)
    np.testing.assert_allclose(circle.point_at(0.0), [0.1, 0.0, 0.2], atol=ATOL)
    # Counter-clockwise about +z: a quarter turn reaches +y.
    np.testing.assert_allclose(circle.point_at(math.pi / 2), [0.0, 0.1, 0.2], atol=ATOL)
    np.testing.assert_allclose(circle.sample(0.0).position, [0.1, 0.0, 0.2], atol=ATOL)
    # Half time of one turn: half way round.
    np.testing.assert_allclose(circle.sample(0.5).position, [-0.1, 0.0, 0.2], atol=ATOL)


def test_circle_default_reference_direction_is_the_least_aligned_world_axis():
    # Axis close to x: the default direction comes from the world y axis (the
    # smallest component of the axis), projected.
    axis = np.array([0.9, 0.1, 0.3])
    circle = CircleTrajectory([0.0, 0.0, 0.0], axis, 1.0, 1.0)
    unit = axis / np.linalg.norm(axis)
    expected = np.array([0.0, 1.0, 0.0]) - unit[1] * unit
    np.testing.assert_allclose(
        circle.reference_direction, expected / np.linalg.norm(expected), atol=ATOL
    )


def test_circle_reference_direction_is_projected_onto_the_plane():
    circle = CircleTrajectory(
        [0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.2, 1.0, reference_direction=[1.0, 1.0, 5.0]
    )
    np.testing.assert_allclose(
        circle.reference_direction, np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0), atol=ATOL
    )
    np.testing.assert_allclose(
        circle.sample(0.0).position, 0.2 * np.array([1.0, 1.0, 0.0]) / math.sqrt(2.0), atol=ATOL
    )


def test_circle_points_lie_on_the_circle(circle):
    for time in np.linspace(0.0, 3.0, 61):
        _assert_on_circle(circle.sample(time).position, CENTER, AXIS, RADIUS)


def test_circle_angle_follows_the_quintic_scaling(circle):
    for time in np.linspace(START_TIME, START_TIME + DURATION, 11):
        s = quintic_time_scaling((time - START_TIME) / DURATION).s
        angle = CIRCLE_START_ANGLE + 2.0 * math.pi * TURNS * s
        np.testing.assert_allclose(circle.sample(time).position, circle.point_at(angle), atol=ATOL)


def test_circle_derivatives_match_finite_differences(circle):
    # Interior points and points close to both ends of the motion.
    times = np.concatenate(
        [
            np.linspace(START_TIME + 1e-4, START_TIME + DURATION - 1e-4, 41),
            START_TIME + np.array([1e-3, 1e-2]),
            START_TIME + DURATION - np.array([1e-3, 1e-2]),
        ]
    )
    for time in times:
        plus, minus = circle.sample(time + FD_STEP), circle.sample(time - FD_STEP)
        reference = circle.sample(time)
        np.testing.assert_allclose(
            reference.velocity, (plus.position - minus.position) / (2 * FD_STEP), atol=FD_ATOL
        )
        np.testing.assert_allclose(
            reference.acceleration,
            (plus.velocity - minus.velocity) / (2 * FD_STEP),
            atol=FD_ATOL,
        )


def test_circle_velocity_is_tangent_with_the_scaled_speed(circle):
    reference = circle.sample(START_TIME + 0.5 * DURATION)
    offset = reference.position - CENTER
    np.testing.assert_allclose(reference.velocity @ offset, 0.0, atol=ATOL)
    np.testing.assert_allclose(reference.velocity @ AXIS, 0.0, atol=ATOL)
    # Peak of the quintic: ds/dτ = 1.875, so |v| = r 2π turns 1.875 / T.
    speed = RADIUS * 2.0 * math.pi * TURNS * 1.875 / DURATION
    np.testing.assert_allclose(np.linalg.norm(reference.velocity), speed, atol=ATOL)
    # dds = 0 there: the acceleration is centripetal, |a| = v² / r.
    np.testing.assert_allclose(reference.acceleration, -(speed**2 / RADIUS**2) * offset, atol=1e-10)


def test_circle_rests_outside_the_motion(circle):
    start_point = circle.point_at(CIRCLE_START_ANGLE)
    end_point = circle.point_at(CIRCLE_START_ANGLE + 2.0 * math.pi * TURNS)
    for time, point in (
        (-5.0, start_point),
        (START_TIME - 1e-3, start_point),
        (START_TIME, start_point),
        (START_TIME + DURATION, end_point),
        (START_TIME + DURATION + 1e-3, end_point),
        (100.0, end_point),
    ):
        reference = circle.sample(time)
        np.testing.assert_allclose(reference.position, point, atol=ATOL)
        np.testing.assert_allclose(reference.velocity, np.zeros(3), atol=ATOL)
        np.testing.assert_allclose(reference.acceleration, np.zeros(3), atol=ATOL)
        assert reference.force_normal == 15.0
        assert reference.rotation is None
    for time in (0.0, START_TIME - 1e-3, 10.0):  # exactly zero, as for the line
        reference = circle.sample(time)
        np.testing.assert_array_equal(reference.velocity, np.zeros(3))
        np.testing.assert_array_equal(reference.acceleration, np.zeros(3))


@pytest.mark.parametrize("turns", [1.0, 2.0, -1.0, -3.0])
def test_whole_turns_return_to_the_start(turns):
    circle = CircleTrajectory(CENTER, AXIS, RADIUS, 1.0, start_angle=0.3, turns=turns)
    np.testing.assert_allclose(circle.sample(1.0).position, circle.sample(0.0).position, atol=ATOL)
    # ... but they do go round: the point crosses to the opposite side.
    distances = [
        np.linalg.norm(circle.sample(t).position - circle.point_at(0.3))
        for t in np.linspace(0.0, 1.0, 201)
    ]
    assert max(distances) > 1.99 * RADIUS


def test_negative_turns_go_the_other_way():
    forward = CircleTrajectory(CENTER, AXIS, RADIUS, 1.0, start_angle=0.3, turns=0.25)
    backward = CircleTrajectory(CENTER, AXIS, RADIUS, 1.0, start_angle=0.3, turns=-0.25)
    np.testing.assert_allclose(
        forward.sample(0.0).position, backward.sample(0.0).position, atol=ATOL
    )
    np.testing.assert_allclose(
        backward.sample(1.0).position, backward.point_at(0.3 - math.pi / 2), atol=ATOL
    )
    np.testing.assert_allclose(
        forward.sample(1.0).position, forward.point_at(0.3 + math.pi / 2), atol=ATOL
    )
    for time in np.linspace(0.05, 0.95, 10):
        for circle, sign in ((forward, 1.0), (backward, -1.0)):
            reference = circle.sample(time)
            # Angular momentum about the axis: + counter-clockwise, − clockwise.
            spin = np.cross(reference.position - CENTER, reference.velocity) @ AXIS
            assert sign * spin > 0.0


def test_circle_with_rotation_is_a_pose_reference():
    rotation = ROTATION.copy()
    circle = CircleTrajectory(CENTER, AXIS, RADIUS, 1.0, rotation=rotation)
    assert circle.task_dimension == 6
    reference = circle.sample(0.3)
    assert reference.position.shape == (3,)
    assert reference.velocity.shape == reference.acceleration.shape == (6,)
    np.testing.assert_array_equal(reference.velocity[3:], np.zeros(3))
    np.testing.assert_array_equal(reference.acceleration[3:], np.zeros(3))
    plain = CircleTrajectory(CENTER, AXIS, RADIUS, 1.0).sample(0.3)
    np.testing.assert_allclose(reference.velocity[:3], plain.velocity, atol=ATOL)
    np.testing.assert_allclose(reference.acceleration[:3], plain.acceleration, atol=ATOL)
    np.testing.assert_allclose(reference.rotation, ROTATION, atol=0.0)
    # Stored and returned as copies.
    rotation[0, 0] = 5.0
    reference.rotation[1, 1] = 7.0
    np.testing.assert_array_equal(circle.sample(0.3).rotation, ROTATION)


def test_circle_copies_its_center():
    center = CENTER.copy()
    circle = CircleTrajectory(center, AXIS, RADIUS, 1.0)
    center[:] = 9.0
    np.testing.assert_allclose(circle.center, CENTER, atol=0.0)


@settings(max_examples=60, deadline=None)
@given(
    axis=st.lists(st.floats(-1.0, 1.0), min_size=3, max_size=3).filter(
        lambda a: np.linalg.norm(a) > 1e-3
    ),
    radius=st.floats(1e-3, 2.0),
    turns=st.floats(-3.0, 3.0).filter(lambda x: abs(x) > 1e-3),
    start_angle=st.floats(-10.0, 10.0),
    phase=st.floats(-0.5, 1.5),
)
def test_circle_properties(axis, radius, turns, start_angle, phase):
    circle = CircleTrajectory(
        CENTER, axis, radius, DURATION, start_angle=start_angle, turns=turns, start_time=1.0
    )
    unit = np.asarray(axis) / np.linalg.norm(axis)
    time = 1.0 + phase * DURATION
    reference = circle.sample(time)
    _assert_on_circle(reference.position, CENTER, unit, radius)
    offset = reference.position - CENTER
    # Velocity tangent; acceleration in the plane.
    np.testing.assert_allclose(reference.velocity @ offset, 0.0, atol=1e-12)
    np.testing.assert_allclose(reference.velocity @ unit, 0.0, atol=1e-12)
    np.testing.assert_allclose(reference.acceleration @ unit, 0.0, atol=1e-10)
    if phase < 0.0 or phase > 1.0:
        np.testing.assert_array_equal(reference.velocity, np.zeros(3))


def test_circle_on_sphere_lies_on_the_sphere():
    center = np.array([0.5, 0.1, -0.2])
    axis = np.array([0.0, 1.0, 1.0])
    sphere_radius, depth, polar_angle = 0.3, 0.004, 1.1
    circle = CircleTrajectory.on_sphere(
        center, sphere_radius, polar_angle, DURATION, axis=axis, depth=depth, turns=-1.5
    )
    unit = axis / np.linalg.norm(axis)
    np.testing.assert_allclose(
        circle.center, center + (sphere_radius - depth) * math.cos(polar_angle) * unit, atol=ATOL
    )
    np.testing.assert_allclose(
        circle.radius, (sphere_radius - depth) * math.sin(polar_angle), atol=ATOL
    )
    np.testing.assert_allclose(circle.axis, unit, atol=ATOL)
    assert circle.turns == -1.5
    for time in np.linspace(0.0, DURATION, 41):
        position = circle.sample(time).position
        np.testing.assert_allclose(
            np.linalg.norm(position - center), sphere_radius - depth, atol=ATOL
        )
        # Polar angle β from the +axis pole.
        cosine = (position - center) @ unit / (sphere_radius - depth)
        np.testing.assert_allclose(math.acos(cosine), polar_angle, atol=1e-9)


def test_circle_on_sphere_equator_and_keywords():
    circle = CircleTrajectory.on_sphere(
        [0.0, 0.0, 0.0],
        0.2,
        math.pi / 2,
        1.0,
        start_time=0.5,
        force_normal=8.0,
        rotation=ROTATION,
        reference_direction=[0.0, 1.0, 0.0],
    )
    np.testing.assert_allclose(circle.center, 0.0, atol=ATOL)
    np.testing.assert_allclose(circle.radius, 0.2, atol=ATOL)
    np.testing.assert_allclose(circle.sample(0.0).position, [0.0, 0.2, 0.0], atol=ATOL)
    assert circle.start_time == 0.5
    assert circle.task_dimension == 6
    assert circle.sample(0.0).force_normal == 8.0


@pytest.mark.parametrize(
    ("kwargs", "error", "argument"),
    [
        ({"center": [0.0, 0.0]}, InvalidShape, "center"),
        ({"center": [0.0, np.nan, 0.0]}, NonFiniteInput, "center"),
        ({"axis": [0.0, 0.0, 0.0]}, InvalidParameter, "axis"),
        ({"axis": [0.0, 1.0]}, InvalidShape, "axis"),
        ({"axis": [0.0, np.inf, 0.0]}, NonFiniteInput, "axis"),
        ({"radius": 0.0}, InvalidParameter, "radius"),
        ({"radius": -0.1}, InvalidParameter, "radius"),
        ({"radius": np.nan}, InvalidParameter, "radius"),
        ({"duration": 0.0}, InvalidParameter, "duration"),
        ({"duration": np.inf}, InvalidParameter, "duration"),
        ({"turns": 0.0}, InvalidParameter, "turns"),
        ({"turns": np.inf}, InvalidInput, "turns"),
        ({"turns": np.nan}, InvalidInput, "turns"),
        ({"start_angle": np.nan}, InvalidInput, "start_angle"),
        ({"start_time": np.inf}, InvalidInput, "start_time"),
        ({"force_normal": "ten"}, InvalidInput, "force_normal"),
        ({"rotation": 2.0 * np.eye(3)}, InvalidInput, "rotation"),
        ({"rotation": np.eye(2)}, InvalidShape, "rotation"),
        ({"reference_direction": [0.0, 0.0, -2.0]}, InvalidParameter, "reference_direction"),
        ({"reference_direction": [0.0, 0.0, 0.0]}, InvalidParameter, "reference_direction"),
        ({"reference_direction": [1.0, 0.0]}, InvalidShape, "reference_direction"),
    ],
)
def test_invalid_circle_arguments_raise(kwargs, error, argument):
    arguments = {
        "center": [0.0, 0.0, 0.0],
        "axis": [0.0, 0.0, 1.0],
        "radius": 0.1,
        "duration": 1.0,
        **kwargs,
    }
    with pytest.raises(error, match=rf"^{argument}"):
        CircleTrajectory(**arguments)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"sphere_radius": 0.0}, "sphere_radius"),
        ({"polar_angle": 0.0}, "polar_angle"),
        ({"polar_angle": math.pi}, "polar_angle"),
        ({"polar_angle": -0.5}, "polar_angle"),
        ({"polar_angle": np.nan}, "polar_angle"),
        ({"depth": -1e-3}, "depth"),
        ({"depth": 0.2}, "depth"),
        ({"axis": [0.0, 0.0, 0.0]}, "axis"),
        ({"turns": 0.0}, "turns"),
    ],
)
def test_invalid_sphere_circle_arguments_raise(kwargs, argument):
    arguments = {
        "center": [0.0, 0.0, 0.0],
        "sphere_radius": 0.2,
        "polar_angle": 1.0,
        "duration": 1.0,
        **kwargs,
    }
    with pytest.raises(InvalidInput, match=rf"^{argument}"):
        CircleTrajectory.on_sphere(**arguments)


@pytest.mark.parametrize("time", [float("nan"), float("inf"), "1.0", None])
def test_circle_rejects_bad_times(circle, time):
    with pytest.raises(InvalidInput, match=r"^time"):
        circle.sample(time)


def test_circle_point_at_rejects_non_finite_angles(circle):
    with pytest.raises(InvalidInput, match=r"^angle"):
        circle.point_at(float("nan"))


# --- SequenceTrajectory and approach_then -----------------------------------

P0 = np.array([0.3, 0.2, 0.6])
P1 = np.array([0.5, 0.0, 0.4])


@pytest.fixture
def sequence() -> SequenceTrajectory:
    """Line P0 → P1 on [0, 1] s, pause, circle from P1 on [1.5, 3.5] s, line back on [4, 5] s."""
    first = LineTrajectory(P0, P1, 1.0, force_normal=0.0)
    circle = CircleTrajectory(
        P1 - np.array([0.1, 0.0, 0.0]),
        [0.0, 0.0, 1.0],
        0.1,
        2.0,
        start_time=1.5,
        turns=0.5,
        force_normal=10.0,
    )
    back = LineTrajectory(circle.point_at(math.pi), P0, 1.0, start_time=4.0, force_normal=2.0)
    return SequenceTrajectory([first, circle, back])


def test_sequence_timing_properties(sequence):
    assert sequence.start_time == 0.0
    assert sequence.end_time == 5.0
    assert sequence.duration == 5.0
    assert sequence.task_dimension == 3
    assert len(sequence.segments) == 3
    assert isinstance(sequence, Trajectory)


def test_sequence_picks_the_active_segment(sequence):
    for time, index in (
        (-1.0, 0),
        (0.5, 0),
        (1.0, 0),  # the first segment's end
        (1.2, 0),  # pause: the first segment's rest state
        (1.5, 1),
        (3.0, 1),
        (3.7, 1),
        (4.0, 2),
        (4.5, 2),
        (9.0, 2),
    ):
        assert sequence.segment_index(time) == index
        reference = sequence.sample(time)
        expected = sequence.segments[index].sample(time)
        np.testing.assert_array_equal(reference.position, expected.position)
        np.testing.assert_array_equal(reference.velocity, expected.velocity)
        np.testing.assert_array_equal(reference.acceleration, expected.acceleration)
        assert reference.force_normal == expected.force_normal
    # Each segment keeps its desired force.
    assert [sequence.sample(t).force_normal for t in (0.5, 2.0, 4.5)] == [0.0, 10.0, 2.0]


def test_sequence_holds_rest_between_and_after_segments(sequence):
    for time, point in ((1.2, P1), (1.49, P1), (3.8, sequence.segments[1].point_at(math.pi))):
        reference = sequence.sample(time)
        np.testing.assert_allclose(reference.position, point, atol=ATOL)
        np.testing.assert_array_equal(reference.velocity, np.zeros(3))
        np.testing.assert_array_equal(reference.acceleration, np.zeros(3))
    np.testing.assert_allclose(sequence.sample(-2.0).position, P0, atol=ATOL)
    np.testing.assert_allclose(sequence.sample(20.0).position, P0, atol=ATOL)


def test_sequence_position_is_continuous(sequence):
    times = np.linspace(-0.5, 5.5, 6001)
    positions = np.array([sequence.sample(t).position for t in times])
    steps = np.linalg.norm(np.diff(positions, axis=0), axis=1)
    # Peak speed of the fastest segment is < 0.6 m/s: a step of 1 ms moves < 1 mm.
    assert steps.max() < 1e-3


def test_sequences_nest():
    inner = SequenceTrajectory([LineTrajectory(P0, P1, 1.0)])
    outer = SequenceTrajectory([inner, LineTrajectory(P1, P0, 1.0, start_time=2.0)])
    assert outer.duration == 3.0
    np.testing.assert_allclose(outer.sample(1.5).position, P1, atol=ATOL)
    np.testing.assert_allclose(outer.sample(3.0).position, P0, atol=ATOL)


def test_sequence_tolerates_rounding_at_the_joints():
    first = LineTrajectory(P0, P1, 1.0)
    # Starts 1e-10 s before the first ends and 1e-7 m away: accepted.
    second = LineTrajectory(P1 + 1e-7, P0, 1.0, start_time=1.0 - 1e-10)
    sequence = SequenceTrajectory((first, second))
    # The first segment is used until it ends, the second from then on.
    assert sequence.segment_index(0.5) == 0
    assert sequence.segment_index(1.0 - 5e-11) == 0
    assert sequence.segment_index(1.0) == 1


@pytest.mark.parametrize(
    ("segments", "argument", "message"),
    [
        ([], "segments", "non-empty"),
        (LineTrajectory(P0, P1, 1.0), "segments", "list or tuple"),
        ([LineTrajectory(P0, P1, 1.0), "line"], r"segments\[1\]", "Trajectory"),
        (
            [LineTrajectory(P0, P1, 1.0), LineTrajectory(P1, P0, 1.0, start_time=0.9)],
            r"segments\[1\]",
            "start_time",
        ),
        (
            [LineTrajectory(P0, P1, 1.0, start_time=2.0), LineTrajectory(P1, P0, 1.0)],
            r"segments\[1\]",
            "start_time",
        ),
        (
            [LineTrajectory(P0, P1, 1.0), LineTrajectory(P1 + 1e-5, P0, 1.0, start_time=1.0)],
            r"segments\[1\]",
            "gap of 0.0173205 mm",
        ),
        (
            [LineTrajectory(P0, P1, 1.0), LineTrajectory(P0, P1, 1.0, start_time=1.0)],
            r"segments\[1\]",
            "mm",
        ),
        (
            [LineTrajectory(P0, P1, 1.0), LineTrajectory(P1[:2], P0[:2], 1.0, start_time=1.0)],
            r"segments\[1\]",
            "task_dimension",
        ),
        (
            [
                LineTrajectory(P0, P1, 1.0),
                LineTrajectory(P1, P0, 1.0, start_time=1.0, rotation=ROTATION),
            ],
            r"segments\[1\]",
            "task_dimension",
        ),
    ],
)
def test_invalid_sequences_raise(segments, argument, message):
    with pytest.raises(InvalidInput, match=rf"^{argument}: .*{message}"):
        SequenceTrajectory(segments)


def test_sequence_rejects_trajectories_without_timing():
    class Constant(Trajectory):
        task_dimension = 3

        def sample(self, time):
            return LineTrajectory(P0, P0 + 1.0, 1.0).sample(0.0)

    with pytest.raises(InvalidInput, match=r"^segments\[0\]: .*start_time"):
        SequenceTrajectory([Constant()])


def test_sequence_rejects_bad_times(sequence):
    with pytest.raises(InvalidInput, match=r"^time"):
        sequence.sample(float("nan"))


def test_approach_then_circle():
    circle = CircleTrajectory.on_sphere(
        [0.5, 0.0, 0.0], 0.2, 0.6, 2.0, start_time=1.0, force_normal=12.0, rotation=ROTATION
    )
    approach_from = np.array([0.3, 0.3, 0.5])
    sequence = approach_then(circle, approach_from, 0.8, start_time=0.1)
    approach, path = sequence.segments
    assert path is circle
    assert isinstance(approach, LineTrajectory)
    assert sequence.start_time == 0.1
    assert sequence.end_time == circle.end_time
    assert sequence.task_dimension == 6
    first = sequence.sample(sequence.start_time)
    np.testing.assert_allclose(first.position, approach_from, atol=ATOL)
    np.testing.assert_array_equal(first.velocity, np.zeros(6))
    assert first.force_normal == 12.0
    np.testing.assert_allclose(first.rotation, ROTATION, atol=0.0)
    circle_start = circle.sample(circle.start_time).position
    # Arrives at 0.9 s and waits at the circle's first point until 1.0 s.
    for time in (0.9, 0.95, 1.0):
        np.testing.assert_allclose(sequence.sample(time).position, circle_start, atol=ATOL)
    np.testing.assert_allclose(sequence.sample(2.0).position, circle.sample(2.0).position)


def test_approach_then_may_start_the_path_right_away():
    path = LineTrajectory([0.0, 0.0], [0.1, 0.0], 1.0, start_time=0.5, force_normal=3.0)
    sequence = approach_then(path, [0.0, 0.2], 0.5)
    assert sequence.task_dimension == 2
    assert sequence.duration == 1.5
    np.testing.assert_allclose(sequence.sample(0.0).position, [0.0, 0.2], atol=ATOL)
    np.testing.assert_allclose(sequence.sample(0.5).position, [0.0, 0.0], atol=ATOL)
    assert sequence.sample(0.2).force_normal == 3.0


def test_approach_then_a_sequence():
    inner = SequenceTrajectory([LineTrajectory(P0, P1, 1.0, start_time=2.0)])
    sequence = approach_then(inner, [0.0, 0.0, 0.0], 1.0)
    np.testing.assert_allclose(sequence.sample(1.0).position, P0, atol=ATOL)


@pytest.mark.parametrize(
    ("kwargs", "error", "argument"),
    [
        ({"approach_duration": 1.5}, InvalidInput, "path"),
        ({"start_time": 0.6}, InvalidInput, "path"),
        ({"path": "circle"}, InvalidInput, "path"),
        ({"approach_duration": 0.0}, InvalidParameter, "approach_duration"),
        ({"approach_from": [0.0, 0.0]}, InvalidShape, "approach_from"),
        ({"approach_from": [0.0, np.nan, 0.0]}, NonFiniteInput, "approach_from"),
        ({"start_time": np.nan}, InvalidInput, "start_time"),
    ],
)
def test_invalid_approach_arguments_raise(kwargs, error, argument):
    arguments = {
        "path": LineTrajectory(P0, P1, 1.0, start_time=1.0),
        "approach_from": [0.0, 0.0, 0.0],
        "approach_duration": 0.5,
        **kwargs,
    }
    with pytest.raises(error, match=rf"^{argument}"):
        approach_then(**arguments)
