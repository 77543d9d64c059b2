"""Straight lines, with a time profile and, for pose tasks, a slerp of the orientation."""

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
from hic.exceptions import InvalidInput, InvalidShape
from hic.model.robot import RobotModel
from hic.trajectory.base import Trajectory, make_reference
from hic.trajectory.current import current_pose
from hic.trajectory.profiles import TimeProfile
from hic.trajectory.rotation import Slerp


class LineTrajectory(Trajectory):
    """A straight line from ``start`` to ``end`` under a time profile.

    p(t) = start + s(t) (end − start), with s of the ``profile``
    (:mod:`hic.trajectory.profiles`): minimum jerk by default (peak speed
    1.875× the average), or a ``"trapezoid"`` at constant speed between two
    ramps of ``acceleration_time`` (peak speed T/(T − t_a)× the average,
    acceleration steps at the ramps' corners), or an ``"s_curve"`` (the same
    speed, continuous acceleration, bounded jerk). Before ``start_time`` the
    reference rests at ``start``; after ``start_time + duration`` it rests at
    ``end``. The desired normal force is constant.

    For pose tasks the orientation is ``rotation``, or with ``end_rotation``
    the slerp R(t) = exp3(s(t) r) R₀, r = R₀ log3(R₀ᵀ R₁): the geodesic on
    the same profile, with world-frame ω = ṡ r and ω̇ = s̈ r.

    Args:
        start: Start point, world frame, shape (k,) [m], k = 2 or 3.
        end: End point, same shape [m].
        duration: Travel time [s], > 0.
        start_time: Time the motion begins [s].
        force_normal: Desired contact force λ_d [N], in [0, 1e6]: a contact
            pushes, it cannot pull (:data:`hic._validation.MAX_FORCE`).
        rotation: Desired orientation at the start (pose tasks, k = 3),
            shape (3, 3); constant without ``end_rotation``.
        end_rotation: Desired orientation at the end, shape (3, 3); needs
            ``rotation``.
        profile: ``"min_jerk"`` (default), ``"trapezoid"``, ``"s_curve"``
            or a :class:`~hic.trajectory.profiles.TimeProfile`.
        acceleration_time: Time of each speed ramp of a trapezoid or
            S-curve [s], up to duration/2; default duration/5. None for
            minimum jerk.

    Raises:
        InvalidShape: If ``start`` or ``end`` has the wrong shape.
        NonFiniteInput: On NaN or Inf in them.
        InvalidParameter: Naming ``duration``, ``force_normal``,
            ``profile`` or ``acceleration_time``.
        InvalidInput: Naming ``rotation`` or ``end_rotation`` if it is not a
            rotation matrix, is given for a planar line, or ``end_rotation``
            comes without ``rotation``.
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
        end_rotation: npt.ArrayLike | None = None,
        profile: str | TimeProfile = "min_jerk",
        acceleration_time: float | None = None,
    ) -> None:
        size = np.shape(start)[0] if np.ndim(start) == 1 else 0
        if size not in (2, 3):
            raise InvalidShape("start", "shape (2,) or (3,) [m]", f"shape {np.shape(start)}")
        self.start = as_vector("start", start, size).copy()
        self.end = as_vector("end", end, size).copy()
        self.duration = check_positive("duration", duration)
        self.start_time = check_finite("start_time", start_time)
        self.force_normal = check_force("force_normal", force_normal)
        self.rotation = None if rotation is None else check_rotation("rotation", rotation)
        if self.rotation is not None and size != 3:
            raise InvalidInput("rotation", "None for a planar (2-D) line", "a rotation")
        self.end_rotation = None
        self._slerp: Slerp | None = None
        if end_rotation is not None:
            if self.rotation is None:
                raise InvalidInput(
                    "end_rotation",
                    "None unless rotation (the start orientation) is given",
                    "a rotation",
                )
            self.end_rotation = check_rotation("end_rotation", end_rotation)
            self._slerp = Slerp.between(self.rotation, self.end_rotation)
        self.profile = TimeProfile.make(profile, acceleration_time, self.duration)
        self._delta = self.end - self.start

    @classmethod
    def from_current(
        cls,
        robot: RobotModel,
        q: npt.ArrayLike,
        end: npt.ArrayLike,
        duration: float,
        *,
        end_rotation: npt.ArrayLike | None = None,
        start_time: float = 0.0,
        force_normal: float = 0.0,
        profile: str | TimeProfile = "min_jerk",
        acceleration_time: float | None = None,
    ) -> LineTrajectory:
        """A line from where the arm is at ``q``, at rest: nothing steps at ``start_time``.

        The start is the end-effector position at ``q`` in the robot's task
        coordinates (k = 2 for ``"xy"``); for a pose task (m = 6) the start
        orientation is the current one and the line turns to
        ``end_rotation`` (default: it keeps the current orientation). At
        ``start_time`` the reference equals the current pose with zero
        velocity.

        Args:
            robot: The robot model.
            q: Joint configuration the motion starts from, shape (nq,).
            end: End point, world frame, shape (k,) [m].
            duration: Travel time [s], > 0.
            end_rotation: End orientation for a pose task, shape (3, 3).
            start_time: Time the motion begins [s].
            force_normal: Desired contact force λ_d [N].
            profile: See :class:`LineTrajectory`.
            acceleration_time: See :class:`LineTrajectory` [s].

        Raises:
            InvalidInput: If ``robot`` is not a RobotModel, or
                ``end_rotation`` is given for a task without orientation.
            InvalidShape: If ``q`` or ``end`` has the wrong shape.
        """
        pose = current_pose(robot, q)
        if pose.rotation is None and end_rotation is not None:
            raise InvalidInput(
                "end_rotation",
                f"None for a robot with task_axes {robot.task_axes.value!r} (no orientation)",
                "a rotation",
            )
        if pose.rotation is not None and end_rotation is None:
            end_rotation = pose.rotation
        return cls(
            pose.position,
            as_vector("end", end, pose.position.shape[0]),
            duration,
            start_time=start_time,
            force_normal=force_normal,
            rotation=pose.rotation,
            end_rotation=end_rotation,
            profile=profile,
            acceleration_time=acceleration_time,
        )

    @property
    def task_dimension(self) -> int:
        """M of the references produced: k, or 6 with an orientation."""
        return 6 if self.rotation is not None else self.start.shape[0]

    @property
    def end_time(self) -> float:
        """Time the motion ends, ``start_time + duration`` [s]."""
        return self.start_time + self.duration

    @property
    def peak_speed(self) -> float:
        """Largest speed along the line [m/s]: length/duration × the profile's peak rate."""
        return math.hypot(*self._delta) / self.duration * self.profile.peak_rate

    def sample(self, time: float) -> TaskReference:
        """Position, velocity and acceleration on the line at ``time`` [s].

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        s, ds, dds = self.profile.at(time, self.start_time, self.duration)
        if self._slerp is None:
            return make_reference(
                self.start + s * self._delta,
                ds * self._delta,
                dds * self._delta,
                self.force_normal,
                self.rotation,
            )
        orientation = self._slerp.at(s, ds, dds)
        return TaskReference(
            position=self.start + s * self._delta,
            velocity=np.concatenate([ds * self._delta, orientation.angular_velocity]),
            acceleration=np.concatenate([dds * self._delta, orientation.angular_acceleration]),
            force_normal=self.force_normal,
            rotation=orientation.rotation,
        )
