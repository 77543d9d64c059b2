"""Waypoint splines: C² paths through positions and, for pose tasks, orientations."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import (
    as_vector,
    check_finite,
    check_force,
    check_positive,
    check_rotation,
    describe,
)
from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput, InvalidParameter, InvalidShape
from hic.model.robot import RobotModel
from hic.trajectory.base import Trajectory, _check_time
from hic.trajectory.cubic import BOUNDARIES, CubicSpline
from hic.trajectory.current import current_pose
from hic.trajectory.rotation import RotationVectorCurve

MAX_ROTATION_ANGLE = math.pi - 1e-3
"""Largest angle between a waypoint's orientation and the first one's [rad]."""


def _points(name: str, value: npt.ArrayLike, minimum: int) -> np.ndarray:
    """``value`` as finite points of shape (n, k), n ≥ ``minimum``, k = 2 or 3 [m].

    Raises:
        InvalidShape: On another shape (naming ``name``), booleans or strings.
        NonFiniteInput: On NaN or Inf (naming ``name[i]``).
    """
    expected = f"shape (n, k) with n >= {minimum} points and k = 2 or 3 [m]"
    try:
        shape = np.shape(value)
    except (TypeError, ValueError) as err:  # ragged
        raise InvalidShape(name, expected, describe(value)) from err
    if len(shape) != 2 or shape[0] < minimum or shape[1] not in (2, 3):
        raise InvalidShape(name, expected, f"shape {shape}")
    rows = [as_vector(f"{name}[{i}]", row, shape[1]) for i, row in enumerate(value)]  # type: ignore[arg-type]
    return np.array(rows, dtype=float)


def _knots(times: npt.ArrayLike, count: int, after: float | None) -> np.ndarray:
    """Strictly increasing finite times of shape (count,), all > ``after`` if given [s].

    Raises:
        InvalidShape: On a wrong shape.
        NonFiniteInput: On NaN or Inf.
        InvalidParameter: If they do not increase strictly (or start too early).
    """
    knots = as_vector("times", times, count).copy()
    steps = np.diff(knots)
    if steps.size and not (steps > 0.0).all():
        i = int(np.flatnonzero(steps <= 0.0)[0]) + 1
        raise InvalidParameter(
            "times",
            "strictly increasing times [s]",
            f"times[{i}] = {knots[i]!r} after {knots[i - 1]!r}",
        )
    if after is not None and not knots[0] > after:
        raise InvalidParameter(
            "times", f"times after start_time = {after!r} [s]", f"times[0] = {knots[0]!r}"
        )
    return knots


def _rotation_vectors(
    base: np.ndarray, rotations: Sequence[npt.ArrayLike], count: int
) -> tuple[list[np.ndarray], np.ndarray]:
    """The checked ``rotations`` and their body rotation vectors log3(R₀ᵀ R_i) [rad].

    Args:
        base: R₀, a checked rotation, shape (3, 3).
        rotations: ``count`` rotations, shape (3, 3) each.
        count: How many there must be.

    Returns:
        The rotations as float arrays, and the vectors, shape (count, 3).

    Raises:
        InvalidShape: If there are not ``count`` rotations.
        InvalidInput: Naming ``rotations[i]`` if it is not a rotation matrix.
        InvalidParameter: Naming ``rotations[i]`` if it is more than
            :data:`MAX_ROTATION_ANGLE` away from ``base``.
    """
    expected = f"{count} rotations of shape (3, 3), one per waypoint"
    if not isinstance(rotations, (list, tuple, np.ndarray)):
        raise InvalidShape("rotations", expected, type(rotations).__name__)
    if len(rotations) != count:
        raise InvalidShape("rotations", expected, f"{len(rotations)} rotations")
    checked = [check_rotation(f"rotations[{i}]", rotation) for i, rotation in enumerate(rotations)]
    vectors = np.array([pin.log3(base.T @ rotation) for rotation in checked]).reshape(count, 3)
    for i, vector in enumerate(vectors):
        angle = float(np.linalg.norm(vector))
        if angle > MAX_ROTATION_ANGLE:
            raise InvalidParameter(
                f"rotations[{i}]",
                f"an orientation within {math.degrees(MAX_ROTATION_ANGLE):.2f}° of the first "
                "(the orientations are interpolated as rotation vectors about it)",
                f"{math.degrees(angle):.4g}°",
            )
    return checked, vectors


class SplineTrajectory(Trajectory):
    """A C² cubic spline through waypoints, timed at given times or by a speed.

    The position is the cubic spline through ``waypoints`` at ``times``
    (:mod:`hic.trajectory.cubic`): continuous in position, velocity and
    acceleration, sampled exactly (no differences). ``"clamped"`` ends
    (default) start and end with zero velocity, but with an acceleration,
    which steps from the hold; ``"rest"`` ends have zero velocity and zero
    acceleration (two free knots are added inside the end intervals);
    ``"natural"`` ends have zero acceleration but a velocity, so the hold
    before the start and after the end steps the velocity. Before the first
    time the reference rests at the first waypoint, after the last at the
    last. λ_d is constant.

    For pose tasks ``rotations`` gives an orientation per waypoint; the
    orientation is R(t) = R₀ exp3(ρ(t)) with ρ the cubic spline (same ends)
    of the rotation vectors ρ_i = log3(R₀ᵀ R_i) about the first orientation
    R₀, so it passes through every R_i and is C²; with two waypoints it is
    the geodesic (slerp) of :class:`~hic.trajectory.rotation.Slerp`. Its
    world-frame rates are ω = R₀ J_l(ρ) ρ̇ and ω̇ = R₀ (J̇_l ρ̇ + J_l ρ̈).

    Args:
        waypoints: Positions, world frame, shape (n, k) [m], n ≥ 2, k = 2 or 3.
        times: The time of each waypoint, strictly increasing, shape (n,)
            [s]; or None with ``speed``.
        speed: Instead of ``times``: each interval takes its chord length
            over ``speed`` [m/s], > 0, from ``start_time``. The speed of the
            spline varies about it (it starts from rest with clamped ends).
        start_time: Time of the first waypoint with ``speed`` [s] (default
            0); None with ``times`` (``times[0]`` is the start).
        boundary: ``"clamped"`` (zero end velocities), ``"rest"`` (zero
            end velocities and accelerations) or ``"natural"`` (zero end
            accelerations).
        rotations: One orientation per waypoint, shape (3, 3) each, k = 3,
            each within :data:`MAX_ROTATION_ANGLE` of the first.
        force_normal: Desired contact force λ_d [N], in [0, 1e6].

    Raises:
        InvalidShape: Naming ``waypoints``, ``times`` or ``rotations`` on a
            wrong shape.
        NonFiniteInput: On NaN or Inf.
        InvalidParameter: Naming ``times`` (not strictly increasing),
            ``speed``, ``boundary``, ``force_normal``, ``rotations[i]`` (too
            far from the first), or ``waypoints`` (repeated points with
            ``speed``, or so large that the spline overflows).
        InvalidInput: Naming ``times``/``speed`` if not exactly one is
            given, ``start_time``, or ``rotations`` for a planar path.
    """

    def __init__(
        self,
        waypoints: npt.ArrayLike,
        times: npt.ArrayLike | None = None,
        *,
        speed: float | None = None,
        start_time: float | None = None,
        boundary: str = "clamped",
        rotations: Sequence[npt.ArrayLike] | None = None,
        force_normal: float = 0.0,
    ) -> None:
        points = _points("waypoints", waypoints, 2)
        count, size = points.shape
        if (times is None) == (speed is None):
            raise InvalidInput(
                "times",
                "exactly one of times and speed",
                f"times {describe(times)}, speed {describe(speed)}",
            )
        if times is not None:
            if start_time is not None:
                raise InvalidInput(
                    "start_time",
                    "None with times (times[0] is the start time)",
                    describe(start_time),
                )
            knots = _knots(times, count, None)
        else:
            rate = check_positive("speed", speed)  # type: ignore[arg-type]
            begin = 0.0 if start_time is None else check_finite("start_time", start_time)
            chords = np.linalg.norm(np.diff(points, axis=0), axis=1)
            if not (chords > 0.0).all():
                i = int(np.flatnonzero(~(chords > 0.0))[0]) + 1
                raise InvalidParameter(
                    "waypoints",
                    "distinct consecutive waypoints to time by speed (else give times)",
                    f"waypoints[{i}] equal to waypoints[{i - 1}]",
                )
            knots = begin + np.concatenate([[0.0], np.cumsum(chords / rate)])
            if not (np.isfinite(knots).all() and (np.diff(knots) > 0.0).all()):
                raise InvalidParameter(
                    "speed", "a speed that gives finite distinct times", describe(speed)
                )
        if not isinstance(boundary, str) or boundary not in BOUNDARIES:
            raise InvalidParameter("boundary", f"one of {list(BOUNDARIES)}", describe(boundary))
        self.force_normal = check_force("force_normal", force_normal)
        self.boundary = boundary
        self.waypoints = points
        self.times = knots
        self.rotations: tuple[np.ndarray, ...] | None = None
        self._curve: RotationVectorCurve | None = None
        values = points
        if rotations is not None:
            if size != 3:
                raise InvalidInput("rotations", "None for a planar (2-D) path", "rotations")
            if not isinstance(rotations, (list, tuple, np.ndarray)) or len(rotations) != count:
                _rotation_vectors(np.eye(3), rotations, count)  # raises, naming rotations
            base = check_rotation("rotations[0]", rotations[0])
            checked, vectors = _rotation_vectors(base, rotations, count)
            self.rotations = tuple(checked)
            self._curve = RotationVectorCurve(base.copy())
            values = np.hstack([points, vectors])  # one spline: positions, then ρ
        self._spline = CubicSpline(knots, values, boundary)
        if not self._spline.is_finite():
            raise InvalidParameter(
                "waypoints", "waypoints and times whose spline is finite", "an overflow"
            )

    @classmethod
    def from_current(
        cls,
        robot: RobotModel,
        q: npt.ArrayLike,
        waypoints: npt.ArrayLike,
        times: npt.ArrayLike | None = None,
        *,
        speed: float | None = None,
        start_time: float = 0.0,
        rotations: Sequence[npt.ArrayLike] | None = None,
        force_normal: float = 0.0,
        boundary: str = "rest",
    ) -> SplineTrajectory:
        """A spline from where the arm is at ``q`` through ``waypoints``.

        The first knot is the end-effector pose at ``q`` (position in the
        robot's task coordinates, and for a pose task its orientation) at
        ``start_time``, at rest: nothing steps there (with the default
        ``"rest"`` ends not even the acceleration).

        Args:
            robot: The robot model.
            q: Joint configuration the motion starts from, shape (nq,).
            waypoints: The positions after the current one, shape (n, k)
                [m], n ≥ 1, k the robot's translational task dimension.
            times: Their times, strictly increasing and after
                ``start_time``, shape (n,) [s]; or None with ``speed``.
            speed: See :class:`SplineTrajectory` [m/s].
            start_time: Time the motion begins, at the current pose [s].
            rotations: For a pose task, the orientations at ``waypoints``,
                n of shape (3, 3); None keeps the current orientation.
            force_normal: Desired contact force λ_d [N].
            boundary: ``"rest"`` or ``"clamped"`` (``"natural"`` would step
                the velocity at the start).

        Raises:
            InvalidInput: If ``robot`` is not a RobotModel, or ``rotations``
                is given for a task without orientation.
            InvalidShape: Naming ``waypoints`` (k must match the task) or ``times``.
            InvalidParameter: As for :class:`SplineTrajectory`, with the
                indices of the arguments given here.
        """
        if not isinstance(boundary, str) or boundary not in ("rest", "clamped"):
            raise InvalidParameter(
                "boundary",
                "'rest' or 'clamped' for a path from the current pose (zero start velocity)",
                describe(boundary),
            )
        pose = current_pose(robot, q)
        k = pose.position.shape[0]
        points = _points("waypoints", waypoints, 1)
        if points.shape[1] != k:
            raise InvalidShape(
                "waypoints",
                f"shape (n, {k}) for task_axes {robot.task_axes.value!r}",
                f"shape {points.shape}",
            )
        start_time = check_finite("start_time", start_time)
        knots = None
        if times is not None:
            if speed is not None:
                raise InvalidInput("times", "exactly one of times and speed", "both")
            knots = np.concatenate([[start_time], _knots(times, points.shape[0], start_time)])
        if pose.rotation is None and rotations is not None:
            raise InvalidInput(
                "rotations",
                f"None for a robot with task_axes {robot.task_axes.value!r} (no orientation)",
                "rotations",
            )
        full_rotations = None
        if pose.rotation is not None:
            if rotations is None:
                given = [pose.rotation] * points.shape[0]
            else:  # checked here so that errors carry the indices of the caller's list
                given, _ = _rotation_vectors(pose.rotation, rotations, points.shape[0])
            full_rotations = [pose.rotation, *given]
        return cls(
            np.vstack([pose.position, points]),
            knots,
            speed=speed,
            start_time=None if knots is not None else start_time,
            rotations=full_rotations,
            force_normal=force_normal,
            boundary=boundary,
        )

    @property
    def start_time(self) -> float:
        """Time of the first waypoint [s]."""
        return float(self.times[0])

    @property
    def end_time(self) -> float:
        """Time of the last waypoint [s]."""
        return float(self.times[-1])

    @property
    def duration(self) -> float:
        """``end_time − start_time`` [s]."""
        return float(self.times[-1] - self.times[0])

    @property
    def task_dimension(self) -> int:
        """M of the references produced: k, or 6 with rotations."""
        return 6 if self.rotations is not None else self.waypoints.shape[1]

    def sample(self, time: float) -> TaskReference:
        """Position, velocity and acceleration (and orientation) at ``time`` [s].

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        value, rate, acceleration = self._spline.at(_check_time(time))
        if self._curve is None:
            return TaskReference(
                position=value,
                velocity=rate,
                acceleration=acceleration,
                force_normal=self.force_normal,
            )
        orientation = self._curve.at(value[3:], rate[3:], acceleration[3:])
        rate[3:] = orientation.angular_velocity  # [ẋ, ω], [ẍ, ω̇] in place of ρ̇, ρ̈
        acceleration[3:] = orientation.angular_acceleration
        return TaskReference(
            position=value[:3].copy(),
            velocity=rate,
            acceleration=acceleration,
            force_normal=self.force_normal,
            rotation=orientation.rotation,
        )


__all__ = ["MAX_ROTATION_ANGLE", "SplineTrajectory"]
