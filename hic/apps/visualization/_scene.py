"""Geometry helpers of the viewer: transforms, sampled surfaces, one frame's state."""

from __future__ import annotations

import math
import warnings
from typing import Any

import numpy as np
import numpy.typing as npt

from hic.exceptions import HicError, InvalidInput, InvalidShape
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface

_SURFACE_COLOR = 0x7A9CC6
_PATH_COLOR = 0xE69500
_AXIS_COLORS = (0xE03030, 0x30B030, 0x3050E0)  # t̂1 red, t̂2 green, n̂ blue
_FORCE_COLOR = 0xD02090
_Y = np.array([0.0, 1.0, 0.0])


def _transform(
    rotation: np.ndarray | None = None, translation: npt.ArrayLike = (0, 0, 0)
) -> np.ndarray:
    """Homogeneous transform, shape (4, 4), from a rotation (3, 3) and a translation [m]."""
    matrix = np.eye(4)
    if rotation is not None:
        matrix[:3, :3] = rotation
    matrix[:3, 3] = translation
    return matrix


def _rotation_y_to(direction: np.ndarray) -> np.ndarray:
    """The smallest rotation taking the y axis (MeshCat cylinders) to a unit ``direction``."""
    cosine = float(direction @ _Y)
    if cosine < -1.0 + 1e-9:
        return np.diag([1.0, -1.0, -1.0])
    x, y, z = np.cross(_Y, direction)
    skew = np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])
    return np.eye(3) + skew + skew @ skew / (1.0 + cosine)


def _embed(vector: np.ndarray) -> np.ndarray:
    """A planar (k = 2) or spatial vector as a 3-vector with z = 0 for planar ones."""
    return vector if vector.shape == (3,) else np.append(vector, 0.0)


def _as_points(name: str, points: npt.ArrayLike) -> np.ndarray:
    """Points of shape (N, 2) or (N, 3) [m] as a finite float array (N, 3), N ≥ 2."""
    try:
        array = np.asarray(points, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidShape(name, "an array of shape (N, 2) or (N, 3) [m]", repr(points)) from err
    if array.ndim != 2 or array.shape[1] not in (2, 3) or array.shape[0] < 2:
        raise InvalidShape(name, "shape (N, 2) or (N, 3) with N >= 2", f"shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise InvalidInput(name, "finite values", "NaN or Inf")
    if array.shape[1] == 2:
        array = np.column_stack([array, np.zeros(len(array))])
    return array


def _frame_indices(times: np.ndarray, fps: float) -> np.ndarray:
    """Indices of the ticks nearest to ``t0 + j / fps``, j = 0, 1, ..., ending on the last tick."""
    start, end = float(times[0]), float(times[-1])
    count = math.ceil((end - start) * fps - 1e-9) + 1
    targets = np.minimum(start + np.arange(count) / fps, end)
    after = np.searchsorted(times, targets).clip(0, len(times) - 1)
    before = (after - 1).clip(0)
    closer = np.abs(times[before] - targets) < np.abs(times[after] - targets)
    return np.where(closer, before, after)


def _sample_surface(
    surface: Surface, center: np.ndarray, half: float, count: int = 28
) -> np.ndarray:
    """Points where φ changes sign along the edges of a grid around ``center``, shape (N, 3)."""
    axis = np.linspace(-half, half, count)
    grid = center + np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1)
    values = np.array([surface.phi(point) for point in grid.reshape(-1, 3)]).reshape(grid.shape[:3])
    found = []
    for dim in range(3):
        low = [slice(None)] * 3
        high = [slice(None)] * 3
        low[dim], high[dim] = slice(None, -1), slice(1, None)
        a, b = values[tuple(low)], values[tuple(high)]
        crossing = np.isfinite(a) & np.isfinite(b) & ((a < 0.0) != (b < 0.0))
        weight = (a[crossing] / (a[crossing] - b[crossing]))[:, None]
        found.append(
            grid[tuple(low)][crossing] * (1.0 - weight) + grid[tuple(high)][crossing] * weight
        )
    return np.concatenate(found)


CAMERA_FOV_DEG = 75.0
"""Vertical field of view of MeshCat's default perspective camera [deg]."""
_FRAMING_MARGIN = 1.15
"""The camera's distance is this multiple of the distance that just fits the scene."""
_MIN_SCENE_RADIUS = 0.2
"""Smallest radius of the framed scene [m]."""


def surface_points_near(surface: Surface, center: np.ndarray, radius: float) -> np.ndarray:
    """The point of ``surface`` nearest to ``center`` when within ``2 radius``, shape (≤1, 3) [m].

    Newton steps ``x ← x − d(x) n̂(x)`` (d the signed distance) from
    ``center``: exact in one step for planes, spheres and cylinders, a
    projection for other surfaces. No point if it fails or lands far away
    (a distant surface must not zoom the camera out).
    """
    point = np.asarray(center, dtype=float).copy()
    try:
        for _ in range(5):
            step = surface.signed_distance(point) * surface.normal(point)
            point = point - step
            if float(np.linalg.norm(step)) < 1e-9:
                break
    except (HicError, ArithmeticError, TypeError, ValueError):
        return np.empty((0, 3))
    if not np.all(np.isfinite(point)) or np.linalg.norm(point - center) > 2.0 * radius:
        return np.empty((0, 3))
    return point[None, :]


def frame_scene(
    points: np.ndarray, view: np.ndarray, fov_deg: float = CAMERA_FOV_DEG
) -> tuple[np.ndarray, float, np.ndarray]:
    """Camera target and position that show every point, looking along ``-view``.

    Args:
        points: What must be seen, world frame, shape (N, 3) [m].
        view: Direction from the target to the camera, world frame, shape (3,).
        fov_deg: The camera's vertical field of view [deg].

    Returns:
        The centre of the points' bounding box (the camera target) [m], the
        radius of the sphere around it holding the box (at least 0.2 m) [m],
        and the camera position, at the distance where that sphere fits the
        field of view with a margin [m].
    """
    low, high = points.min(axis=0), points.max(axis=0)
    center = (low + high) / 2.0
    radius = max(0.5 * float(np.linalg.norm(high - low)), _MIN_SCENE_RADIUS)
    distance = _FRAMING_MARGIN * radius / math.sin(math.radians(fov_deg) / 2.0)
    eye = center + distance * view / float(np.linalg.norm(view))
    return center, radius, eye


class _Frame:
    """One drawn state: node transforms (rigid), scales and visibility, paths under /hic."""

    def __init__(self) -> None:
        self.transforms: dict[str, np.ndarray] = {}
        self.scales: dict[str, list[float]] = {}
        self.visible: dict[str, bool] = {}


# ------------------------------------------------------------------ viewer


def draw_surface(
    node: Any,
    mg: Any,
    surface: Surface,
    center: np.ndarray,
    radius: float,
    planar: bool,
) -> None:
    """Draw ``surface`` into the MeshCat ``node`` around ``center`` [m].

    Planes are a slab on the environment side φ > 0 (a low wall for planar
    tasks), spheres and cylinders solids, other surfaces points sampled on
    φ = 0 (skipped with a warning if φ fails or has no zero nearby).

    Args:
        node: The MeshCat node to draw into.
        mg: ``meshcat.geometry``.
        surface: The surface.
        center: Centre of the scene, world frame, shape (3,) [m].
        radius: Radius of the scene [m].
        planar: True for planar tasks.
    """
    size = 3.0 * radius
    material = mg.MeshPhongMaterial(color=_SURFACE_COLOR, opacity=0.55)
    if isinstance(surface, Plane):
        normal = surface.normal(center)
        foot = center - surface.signed_distance(center) * normal
        helper = np.array([0.0, 0.0, 1.0]) if abs(normal[2]) < 0.9 else np.array([1.0, 0, 0])
        first = np.cross(helper, normal)
        first /= np.linalg.norm(first)
        depth = 0.1 * size  # a slab on the environment side, φ > 0
        # For planar tasks the plane is a wall across the x-y plane: keep it low.
        height = 0.25 * size if planar else size
        node.set_object(mg.Box([size, height, depth]), material)
        basis = np.column_stack([first, np.cross(normal, first), normal])
        node.set_transform(_transform(basis, foot + normal * depth / 2))
    elif isinstance(surface, Sphere):
        node.set_object(mg.Sphere(surface.radius), material)
        node.set_transform(_transform(None, surface.center))
    elif isinstance(surface, Cylinder):
        length = max(1.0, 2.0 * radius)
        along = float((center - surface.point) @ surface.axis)
        node.set_object(mg.Cylinder(length, surface.radius), material)
        middle = surface.point + along * surface.axis
        node.set_transform(_transform(_rotation_y_to(surface.axis), middle))
    else:
        try:
            points = _sample_surface(surface, center, 0.6 * size)
        except (HicError, ArithmeticError, TypeError, ValueError) as err:
            warnings.warn(f"surface not drawn: φ failed ({err})", stacklevel=4)
            return
        if len(points) == 0:
            warnings.warn("surface not drawn: φ = 0 not found near the robot", stacklevel=4)
            return
        colors = np.tile(np.array([[0.48], [0.61], [0.78]], np.float32), len(points))
        cloud = mg.PointsGeometry(points.T.astype(np.float32), color=colors)
        node.set_object(mg.Points(cloud, mg.PointsMaterial(size=size / 150)))
        node.set_transform(np.eye(4))
