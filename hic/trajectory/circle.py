"""Circular arcs under a time profile (minimum jerk by default), e.g. circles of latitude."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hic._validation import (
    as_vector,
    check_finite,
    check_force,
    check_positive,
    check_rotation,
)
from hic.control.reference import TaskReference
from hic.exceptions import InvalidParameter
from hic.trajectory.base import Trajectory, make_reference
from hic.trajectory.profiles import TimeProfile

_PARALLEL_TOL = 1e-9
"""Smallest sine of the angle between ``reference_direction`` and the circle axis."""


def _unit_vector(name: str, value: npt.ArrayLike) -> np.ndarray:
    """``value`` as a unit vector of shape (3,); scaled first so that no norm overflows.

    Raises:
        InvalidShape: If the shape is not (3,).
        NonFiniteInput: On NaN or Inf.
        InvalidParameter: If the vector is zero.
    """
    vector = as_vector(name, value, 3)
    scale = float(np.abs(vector).max())
    if scale == 0.0:
        raise InvalidParameter(name, "a non-zero direction", str(vector.tolist()))
    vector = vector / scale
    return vector / float(np.linalg.norm(vector))


def _plane_direction(axis: np.ndarray, reference_direction: npt.ArrayLike | None) -> np.ndarray:
    """Unit vector ⟂ ``axis`` along ``reference_direction`` projected on the plane.

    Without a reference direction, the world axis least aligned with ``axis``
    is projected (its projection has a norm of at least √(2/3)).

    Raises:
        InvalidParameter: If ``reference_direction`` is zero or parallel to ``axis``.
    """
    if reference_direction is None:
        direction = np.zeros(3)
        direction[int(np.argmin(np.abs(axis)))] = 1.0
    else:
        direction = _unit_vector("reference_direction", reference_direction)
    projected = direction - (direction @ axis) * axis
    norm = float(np.linalg.norm(projected))
    if norm <= _PARALLEL_TOL:
        raise InvalidParameter(
            "reference_direction",
            f"a direction not parallel to axis {axis.tolist()}",
            str(np.asarray(reference_direction, dtype=float).tolist()),
        )
    return projected / norm


class CircleTrajectory(Trajectory):
    """A circular arc about ``axis`` with the angle timed by a profile.

    The angle is θ(t) = θ₀ + 2π·turns·s(τ), τ = (t − start_time)/duration,
    with the scaling s of the ``profile``: by default the quintic of
    :func:`quintic_time_scaling` (peak speed 1.875× the average), else a
    ``"trapezoid"`` or ``"s_curve"`` (:mod:`hic.trajectory.profiles`) at
    constant speed between two ramps of ``acceleration_time``; the point
    is p = c + r (cos θ u + sin θ w) in the world frame Σ^0, where u is the
    unit ``reference_direction`` in the plane ⟂ ``axis`` and w = axis × u.
    Positive ``turns`` run counter-clockwise seen from the tip of ``axis``.
    Before ``start_time`` and after ``start_time + duration`` the reference
    rests (velocity and acceleration exactly zero). Velocity and acceleration
    are analytic: ṗ = r θ̇ (−sin θ u + cos θ w) and
    p̈ = r θ̈ (−sin θ u + cos θ w) − r θ̇² (cos θ u + sin θ w).

    Args:
        center: Circle centre c, world frame, shape (3,) [m].
        axis: Normal of the circle's plane, world frame, shape (3,);
            normalised, must be non-zero.
        radius: Circle radius r [m], > 0.
        duration: Travel time [s], > 0.
        start_angle: θ₀, measured from u towards w [rad].
        turns: Number of turns, finite and non-zero; negative runs clockwise.
        start_time: Time the motion begins [s].
        force_normal: Desired contact force λ_d [N], in [0, 1e6]: a contact
            pushes, it cannot pull (:data:`hic._validation.MAX_FORCE`).
        rotation: Constant desired orientation, shape (3, 3); with it the
            reference is a pose reference (m = 6), else m = 3.
        reference_direction: Direction of θ = 0, world frame, shape (3,);
            projected onto the plane and normalised, must not be parallel to
            ``axis``. Default: the world axis least aligned with ``axis``.
        profile: ``"min_jerk"`` (default), ``"trapezoid"``, ``"s_curve"``
            or a :class:`~hic.trajectory.profiles.TimeProfile`.
        acceleration_time: Time of each speed ramp of a trapezoid or
            S-curve [s], up to duration/2; default duration/5. None for
            minimum jerk.

    Attributes:
        axis: Unit normal of the plane, shape (3,).
        reference_direction: Unit u, the direction of θ = 0, shape (3,).
        orthogonal_direction: Unit w = axis × u, the direction of θ = π/2, shape (3,).
    """

    def __init__(
        self,
        center: npt.ArrayLike,
        axis: npt.ArrayLike,
        radius: float,
        duration: float,
        *,
        start_angle: float = 0.0,
        turns: float = 1.0,
        start_time: float = 0.0,
        force_normal: float = 0.0,
        rotation: npt.ArrayLike | None = None,
        reference_direction: npt.ArrayLike | None = None,
        profile: str | TimeProfile = "min_jerk",
        acceleration_time: float | None = None,
    ) -> None:
        self.center = as_vector("center", center, 3).copy()
        self.axis = _unit_vector("axis", axis)
        self.radius = check_positive("radius", radius)
        self.duration = check_positive("duration", duration)
        self.start_angle = check_finite("start_angle", start_angle)
        self.turns = check_finite("turns", turns)
        if self.turns == 0.0:
            raise InvalidParameter("turns", "a finite non-zero number of turns", repr(turns))
        self.start_time = check_finite("start_time", start_time)
        self.force_normal = check_force("force_normal", force_normal)
        self.rotation = None if rotation is None else check_rotation("rotation", rotation)
        self.reference_direction = _plane_direction(self.axis, reference_direction)
        self.orthogonal_direction = np.cross(self.axis, self.reference_direction)
        self.profile = TimeProfile.make(profile, acceleration_time, self.duration)

    @classmethod
    def on_sphere(
        cls,
        center: npt.ArrayLike,
        sphere_radius: float,
        polar_angle: float,
        duration: float,
        *,
        axis: npt.ArrayLike = (0.0, 0.0, 1.0),
        depth: float = 0.0,
        start_angle: float = 0.0,
        turns: float = 1.0,
        start_time: float = 0.0,
        force_normal: float = 0.0,
        rotation: npt.ArrayLike | None = None,
        reference_direction: npt.ArrayLike | None = None,
        profile: str | TimeProfile = "min_jerk",
        acceleration_time: float | None = None,
    ) -> CircleTrajectory:
        """The circle of latitude at polar angle β on a sphere.

        Every point of the circle is at distance ``sphere_radius − depth``
        from the sphere's centre: the circle centre is
        ``center + (sphere_radius − depth) cos β axis`` and its radius
        ``(sphere_radius − depth) sin β``.

        Args:
            center: Sphere centre, world frame, shape (3,) [m].
            sphere_radius: Sphere radius [m], > 0.
            polar_angle: β, from the pole on the +``axis`` side [rad], 0 < β < π.
            duration: Travel time [s], > 0.
            axis: Polar axis of the sphere, world frame, shape (3,); normalised.
            depth: How far inside the sphere the path runs, along the radius
                [m], 0 ≤ depth < sphere_radius (a desired penetration for a
                force task on the spring environment).
            start_angle: See :class:`CircleTrajectory` [rad].
            turns: See :class:`CircleTrajectory`.
            start_time: See :class:`CircleTrajectory` [s].
            force_normal: See :class:`CircleTrajectory` [N].
            rotation: See :class:`CircleTrajectory`, shape (3, 3).
            reference_direction: See :class:`CircleTrajectory`, shape (3,).
            profile: See :class:`CircleTrajectory`.
            acceleration_time: See :class:`CircleTrajectory` [s].

        Returns:
            The circle.

        Raises:
            InvalidParameter: If ``sphere_radius``, ``polar_angle`` or
                ``depth`` is out of range, or ``axis`` is zero.
            InvalidShape: If ``center`` or ``axis`` does not have shape (3,).
            NonFiniteInput: On NaN or Inf in ``center`` or ``axis``.
        """
        sphere_center = as_vector("center", center, 3)
        unit_axis = _unit_vector("axis", axis)
        sphere_radius = check_positive("sphere_radius", sphere_radius)
        polar_angle = check_finite("polar_angle", polar_angle)
        if not 0.0 < polar_angle < math.pi:
            raise InvalidParameter("polar_angle", "an angle in (0, π) [rad]", repr(polar_angle))
        depth = check_finite("depth", depth)
        if not 0.0 <= depth < sphere_radius:
            raise InvalidParameter(
                "depth", f"a depth in [0, {sphere_radius:g}) [m] (sphere_radius)", repr(depth)
            )
        distance = sphere_radius - depth
        return cls(
            sphere_center + distance * math.cos(polar_angle) * unit_axis,
            unit_axis,
            distance * math.sin(polar_angle),
            duration,
            start_angle=start_angle,
            turns=turns,
            start_time=start_time,
            force_normal=force_normal,
            rotation=rotation,
            reference_direction=reference_direction,
            profile=profile,
            acceleration_time=acceleration_time,
        )

    @property
    def task_dimension(self) -> int:
        """M of the references produced: 3, or 6 with an orientation."""
        return 6 if self.rotation is not None else 3

    @property
    def end_time(self) -> float:
        """Time the motion ends, ``start_time + duration`` [s]."""
        return self.start_time + self.duration

    @property
    def peak_speed(self) -> float:
        """Largest speed along the arc [m/s]: arc length/duration × the profile's peak rate."""
        arc = 2.0 * math.pi * abs(self.turns) * self.radius
        return arc / self.duration * self.profile.peak_rate

    def point_at(self, angle: float) -> np.ndarray:
        """The point of the circle at angle θ, world frame, shape (3,) [m].

        Args:
            angle: θ, measured from ``reference_direction`` towards
                ``orthogonal_direction`` [rad].

        Raises:
            InvalidInput: If ``angle`` is not finite.
        """
        angle = check_finite("angle", angle)
        return self.center + self.radius * (
            math.cos(angle) * self.reference_direction + math.sin(angle) * self.orthogonal_direction
        )

    def sample(self, time: float) -> TaskReference:
        """Position, velocity and acceleration on the circle at ``time`` [s].

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        s, ds, dds = self.profile.at(time, self.start_time, self.duration)
        sweep = 2.0 * math.pi * self.turns
        angle = self.start_angle + sweep * s
        rate = sweep * ds  # θ̇ [rad/s]
        angular_acceleration = sweep * dds  # θ̈ [rad/s²]
        cos, sin = math.cos(angle), math.sin(angle)
        radial = cos * self.reference_direction + sin * self.orthogonal_direction
        tangent = cos * self.orthogonal_direction - sin * self.reference_direction
        velocity = (self.radius * rate) * tangent
        acceleration = (self.radius * angular_acceleration) * tangent - (
            self.radius * rate * rate
        ) * radial
        return make_reference(
            self.center + self.radius * radial,
            velocity,
            acceleration,
            self.force_normal,
            self.rotation,
        )
