"""Tests of hic.trajectory: the straight line with minimum-jerk timing."""

from __future__ import annotations

import numpy as np
import pytest

from hic.exceptions import (
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)
from hic.trajectory import LineTrajectory, quintic_time_scaling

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
