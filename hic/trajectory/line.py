"""Straight lines with minimum-jerk timing."""

from __future__ import annotations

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
from hic.trajectory.base import Trajectory, make_reference, scaling_at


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
        force_normal: Desired contact force λ_d [N], in [0, 1e6]: a contact
            pushes, it cannot pull (:data:`hic._validation.MAX_FORCE`).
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
        self.force_normal = check_force("force_normal", force_normal)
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
        s, ds, dds = scaling_at(time, self.start_time, self.duration)
        return make_reference(
            self.start + s * self._delta,
            ds * self._delta,
            dds * self._delta,
            self.force_normal,
            self.rotation,
        )
