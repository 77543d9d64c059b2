"""Tests of hic.model.surfaces: φ, ∇φ, the normal of Eq. (2) and signed distances."""

from __future__ import annotations

import numpy as np
import pytest

from hic.exceptions import DegenerateSurface, InvalidInput, InvalidParameter
from hic.model.surfaces import Cylinder, ImplicitSurface, Plane, Sphere, Surface

ATOL = 1e-12
"""Tolerance of closed-form values."""

FD_STEP = 1e-6
"""Central finite-difference step [m]."""

FD_ATOL = 1e-8
"""Tolerance of a central difference of φ."""

IMPLICIT_FD_ATOL = 1e-8
"""Tolerance between ImplicitSurface's own finite differences and the analytic gradient."""

NORMAL_STEP = 1e-4
"""Step along n̂ used to check that φ increases into the environment [m]."""


def numeric_gradient(surface: Surface, point: np.ndarray) -> np.ndarray:
    gradient = np.empty(3)
    for axis in range(3):
        delta = np.zeros(3)
        delta[axis] = FD_STEP
        gradient[axis] = (surface.phi(point + delta) - surface.phi(point - delta)) / (2 * FD_STEP)
    return gradient


def sphere_phi(point: np.ndarray) -> float:
    return 0.3 - float(np.linalg.norm(point - np.array([0.1, -0.2, 0.5])))


def sphere_gradient(point: np.ndarray) -> np.ndarray:
    offset = point - np.array([0.1, -0.2, 0.5])
    return -offset / np.linalg.norm(offset)


SURFACES = {
    "paper_plane": Plane((5.0, 1.0, 0.0), -2.0),
    "tilted_plane": Plane((0.3, -1.2, 2.0), 0.7),
    "sphere": Sphere((0.1, -0.2, 0.5), 0.3),
    "cylinder": Cylinder((0.2, 0.1, 0.0), (1.0, 1.0, 0.5), 0.25),
    "implicit_analytic": ImplicitSurface(sphere_phi, sphere_gradient),
    "implicit_numeric": ImplicitSurface(sphere_phi),
    "implicit_paraboloid": ImplicitSurface(lambda p: p[2] - p[0] ** 2 - 0.5 * p[1] ** 2),
}


def sample_points(seed: int, count: int = 10) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-1.0, 1.0, size=(count, 3))


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_gradient_matches_finite_differences(name):
    surface = SURFACES[name]
    for point in sample_points(seed=1):
        np.testing.assert_allclose(
            surface.gradient(point), numeric_gradient(surface, point), atol=FD_ATOL
        )


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_normal_is_unit_and_points_into_the_environment(name):
    surface = SURFACES[name]
    for point in sample_points(seed=2):
        normal = surface.normal(point)
        np.testing.assert_allclose(np.linalg.norm(normal), 1.0, atol=ATOL)
        gradient = surface.gradient(point)
        np.testing.assert_allclose(normal, gradient / np.linalg.norm(gradient), atol=ATOL)
        assert surface.phi(point + NORMAL_STEP * normal) > surface.phi(point)
        assert surface.phi(point - NORMAL_STEP * normal) < surface.phi(point)


def test_paper_plane_values(paper_plane):
    root = np.sqrt(26.0)
    np.testing.assert_allclose(paper_plane.phi(np.zeros(3)), -2.0, atol=ATOL)
    np.testing.assert_allclose(paper_plane.signed_distance(np.zeros(3)), -2.0 / root, atol=ATOL)
    # (0.4, 0, 0) and (0, 2, 0) are on the surface; z does not matter.
    for point in ([0.4, 0.0, 0.0], [0.0, 2.0, 0.0], [0.3, 0.5, 7.0]):
        np.testing.assert_allclose(paper_plane.signed_distance(np.array(point)), 0.0, atol=ATOL)
    np.testing.assert_allclose(
        paper_plane.signed_distance(np.array([1.0, 0.0, 0.0])), 3.0 / root, atol=ATOL
    )
    np.testing.assert_allclose(
        paper_plane.normal(np.zeros(3)), np.array([5.0, 1.0, 0.0]) / root, atol=ATOL
    )
    np.testing.assert_allclose(paper_plane.gradient(np.zeros(3)), [5.0, 1.0, 0.0], atol=0.0)


def test_plane_signed_distance_is_exact_along_the_normal(paper_plane):
    on_surface = np.array([0.4, 0.0, 0.0])
    normal = paper_plane.normal(on_surface)
    for depth in (-0.3, -1e-3, 0.0, 2e-4, 0.05):
        point = on_surface + depth * normal
        np.testing.assert_allclose(paper_plane.signed_distance(point), depth, atol=ATOL)


def test_plane_returns_copies(paper_plane):
    normal = paper_plane.normal(np.zeros(3))
    normal[:] = 0.0
    gradient = paper_plane.gradient(np.zeros(3))
    gradient[:] = 0.0
    np.testing.assert_allclose(
        paper_plane.normal(np.zeros(3)), np.array([5.0, 1.0, 0.0]) / np.sqrt(26.0), atol=ATOL
    )
    np.testing.assert_allclose(paper_plane.gradient(np.zeros(3)), [5.0, 1.0, 0.0], atol=0.0)


def test_sphere_values():
    sphere = Sphere((1.0, 2.0, 3.0), 0.5)
    # Outside at distance 2 from the centre: signed distance −1.5.
    np.testing.assert_allclose(sphere.signed_distance(np.array([3.0, 2.0, 3.0])), -1.5, atol=ATOL)
    np.testing.assert_allclose(sphere.phi(np.array([1.0, 2.0, 3.5])), 0.0, atol=ATOL)
    # 0.1 m deep inside, below the centre.
    np.testing.assert_allclose(sphere.signed_distance(np.array([1.0, 2.0, 2.6])), 0.1, atol=ATOL)
    # The normal points to the centre (into the ball).
    np.testing.assert_allclose(sphere.normal(np.array([1.0, 2.0, 4.0])), [0, 0, -1], atol=ATOL)


def test_cylinder_values():
    cylinder = Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 2.0), 1.0)
    np.testing.assert_allclose(cylinder.axis, [0.0, 0.0, 1.0], atol=ATOL)
    # Distance to the axis is 5 for (3, 4, z), whatever z.
    for z in (-10.0, 0.0, 3.0):
        point = np.array([3.0, 4.0, z])
        np.testing.assert_allclose(cylinder.signed_distance(point), -4.0, atol=ATOL)
        np.testing.assert_allclose(cylinder.normal(point), [-0.6, -0.8, 0.0], atol=ATOL)
    np.testing.assert_allclose(cylinder.phi(np.array([0.0, 0.25, 1.0])), 0.75, atol=ATOL)


def test_implicit_sphere_with_and_without_gradient_agree():
    analytic = ImplicitSurface(sphere_phi, sphere_gradient)
    numeric = ImplicitSurface(sphere_phi)
    reference = Sphere((0.1, -0.2, 0.5), 0.3)
    for point in sample_points(seed=3):
        np.testing.assert_allclose(analytic.phi(point), reference.phi(point), atol=ATOL)
        np.testing.assert_allclose(analytic.gradient(point), reference.gradient(point), atol=ATOL)
        np.testing.assert_allclose(
            numeric.gradient(point), analytic.gradient(point), atol=IMPLICIT_FD_ATOL
        )
        np.testing.assert_allclose(
            numeric.normal(point), analytic.normal(point), atol=IMPLICIT_FD_ATOL
        )
        # φ/‖∇φ‖ is exact for a distance function with unit gradient.
        np.testing.assert_allclose(
            analytic.signed_distance(point), reference.signed_distance(point), atol=ATOL
        )


def test_implicit_plane_signed_distance_is_first_order_estimate(paper_plane):
    implicit = ImplicitSurface(lambda p: 5.0 * p[0] + p[1] - 2.0)
    for point in sample_points(seed=4):
        np.testing.assert_allclose(
            implicit.signed_distance(point), paper_plane.signed_distance(point), atol=1e-9
        )


@pytest.mark.parametrize(
    ("surface", "point"),
    [
        (Sphere((0.1, 0.2, 0.3), 0.5), np.array([0.1, 0.2, 0.3])),
        (Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5), np.array([0.0, 0.0, 0.7])),
        (Cylinder((1.0, 0.0, 0.0), (1.0, 1.0, 0.0), 0.5), np.array([3.0, 2.0, 0.0])),
        (ImplicitSurface(lambda p: float(p @ p)), np.zeros(3)),
        (ImplicitSurface(lambda p: 1.0, lambda p: np.zeros(3)), np.ones(3)),
    ],
    ids=["sphere-centre", "cylinder-axis", "cylinder-oblique-axis", "implicit-min", "flat"],
)
def test_zero_gradient_raises_degenerate_surface(surface, point):
    with pytest.raises(DegenerateSurface, match=r"gradient is zero") as info:
        surface.normal(point)
    np.testing.assert_allclose(info.value.point, point, atol=0.0)
    assert info.value.gradient_norm < 1e-9


def test_plane_with_zero_normal_raises():
    with pytest.raises(InvalidInput, match=r"^normal"):
        Plane((0.0, 0.0, 0.0), 1.0)
    with pytest.raises(InvalidInput, match=r"^offset"):
        Plane((1.0, 0.0, 0.0), float("nan"))


def test_surfaces_copy_their_arrays():
    normal, center = np.array([0.0, 0.0, 1.0]), np.array([0.0, 0.0, 0.0])
    plane, sphere = Plane(normal, 0.0), Sphere(center, 1.0)
    normal[:] = (1.0, 0.0, 0.0)
    center[:] = 5.0
    point = np.array([0.0, 0.0, 0.5])
    assert plane.phi(point) == pytest.approx(0.5)
    assert sphere.phi(point) == pytest.approx(0.5)


def test_implicit_phi_must_return_a_number():
    surface = ImplicitSurface(lambda point: np.array([1.0, 2.0]))
    with pytest.raises(InvalidInput, match=r"^phi\(point\)"):
        surface.phi(np.zeros(3))


def test_non_callable_phi_raises():
    with pytest.raises(InvalidInput, match=r"^phi"):
        ImplicitSurface(3.0)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match=r"^gradient"):
        ImplicitSurface(sphere_phi, gradient=np.zeros(3))  # type: ignore[arg-type]


def test_implicit_gradient_of_wrong_shape_raises():
    surface = ImplicitSurface(sphere_phi, lambda p: np.zeros(2))
    with pytest.raises(InvalidInput, match=r"gradient"):
        surface.gradient(np.zeros(3))


def test_invalid_construction_arguments_raise():
    with pytest.raises(InvalidInput, match=r"^normal"):
        Plane((1.0, 0.0), 0.0)
    with pytest.raises(InvalidInput, match=r"^normal"):
        Plane((np.nan, 1.0, 0.0), 0.0)
    with pytest.raises(InvalidParameter, match=r"^radius"):
        Sphere((0.0, 0.0, 0.0), 0.0)
    with pytest.raises(InvalidInput, match=r"^center"):
        Sphere((0.0, 0.0), 1.0)
    with pytest.raises(InvalidInput, match=r"^axis"):
        Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 0.0), 1.0)
    with pytest.raises(InvalidParameter, match=r"^radius"):
        Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), -1.0)
    with pytest.raises(InvalidParameter, match=r"^step"):
        ImplicitSurface(sphere_phi, step=0.0)


def sphere_gradient_or_zero(point: np.ndarray) -> np.ndarray:
    offset = point - np.array([0.1, -0.2, 0.5])
    norm = np.linalg.norm(offset)
    return np.zeros(3) if norm == 0.0 else -offset / norm


def test_implicit_signed_distance_at_zero_gradient_raises():
    surface = ImplicitSurface(sphere_phi, sphere_gradient_or_zero)
    with pytest.raises(DegenerateSurface):
        surface.signed_distance(np.array([0.1, -0.2, 0.5]))


# ------------------------------------------------------------ normal rate dn̂/dt
RATE_FD_STEP = 1e-5
"""Time step of the central difference of n̂(x + t ẋ) [s]."""

RATE_ATOL = 1e-8
"""Tolerance of a closed-form dn̂/dt against the central difference [1/s]."""

NUMERIC_RATE_ATOL = 1e-3
"""Tolerance of the numerical dn̂/dt when ∇φ itself is a finite difference [1/s]."""

NUMERIC_GRADIENT = frozenset({"implicit_numeric", "implicit_paraboloid"})
"""Surfaces of SURFACES whose ∇φ is itself a finite difference."""


def paraboloid_phi(point: np.ndarray) -> float:
    return float(point[2] - point[0] ** 2 - 0.5 * point[1] ** 2)


def paraboloid_gradient(point: np.ndarray) -> np.ndarray:
    return np.array([-2.0 * point[0], -point[1], 1.0])


PARABOLOID = ImplicitSurface(paraboloid_phi, paraboloid_gradient)
"""z = x² + y²/2 with its exact gradient: the base-class dn̂/dt is then a clean difference."""

RATE_SURFACES = {
    name: SURFACES[name] for name in sorted(SURFACES) if name not in NUMERIC_GRADIENT
} | {
    "cylinder_z": Cylinder((0.3, -0.1, 0.0), (0.0, 0.0, 1.0), 0.2),
    "paraboloid_analytic": PARABOLOID,
}


def normal_rate_by_differences(surface: Surface, point: np.ndarray, velocity: np.ndarray):
    """d/dt n̂(x + t ẋ) at t = 0 by a central difference in time."""
    return (
        surface.normal(point + RATE_FD_STEP * velocity)
        - surface.normal(point - RATE_FD_STEP * velocity)
    ) / (2.0 * RATE_FD_STEP)


def sample_velocities(seed: int, count: int = 10) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-2.0, 2.0, size=(count, 3))


@pytest.mark.parametrize("name", sorted(RATE_SURFACES))
def test_normal_rate_matches_the_derivative_of_the_normal_along_the_motion(name):
    surface = RATE_SURFACES[name]
    for point, velocity in zip(sample_points(seed=11), sample_velocities(seed=12), strict=True):
        rate = surface.normal_rate(point, velocity)
        assert rate.shape == (3,)
        np.testing.assert_allclose(
            rate, normal_rate_by_differences(surface, point, velocity), atol=RATE_ATOL
        )


@pytest.mark.parametrize(
    ("name", "reference"),
    [("implicit_numeric", SURFACES["sphere"]), ("implicit_paraboloid", PARABOLOID)],
)
def test_numerical_normal_rate_of_a_numerical_gradient_is_close(name, reference):
    """ImplicitSurface without ∇φ: two nested finite differences, still near the exact rate."""
    surface = SURFACES[name]
    for point, velocity in zip(sample_points(seed=13), sample_velocities(seed=14), strict=True):
        np.testing.assert_allclose(
            surface.normal_rate(point, velocity),
            reference.normal_rate(point, velocity),
            atol=NUMERIC_RATE_ATOL,
        )


def test_numerical_normal_rate_matches_the_hessian_formula():
    """Base-class dn̂/dt = (I − n̂ n̂ᵀ) H ẋ / ‖∇φ‖ on the paraboloid z = x² + y²/2."""
    surface = PARABOLOID
    hessian = np.diag([-2.0, -1.0, 0.0])
    for point, velocity in zip(sample_points(seed=15), sample_velocities(seed=16), strict=True):
        gradient = surface.gradient(point)
        normal = gradient / np.linalg.norm(gradient)
        projector = np.eye(3) - np.outer(normal, normal)
        expected = projector @ hessian @ velocity / np.linalg.norm(gradient)
        np.testing.assert_allclose(surface.normal_rate(point, velocity), expected, atol=RATE_ATOL)


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_normal_rate_is_orthogonal_to_the_normal_and_linear_in_the_velocity(name):
    surface = SURFACES[name]
    tolerance = NUMERIC_RATE_ATOL if name in NUMERIC_GRADIENT else RATE_ATOL
    for point, velocity in zip(sample_points(seed=17), sample_velocities(seed=18), strict=True):
        rate = surface.normal_rate(point, velocity)
        np.testing.assert_allclose(rate @ surface.normal(point), 0.0, atol=tolerance)
        np.testing.assert_allclose(
            surface.normal_rate(point, -3.0 * velocity), -3.0 * rate, atol=3.0 * tolerance
        )


@pytest.mark.parametrize("name", sorted(SURFACES))
def test_normal_rate_at_rest_is_zero(name):
    surface = SURFACES[name]
    for point in sample_points(seed=19, count=3):
        np.testing.assert_array_equal(surface.normal_rate(point, np.zeros(3)), np.zeros(3))


def test_closed_form_normal_rates_by_hand():
    # Sphere of radius 0.5 at the origin, touched at its top, moving at 2 m/s along x:
    # n̂ = (0, 0, -1) turns about y at v/ρ = 4 rad/s, its rate is (-4, 0, 0).
    sphere = Sphere((0.0, 0.0, 0.0), 0.5)
    np.testing.assert_allclose(
        sphere.normal_rate(np.array([0.0, 0.0, 0.5]), np.array([2.0, 0.0, 0.0])),
        [-4.0, 0.0, 0.0],
        atol=ATOL,
    )
    # Moving radially or along a cylinder's axis does not turn the normal.
    np.testing.assert_allclose(
        sphere.normal_rate(np.array([0.0, 0.0, 0.5]), np.array([0.0, 0.0, 3.0])), 0.0, atol=ATOL
    )
    cylinder = Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 1.0)
    point = np.array([2.0, 0.0, 0.3])
    np.testing.assert_allclose(
        cylinder.normal_rate(point, np.array([0.0, 0.0, 5.0])), 0.0, atol=ATOL
    )
    # Around the axis at distance 2: n̂ = (-1, 0, 0), rate −ẏ/d along y.
    np.testing.assert_allclose(
        cylinder.normal_rate(point, np.array([0.0, 1.0, 7.0])), [0.0, -0.5, 0.0], atol=ATOL
    )
    plane = Plane((0.3, -1.2, 2.0), 0.7)
    np.testing.assert_array_equal(plane.normal_rate(point, np.array([1.0, 2.0, 3.0])), 0.0)


@pytest.mark.parametrize(
    ("surface", "point"),
    [
        (Sphere((0.1, 0.2, 0.3), 0.5), np.array([0.1, 0.2, 0.3])),
        (Cylinder((0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5), np.array([0.0, 0.0, 0.7])),
        (Cylinder((1.0, 0.0, 0.0), (1.0, 1.0, 0.0), 0.5), np.array([3.0, 2.0, 0.0])),
        (ImplicitSurface(lambda p: 1.0, lambda p: np.zeros(3)), np.ones(3)),
    ],
    ids=["sphere-centre", "cylinder-axis", "cylinder-oblique-axis", "flat"],
)
def test_normal_rate_where_the_normal_is_undefined_raises(surface, point):
    with pytest.raises(DegenerateSurface) as info:
        surface.normal_rate(point, np.array([0.1, -0.2, 0.3]))
    np.testing.assert_allclose(info.value.point, point, atol=1e-5)
