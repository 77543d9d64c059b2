"""Contact surfaces φ(x) = 0, their gradients and normals, Eqs. (1)-(2).

Sign convention (the paper's Section 4 example): φ < 0 in free space, where
the robot is, and φ > 0 inside the environment. The unit normal
``n̂ = ∇φ / ‖∇φ‖`` of Eq. (2) therefore points *into* the environment, the
direction in which the robot presses, and the contact force λ along n̂ is
positive when pushing. :meth:`Surface.signed_distance` follows the same
sign: it is the penetration depth δ when positive and minus the distance to
the surface in free space.

This is the opposite of the outward normal one usually gives for a table or
a wall. To write a plane the natural way, use :meth:`Plane.table` or
:meth:`Plane.from_point_normal`, which take the *outward* normal (out of
the material, towards the robot) and flip it::

    Plane.table(0.4)                                  # table top at z = 0.4 m
    Plane.from_point_normal((0.5, 0, 0.4), (0, 0, 1))  # the same plane
    # both: n̂ = (0, 0, −1), signed_distance < 0 above the table

All surfaces live in the 3-D world frame [m]; planar tasks use the x-y
components.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector, check_finite, check_positive
from hic.exceptions import DegenerateSurface, InvalidInput

_GRADIENT_EPS = 1e-12
_NORMAL_RATE_STEP = 1e-6
"""Step of the numerical dn̂/dt of :meth:`Surface.normal_rate` [m]."""


class Surface(abc.ABC):
    """An implicit contact surface φ(x) = 0 in the world frame, Eq. (1)."""

    flat: bool = False
    """True if the normal is the same everywhere (dn̂/dt = 0): lets the
    controller skip the rotating-frame terms when they are exactly zero."""

    @abc.abstractmethod
    def phi(self, point: np.ndarray) -> float:
        """Value of φ at ``point``, shape (3,) [m]; Eq. (1)."""

    @abc.abstractmethod
    def gradient(self, point: np.ndarray) -> np.ndarray:
        """Gradient ∇φ at ``point``, shape (3,)."""

    def _gradient_and_norm(self, point: np.ndarray) -> tuple[np.ndarray, float]:
        """∇φ and ‖∇φ‖ at ``point``; raises where the normal of Eq. (2) is undefined."""
        gradient = self.gradient(point)
        norm = float(np.linalg.norm(gradient))
        if not np.isfinite(norm) or norm < _GRADIENT_EPS:
            raise DegenerateSurface(np.asarray(point, dtype=float).tolist(), norm)
        return gradient, norm

    def signed_distance(self, point: np.ndarray) -> float:
        """Signed distance to the surface [m]: > 0 inside the environment.

        The base implementation is the first-order estimate φ / ‖∇φ‖, exact
        for planes; subclasses with a closed form override it.

        Raises:
            DegenerateSurface: If ‖∇φ‖ vanishes at ``point``.
        """
        return self.phi(point) / self._gradient_and_norm(point)[1]

    def normal(self, point: np.ndarray) -> np.ndarray:
        """Unit normal ``n̂ = ∇φ / ‖∇φ‖`` of Eq. (2), into the environment.

        Args:
            point: World position, shape (3,) [m].

        Returns:
            Unit vector, shape (3,).

        Raises:
            DegenerateSurface: If ‖∇φ‖ vanishes at ``point``.
        """
        gradient, norm = self._gradient_and_norm(point)
        return gradient / norm

    def normal_rate(self, point: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Rate of change ``dn̂/dt`` of the unit normal of Eq. (2) at a moving point.

        ``dn̂/dt = (I − n̂ n̂ᵀ) H ẋ / ‖∇φ‖`` with H the Hessian of φ: the
        surface's curvature seen at the speed ẋ. It feeds the rotating-frame
        terms ``Ṙ`` of the constraint frame (see
        :func:`hic.control.constraint_frame.compute_constraint_rotation_rate`).

        The base implementation differentiates :meth:`normal` numerically
        along ``velocity`` (central difference over 1 µm), which
        :class:`ImplicitSurface` uses; :class:`Plane`, :class:`Sphere` and
        :class:`Cylinder` override it with the closed form.

        Args:
            point: World position, shape (3,) [m].
            velocity: World velocity of the point, shape (3,) [m/s].

        Returns:
            dn̂/dt, shape (3,) [1/s], orthogonal to n̂.

        Raises:
            DegenerateSurface: If ‖∇φ‖ vanishes near ``point``.
        """
        speed = float(np.linalg.norm(velocity))
        if speed == 0.0:
            return np.zeros(3)
        step = _NORMAL_RATE_STEP * velocity / speed
        return (self.normal(point + step) - self.normal(point - step)) * (
            speed / (2.0 * _NORMAL_RATE_STEP)
        )


class Plane(Surface):
    """The plane φ(x) = a·x + b, e.g. the paper's φ = 5x + y − 2.

    The constructor takes hic's convention: ``a`` points *into* the
    environment (φ > 0 inside). A plane known by a point on it and its
    outward normal (a table top, a wall facing the robot) is easier to write
    with :meth:`from_point_normal` or :meth:`table`.

    Args:
        normal: The coefficient vector a, shape (3,); need not be unit. It
            points into the environment.
        offset: The constant b [m times ‖a‖].

    Raises:
        InvalidInput: If ``normal`` is zero or ``offset`` is not finite.
    """

    @classmethod
    def from_point_normal(cls, point: npt.ArrayLike, outward_normal: npt.ArrayLike) -> Plane:
        """The plane through ``point`` whose material lies opposite ``outward_normal``.

        ``outward_normal`` is the normal as one usually states it: pointing
        *out of* the material, towards the robot (up for a table top). hic's
        normal n̂ of Eq. (2) is its opposite, so the plane built is
        ``φ(x) = −û·(x − p)`` with û the unit outward normal: φ is the exact
        signed distance [m], negative on the side ``outward_normal`` points
        to (free space) and positive in the material.

        Args:
            point: A point on the surface, world frame, shape (3,) [m].
            outward_normal: Direction out of the material, shape (3,); need not be unit.

        Returns:
            The plane, with unit coefficients ``a = −û``.

        Raises:
            InvalidInput: If ``outward_normal`` is zero, or either argument
                is not a finite 3-vector.
        """
        on_plane = as_vector("point", point, 3)
        outward = as_vector("outward_normal", outward_normal, 3)
        norm = float(np.linalg.norm(outward))
        if norm < _GRADIENT_EPS:
            raise InvalidInput("outward_normal", "a non-zero direction", str(outward.tolist()))
        unit = outward / norm
        # + 0.0 turns the −0.0 of negated zeros into 0.0 (a clean repr).
        return cls(-unit + 0.0, float(unit @ on_plane) + 0.0)

    @classmethod
    def table(cls, height: float) -> Plane:
        """A horizontal table top at z = ``height``, the material below it.

        The robot works above the table: ``signed_distance`` < 0 for z > height,
        > 0 below, and hic's normal n̂ = (0, 0, −1) points down into the
        table (the direction of pushing). Same as
        ``Plane.from_point_normal((0, 0, height), (0, 0, 1))``: φ = height − z.

        Args:
            height: Height of the table top in the world frame [m].

        Returns:
            The plane.

        Raises:
            InvalidInput: If ``height`` is not a finite number.
        """
        return cls.from_point_normal((0.0, 0.0, check_finite("height", height)), (0.0, 0.0, 1.0))

    def __init__(self, normal: npt.ArrayLike, offset: float) -> None:
        coefficients = as_vector("normal", normal, 3).copy()
        norm = float(np.linalg.norm(coefficients))
        if norm < _GRADIENT_EPS:
            raise InvalidInput("normal", "a non-zero coefficient vector (∇φ of Eq. (2))", "zero")
        self.coefficients = coefficients
        self.offset = check_finite("offset", offset)
        self._unit_normal = coefficients / norm
        self._norm = norm

    @property
    def gradient_norm(self) -> float:
        """‖a‖ = ‖∇φ‖, the norm of the coefficient vector (read-only)."""
        return self._norm

    @property
    def unit_normal(self) -> np.ndarray:
        """n̂ = a / ‖a‖, shape (3,) (a copy)."""
        return self._unit_normal.copy()

    def phi(self, point: np.ndarray) -> float:
        """φ = a·x + b."""
        return float(self.coefficients @ point + self.offset)

    def gradient(self, point: np.ndarray) -> np.ndarray:
        """∇φ = a, constant."""
        return self.coefficients.copy()

    def signed_distance(self, point: np.ndarray) -> float:
        """Exact signed distance (a·x + b) / ‖a‖ [m]."""
        return float(self.coefficients @ point + self.offset) / self._norm

    def normal(self, point: np.ndarray) -> np.ndarray:
        """Constant unit normal a / ‖a‖."""
        return self._unit_normal.copy()

    flat = True

    def normal_rate(self, point: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Zero: a plane's normal does not turn."""
        return np.zeros(3)

    def __repr__(self) -> str:
        return f"Plane(normal={self.coefficients.tolist()}, offset={self.offset})"


class Sphere(Surface):
    """A solid ball the robot touches from outside: φ = ρ − ‖x − c‖.

    Args:
        center: Centre c, shape (3,) [m].
        radius: Radius ρ > 0 [m].
    """

    def __init__(self, center: npt.ArrayLike, radius: float) -> None:
        self.center = as_vector("center", center, 3).copy()
        self.radius = check_positive("radius", radius)

    def phi(self, point: np.ndarray) -> float:
        """φ = ρ − ‖x − c‖ [m]."""
        return self.radius - float(np.linalg.norm(point - self.center))

    def gradient(self, point: np.ndarray) -> np.ndarray:
        """∇φ = −(x − c)/‖x − c‖, undefined (zero) at the centre."""
        offset = point - self.center
        norm = float(np.linalg.norm(offset))
        if norm < _GRADIENT_EPS:
            return np.zeros(3)
        return -offset / norm

    def signed_distance(self, point: np.ndarray) -> float:
        """Exact: ρ − ‖x − c‖ [m]."""
        return self.phi(point)

    def normal_rate(self, point: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Closed form ``dn̂/dt = −(I − n̂ n̂ᵀ) ẋ / ‖x − c‖`` [1/s].

        Raises:
            DegenerateSurface: At the centre, where n̂ is undefined.
        """
        offset = point - self.center
        distance = math.sqrt(offset @ offset)
        if distance < _GRADIENT_EPS:
            raise DegenerateSurface(np.asarray(point, dtype=float).tolist(), 0.0)
        normal = -offset / distance
        return -(velocity - (velocity @ normal) * normal) / distance

    def __repr__(self) -> str:
        return f"Sphere(center={self.center.tolist()}, radius={self.radius})"


class Cylinder(Surface):
    """An infinite solid cylinder touched from outside: φ = ρ − dist(x, axis).

    Args:
        point: A point on the axis, shape (3,) [m].
        axis: Axis direction, shape (3,); normalised here.
        radius: Radius ρ > 0 [m].

    Raises:
        InvalidInput: If ``axis`` is zero.
    """

    def __init__(self, point: npt.ArrayLike, axis: npt.ArrayLike, radius: float) -> None:
        self.point = as_vector("point", point, 3).copy()
        axis_vector = as_vector("axis", axis, 3)
        norm = float(np.linalg.norm(axis_vector))
        if norm < _GRADIENT_EPS:
            raise InvalidInput("axis", "a non-zero direction", str(axis_vector.tolist()))
        self.axis = axis_vector / norm
        self.radius = check_positive("radius", radius)

    def _radial(self, point: np.ndarray) -> np.ndarray:
        offset = point - self.point
        return offset - (offset @ self.axis) * self.axis

    def phi(self, point: np.ndarray) -> float:
        """φ = ρ − ‖radial offset‖ [m]."""
        return self.radius - float(np.linalg.norm(self._radial(point)))

    def gradient(self, point: np.ndarray) -> np.ndarray:
        """∇φ = −radial / ‖radial‖, zero on the axis."""
        radial = self._radial(point)
        norm = float(np.linalg.norm(radial))
        if norm < _GRADIENT_EPS:
            return np.zeros(3)
        return -radial / norm

    def signed_distance(self, point: np.ndarray) -> float:
        """Exact: ρ − distance to the axis [m]."""
        return self.phi(point)

    def normal_rate(self, point: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Closed form ``dn̂/dt = −(I − n̂ n̂ᵀ)(I − â âᵀ) ẋ / d`` [1/s], d the distance to the axis.

        Raises:
            DegenerateSurface: On the axis, where n̂ is undefined.
        """
        radial = self._radial(point)
        distance = math.sqrt(radial @ radial)
        if distance < _GRADIENT_EPS:
            raise DegenerateSurface(np.asarray(point, dtype=float).tolist(), 0.0)
        normal = -radial / distance
        across = velocity - (velocity @ self.axis) * self.axis
        return -(across - (across @ normal) * normal) / distance

    def __repr__(self) -> str:
        return (
            f"Cylinder(point={self.point.tolist()}, axis={self.axis.tolist()}, "
            f"radius={self.radius})"
        )


class ImplicitSurface(Surface):
    """A user-given implicit surface φ(x) = 0.

    Args:
        phi: Callable mapping a point, shape (3,) [m], to φ (float).
        gradient: Callable mapping a point to ∇φ, shape (3,); None uses
            central finite differences with step ``step``.
        step: Finite-difference step [m].

    Raises:
        InvalidInput: If ``phi`` or ``gradient`` is not callable.
    """

    def __init__(
        self,
        phi: Callable[[np.ndarray], float],
        gradient: Callable[[np.ndarray], npt.ArrayLike] | None = None,
        *,
        step: float = 1e-6,
    ) -> None:
        if not callable(phi):
            raise InvalidInput("phi", "a callable point -> float", repr(phi))
        if gradient is not None and not callable(gradient):
            raise InvalidInput("gradient", "a callable point -> (3,) array or None", repr(gradient))
        self._phi = phi
        self._gradient = gradient
        self.step = check_positive("step", step)

    def phi(self, point: np.ndarray) -> float:
        """φ(x) from the user's callable.

        Raises:
            InvalidInput: If the callable does not return a real number.
        """
        value = self._phi(point)
        try:
            return float(value)
        except (TypeError, ValueError) as err:
            raise InvalidInput("phi(point)", "a real number", repr(value)) from err

    def gradient(self, point: np.ndarray) -> np.ndarray:
        """∇φ from the user's callable or by central differences."""
        if self._gradient is not None:
            return as_vector("gradient(point)", self._gradient(point), 3)
        gradient = np.empty(3)
        for axis in range(3):
            delta = np.zeros(3)
            delta[axis] = self.step
            gradient[axis] = (self._phi(point + delta) - self._phi(point - delta)) / (
                2.0 * self.step
            )
        return gradient


__all__ = ["Cylinder", "ImplicitSurface", "Plane", "Sphere", "Surface"]
