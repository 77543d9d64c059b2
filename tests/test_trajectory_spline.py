"""Tests of hic.trajectory.spline: C² waypoint splines of positions and poses."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest
from test_trajectory_orientation import FD_ATOL, FD_STEP, check_pose_derivatives

from hic.exceptions import InvalidInput, InvalidParameter, InvalidShape, NonFiniteInput
from hic.trajectory import ForceProfile, SequenceTrajectory, SplineTrajectory, approach_then

ATOL = 1e-12
"""Tolerance of closed-form values."""

SCIPY_ATOL = 1e-12
"""Agreement with SciPy's independent cubic spline."""

CONTINUITY_ATOL = 1e-8
"""Jump allowed across a knot 1e-10 s wide (position, velocity, acceleration)."""

RNG = np.random.default_rng(11)
WAYPOINTS = RNG.uniform(-0.2, 0.2, size=(6, 3)) + np.array([0.4, 0.0, 0.3])
TIMES = 0.5 + np.cumsum(RNG.uniform(0.4, 1.2, size=6))


@pytest.mark.parametrize("boundary", ["clamped", "natural"])
def test_spline_equals_scipys(boundary):
    # An independent implementation (SciPy is not a dependency of hic: skip without it).
    interpolate = pytest.importorskip("scipy.interpolate")
    spline = SplineTrajectory(WAYPOINTS, TIMES, boundary=boundary)
    reference = interpolate.CubicSpline(TIMES, WAYPOINTS, bc_type=boundary)
    for time in np.linspace(TIMES[0], TIMES[-1], 397):
        sample = spline.sample(time)
        np.testing.assert_allclose(sample.position, reference(time), atol=SCIPY_ATOL)
        np.testing.assert_allclose(sample.velocity, reference(time, 1), atol=SCIPY_ATOL)
        np.testing.assert_allclose(sample.acceleration, reference(time, 2), atol=SCIPY_ATOL)


@pytest.mark.parametrize("boundary", ["clamped", "natural", "rest"])
def test_spline_passes_through_the_waypoints_with_c2_continuity(boundary):
    spline = SplineTrajectory(WAYPOINTS, TIMES, boundary=boundary, force_normal=12.0)
    assert spline.task_dimension == 3
    assert spline.start_time == TIMES[0] and spline.end_time == TIMES[-1]
    np.testing.assert_allclose(spline.duration, TIMES[-1] - TIMES[0], atol=ATOL)
    for time, point in zip(TIMES, WAYPOINTS, strict=True):
        np.testing.assert_allclose(spline.sample(time).position, point, atol=ATOL)
        assert spline.sample(time).force_normal == 12.0
    epsilon = 1e-10
    for time in TIMES[1:-1]:
        before, after = spline.sample(time - epsilon), spline.sample(time + epsilon)
        for field in ("position", "velocity", "acceleration"):
            np.testing.assert_allclose(
                getattr(before, field), getattr(after, field), atol=CONTINUITY_ATOL
            )


@pytest.mark.parametrize("boundary", ["clamped", "natural", "rest"])
def test_spline_derivatives_match_differences(boundary):
    spline = SplineTrajectory(WAYPOINTS, TIMES, boundary=boundary)
    for time in np.linspace(TIMES[0] + 1e-3, TIMES[-1] - 1e-3, 211):
        here, plus, minus = (spline.sample(time + d) for d in (0.0, FD_STEP, -FD_STEP))
        np.testing.assert_allclose(
            here.velocity, (plus.position - minus.position) / (2 * FD_STEP), atol=FD_ATOL
        )
        np.testing.assert_allclose(
            here.acceleration, (plus.velocity - minus.velocity) / (2 * FD_STEP), atol=FD_ATOL
        )


def test_end_conditions_and_holds():
    zero = np.zeros(3)
    clamped = SplineTrajectory(WAYPOINTS, TIMES)
    rest = SplineTrajectory(WAYPOINTS, TIMES, boundary="rest")
    natural = SplineTrajectory(WAYPOINTS, TIMES, boundary="natural")
    for time in (TIMES[0], TIMES[-1]):
        np.testing.assert_array_equal(clamped.sample(time).velocity, zero)
        np.testing.assert_array_equal(rest.sample(time).velocity, zero)
        np.testing.assert_allclose(rest.sample(time).acceleration, zero, atol=1e-12)
        np.testing.assert_allclose(natural.sample(time).acceleration, zero, atol=1e-12)
    # A clamped start has an acceleration (which steps from the hold), a natural one a speed.
    assert np.linalg.norm(clamped.sample(TIMES[0]).acceleration) > 1e-3
    assert np.linalg.norm(natural.sample(TIMES[0]).velocity) > 1e-3
    for spline in (clamped, rest, natural):
        for time, point in ((-1e300, WAYPOINTS[0]), (0.0, WAYPOINTS[0]), (1e300, WAYPOINTS[-1])):
            sample = spline.sample(time)
            np.testing.assert_array_equal(sample.position, point)
            np.testing.assert_array_equal(sample.velocity, zero)
            np.testing.assert_array_equal(sample.acceleration, zero)


def test_two_waypoints():
    start, end = np.array([0.1, 0.2]), np.array([0.3, 0.0])
    clamped = SplineTrajectory([start, end], [1.0, 3.0])
    # The cubic Hermite from rest to rest: s = 3u² − 2u³.
    np.testing.assert_allclose(clamped.sample(2.0).position, (start + end) / 2, atol=ATOL)
    np.testing.assert_allclose(clamped.sample(2.0).velocity, 1.5 * (end - start) / 2.0, atol=ATOL)
    natural = SplineTrajectory([start, end], [1.0, 3.0], boundary="natural")
    np.testing.assert_allclose(natural.sample(1.7).velocity, (end - start) / 2.0, atol=ATOL)
    rest = SplineTrajectory([start, end], [1.0, 3.0], boundary="rest")
    np.testing.assert_allclose(rest.sample(3.0).position, end, atol=ATOL)
    np.testing.assert_allclose(rest.sample(2.0).position, (start + end) / 2, atol=1e-12)


def test_speed_timing_by_chord_length():
    points = np.array([[0.0, 0.0, 0.0], [0.03, 0.04, 0.0], [0.03, 0.04, 0.1]])
    spline = SplineTrajectory(points, speed=0.05, start_time=2.0)
    np.testing.assert_allclose(spline.times, [2.0, 3.0, 5.0], atol=ATOL)
    np.testing.assert_allclose(SplineTrajectory(points, speed=0.05).times, [0, 1, 3], atol=ATOL)


def _rotations(count: int, seed: int = 12) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    base = pin.exp3(rng.normal(size=3))
    return [pin.exp3(rng.uniform(-0.6, 0.6, size=3)) @ base for _ in range(count)]


@pytest.mark.parametrize("boundary", ["clamped", "natural", "rest"])
def test_spline_of_poses(boundary):
    rotations = _rotations(len(WAYPOINTS))
    spline = SplineTrajectory(WAYPOINTS, TIMES, rotations=rotations, boundary=boundary)
    assert spline.task_dimension == 6
    for time, rotation in zip(TIMES, rotations, strict=True):
        np.testing.assert_allclose(spline.sample(time).rotation, rotation, atol=1e-12)
    times = np.linspace(TIMES[0] + 1e-3, TIMES[-1] - 1e-3, 151)
    check_pose_derivatives(spline, times)
    epsilon = 1e-10
    for time in TIMES[1:-1]:  # ω and ω̇ are continuous at the knots
        before, after = spline.sample(time - epsilon), spline.sample(time + epsilon)
        np.testing.assert_allclose(before.velocity, after.velocity, atol=CONTINUITY_ATOL)
        np.testing.assert_allclose(before.acceleration, after.acceleration, atol=CONTINUITY_ATOL)
    held = spline.sample(TIMES[-1] + 5.0)
    np.testing.assert_allclose(held.rotation, rotations[-1], atol=1e-12)
    np.testing.assert_array_equal(held.velocity, np.zeros(6))


def test_two_pose_spline_is_the_geodesic():
    rotations = _rotations(2, seed=13)
    spline = SplineTrajectory(WAYPOINTS[:2], TIMES[:2], rotations=rotations)
    whole = np.linalg.norm(pin.log3(rotations[0].T @ rotations[1]))
    for time in np.linspace(TIMES[0], TIMES[1], 13):
        rotation = spline.sample(time).rotation
        from_start = np.linalg.norm(pin.log3(rotations[0].T @ rotation))
        to_end = np.linalg.norm(pin.log3(rotation.T @ rotations[1]))
        np.testing.assert_allclose(from_start + to_end, whole, atol=1e-12)


def test_splines_in_sequences_and_force_profiles():
    spline = SplineTrajectory(WAYPOINTS, TIMES, force_normal=10.0)
    sequence = approach_then(spline, [0.4, 0.0, 0.6], 1.0, start_time=TIMES[0] - 1.0)
    assert isinstance(sequence, SequenceTrajectory)
    np.testing.assert_allclose(sequence.sample(TIMES[0]).position, WAYPOINTS[0], atol=ATOL)
    profiled = ForceProfile(spline, [(TIMES[0], 0.0), (TIMES[1], 10.0)])
    np.testing.assert_allclose(profiled.sample(0.5 * (TIMES[0] + TIMES[1])).force_normal, 5.0)


@pytest.mark.parametrize(
    ("args", "kwargs", "error", "match"),
    [
        ((WAYPOINTS[:1], TIMES[:1]), {}, InvalidShape, "waypoints"),
        ((np.zeros((3, 4)), TIMES[:3]), {}, InvalidShape, "waypoints"),
        (([[0, 0], [1]], [0, 1]), {}, InvalidShape, "waypoints"),
        (([[0, 0], [1, "a"]], [0, 1]), {}, InvalidShape, r"waypoints\[1\]"),
        (([[0, 0], [1, np.nan]], [0, 1]), {}, NonFiniteInput, r"waypoints\[1\]"),
        ((WAYPOINTS, TIMES[:3]), {}, InvalidShape, "times"),
        ((WAYPOINTS, TIMES[::-1]), {}, InvalidParameter, "times"),
        ((WAYPOINTS, np.zeros(6)), {}, InvalidParameter, "times"),
        ((WAYPOINTS, [0, 1, 2, 3, 4, np.inf]), {}, NonFiniteInput, "times"),
        ((WAYPOINTS,), {}, InvalidInput, "times"),  # neither times nor speed
        ((WAYPOINTS, TIMES), {"speed": 0.1}, InvalidInput, "times"),
        ((WAYPOINTS, TIMES), {"start_time": 0.0}, InvalidInput, "start_time"),
        ((WAYPOINTS,), {"speed": 0.0}, InvalidParameter, "speed"),
        ((WAYPOINTS,), {"speed": math.nan}, InvalidParameter, "speed"),
        ((WAYPOINTS,), {"speed": 0.1, "start_time": math.inf}, InvalidInput, "start_time"),
        (([[0, 0], [0, 0], [1, 0]],), {"speed": 0.1}, InvalidParameter, "waypoints"),
        ((WAYPOINTS, TIMES), {"boundary": "periodic"}, InvalidParameter, "boundary"),
        ((WAYPOINTS, TIMES), {"boundary": ["clamped"]}, InvalidParameter, "boundary"),
        ((WAYPOINTS, TIMES), {"force_normal": -1.0}, InvalidParameter, "force_normal"),
        ((WAYPOINTS, TIMES), {"rotations": [np.eye(3)] * 5}, InvalidShape, "rotations"),
        ((WAYPOINTS, TIMES), {"rotations": np.eye(3)}, InvalidShape, "rotations"),
        ((WAYPOINTS, TIMES), {"rotations": 3}, InvalidShape, "rotations"),
        (
            (WAYPOINTS, TIMES),
            {"rotations": [np.eye(3)] * 5 + [2 * np.eye(3)]},
            InvalidInput,
            r"rotations\[5\]",
        ),
        (
            (WAYPOINTS, TIMES),
            {"rotations": [np.eye(3)] * 5 + [pin.exp3(np.array([0.0, 0.0, 3.1415]))]},
            InvalidParameter,
            r"rotations\[5\]",
        ),
        (([[0, 0], [1, 0]], [0, 1]), {"rotations": [np.eye(3)] * 2}, InvalidInput, "rotations"),
        (
            ([[0, 0], [1e308, 0], [-1e308, 0]], [0, 1e-300, 2e-300]),
            {},
            InvalidParameter,
            "waypoints",
        ),
    ],
)
def test_bad_spline_arguments_name_the_argument(args, kwargs, error, match):
    with pytest.raises(error, match=match):
        SplineTrajectory(*args, **kwargs)


def test_spline_samples_finite_values_at_any_time():
    spline = SplineTrajectory(WAYPOINTS, TIMES, rotations=_rotations(6), boundary="rest")
    for time in (-1e300, TIMES[0], *np.linspace(TIMES[0], TIMES[-1], 50), TIMES[-1], 1e300):
        sample = spline.sample(time)
        for array in (sample.position, sample.velocity, sample.acceleration, sample.rotation):
            assert np.isfinite(array).all()
    with pytest.raises(InvalidInput, match="time"):
        spline.sample(math.nan)
