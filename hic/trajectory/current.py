"""The pose the arm is at: where a path that starts from the current state begins."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hic.exceptions import InvalidInput
from hic.model.robot import RobotModel
from hic.model.task_space import TaskAxes


class CurrentPose(NamedTuple):
    """The end-effector pose in the robot's task coordinates."""

    position: np.ndarray
    """Frame origin, world frame, shape (k,) [m]: (x, y) for a planar task, else (x, y, z)."""
    rotation: np.ndarray | None
    """Frame orientation, shape (3, 3), for a pose task (m = 6); None otherwise."""


def current_pose(robot: RobotModel, q: npt.ArrayLike) -> CurrentPose:
    """The end-effector pose of ``robot`` at ``q``, as a path's start.

    Args:
        robot: The robot; its ``task_axes`` decide k and whether an
            orientation is returned.
        q: Joint configuration, shape (nq,).

    Returns:
        The position, shape (k,) [m], and for pose tasks the rotation, shape (3, 3).

    Raises:
        InvalidInput: If ``robot`` is not a :class:`~hic.model.robot.RobotModel`.
        InvalidShape: If ``q`` does not have shape (nq,).
        NonFiniteInput: On NaN or Inf in ``q``.
    """
    if not isinstance(robot, RobotModel):
        raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
    placement = robot.frame_placement(q)
    position = np.array(placement.translation, dtype=float)
    if robot.task_axes is TaskAxes.XY:
        return CurrentPose(position[:2].copy(), None)
    if robot.task_axes is TaskAxes.POSE:
        return CurrentPose(position, np.array(placement.rotation, dtype=float))
    return CurrentPose(position, None)


__all__ = ["CurrentPose", "current_pose"]
