"""Tests of orientation interpolation for pose tasks: slerp, lines with two orientations."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hic.exceptions import InvalidInput, NonFiniteInput
from hic.trajectory import LineTrajectory, approach_then, slerp
from hic.trajectory.rotation import RotationVectorCurve, left_jacobian, left_jacobian_rate

ATOL = 1e-12
"""Tolerance of closed-form values."""

FD_STEP = 1e-6
"""Central-difference step in time [s]."""

FD_ATOL = 1e-6
"""Tolerance of a central difference."""

SO3_ATOL = 1e-12
"""Tolerance on RᵀR = I and det R = 1."""


def _rotation(rng: np.random.Generator, angle: float | None = None) -> np.ndarray:
    axis = rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return pin.exp3(axis * (rng.uniform(0.0, 3.0) if angle is None else angle))


def _assert_on_so3(rotation: np.ndarray) -> None:
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(3), atol=SO3_ATOL)
    np.testing.assert_allclose(np.linalg.det(rotation), 1.0, atol=SO3_ATOL)


def angular_velocity_by_differences(path, time: float) -> np.ndarray:
    """ω ≈ log3(R(t + h) R(t − h)ᵀ)/(2h), world frame [rad/s]."""
    plus, minus = path.sample(time + FD_STEP).rotation, path.sample(time - FD_STEP).rotation
    return pin.log3(plus @ minus.T) / (2 * FD_STEP)


def check_pose_derivatives(path, times) -> None:
    """Velocity = d/dt position, ω from rotations, acceleration = d/dt velocity."""
    for time in times:
        here, plus, minus = (path.sample(time + d) for d in (0.0, FD_STEP, -FD_STEP))
        _assert_on_so3(here.rotation)
        np.testing.assert_allclose(
            here.velocity[:3], (plus.position - minus.position) / (2 * FD_STEP), atol=FD_ATOL
        )
        np.testing.assert_allclose(
            here.velocity[3:], angular_velocity_by_differences(path, time), atol=FD_ATOL
        )
        np.testing.assert_allclose(
            here.acceleration, (plus.velocity - minus.velocity) / (2 * FD_STEP), atol=FD_ATOL
        )


def test_left_jacobian_is_the_transpose_of_pinocchios_jexp3():
    rng = np.random.default_rng(3)
    for scale in (0.0, 1e-9, 1e-4, 0.05, 0.099, 0.1, 0.101, 1.0, 2.5, 3.1):
        rho = rng.normal(size=3)
        rho *= scale / max(np.linalg.norm(rho), 1e-300)
        np.testing.assert_allclose(left_jacobian(rho), pin.Jexp3(rho).T, atol=1e-13)


def test_left_jacobian_rate_matches_differences():
    rng = np.random.default_rng(4)
    for scale in (1e-6, 0.05, 0.0999, 0.1001, 0.7, 2.9):
        rho, rho_dot = rng.normal(size=3), rng.normal(size=3)
        rho *= scale / np.linalg.norm(rho)
        plus = left_jacobian(rho + FD_STEP * rho_dot)
        minus = left_jacobian(rho - FD_STEP * rho_dot)
        np.testing.assert_allclose(
            left_jacobian_rate(rho, rho_dot), (plus - minus) / (2 * FD_STEP), atol=1e-8
        )


def test_rotation_vector_curve_rates_match_differences():
    rng = np.random.default_rng(5)
    base = _rotation(rng)
    a, b, c = rng.normal(size=(3, 3))

    def rho(t):
        return a * t + b * t**2 + c * t**3, a + 2 * b * t + 3 * c * t**2, 2 * b + 6 * c * t

    curve = RotationVectorCurve(base)
    for t in np.linspace(-0.8, 0.8, 17):
        sample = curve.at(*rho(t))
        plus, minus = curve.at(*rho(t + FD_STEP)), curve.at(*rho(t - FD_STEP))
        _assert_on_so3(sample.rotation)
        # The inlined products equal the matrix forms R₀ J_l ρ̇ and R₀ (J̇_l ρ̇ + J_l ρ̈).
        value, rate, acceleration = rho(t)
        np.testing.assert_allclose(
            sample.angular_velocity, base @ left_jacobian(value) @ rate, atol=ATOL
        )
        np.testing.assert_allclose(
            sample.angular_acceleration,
            base @ (left_jacobian_rate(value, rate) @ rate + left_jacobian(value) @ acceleration),
            atol=1e-11,
        )
        omega = pin.log3(plus.rotation @ minus.rotation.T) / (2 * FD_STEP)
        np.testing.assert_allclose(sample.angular_velocity, omega, atol=FD_ATOL)
        np.testing.assert_allclose(
            sample.angular_acceleration,
            (plus.angular_velocity - minus.angular_velocity) / (2 * FD_STEP),
            atol=FD_ATOL,
        )


@settings(max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    fraction=st.floats(0.0, 1.0),
    angle=st.floats(0.0, math.pi - 1e-3),
)
def test_slerp_stays_on_so3_and_is_the_geodesic(seed, fraction, angle):
    rng = np.random.default_rng(seed)
    start = _rotation(rng)
    end = _rotation(rng, angle) @ start
    rotation = slerp(start, end, fraction)
    _assert_on_so3(rotation)
    # On the geodesic: the distances from both ends add up to the whole angle,
    # split in the ratio of the fraction.
    from_start = np.linalg.norm(pin.log3(start.T @ rotation))
    to_end = np.linalg.norm(pin.log3(rotation.T @ end))
    np.testing.assert_allclose(from_start, fraction * angle, atol=1e-9)
    np.testing.assert_allclose(to_end, (1.0 - fraction) * angle, atol=1e-9)


def test_slerp_ends_and_midpoint():
    rng = np.random.default_rng(6)
    start, end = _rotation(rng), _rotation(rng)
    np.testing.assert_allclose(slerp(start, end, 0.0), start, atol=ATOL)
    np.testing.assert_allclose(slerp(start, end, 1.0), end, atol=1e-12)
    about_z = pin.exp3(np.array([0.0, 0.0, 1.2]))
    np.testing.assert_allclose(
        slerp(np.eye(3), about_z, 0.5), pin.exp3(np.array([0.0, 0.0, 0.6])), atol=ATOL
    )


@pytest.mark.parametrize("profile", ["min_jerk", "trapezoid", "s_curve"])
def test_line_with_two_orientations_has_consistent_angular_rates(profile):
    rng = np.random.default_rng(7)
    start_rotation = _rotation(rng)
    end_rotation = _rotation(rng, 1.3) @ start_rotation
    ramp = None if profile == "min_jerk" else 0.5
    line = LineTrajectory(
        [0.3, 0.0, 0.2],
        [0.4, 0.1, 0.2],
        2.0,
        start_time=0.5,
        rotation=start_rotation,
        end_rotation=end_rotation,
        profile=profile,
        acceleration_time=ramp,
    )
    assert line.task_dimension == 6
    corners = [0.5, 1.0, 2.0, 2.5]
    times = [t for t in np.linspace(0.0, 3.0, 91) if min(abs(t - c) for c in corners) > 1e-4]
    check_pose_derivatives(line, times)
    np.testing.assert_allclose(line.sample(0.0).rotation, start_rotation, atol=ATOL)
    np.testing.assert_allclose(line.sample(2.5).rotation, end_rotation, atol=1e-12)
    np.testing.assert_allclose(line.sample(9.0).rotation, end_rotation, atol=1e-12)
    # One fixed axis: ω is parallel to the rotation vector between the ends.
    axis = pin.log3(end_rotation @ start_rotation.T)
    omega = line.sample(1.3).velocity[3:]
    np.testing.assert_allclose(np.cross(omega, axis), np.zeros(3), atol=1e-12)
    assert omega @ axis > 0.0
    for time in (-1.0, 2.6):
        np.testing.assert_array_equal(line.sample(time).velocity[3:], np.zeros(3))


def test_line_with_an_equal_end_orientation_keeps_it_constant():
    rotation = pin.exp3(np.array([0.1, -0.2, 0.3]))
    line = LineTrajectory([0, 0, 0], [0.1, 0, 0], 1.0, rotation=rotation, end_rotation=rotation)
    for time in np.linspace(-0.5, 1.5, 9):
        reference = line.sample(time)
        np.testing.assert_allclose(reference.rotation, rotation, atol=ATOL)
        np.testing.assert_allclose(reference.velocity[3:], np.zeros(3), atol=ATOL)


def test_approach_with_a_start_orientation_turns_to_the_paths():
    rng = np.random.default_rng(8)
    path_rotation, start_rotation = _rotation(rng), _rotation(rng)
    path = LineTrajectory(
        [0.4, 0.0, 0.2], [0.5, 0.0, 0.2], 1.0, start_time=2.0, rotation=path_rotation
    )
    sequence = approach_then(path, [0.3, 0.1, 0.4], 1.5, approach_rotation=start_rotation)
    np.testing.assert_allclose(sequence.sample(0.0).rotation, start_rotation, atol=ATOL)
    np.testing.assert_allclose(sequence.sample(1.5).rotation, path_rotation, atol=1e-12)
    np.testing.assert_allclose(sequence.sample(2.0).rotation, path_rotation, atol=1e-12)
    check_pose_derivatives(sequence, np.linspace(0.01, 1.49, 23))
    with pytest.raises(InvalidInput, match="approach_rotation"):
        approach_then(
            LineTrajectory([0.4, 0.0, 0.2], [0.5, 0.0, 0.2], 1.0, start_time=2.0),
            [0.3, 0.1, 0.4],
            1.5,
            approach_rotation=start_rotation,
        )


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"end_rotation": np.eye(3)}, InvalidInput, "end_rotation"),  # without rotation
        ({"rotation": np.eye(3), "end_rotation": 2 * np.eye(3)}, InvalidInput, "end_rotation"),
        ({"rotation": np.eye(3), "end_rotation": np.eye(2)}, InvalidInput, "end_rotation"),
        (
            {"rotation": np.eye(3), "end_rotation": np.full((3, 3), np.nan)},
            NonFiniteInput,
            "end_rotation",
        ),
        ({"rotation": -np.eye(3), "end_rotation": np.eye(3)}, InvalidInput, "^rotation"),
    ],
)
def test_bad_orientations_name_the_argument(kwargs, error, match):
    with pytest.raises(error, match=match):
        LineTrajectory([0.0, 0.0, 0.0], [0.1, 0.0, 0.0], 1.0, **kwargs)


def test_bad_slerp_arguments():
    with pytest.raises(InvalidInput, match="start"):
        slerp(np.zeros((3, 3)), np.eye(3), 0.5)
    with pytest.raises(InvalidInput, match="end"):
        slerp(np.eye(3), np.eye(4), 0.5)
    with pytest.raises(InvalidInput, match="fraction"):
        slerp(np.eye(3), np.eye(3), math.inf)
