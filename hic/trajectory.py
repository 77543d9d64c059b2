"""Desired trajectories in task space.

Straight lines and circular arcs with minimum-jerk timing, and sequences of
them (an approach move followed by a path on a surface, for instance).
"""

from __future__ import annotations

import abc
import bisect
import math
import numbers
from collections.abc import Sequence
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector, check_finite, check_positive, check_rotation
from hic.exceptions import InvalidInput, InvalidParameter, InvalidShape
from hic.reference import TaskReference


class Trajectory(abc.ABC):
    """A desired motion and force as a function of time."""

    @abc.abstractmethod
    def sample(self, time: float) -> TaskReference:
        """The reference at ``time`` [s]."""


class TimeScaling(NamedTuple):
    """A time scaling s(τ) and its derivatives with respect to the phase τ."""

    s: float
    """Path parameter in [0, 1]."""
    ds: float
    """ds/dτ."""
    dds: float
    """d²s/dτ²."""


def quintic_time_scaling(phase: float) -> TimeScaling:
    """Minimum-jerk scaling ``s = 10τ³ − 15τ⁴ + 6τ⁵`` and its derivatives.

    Args:
        phase: τ in [0, 1] (clipped outside).

    Returns:
        ``(s, ds/dτ, d²s/dτ²)``; the derivatives vanish at both ends.
    """
    tau = min(max(phase, 0.0), 1.0)
    tau2 = tau * tau
    s = tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2)
    ds = 30.0 * tau2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return TimeScaling(s, ds, dds)


def _check_time(time: float) -> float:
    """Return ``time`` [s] after checking it is a finite real number.

    Raises:
        InvalidInput: If ``time`` is not a finite real number.
    """
    if not isinstance(time, numbers.Real) or not math.isfinite(time):
        raise InvalidInput("time", "a finite time [s]", repr(time))
    return float(time)


class LineTrajectory(Trajectory):
    """A straight line from ``start`` to ``end`` with minimum-jerk timing.

    Before ``start_time`` the reference rests at ``start``; after
    ``start_time + duration`` it rests at ``end``. The desired normal force
    is constant.

    Args:
        start: Start point, world frame, shape (k,) [m], k = 2 or 3.
        end: End point, same shape [m].
        duration: Travel time [s], > 0.
        start_time: Time the motion begins [s].
        force_normal: Desired contact force λ_d [N].
        rotation: Constant desired orientation (pose tasks), shape (3, 3).
    """

    def __init__(
        self,
        start: npt.ArrayLike,
        end: npt.ArrayLike,
        duration: float,
        *,
        start_time: float = 0.0,
        force_normal: float = 0.0,
        rotation: npt.ArrayLike | None = None,
    ) -> None:
        size = np.shape(start)[0] if np.ndim(start) == 1 else 0
        if size not in (2, 3):
            raise InvalidShape("start", "shape (2,) or (3,) [m]", f"shape {np.shape(start)}")
        self.start = as_vector("start", start, size).copy()
        self.end = as_vector("end", end, size).copy()
        self.duration = check_positive("duration", duration)
        self.start_time = check_finite("start_time", start_time)
        self.force_normal = check_finite("force_normal", force_normal)
        self.rotation = None if rotation is None else check_rotation("rotation", rotation)
        if self.rotation is not None and size != 3:
            raise InvalidInput("rotation", "None for a planar (2-D) line", "a rotation")
        self._delta = self.end - self.start

    @property
    def task_dimension(self) -> int:
        """M of the references produced: k, or 6 with an orientation."""
        return 6 if self.rotation is not None else self.start.shape[0]

    @property
    def end_time(self) -> float:
        """Time the motion ends, ``start_time + duration`` [s]."""
        return self.start_time + self.duration

    def sample(self, time: float) -> TaskReference:
        """Position, velocity and acceleration on the line at ``time`` [s].

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        phase = (_check_time(time) - self.start_time) / self.duration
        s, ds, dds = quintic_time_scaling(phase)
        if phase < 0.0 or phase > 1.0:
            ds = dds = 0.0
        position = self.start + s * self._delta
        velocity = (ds / self.duration) * self._delta
        acceleration = (dds / self.duration**2) * self._delta
        if self.rotation is not None:
            velocity = np.concatenate([velocity, np.zeros(3)])
            acceleration = np.concatenate([acceleration, np.zeros(3)])
        return TaskReference(
            position=position,
            velocity=velocity,
            acceleration=acceleration,
            force_normal=self.force_normal,
            rotation=None if self.rotation is None else self.rotation.copy(),
        )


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
    """A circular arc about ``axis`` with minimum-jerk timing of the angle.

    The angle is θ(t) = θ₀ + 2π·turns·s(τ), τ = (t − start_time)/duration,
    with the quintic scaling s of :func:`quintic_time_scaling`, and the point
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
        force_normal: Desired contact force λ_d [N].
        rotation: Constant desired orientation, shape (3, 3); with it the
            reference is a pose reference (m = 6), else m = 3.
        reference_direction: Direction of θ = 0, world frame, shape (3,);
            projected onto the plane and normalised, must not be parallel to
            ``axis``. Default: the world axis least aligned with ``axis``.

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
        self.force_normal = check_finite("force_normal", force_normal)
        self.rotation = None if rotation is None else check_rotation("rotation", rotation)
        self.reference_direction = _plane_direction(self.axis, reference_direction)
        self.orthogonal_direction = np.cross(self.axis, self.reference_direction)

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
        )

    @property
    def task_dimension(self) -> int:
        """M of the references produced: 3, or 6 with an orientation."""
        return 6 if self.rotation is not None else 3

    @property
    def end_time(self) -> float:
        """Time the motion ends, ``start_time + duration`` [s]."""
        return self.start_time + self.duration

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
        phase = (_check_time(time) - self.start_time) / self.duration
        s, ds, dds = quintic_time_scaling(phase)
        if phase < 0.0 or phase > 1.0:
            ds = dds = 0.0
        sweep = 2.0 * math.pi * self.turns
        angle = self.start_angle + sweep * s
        rate = sweep * ds / self.duration  # θ̇ [rad/s]
        angular_acceleration = sweep * dds / self.duration**2  # θ̈ [rad/s²]
        cos, sin = math.cos(angle), math.sin(angle)
        radial = cos * self.reference_direction + sin * self.orthogonal_direction
        tangent = cos * self.orthogonal_direction - sin * self.reference_direction
        position = self.center + self.radius * radial
        velocity = (self.radius * rate) * tangent
        acceleration = (self.radius * angular_acceleration) * tangent - (
            self.radius * rate * rate
        ) * radial
        if self.rotation is not None:
            velocity = np.concatenate([velocity, np.zeros(3)])
            acceleration = np.concatenate([acceleration, np.zeros(3)])
        return TaskReference(
            position=position,
            velocity=velocity,
            acceleration=acceleration,
            force_normal=self.force_normal,
            rotation=None if self.rotation is None else self.rotation.copy(),
        )


_OVERLAP_ATOL = 1e-9
"""How much a segment may start before the previous one ends [s]."""

_GAP_ATOL = 1e-6
"""Largest position jump between consecutive segments [m]."""


def _timing(name: str, trajectory: object) -> tuple[float, float]:
    """Start and end time [s] of a trajectory with ``start_time`` and ``duration``.

    Raises:
        InvalidInput: If ``trajectory`` is not a :class:`Trajectory` with a
            finite ``start_time`` and a finite ``duration`` > 0.
    """
    expected = "a Trajectory with a finite start_time and a duration > 0 [s]"
    if not isinstance(trajectory, Trajectory):
        raise InvalidInput(name, expected, type(trajectory).__name__)
    start_time = getattr(trajectory, "start_time", None)
    duration = getattr(trajectory, "duration", None)
    got = f"start_time {start_time!r}, duration {duration!r}"
    try:
        start, length = float(start_time), float(duration)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError) as err:
        raise InvalidInput(name, expected, got) from err
    if not (math.isfinite(start) and math.isfinite(length) and length > 0.0):
        raise InvalidInput(name, expected, got)
    return start, start + length


class SequenceTrajectory(Trajectory):
    """Trajectories played one after the other.

    Before the first segment ends, the first segment is sampled; afterwards
    the last segment that has started. Between two segments the previous
    one's end (rest) state holds, and after the last segment its end state.
    Each segment keeps its own desired force λ_d, which may step from one
    segment to the next; the position must not.

    Args:
        segments: Non-empty list or tuple of trajectories with ``start_time``
            [s], ``duration`` [s] and ``task_dimension`` attributes
            (:class:`LineTrajectory`, :class:`CircleTrajectory`,
            :class:`SequenceTrajectory`), in time order, not overlapping
            (by more than 1e-9 s), with one task dimension, each starting
            where the previous one ends (within 1e-6 m).

    Raises:
        InvalidInput: Naming ``segments`` or ``segments[i]`` if the list is
            empty, a segment lacks the attributes, starts before the previous
            one ends, has another task dimension, or starts away from the
            previous one's end point (the gap is given in mm).
    """

    def __init__(self, segments: Sequence[Trajectory]) -> None:
        if not isinstance(segments, (list, tuple)) or not segments:
            got = repr(segments) if isinstance(segments, (list, tuple)) else type(segments).__name__
            raise InvalidInput("segments", "a non-empty list or tuple of trajectories", got)
        times = [_timing(f"segments[{i}]", segment) for i, segment in enumerate(segments)]
        dimension = getattr(segments[0], "task_dimension", None)
        if not isinstance(dimension, int):
            raise InvalidInput("segments[0]", "a trajectory with a task_dimension", repr(dimension))
        for i, segment in enumerate(segments[1:], start=1):
            name = f"segments[{i}]"
            segment_dimension = getattr(segment, "task_dimension", None)
            if segment_dimension != dimension:
                raise InvalidInput(
                    name,
                    f"task_dimension {dimension} like segments[0]",
                    f"task_dimension {segment_dimension!r}",
                )
            previous_end = times[i - 1][1]
            if times[i][0] < previous_end - _OVERLAP_ATOL:
                raise InvalidInput(
                    name,
                    f"a start_time ≥ {previous_end:.9g} s, the end of segments[{i - 1}]",
                    f"start_time {times[i][0]:.9g} s",
                )
            end = np.asarray(segments[i - 1].sample(previous_end).position, dtype=float)
            start = np.asarray(segment.sample(times[i][0]).position, dtype=float)
            gap = float(np.linalg.norm(start - end)) if start.shape == end.shape else math.inf
            if not gap <= _GAP_ATOL:
                raise InvalidInput(
                    name,
                    f"a start within {_GAP_ATOL * 1e3:g} mm of the end of segments[{i - 1}], "
                    f"{end.tolist()} [m]",
                    f"a gap of {gap * 1e3:.6g} mm",
                )
        self.segments: tuple[Trajectory, ...] = tuple(segments)
        self._dimension = dimension
        self._starts = [start for start, _ in times]
        self._first_end = times[0][1]
        self._end = times[-1][1]

    @property
    def start_time(self) -> float:
        """Time the first segment begins [s]."""
        return self._starts[0]

    @property
    def end_time(self) -> float:
        """Time the last segment ends [s]."""
        return self._end

    @property
    def duration(self) -> float:
        """``end_time − start_time`` [s], pauses between segments included."""
        return self._end - self._starts[0]

    @property
    def task_dimension(self) -> int:
        """M of the references produced, the same for every segment."""
        return self._dimension

    def segment_index(self, time: float) -> int:
        """Index of the segment sampled at ``time`` [s].

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        time = _check_time(time)
        if time < self._first_end:
            return 0
        return bisect.bisect_right(self._starts, time) - 1

    def sample(self, time: float) -> TaskReference:
        """The reference of the segment active at ``time`` [s].

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        return self.segments[self.segment_index(time)].sample(time)


def approach_then(
    path: Trajectory,
    approach_from: npt.ArrayLike,
    approach_duration: float,
    *,
    start_time: float = 0.0,
) -> SequenceTrajectory:
    """A straight approach to the start of ``path``, then ``path``.

    The approach is a :class:`LineTrajectory` from ``approach_from`` to the
    path's first point, from ``start_time`` to ``start_time +
    approach_duration``, with the desired force λ_d and orientation of the
    path's first sample; it rests at the path's first point until the path
    begins.

    Args:
        path: A trajectory with ``start_time``, ``duration`` and
            ``task_dimension`` (a line, circle or sequence).
        approach_from: Start point of the approach, world frame, shape (k,)
            like the path's positions [m].
        approach_duration: Travel time of the approach [s], > 0.
        start_time: Time the approach begins [s].

    Returns:
        The sequence ``[approach, path]``.

    Raises:
        InvalidInput: If ``path`` is not such a trajectory or begins before
            ``start_time + approach_duration``, or ``start_time`` is not finite.
        InvalidParameter: If ``approach_duration`` is not > 0.
        InvalidShape: If ``approach_from`` does not have the shape of the
            path's positions.
        NonFiniteInput: On NaN or Inf in ``approach_from``.
    """
    path_start, _ = _timing("path", path)
    approach_duration = check_positive("approach_duration", approach_duration)
    start_time = check_finite("start_time", start_time)
    arrival = start_time + approach_duration
    if path_start < arrival - _OVERLAP_ATOL:
        raise InvalidInput(
            "path",
            f"a path beginning at or after start_time + approach_duration = {arrival:.9g} s",
            f"start_time {path_start:.9g} s",
        )
    first = path.sample(path_start)
    target = np.asarray(first.position, dtype=float)
    approach = LineTrajectory(
        as_vector("approach_from", approach_from, target.shape[0]),
        target,
        approach_duration,
        start_time=start_time,
        force_normal=first.force_normal,
        rotation=first.rotation,
    )
    return SequenceTrajectory([approach, path])


__all__ = [
    "CircleTrajectory",
    "LineTrajectory",
    "SequenceTrajectory",
    "TimeScaling",
    "Trajectory",
    "approach_then",
    "quintic_time_scaling",
]
