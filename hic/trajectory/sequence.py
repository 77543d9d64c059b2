"""Sequences of trajectories: an approach, then a path on a surface."""

from __future__ import annotations

import bisect
import math
from collections.abc import Sequence

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector, check_finite, check_positive
from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput
from hic.model.robot import RobotModel
from hic.trajectory.base import Trajectory, _check_time
from hic.trajectory.current import current_pose
from hic.trajectory.line import LineTrajectory
from hic.trajectory.profiles import TimeProfile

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
            :class:`~hic.trajectory.spline.SplineTrajectory`,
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
    approach_rotation: npt.ArrayLike | None = None,
    profile: str | TimeProfile = "min_jerk",
    acceleration_time: float | None = None,
) -> SequenceTrajectory:
    """A straight approach to the start of ``path``, then ``path``.

    The approach is a :class:`LineTrajectory` from ``approach_from`` to the
    path's first point, from ``start_time`` to ``start_time +
    approach_duration``, with the desired force λ_d and orientation of the
    path's first sample; it rests at the path's first point until the path
    begins. With ``approach_rotation`` (pose paths) the approach turns from
    it to the path's first orientation on the same profile (a slerp).

    Args:
        path: A trajectory with ``start_time``, ``duration`` and
            ``task_dimension`` (a line, circle, spline or sequence).
        approach_from: Start point of the approach, world frame, shape (k,)
            like the path's positions [m].
        approach_duration: Travel time of the approach [s], > 0.
        start_time: Time the approach begins [s].
        approach_rotation: Start orientation of the approach, shape (3, 3),
            for a path with orientations; default the path's first one.
        profile: Time profile of the approach (see :class:`LineTrajectory`).
        acceleration_time: Ramp time of a trapezoid or S-curve approach [s].

    Returns:
        The sequence ``[approach, path]``.

    Raises:
        InvalidInput: If ``path`` is not such a trajectory or begins before
            ``start_time + approach_duration``, ``start_time`` is not finite,
            or ``approach_rotation`` is given for a path without orientation
            or is not a rotation.
        InvalidParameter: If ``approach_duration`` is not > 0, or on a bad
            ``profile`` or ``acceleration_time``.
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
    if approach_rotation is not None and first.rotation is None:
        raise InvalidInput(
            "approach_rotation", "None for a path without orientations", "a rotation"
        )
    target = np.asarray(first.position, dtype=float)
    approach = LineTrajectory(
        as_vector("approach_from", approach_from, target.shape[0]),
        target,
        approach_duration,
        start_time=start_time,
        force_normal=first.force_normal,
        rotation=first.rotation if approach_rotation is None else approach_rotation,
        end_rotation=None if approach_rotation is None else first.rotation,
        profile=profile,
        acceleration_time=acceleration_time,
    )
    return SequenceTrajectory([approach, path])


def approach_from_current(
    robot: RobotModel,
    q: npt.ArrayLike,
    path: Trajectory,
    approach_duration: float,
    *,
    start_time: float = 0.0,
    profile: str | TimeProfile = "min_jerk",
    acceleration_time: float | None = None,
) -> SequenceTrajectory:
    """:func:`approach_then` from where the arm is at ``q``: nothing steps at ``start_time``.

    The approach starts at the end-effector position at ``q`` (and, for a
    pose task, turns from the current orientation to the path's first one),
    at rest.

    Args:
        robot: The robot model; its task must match the path's dimension.
        q: Joint configuration the approach starts from, shape (nq,).
        path: See :func:`approach_then`.
        approach_duration: Travel time of the approach [s], > 0.
        start_time: Time the approach begins [s].
        profile: Time profile of the approach.
        acceleration_time: Ramp time of a trapezoid or S-curve approach [s].

    Returns:
        The sequence ``[approach, path]``.

    Raises:
        InvalidInput: If ``robot`` is not a RobotModel, or the path's
            ``task_dimension`` differs from the robot's; see :func:`approach_then`.
    """
    pose = current_pose(robot, q)
    dimension = getattr(path, "task_dimension", None)
    if dimension != robot.task_dimension:
        raise InvalidInput(
            "path",
            f"a path of task_dimension {robot.task_dimension} like the robot "
            f"(task_axes {robot.task_axes.value!r})",
            f"task_dimension {dimension!r}",
        )
    return approach_then(
        path,
        pose.position,
        approach_duration,
        start_time=start_time,
        approach_rotation=pose.rotation,
        profile=profile,
        acceleration_time=acceleration_time,
    )
