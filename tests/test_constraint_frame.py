"""Tests of hic.control.constraint_frame: R = [t̂1 t̂2 n̂]ᵀ of Eqs. (3)-(5)."""

from __future__ import annotations

import itertools
from typing import NamedTuple

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from hic.control.constraint_frame import (
    DEFAULT_MIN_TANGENTIAL_SPEED,
    ConstraintFrame,
    compute_constraint_rotation,
    compute_constraint_rotation_rate,
    expand_to_task,
    fallback_tangent,
    task_normal,
    task_normal_rate,
)
from hic.exceptions import DegenerateSurface, InvalidInput
from hic.model.surfaces import Cylinder, Sphere, Surface
from hic.model.task_space import TaskAxes

ATOL = 1e-12
"""Tolerance of exact values and orthonormality."""

CONTINUITY_GAIN = 4.0
"""Bound on ‖ΔR‖ / (‖Δẋ_d‖ / ‖tangential part of ẋ_d‖) for a smooth R."""

SETTINGS = settings(max_examples=200, deadline=None, derandomize=True, database=None)

coordinate = st.floats(min_value=-1.0, max_value=1.0, allow_nan=False)
speed = st.floats(min_value=-2.0, max_value=2.0, allow_nan=False)


@st.composite
def unit_vectors(draw, size: int = 3) -> np.ndarray:
    vector = np.array(draw(st.lists(coordinate, min_size=size, max_size=size)))
    assume(np.linalg.norm(vector) > 0.1)
    return vector / np.linalg.norm(vector)


@st.composite
def velocities(draw, size: int = 3) -> np.ndarray:
    return np.array(draw(st.lists(speed, min_size=size, max_size=size)))


def tangential_part(velocity: np.ndarray, normal: np.ndarray) -> np.ndarray:
    return velocity - (velocity @ normal) * normal


def assert_orthonormal(rotation: np.ndarray) -> None:
    assert np.all(np.isfinite(rotation))
    size = rotation.shape[0]
    np.testing.assert_allclose(rotation @ rotation.T, np.eye(size), atol=ATOL)
    np.testing.assert_allclose(rotation.T @ rotation, np.eye(size), atol=ATOL)


# ------------------------------------------------------------ hand values
def test_hand_computation_vertical_normal():
    normal = np.array([0.0, 0.0, 1.0])
    velocity = np.array([1.0, 1.0, 5.0])
    rotation, tangent = compute_constraint_rotation(normal, velocity)
    # t̂2 = n̂ × ẋ_d / ‖·‖ = (−1, 1, 0)/√2; t̂1 = t̂2 × n̂ = (1, 1, 0)/√2.
    root2 = np.sqrt(2.0)
    expected = np.array([[1 / root2, 1 / root2, 0.0], [-1 / root2, 1 / root2, 0.0], [0, 0, 1]])
    np.testing.assert_allclose(rotation, expected, atol=ATOL)
    np.testing.assert_allclose(tangent, expected[1], atol=ATOL)


def test_hand_computation_paper_plane():
    root = np.sqrt(26.0)
    normal = np.array([5.0, 1.0, 0.0]) / root
    velocity = np.array([-0.1, 0.5, 0.0])  # along the surface, up and left
    rotation, _ = compute_constraint_rotation(normal, velocity)
    # n̂ × ẋ_d = (0, 0, 2.6)/√26 -> t̂2 = e_z; t̂1 = e_z × n̂ = (−1, 5, 0)/√26.
    expected = np.array([[-1.0 / root, 5.0 / root, 0.0], [0.0, 0.0, 1.0], [5 / root, 1 / root, 0]])
    np.testing.assert_allclose(rotation, expected, atol=ATOL)
    # A world vector along ẋ_d has only a t̂1 component in Σ^c.
    np.testing.assert_allclose(rotation @ velocity, [np.linalg.norm(velocity), 0.0, 0.0], atol=ATOL)
    planar, tangent = compute_constraint_rotation(normal[:2], velocity[:2])
    np.testing.assert_allclose(planar, [[-1 / root, 5 / root], [5 / root, 1 / root]], atol=ATOL)
    np.testing.assert_allclose(tangent, [-1 / root, 5 / root], atol=ATOL)


def test_fallback_hand_values():
    np.testing.assert_allclose(fallback_tangent(np.array([0.0, 0.0, 1.0])), [0, 1, 0], atol=ATOL)
    # Ties between the least-aligned axes go to the first: e_y for n̂ = e_x.
    np.testing.assert_allclose(fallback_tangent(np.array([1.0, 0.0, 0.0])), [0, 0, 1], atol=ATOL)
    np.testing.assert_allclose(fallback_tangent(np.array([0.6, 0.8])), [0.8, -0.6], atol=ATOL)
    rotation, _ = compute_constraint_rotation(np.array([0.0, 0.0, 1.0]), np.zeros(3))
    np.testing.assert_allclose(rotation, np.eye(3), atol=ATOL)


# -------------------------------------------------------------- properties
@SETTINGS
@given(normal=unit_vectors(), velocity=velocities())
def test_rotation_is_proper_and_built_from_eqs_3_to_5(normal, velocity):
    tangential = tangential_part(velocity, normal)
    assume(np.linalg.norm(tangential) > 1e-3)
    rotation, tangent = compute_constraint_rotation(normal, velocity)
    assert_orthonormal(rotation)
    np.testing.assert_allclose(np.linalg.det(rotation), 1.0, atol=ATOL)
    np.testing.assert_allclose(rotation[2], normal, atol=0.0)
    np.testing.assert_allclose(rotation[1], tangent, atol=0.0)
    np.testing.assert_allclose(rotation[0], tangential / np.linalg.norm(tangential), atol=1e-9)
    # ẋ_d lies in the t̂1-n̂ plane ω(x) of Fig. 2.
    np.testing.assert_allclose((rotation @ velocity)[1], 0.0, atol=1e-12)


@SETTINGS
@given(normal=unit_vectors(size=2), velocity=velocities(size=2))
def test_planar_rotation_is_orthonormal(normal, velocity):
    tangential = tangential_part(velocity, normal)
    assume(np.linalg.norm(tangential) > 1e-3)
    rotation, tangent = compute_constraint_rotation(normal, velocity)
    assert rotation.shape == (2, 2)
    assert_orthonormal(rotation)
    np.testing.assert_allclose(rotation[1], normal, atol=0.0)
    np.testing.assert_allclose(rotation[0], tangent, atol=0.0)
    np.testing.assert_allclose(rotation[0], tangential / np.linalg.norm(tangential), atol=1e-9)


@SETTINGS
@given(normal=unit_vectors(size=2), velocity=velocities(size=2))
def test_planar_reduction_matches_the_spatial_construction(normal, velocity):
    assume(np.linalg.norm(tangential_part(velocity, normal)) > 1e-3)
    planar, _ = compute_constraint_rotation(normal, velocity)
    spatial, _ = compute_constraint_rotation(np.append(normal, 0.0), np.append(velocity, 0.0))
    # For x-y vectors, t̂2 = ±e_z and t̂1, n̂ stay in the plane.
    np.testing.assert_allclose(abs(spatial[1, 2]), 1.0, atol=ATOL)
    np.testing.assert_allclose(spatial[1, :2], 0.0, atol=ATOL)
    np.testing.assert_allclose(spatial[[0, 2], 2], 0.0, atol=ATOL)
    np.testing.assert_allclose(planar, spatial[np.ix_([0, 2], [0, 1])], atol=1e-9)


@SETTINGS
@given(normal=unit_vectors(), scale=st.floats(min_value=-10.0, max_value=10.0))
def test_degenerate_velocity_never_gives_nan(normal, scale):
    for velocity in (np.zeros(3), scale * normal):
        rotation, tangent = compute_constraint_rotation(normal, velocity)
        assert_orthonormal(rotation)
        np.testing.assert_allclose(np.linalg.det(rotation), 1.0, atol=ATOL)
        np.testing.assert_allclose(rotation[2], normal, atol=0.0)
        np.testing.assert_allclose(tangent @ normal, 0.0, atol=ATOL)


@SETTINGS
@given(normal=unit_vectors(size=2), scale=st.floats(min_value=-10.0, max_value=10.0))
def test_planar_degenerate_velocity_never_gives_nan(normal, scale):
    for velocity in (np.zeros(2), scale * normal):
        rotation, _ = compute_constraint_rotation(normal, velocity)
        assert_orthonormal(rotation)
        np.testing.assert_allclose(rotation[1], normal, atol=0.0)
        # The planar fallback gives det R = +1.
        np.testing.assert_allclose(np.linalg.det(rotation), 1.0, atol=ATOL)


@SETTINGS
@given(normal=unit_vectors())
def test_fallback_tangent_is_orthogonal_unit(normal):
    tangent = fallback_tangent(normal)
    np.testing.assert_allclose(np.linalg.norm(tangent), 1.0, atol=ATOL)
    np.testing.assert_allclose(tangent @ normal, 0.0, atol=ATOL)


@SETTINGS
@given(normal=unit_vectors(size=2))
def test_planar_fallback_tangent_is_orthogonal_unit(normal):
    tangent = fallback_tangent(normal)
    np.testing.assert_allclose(np.linalg.norm(tangent), 1.0, atol=ATOL)
    np.testing.assert_allclose(tangent @ normal, 0.0, atol=ATOL)


@SETTINGS
@given(
    normal=unit_vectors(),
    velocity=velocities(),
    scale=st.floats(min_value=-10.0, max_value=10.0),
)
def test_frame_holds_last_valid_rotation(normal, velocity, scale):
    assume(np.linalg.norm(tangential_part(velocity, normal)) > 1e-3)
    frame = ConstraintFrame("xyz")
    before = frame.update(normal, velocity)
    np.testing.assert_allclose(frame.update(normal, np.zeros(3)), before, atol=ATOL)
    np.testing.assert_allclose(frame.update(normal, scale * normal), before, atol=ATOL)
    np.testing.assert_allclose(frame.update(normal, np.zeros(3)), before, atol=ATOL)


@SETTINGS
@given(normal=unit_vectors(), velocity=velocities(), direction=unit_vectors())
def test_rotation_depends_continuously_on_velocity(normal, velocity, direction):
    tangential_speed = np.linalg.norm(tangential_part(velocity, normal))
    assume(tangential_speed > 0.1)
    perturbation = 1e-6 * direction
    rotation, _ = compute_constraint_rotation(normal, velocity)
    perturbed, _ = compute_constraint_rotation(normal, velocity + perturbation)
    change = np.linalg.norm(perturbed - rotation)
    assert change <= CONTINUITY_GAIN * np.linalg.norm(perturbation) / tangential_speed


# --------------------------------------------------------- held frame paths
def max_step(rotations: list[np.ndarray]) -> float:
    return max(np.linalg.norm(b - a) for a, b in itertools.pairwise(rotations))


def test_rotation_is_continuous_as_velocity_shrinks_to_zero(paper_plane):
    normal = paper_plane.normal(np.zeros(3))
    direction = np.array([-1.0, 5.0, 0.3])
    frame = ConstraintFrame("xyz")
    # Geometric decay from 1 m/s through the threshold down to 1e-12 m/s, then 0.
    scales = [*np.geomspace(1.0, 1e-12, 400), 0.0]
    rotations = [frame.update(normal, s * direction) for s in scales]
    for rotation in rotations:
        np.testing.assert_allclose(rotation, rotations[0], atol=1e-9)


def test_rotation_is_continuous_as_velocity_turns_parallel_to_the_normal():
    normal = np.array([0.0, 0.6, 0.8])
    tangent = np.array([1.0, 0.0, 0.0])
    frame = ConstraintFrame("xyz")
    angles = np.linspace(0.0, np.pi / 2, 2001)
    rotations = [frame.update(normal, np.cos(a) * tangent + np.sin(a) * normal) for a in angles]
    for rotation in rotations:
        assert_orthonormal(rotation)
        np.testing.assert_allclose(rotation, rotations[0], atol=1e-9)


def test_rotation_is_continuous_as_velocity_turns_about_the_normal():
    normal = np.array([0.0, 0.0, 1.0])
    frame = ConstraintFrame("xyz")
    angles = np.linspace(0.0, 2 * np.pi, 2001)
    rotations = [frame.update(normal, np.array([np.cos(a), np.sin(a), 0.2])) for a in angles]
    step = angles[1] - angles[0]
    # R turns with ẋ_d: two rows each move by about the angle step.
    assert max_step(rotations) <= 2.0 * step
    np.testing.assert_allclose(rotations[-1], rotations[0], atol=1e-9)


def test_held_tangent_follows_a_slowly_turning_normal():
    frame = ConstraintFrame("xyz")
    frame.update(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    angles = np.linspace(0.0, 1.0, 501)
    normals = [np.array([np.sin(a), 0.0, np.cos(a)]) for a in angles]
    rotations = [frame.update(n, np.zeros(3)) for n in normals]
    for rotation, normal in zip(rotations, normals, strict=True):
        assert_orthonormal(rotation)
        np.testing.assert_allclose(rotation[2], normal, atol=0.0)
    assert max_step(rotations) <= 2.0 * (angles[1] - angles[0])


def test_planar_frame_holds_and_then_resets(paper_plane):
    normal_world = paper_plane.normal(np.zeros(3))
    frame = ConstraintFrame("xy")
    moving = frame.update(normal_world, np.array([0.1, -0.5]))
    # Moving down the plane: t̂ = (1, −5)/√26, the fallback's direction.
    np.testing.assert_allclose(moving[0], np.array([1.0, -5.0]) / np.sqrt(26.0), atol=ATOL)
    np.testing.assert_allclose(frame.update(normal_world, np.zeros(2)), moving, atol=ATOL)
    up = frame.update(normal_world, np.array([-0.1, 0.5]))
    np.testing.assert_allclose(up[0], -moving[0], atol=ATOL)
    np.testing.assert_allclose(frame.update(normal_world, np.zeros(2)), up, atol=ATOL)
    frame.reset()
    np.testing.assert_allclose(frame.update(normal_world, np.zeros(2)), moving, atol=ATOL)


def test_threshold_sets_when_the_velocity_counts():
    normal = np.array([0.0, 0.0, 1.0])
    frame = ConstraintFrame("xyz", min_tangential_speed=0.1)
    frame.update(normal, np.array([1.0, 0.0, 0.0]))
    slow = frame.update(normal, np.array([0.0, 0.05, 0.0]))  # below the threshold: held
    np.testing.assert_allclose(slow, np.eye(3), atol=ATOL)
    fast = frame.update(normal, np.array([0.0, 0.5, 0.0]))
    np.testing.assert_allclose(fast[0], [0.0, 1.0, 0.0], atol=ATOL)
    assert DEFAULT_MIN_TANGENTIAL_SPEED == ConstraintFrame("xyz").min_tangential_speed


# -------------------------------------------------------------- task shapes
def test_pose_task_uses_block_diagonal_rotation():
    normal = np.array([0.0, 0.6, 0.8])
    velocity = np.array([0.3, -0.1, 0.2])
    rotation, _ = compute_constraint_rotation(normal, velocity)
    full = ConstraintFrame("pose").update(normal, velocity)
    assert full.shape == (6, 6)
    np.testing.assert_allclose(full[:3, :3], rotation, atol=0.0)
    np.testing.assert_allclose(full[3:, 3:], rotation, atol=0.0)
    np.testing.assert_allclose(full[:3, 3:], 0.0, atol=0.0)
    np.testing.assert_allclose(full[3:, :3], 0.0, atol=0.0)
    np.testing.assert_allclose(expand_to_task(rotation, TaskAxes.POSE), full, atol=0.0)
    assert_orthonormal(full)


@pytest.mark.parametrize("axes", [TaskAxes.XY, TaskAxes.XYZ])
def test_expand_to_task_is_identity_for_translation(axes):
    size = axes.translation_dimension
    rotation = np.eye(size)[::-1]
    assert expand_to_task(rotation, axes) is rotation


def test_task_normal_reduces_planar_normals():
    normal = np.array([5.0, 1.0, 2.0]) / np.sqrt(30.0)
    np.testing.assert_allclose(
        task_normal(normal, TaskAxes.XY), np.array([5.0, 1.0]) / np.sqrt(26.0), atol=ATOL
    )
    assert task_normal(normal, TaskAxes.XYZ) is normal
    with pytest.raises(DegenerateSurface):
        task_normal(np.array([0.0, 0.0, 1.0]), TaskAxes.XY)


def test_negative_threshold_is_rejected():
    with pytest.raises(InvalidInput, match=r"min_tangential_speed"):
        ConstraintFrame("xyz", min_tangential_speed=-1.0)


def test_zero_threshold_still_handles_zero_velocity():
    frame = ConstraintFrame("xyz", min_tangential_speed=0.0)
    assert_orthonormal(frame.update(np.array([0.0, 0.0, 1.0]), np.zeros(3)))


def test_unknown_task_axes_raise_invalid_input():
    with pytest.raises(InvalidInput, match=r"^task_axes"):
        ConstraintFrame("rpy")


@pytest.mark.parametrize(
    ("axes", "normal", "motion"),
    [
        ("xyz", np.array([0.0, 0.0, -1.0]), np.array([0.3, 0.1, 0.0])),
        ("xy", np.array([5.0, 1.0, 0.0]) / np.sqrt(26.0), np.array([-0.2, 0.98])),
    ],
)
def test_seeded_frame_does_not_reseat_when_motion_starts(axes, normal, motion):
    seeded, unseeded = ConstraintFrame(axes), ConstraintFrame(axes)
    k = motion.shape[0]
    tangent = np.cross(normal, motion) if k == 3 else motion
    seeded.seed(tangent)
    at_rest = seeded.update(normal, np.zeros(k))
    moving = seeded.update(normal, 1e-3 * motion)
    np.testing.assert_allclose(moving, at_rest, atol=1e-9)
    jump = unseeded.update(normal, 1e-3 * motion) - unseeded.update(normal, np.zeros(k))
    assert np.abs(jump).max() < 1e-9  # held after motion, as documented
    with pytest.raises(InvalidInput, match=r"^tangent"):
        seeded.seed(np.zeros(k))


# ------------------------------------------------------------ rate Ṙ of R
RATE_FD_STEP = 1e-6
"""Time step of the central differences of R(t) [s]."""

RATE_ATOL = 1e-7
"""Tolerance of Ṙ against a central difference of R [1/s]."""

RATE_SPHERE = Sphere((0.4, -0.1, 0.3), 0.25)
"""A curved surface whose normal has a z component (planar tasks renormalise n̂_xy)."""

RATE_CYLINDER = Cylinder((0.4, -0.1, 0.0), (0.0, 0.0, 1.0), 0.25)
"""A vertical cylinder: its normal is horizontal, the planar tasks' case."""


class RateSample(NamedTuple):
    """A moving point x + t ẋ and a desired motion ẋ_d + t ẍ_d."""

    point: np.ndarray
    velocity: np.ndarray
    velocity_desired: np.ndarray
    acceleration_desired: np.ndarray


def rate_samples(seed: int, count: int = 50, planar: bool = False) -> list[RateSample]:
    """Random states near a surface; planar ones in z = 0 with (k = 2) desired motion."""
    rng = np.random.default_rng(seed)
    samples = []
    while len(samples) < count:
        point = RATE_SPHERE.center + rng.uniform(-0.6, 0.6, 3)
        velocity = rng.uniform(-1.0, 1.0, 3)
        velocity_desired = rng.uniform(-1.0, 1.0, 3)
        acceleration_desired = rng.uniform(-3.0, 3.0, 3)
        if planar:
            point[2] = velocity[2] = 0.0
            velocity_desired, acceleration_desired = velocity_desired[:2], acceleration_desired[:2]
        if np.linalg.norm(point - RATE_SPHERE.center) < 0.1:
            continue  # far from the centre and the axis, where n̂ is undefined
        samples.append(RateSample(point, velocity, velocity_desired, acceleration_desired))
    return samples


def rotation_along(
    frame: ConstraintFrame, surface: Surface, sample: RateSample, time: float
) -> np.ndarray:
    """R(n̂(x + t ẋ), ẋ_d + t ẍ_d) from the frame, without committing."""
    normal = surface.normal(sample.point + time * sample.velocity)
    velocity_desired = sample.velocity_desired + time * sample.acceleration_desired
    return frame.propose(normal, velocity_desired).rotation


def rotation_rate_by_differences(
    frame: ConstraintFrame, surface: Surface, sample: RateSample
) -> np.ndarray:
    return (
        rotation_along(frame, surface, sample, RATE_FD_STEP)
        - rotation_along(frame, surface, sample, -RATE_FD_STEP)
    ) / (2.0 * RATE_FD_STEP)


def frame_rate(frame: ConstraintFrame, surface: Surface, sample: RateSample) -> np.ndarray:
    """Ṙ from :meth:`ConstraintFrame.rate` at t = 0."""
    normal = surface.normal(sample.point)
    k = frame.task_axes.translation_dimension
    return frame.rate(
        frame.propose(normal, sample.velocity_desired).rotation,
        normal,
        surface.normal_rate(sample.point, sample.velocity),
        sample.velocity_desired[:k],
        sample.acceleration_desired[:k],
    )


def assert_skew_product(rotation: np.ndarray, rate: np.ndarray) -> None:
    """d/dt (R Rᵀ) = Ṙ Rᵀ + R Ṙᵀ = 0: R stays orthonormal."""
    np.testing.assert_allclose(rate @ rotation.T + rotation @ rate.T, 0.0, atol=ATOL * 10)


def test_rotation_rate_matches_differences_of_eqs_3_to_5():
    """Ṙ = d/dt R(n̂(x + t ẋ), ẋ_d + t ẍ_d) for random spatial inputs on a sphere."""
    frame = ConstraintFrame("xyz")
    for sample in rate_samples(seed=31):
        normal = RATE_SPHERE.normal(sample.point)
        # Well away from the degenerate Eq. (3).
        assert np.linalg.norm(np.cross(normal, sample.velocity_desired)) > 1e-3
        rotation, _ = compute_constraint_rotation(normal, sample.velocity_desired)
        rate = compute_constraint_rotation_rate(
            rotation,
            RATE_SPHERE.normal_rate(sample.point, sample.velocity),
            sample.velocity_desired,
            sample.acceleration_desired,
        )
        assert rate.shape == (3, 3)
        np.testing.assert_allclose(
            rate, rotation_rate_by_differences(frame, RATE_SPHERE, sample), atol=RATE_ATOL
        )
        np.testing.assert_allclose(frame_rate(frame, RATE_SPHERE, sample), rate, atol=0.0)
        assert_skew_product(rotation, rate)


def test_rotation_rate_from_the_desired_motion_alone_on_a_plane(paper_plane):
    """A flat surface and a turning ẋ_d: the rows t̂1, t̂2 turn, n̂ does not."""
    normal = paper_plane.normal(np.zeros(3))
    frame = ConstraintFrame("xyz")
    for sample in rate_samples(seed=32, count=10):
        rate = frame_rate(frame, paper_plane, sample)
        np.testing.assert_array_equal(rate[2], 0.0)
        np.testing.assert_allclose(
            rate, rotation_rate_by_differences(frame, paper_plane, sample), atol=RATE_ATOL
        )
    # A straight path on a plane (ẍ_d ∥ ẋ_d): the frame does not rotate at all.
    velocity = np.array([-0.1, 0.5, 0.2])
    rotation, _ = compute_constraint_rotation(normal, velocity)
    rate = compute_constraint_rotation_rate(rotation, np.zeros(3), velocity, 3.0 * velocity)
    np.testing.assert_allclose(rate, 0.0, atol=ATOL)


def test_rotation_rate_with_the_held_tangent_matches_differences():
    """ẋ_d = 0: the held t̂2 is re-projected, ṫ2 = −(t̂2 · ṅ) n̂; R(t) from propose with it."""
    for sample in rate_samples(seed=33, count=20):
        frame = ConstraintFrame("xyz")
        normal = RATE_SPHERE.normal(sample.point)
        frame.update(normal, sample.velocity_desired)  # hold the tangent of a past motion
        held = sample._replace(velocity_desired=np.zeros(3), acceleration_desired=np.zeros(3))
        rotation = frame.propose(normal, held.velocity_desired).rotation
        rate = frame_rate(frame, RATE_SPHERE, held)
        np.testing.assert_allclose(
            rate, rotation_rate_by_differences(frame, RATE_SPHERE, held), atol=RATE_ATOL
        )
        np.testing.assert_allclose(rate[1], -(rotation[1] @ rate[2]) * normal, atol=ATOL)
        assert_skew_product(rotation, rate)


def test_rotation_rate_below_the_threshold_uses_the_held_tangent():
    frame = ConstraintFrame("xyz", min_tangential_speed=0.05)
    point = np.array([0.4, -0.1, 0.05])
    normal, normal_rate = RATE_SPHERE.normal(point), RATE_SPHERE.normal_rate(point, [0.3, 0.2, 0])
    frame.update(normal, np.array([0.5, 0.0, 0.0]))
    slow = np.array([0.01, 0.0, 0.0])  # ‖n̂ × ẋ_d‖ = 0.01 < 0.05: Eq. (3) is degenerate
    rotation = frame.propose(normal, slow).rotation
    rate = frame.rate(rotation, normal, normal_rate, slow, np.array([0.0, 9.0, 0.0]))
    expected = frame.rate(rotation, normal, normal_rate, np.zeros(3), np.zeros(3))
    np.testing.assert_allclose(rate, expected, atol=0.0)
    np.testing.assert_allclose(rate[1], -(rotation[1] @ normal_rate) * normal, atol=ATOL)


def test_pose_task_rate_is_block_diagonal_and_matches_differences():
    frame, spatial = ConstraintFrame("pose"), ConstraintFrame("xyz")
    for sample in rate_samples(seed=34, count=10):
        rate = frame_rate(frame, RATE_SPHERE, sample)
        small = frame_rate(spatial, RATE_SPHERE, sample)
        assert rate.shape == (6, 6)
        np.testing.assert_allclose(rate[:3, :3], small, atol=0.0)
        np.testing.assert_allclose(rate[3:, 3:], small, atol=0.0)
        np.testing.assert_array_equal(rate[:3, 3:], 0.0)
        np.testing.assert_array_equal(rate[3:, :3], 0.0)
        np.testing.assert_allclose(
            rate, rotation_rate_by_differences(frame, RATE_SPHERE, sample), atol=RATE_ATOL
        )
        assert_skew_product(
            frame.propose(RATE_SPHERE.normal(sample.point), sample.velocity_desired).rotation, rate
        )


@pytest.mark.parametrize("surface", [RATE_CYLINDER, RATE_SPHERE], ids=["cylinder", "sphere"])
def test_task_normal_rate_matches_differences_of_the_task_normal(surface):
    """Planar: d/dt (n̂_xy / ‖n̂_xy‖); spatial: the world rate itself."""
    for sample in rate_samples(seed=35, count=20, planar=True):

        def planar_normal(time: float, sample: RateSample = sample) -> np.ndarray:
            normal = surface.normal(sample.point + time * sample.velocity)
            return task_normal(normal, TaskAxes.XY)

        expected = (planar_normal(RATE_FD_STEP) - planar_normal(-RATE_FD_STEP)) / (
            2.0 * RATE_FD_STEP
        )
        normal = surface.normal(sample.point)
        normal_rate = surface.normal_rate(sample.point, sample.velocity)
        rate = task_normal_rate(normal, normal_rate, TaskAxes.XY)
        assert rate.shape == (2,)
        np.testing.assert_allclose(rate, expected, atol=RATE_ATOL)
        np.testing.assert_allclose(rate @ task_normal(normal, TaskAxes.XY), 0.0, atol=ATOL)
        for axes in (TaskAxes.XYZ, TaskAxes.POSE):
            assert task_normal_rate(normal, normal_rate, axes) is normal_rate


@pytest.mark.parametrize("surface", [RATE_CYLINDER, RATE_SPHERE], ids=["cylinder", "sphere"])
def test_planar_rate_normal_row_is_the_task_normal_rate(surface):
    frame = ConstraintFrame("xy")
    for sample in rate_samples(seed=36, count=20, planar=True):
        rate = frame_rate(frame, surface, sample)
        expected = rotation_rate_by_differences(frame, surface, sample)
        assert rate.shape == (2, 2)
        np.testing.assert_allclose(rate[1], expected[1], atol=RATE_ATOL)


@pytest.mark.parametrize("surface", [RATE_CYLINDER, RATE_SPHERE], ids=["cylinder", "sphere"])
def test_planar_rotation_rate_matches_differences(surface):
    """Planar R = [t̂ n̂]ᵀ with t̂ = ±n̂⊥: Ṙ = d/dt R(n̂(x + t ẋ), ẋ_d + t ẍ_d), both signs of t̂."""
    frame = ConstraintFrame("xy")
    for sample in rate_samples(seed=37, count=20, planar=True):
        np.testing.assert_allclose(
            frame_rate(frame, surface, sample),
            rotation_rate_by_differences(frame, surface, sample),
            atol=RATE_ATOL,
        )


@pytest.mark.parametrize("tangent_sign", [1.0, -1.0])
def test_planar_rotation_rate_keeps_r_orthonormal(tangent_sign):
    """The paper's plane turned at 2 rad/s: Ṙ Rᵀ + R Ṙᵀ = 0 for t̂ = ±n̂⊥ (det R = ∓1)."""
    normal = np.array([5.0, 1.0]) / np.sqrt(26.0)
    normal_rate = 2.0 * np.array([-normal[1], normal[0]])
    velocity = tangent_sign * np.array([normal[1], -normal[0]])
    rotation, _ = compute_constraint_rotation(normal, velocity)
    rate = compute_constraint_rotation_rate(rotation, normal_rate, velocity, np.zeros(2))
    np.testing.assert_allclose(rate[0], tangent_sign * 2.0 * normal, atol=ATOL)
    assert_skew_product(rotation, rate)
