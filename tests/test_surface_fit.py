"""The surface fitted offline to a run (hic.logs.surface_fit), and when it cannot be."""

from __future__ import annotations

import math

import numpy as np
import pytest

from hic.exceptions import InvalidShape, NonFiniteInput, SurfaceNotObservable
from hic.logs.surface_fit import MIN_SAMPLES, fit_surface


def _slide(count: int, tilt_deg: float = 12.0, friction: float = 0.4, speed: float = 0.05):
    angle = math.radians(tilt_deg)
    normal = np.array([0.0, math.sin(angle), -math.cos(angle)])  # into the material
    along = np.array([1.0, 0.0, 0.0])
    base = np.array([0.3, 0.1, 0.2])
    points = np.array([base + i * 1e-3 * along for i in range(count)])
    forces = np.tile(20.0 * normal + friction * 20.0 * along, (count, 1))
    velocities = np.tile(speed * along, (count, 1))
    return points, forces, velocities, normal, base


def test_the_plane_of_a_sliding_contact_is_found_under_friction():
    points, forces, velocities, normal, base = _slide(50)
    plane = fit_surface(points, forces, velocities)
    np.testing.assert_allclose(plane.unit_normal, normal, atol=1e-12)
    assert plane.signed_distance(base) == pytest.approx(0.0, abs=1e-12)


def test_planar_samples_are_padded():
    points, forces, velocities, _, _ = _slide(20, tilt_deg=0.0)
    plane = fit_surface(points[:, [0, 2]], forces[:, [0, 2]], velocities[:, [0, 2]])
    np.testing.assert_allclose(plane.unit_normal, [0.0, -1.0, 0.0], atol=1e-12)


@pytest.mark.parametrize(
    ("change", "reason"),
    [
        ({"speed": 0.0}, "slides"),
        ({"force": 0.5}, "force"),
    ],
)
def test_no_motion_or_no_force_is_not_observable(change, reason):
    points, forces, velocities, _, _ = _slide(40, speed=change.get("speed", 0.05))
    if "force" in change:
        forces = forces * (change["force"] / 20.0) * 0.1
    with pytest.raises(SurfaceNotObservable) as info:
        fit_surface(points, forces, velocities)
    assert info.value.usable == 0 and info.value.samples == 40
    assert reason in info.value.reason


def test_too_few_sliding_samples_are_not_observable():
    points, forces, velocities, _, _ = _slide(40)
    velocities[MIN_SAMPLES - 1 :] = 0.0
    with pytest.raises(SurfaceNotObservable) as info:
        fit_surface(points, forces, velocities)
    assert info.value.usable == MIN_SAMPLES - 1


def test_bad_arrays_name_the_argument():
    points, forces, velocities, _, _ = _slide(20)
    with pytest.raises(InvalidShape) as info:
        fit_surface(points, forces[:5], velocities)
    assert info.value.argument == "forces"
    forces[3, 1] = np.nan
    with pytest.raises(NonFiniteInput) as info:
        fit_surface(points, forces, velocities)
    assert info.value.argument == "forces"
    with pytest.raises(InvalidShape):
        fit_surface(points[:, 0], forces, velocities)
