"""Surfaces known only roughly, for the studies: the true surface, a wrong prior, the controllers.

A run with a surface error keeps the plant's surface and the path as they
are and changes only what the controller is told (``--surface-error`` of
``hic paper``, ``hic run`` and ``hic sweep``). The prior is the true
surface's tangent plane at the path's pivot (the centroid of its points,
projected onto the surface), tilted by ``tilt_deg`` about a tangent axis
through the pivot and moved ``offset_m`` into the material. Three
controllers can be compared on it (:data:`SURFACE_MODES`):

- ``"true"``: the true surface, known (the reference run);
- ``"prior"``: the prior taken as exact (what a fixed-surface controller does);
- ``"estimate"``: an :class:`~hic.model.estimated_surface.EstimatedSurface`
  on the prior, stating an uncertainty that covers the error: the tilt plus
  the largest angle of the true normals over the path from the pivot's,
  plus :data:`TILT_MARGIN_DEG`; the offset plus :data:`OFFSET_MARGIN_M`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from hic._validation import check_finite
from hic.control.constraint_frame import fallback_tangent
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.estimated_surface import MAX_TILT_UNCERTAINTY_DEG, EstimatedSurface
from hic.model.surfaces import Plane, Surface
from hic.trajectory import Trajectory

SURFACE_MODES = ("true", "prior", "estimate")
"""What the controller is told of the surface (module docstring)."""
TILT_MARGIN_DEG = 5.0
"""The stated tilt uncertainty's margin over the true tilt [deg]."""
OFFSET_MARGIN_M = 0.005
"""The stated offset uncertainty's margin over the true offset [m]."""
_PATH_SAMPLES = 401
_PROJECTION_STEPS = 20


@dataclass(frozen=True)
class SurfaceError:
    """How wrong the prior is.

    Attributes:
        tilt_deg: Rotation of the prior's normal about the tilt axis [deg]
            (right-handed), |tilt| < 80.
        offset_m: The prior lies this far into the material [m] (> 0: it
            says the surface is farther away, contact comes earlier).
    """

    tilt_deg: float = 0.0
    offset_m: float = 0.0

    def __post_init__(self) -> None:
        tilt = check_finite("tilt_deg", self.tilt_deg, InvalidParameter)
        if abs(tilt) >= MAX_TILT_UNCERTAINTY_DEG:
            raise InvalidParameter(
                "tilt_deg", f"|tilt| < {MAX_TILT_UNCERTAINTY_DEG:g} deg", repr(self.tilt_deg)
            )
        object.__setattr__(self, "tilt_deg", tilt)
        object.__setattr__(self, "offset_m", check_finite("offset_m", self.offset_m))

    @classmethod
    def parse(cls, text: str, argument: str = "--surface-error") -> SurfaceError:
        """``"TILT_DEG,OFFSET_MM"``, e.g. ``"10,20"`` (10°, 2 cm)."""
        parts = str(text).split(",")
        try:
            tilt, offset_mm = (float(part) for part in parts)
        except ValueError:
            raise InvalidInput(argument, "TILT_DEG,OFFSET_MM, e.g. 10,20", repr(text)) from None
        return cls(tilt, offset_mm * 1e-3)


def project_onto(surface: Surface, point: npt.ArrayLike) -> np.ndarray:
    """The point of ``surface`` reached from ``point`` along its normals (Newton on δ) [m]."""
    x = np.asarray(point, dtype=float).copy()
    for _ in range(_PROJECTION_STEPS):
        depth = surface.signed_distance(x)
        x = x - depth * surface.normal(x)
        if abs(depth) < 1e-12:
            break
    return x


def path_points(path: Trajectory, translation_dimension: int) -> np.ndarray:
    """Points of ``path`` (start to end, evenly in time), world, shape (N, 3) [m]."""
    start = float(getattr(path, "start_time", 0.0))
    end = float(getattr(path, "end_time", start))
    points = []
    for time in np.linspace(start, end, _PATH_SAMPLES):
        position = np.asarray(path.sample(float(time)).position, dtype=float)
        if translation_dimension == 2:
            position = np.array([position[0], position[1], 0.0])
        points.append(position[:3])
    return np.array(points)


def path_centroid(points: np.ndarray) -> np.ndarray:
    """The centroid by arc length of the polyline ``points`` (N, 3) [m] (still: its first point)."""
    segments = np.linalg.norm(np.diff(points, axis=0), axis=1)
    if segments.sum() <= 0.0:
        return points[0].copy()
    middles = 0.5 * (points[1:] + points[:-1])
    return (middles * segments[:, None]).sum(axis=0) / segments.sum()


@dataclass(frozen=True)
class RoughSurface:
    """A true surface, a path's pivot on it, and the prior a surface error makes.

    Attributes:
        true_surface: The plant's surface.
        error: The error.
        pivot: The path's centroid (by arc length) projected onto the true
            surface [m].
        prior: The tilted, moved tangent plane at the pivot.
        spread_deg: The largest angle between the true normals over the path
            and the true normal at the pivot [deg] (0 on a plane).
    """

    true_surface: Surface
    error: SurfaceError
    pivot: np.ndarray
    prior: Plane
    spread_deg: float

    @classmethod
    def of(
        cls,
        true_surface: Surface,
        path: Trajectory,
        error: SurfaceError,
        translation_dimension: int,
    ) -> RoughSurface:
        """The prior of ``error`` for ``path`` on ``true_surface`` (module docstring)."""
        points = path_points(path, translation_dimension)
        pivot = project_onto(true_surface, path_centroid(points))
        normal = true_surface.normal(pivot)
        spread = max(
            math.degrees(
                math.acos(
                    min(1.0, float(true_surface.normal(project_onto(true_surface, p)) @ normal))
                )
            )
            for p in points
        )
        if translation_dimension == 2:
            axis = np.array([0.0, 0.0, 1.0])
        else:
            direction = points[-1] - points[0]
            direction = direction - float(direction @ normal) * normal
            if np.linalg.norm(direction) < 1e-9:
                axis = fallback_tangent(normal)
            else:
                axis = np.cross(normal, direction / np.linalg.norm(direction))
        tilted = _rotate(normal, axis, math.radians(error.tilt_deg))
        point = pivot + error.offset_m * normal
        prior = Plane(tilted, -float(tilted @ point))
        return cls(true_surface, error, pivot, prior, spread)

    def controller_surface(self, mode: str) -> Surface:
        """What the controller is told in ``mode`` (:data:`SURFACE_MODES`)."""
        if mode == "true":
            return self.true_surface
        if mode == "prior":
            return self.prior
        if mode == "estimate":
            tilt = min(
                abs(self.error.tilt_deg) + self.spread_deg + TILT_MARGIN_DEG,
                MAX_TILT_UNCERTAINTY_DEG,
            )
            return EstimatedSurface(
                self.prior,
                tilt,
                abs(self.error.offset_m) + OFFSET_MARGIN_M,
                anchor=self.pivot,
            )
        raise InvalidInput("mode", f"one of {list(SURFACE_MODES)}", repr(mode))


def _rotate(vector: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """``vector`` rotated by ``angle`` [rad] about the unit ``axis`` (Rodrigues)."""
    k = axis / np.linalg.norm(axis)
    return (
        vector * math.cos(angle)
        + np.cross(k, vector) * math.sin(angle)
        + k * float(k @ vector) * (1.0 - math.cos(angle))
    )


__all__ = [
    "OFFSET_MARGIN_M",
    "SURFACE_MODES",
    "TILT_MARGIN_DEG",
    "RoughSurface",
    "SurfaceError",
    "path_centroid",
    "path_points",
    "project_onto",
]
