"""Tests of hic.trajectory.profiles: trapezoid and S-curve timing beside minimum jerk."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hic.exceptions import InvalidInput, InvalidParameter
from hic.trajectory import (
    CircleTrajectory,
    LineTrajectory,
    TimeProfile,
    approach_then,
    quintic_time_scaling,
    s_curve_time_scaling,
    trapezoid_time_scaling,
)
from hic.trajectory.profiles import DEFAULT_BLEND, MIN_BLEND

ATOL = 1e-12
"""Tolerance of closed-form values."""

FD_STEP = 1e-6
"""Central-difference step in time [s]."""

FD_ATOL = 1e-6
"""Tolerance of a central difference."""

BLENDS = (0.05, 0.2, 0.37, 0.5)


def _away_from(points: list[float], grid: np.ndarray, margin: float) -> np.ndarray:
    """The grid values further than ``margin`` from every corner in ``points``."""
    return np.array([x for x in grid if min(abs(x - p) for p in points) > margin])


@pytest.mark.parametrize("scaling", [trapezoid_time_scaling, s_curve_time_scaling])
@pytest.mark.parametrize("blend", BLENDS)
def test_scalings_are_consistent_with_their_derivatives(scaling, blend):
    corners = [0.0, blend, 1.0 - blend, 1.0]
    for phase in _away_from(corners, np.linspace(0.001, 0.999, 211), 10 * FD_STEP):
        s_plus, ds_plus, _ = scaling(phase + FD_STEP, blend)
        s_minus, ds_minus, _ = scaling(phase - FD_STEP, blend)
        _, ds, dds = scaling(phase, blend)
        np.testing.assert_allclose(ds, (s_plus - s_minus) / (2 * FD_STEP), atol=FD_ATOL)
        np.testing.assert_allclose(dds, (ds_plus - ds_minus) / (2 * FD_STEP), atol=FD_ATOL)


@pytest.mark.parametrize("scaling", [trapezoid_time_scaling, s_curve_time_scaling])
@pytest.mark.parametrize("blend", BLENDS)
def test_scalings_are_continuous_and_at_rest_at_both_ends(scaling, blend):
    assert scaling(-0.1, blend) == (0.0, 0.0, 0.0)
    assert scaling(1.0, blend) == (1.0, 0.0, 0.0)
    assert scaling(1.7, blend) == (1.0, 0.0, 0.0)
    start = scaling(0.0, blend)
    assert start.s == 0.0 and start.ds == 0.0
    for corner in (blend, 1.0 - blend, 1.0):
        before, after = scaling(corner - 1e-12, blend), scaling(corner, blend)
        np.testing.assert_allclose(before.s, after.s, atol=1e-10)
        np.testing.assert_allclose(before.ds, after.ds, atol=1e-9)
    # Monotone: s never runs back.
    values = [scaling(phase, blend).s for phase in np.linspace(0.0, 1.0, 1001)]
    assert np.all(np.diff(values) >= 0.0)


@pytest.mark.parametrize("blend", BLENDS)
def test_trapezoid_peak_rate_and_steps_in_acceleration(blend):
    rate = 1.0 / (1.0 - blend)
    middle = trapezoid_time_scaling(0.5, blend)
    np.testing.assert_allclose(middle.ds, rate, atol=ATOL)
    # The acceleration is ±rate/blend on the ramps and 0 in the cruise: it steps.
    np.testing.assert_allclose(trapezoid_time_scaling(0.0, blend).dds, rate / blend, atol=ATOL)
    np.testing.assert_allclose(
        trapezoid_time_scaling(1.0 - 1e-9, blend).dds, -rate / blend, atol=ATOL
    )
    profile = TimeProfile("trapezoid", blend)
    np.testing.assert_allclose(profile.peak_rate, rate, atol=ATOL)
    np.testing.assert_allclose(profile.peak_acceleration, rate / blend, atol=ATOL)


@pytest.mark.parametrize("blend", BLENDS)
def test_s_curve_has_continuous_acceleration_and_bounded_jerk(blend):
    rate = 1.0 / (1.0 - blend)
    grid = np.linspace(0.0, 1.0 - 1e-12, 20001)
    accelerations = np.array([s_curve_time_scaling(phase, blend).dds for phase in grid])
    # Zero at the corners, at most 1.5 rate/blend, reached mid-ramp.
    for corner in (0.0, blend, 1.0 - blend):
        assert abs(s_curve_time_scaling(corner, blend).dds) < 1e-9
    np.testing.assert_allclose(np.abs(accelerations).max(), 1.5 * rate / blend, rtol=1e-6)
    np.testing.assert_allclose(
        TimeProfile("s_curve", blend).peak_acceleration, 1.5 * rate / blend, atol=ATOL
    )
    # Jerk = d(dds)/dτ bounded by 6 rate / blend² (no jump in dds anywhere).
    jerk = np.diff(accelerations) / np.diff(grid)
    assert np.abs(jerk).max() <= 6.0 * rate / blend**2 * (1.0 + 1e-3)
    np.testing.assert_allclose(s_curve_time_scaling(0.5, blend).ds, rate, atol=ATOL)


def test_min_jerk_profile_is_the_quintic():
    profile = TimeProfile()
    for phase in np.linspace(-0.2, 1.2, 29):
        assert profile.scaling(phase) == quintic_time_scaling(phase)
    np.testing.assert_allclose(profile.peak_rate, quintic_time_scaling(0.5).ds, atol=ATOL)
    peak = max(abs(quintic_time_scaling(p).dds) for p in np.linspace(0, 1, 100001))
    np.testing.assert_allclose(profile.peak_acceleration, peak, rtol=1e-8)


# Values of the min-jerk paths sampled before the time profiles were added
# (line, circle, approach + circle); the default must give them bit for bit.
BASELINE_LINE = {
    0.77: (
        [0.2049726331578125, 0.39005473368437504, 0.10397810652625],
        [0.05113650234375001, -0.10227300468750002, 0.040909201875],
        [0.3196715625, -0.639343125, 0.25573724999999997],
    ),
    2.1: (
        [0.43552000000000013, -0.07104000000000027, 0.2884160000000001],
        [0.09599999999999996, -0.19199999999999992, 0.07679999999999997],
        [-0.36, 0.72, -0.288],
    ),
}
BASELINE_CIRCLE = {
    0.77: (
        [0.5112889255337585, 0.04665469641436698, 0.18600359107568992],
        [-0.1671036367480241, 0.03709510837898366, -0.011128532513695097, 0.0, 0.0, 0.0],
        [-0.41703064327446454, -0.486016320573043, 0.14580489617191286, 0.0, 0.0, 0.0],
    ),
    2.9: (
        [0.4521844051495145, -0.014000946530723252, 0.204200283959217],
        [0.0014303843517763939, -0.004481654969772191, 0.0013444964909316575, 0.0, 0.0, 0.0],
        [-0.027163353943128354, 0.08667636977639445, -0.026002910932918337, 0.0, 0.0, 0.0],
    ),
}
BASELINE_APPROACH = {
    -0.3: (
        [0.5236690107239501, 0.028152804132327028, 0.229062558760302],
        [0.19549550875565888, -0.11357577801095851, -0.2702172665967125, 0.0, 0.0, 0.0],
        [-0.7447447952596526, 0.43266963051793705, 1.0293991108446188, 0.0, 0.0, 0.0],
    ),
}


def _baseline_paths():
    line = LineTrajectory(
        [0.2, 0.4, 0.1], [0.45, -0.1, 0.3], 2.0, start_time=0.5, force_normal=20.0
    )
    circle = CircleTrajectory(
        [0.5, 0.0, 0.2],
        [0.0, 0.3, 1.0],
        0.05,
        3.0,
        start_angle=0.3,
        turns=1.5,
        rotation=np.eye(3),
        force_normal=5.0,
    )
    approach = approach_then(circle, [0.4, 0.1, 0.4], 1.0, start_time=-1.0)
    return line, circle, approach


def test_min_jerk_paths_are_unchanged_bit_for_bit():
    line, circle, approach = _baseline_paths()
    for path, table in (
        (line, BASELINE_LINE),
        (circle, BASELINE_CIRCLE),
        (approach, BASELINE_APPROACH),
    ):
        for time, (position, velocity, acceleration) in table.items():
            reference = path.sample(time)
            np.testing.assert_array_equal(reference.position, position)
            np.testing.assert_array_equal(reference.velocity, velocity)
            np.testing.assert_array_equal(reference.acceleration, acceleration)
    assert line.profile == TimeProfile() and circle.profile == TimeProfile()


def _check_derivatives(path, times, atol=FD_ATOL):
    for time in times:
        plus, minus, here = (
            path.sample(time + FD_STEP),
            path.sample(time - FD_STEP),
            path.sample(time),
        )
        k = here.position.shape[0]
        np.testing.assert_allclose(
            here.velocity[:k], (plus.position - minus.position) / (2 * FD_STEP), atol=atol
        )
        np.testing.assert_allclose(
            here.acceleration, (plus.velocity - minus.velocity) / (2 * FD_STEP), atol=atol
        )


@pytest.mark.parametrize("profile", ["trapezoid", "s_curve"])
def test_line_and_circle_derivatives_under_the_new_profiles(profile):
    line = LineTrajectory(
        [0.1, 0.2, 0.3],
        [0.25, 0.1, 0.3],
        3.0,
        start_time=1.0,
        profile=profile,
        acceleration_time=0.4,
    )
    circle = CircleTrajectory(
        [0.4, 0.0, 0.2],
        [0.0, 0.0, 1.0],
        0.05,
        4.0,
        turns=-1.25,
        profile=profile,
        acceleration_time=1.0,
    )
    for path, ramp in ((line, 0.4), (circle, 1.0)):
        begin, end = path.start_time, path.end_time
        corners = [begin, begin + ramp, end - ramp, end]
        times = _away_from(corners, np.linspace(begin - 0.5, end + 0.5, 173), 10 * FD_STEP)
        _check_derivatives(path, times)


def test_trapezoid_line_runs_at_the_average_speed_between_its_ramps():
    # 15 cm in 3 s, 5 cm/s average: min jerk peaks at 9.375 cm/s, a trapezoid
    # with 0.3 s ramps at 0.15/2.7 = 5.56 cm/s, the default (0.6 s) at 6.25 cm/s.
    start, end = np.array([0.4, -0.075, 0.1]), np.array([0.4, 0.075, 0.1])
    min_jerk = LineTrajectory(start, end, 3.0)
    trapezoid = LineTrajectory(start, end, 3.0, profile="trapezoid", acceleration_time=0.3)
    default = LineTrajectory(start, end, 3.0, profile="trapezoid")
    np.testing.assert_allclose(min_jerk.peak_speed, 0.09375, atol=ATOL)
    np.testing.assert_allclose(trapezoid.peak_speed, 0.15 / 2.7, atol=ATOL)
    np.testing.assert_allclose(default.peak_speed, 0.0625, atol=ATOL)
    np.testing.assert_allclose(default.profile.blend, DEFAULT_BLEND, atol=0.0)
    speeds = [np.linalg.norm(trapezoid.sample(t).velocity) for t in np.linspace(0, 3, 3001)]
    np.testing.assert_allclose(max(speeds), 0.15 / 2.7, atol=1e-12)
    for t in np.linspace(0.31, 2.69, 50):  # the cruise: constant speed, no acceleration
        reference = trapezoid.sample(t)
        np.testing.assert_allclose(np.linalg.norm(reference.velocity), 0.15 / 2.7, atol=1e-12)
        np.testing.assert_allclose(reference.acceleration, np.zeros(3), atol=1e-12)
    np.testing.assert_allclose(trapezoid.sample(3.0).position, end, atol=ATOL)
    np.testing.assert_allclose(trapezoid.sample(1.5).position, (start + end) / 2, atol=ATOL)


def test_trapezoid_circle_peak_speed():
    circle = CircleTrajectory(
        [0.4, 0.0, 0.2], [0.0, 0.0, 1.0], 0.05, 6.0, profile="trapezoid", acceleration_time=0.5
    )
    expected = 2 * math.pi * 0.05 / 5.5
    np.testing.assert_allclose(circle.peak_speed, expected, atol=ATOL)
    np.testing.assert_allclose(np.linalg.norm(circle.sample(3.0).velocity), expected, atol=1e-12)
    sphere = CircleTrajectory.on_sphere(
        [0.0, 0.0, 0.0], 0.1, 1.0, 2.0, profile="s_curve", acceleration_time=0.5
    )
    assert sphere.profile == TimeProfile("s_curve", 0.25)


@pytest.mark.parametrize("profile", ["trapezoid", "s_curve"])
def test_profiles_sample_finite_values_at_any_time(profile):
    line = LineTrajectory([0.0, 0.0], [0.1, 0.0], 1.0, profile=profile, acceleration_time=1e-6)
    for time in (-1e300, -1.0, 0.0, 1e-7, 0.5, 1.0 - 1e-7, 1.0, 2.0, 1e300):
        reference = line.sample(time)
        for array in (reference.position, reference.velocity, reference.acceleration):
            assert np.isfinite(array).all()
    np.testing.assert_array_equal(line.sample(-1.0).position, [0.0, 0.0])
    np.testing.assert_array_equal(line.sample(5.0).position, [0.1, 0.0])
    np.testing.assert_array_equal(line.sample(5.0).velocity, [0.0, 0.0])


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"profile": "cubic"}, "profile"),
        ({"profile": 3}, "profile"),
        ({"profile": None}, "profile"),
        ({"acceleration_time": 0.5}, "acceleration_time"),  # min jerk has no ramps
        ({"profile": "trapezoid", "acceleration_time": 0.0}, "acceleration_time"),
        ({"profile": "trapezoid", "acceleration_time": -1.0}, "acceleration_time"),
        ({"profile": "trapezoid", "acceleration_time": 1.01}, "acceleration_time"),
        ({"profile": "s_curve", "acceleration_time": math.nan}, "acceleration_time"),
        ({"profile": "s_curve", "acceleration_time": True}, "acceleration_time"),
        ({"profile": "s_curve", "acceleration_time": "0.5"}, "acceleration_time"),
        ({"profile": "trapezoid", "acceleration_time": 1e-9}, "acceleration_time"),
        ({"profile": TimeProfile("trapezoid", 0.1), "acceleration_time": 0.2}, "acceleration_time"),
    ],
)
def test_bad_profile_arguments_name_the_argument(kwargs, match):
    with pytest.raises(InvalidParameter, match=match):
        LineTrajectory([0.0, 0.0], [0.1, 0.0], 2.0, **kwargs)
    with pytest.raises(InvalidParameter, match=match):
        CircleTrajectory([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], 0.1, 2.0, **kwargs)


@pytest.mark.parametrize(
    ("kind", "blend", "match"),
    [
        ("bang", 0.2, "profile"),
        (["trapezoid"], 0.2, "profile"),
        ("min_jerk", 0.2, "blend"),
        ("trapezoid", None, "blend"),
        ("trapezoid", 0.6, "blend"),
        ("trapezoid", MIN_BLEND / 2, "blend"),
        ("s_curve", math.inf, "blend"),
        ("s_curve", "0.2", "blend"),
    ],
)
def test_bad_time_profiles(kind, blend, match):
    with pytest.raises(InvalidParameter, match=match):
        TimeProfile(kind, blend)


def test_time_profile_is_frozen_and_usable_directly():
    profile = TimeProfile("s_curve", 0.25)
    with pytest.raises(AttributeError):
        profile.blend = 0.3
    line = LineTrajectory([0.0, 0.0], [0.2, 0.0], 2.0, profile=profile)
    np.testing.assert_allclose(line.peak_speed, 0.1 / 0.75, atol=ATOL)
    with pytest.raises(InvalidInput, match="time"):
        line.sample(math.nan)
