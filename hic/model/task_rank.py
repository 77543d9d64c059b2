"""Whether a task fits a robot: m <= nv, and a task Jacobian of full rank m.

A task the joints cannot move the end effector along (``"xyz"`` on a planar
arm, a pose task on a 5-joint arm) is refused when the robot model is
built, naming the directions it lacks, instead of meeting a singular
J M⁻¹ Jᵀ in every control step.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hic.exceptions import InvalidInput
from hic.model.joint_limits import generic_configurations
from hic.model.task_space import TASK_ROWS, TaskAxes

TASK_RANK_RTOL = 1e-8
"""Singular values of the task Jacobian below this fraction of the largest count as zero."""

TASK_COORDINATE_NAMES: dict[TaskAxes, tuple[str, ...]] = {
    TaskAxes.XY: ("x", "y"),
    TaskAxes.XYZ: ("x", "y", "z"),
    TaskAxes.POSE: ("x", "y", "z", "rotation about x", "rotation about y", "rotation about z"),
}
"""Names of the task coordinates, for messages."""


def check_task_rank(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    task_axes: TaskAxes,
    robot_name: str,
    frame_name: str,
) -> None:
    """Refuse a task with m > nv or a task direction the joints cannot move.

    The rank of the task Jacobian (``LOCAL_WORLD_ALIGNED`` rows of the
    task axes) is taken at seeded generic configurations (the neutral pose
    is often singular: a stretched arm), the largest over them.

    Args:
        model: Pinocchio model.
        data: Its workspace (overwritten).
        frame_id: End-effector frame.
        task_axes: The task coordinates.
        robot_name: For the message.
        frame_name: Name of the end-effector frame, for the message.

    Raises:
        InvalidInput: Naming ``task_axes``.
    """
    m, nv = task_axes.dimension, int(model.nv)
    if m > nv:
        raise InvalidInput(
            "task_axes",
            f"at most nv = {nv} task coordinates for {robot_name!r} (m <= nv)",
            f"{task_axes.value!r} (m = {m})",
        )
    rows = TASK_ROWS[task_axes]
    best_rank, lost = -1, np.zeros((m, 0))
    for q in generic_configurations(model):
        jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)[rows]
        left, singular, _ = np.linalg.svd(jacobian)
        rank = int(np.count_nonzero(singular > TASK_RANK_RTOL * max(singular.max(), 1e-300)))
        if rank > best_rank:
            best_rank, lost = rank, left[:, rank:]
    if best_rank < m:
        raise InvalidInput(
            "task_axes",
            f"task coordinates that the joints of {robot_name!r} can move at frame "
            f"{frame_name!r} (a task Jacobian of rank m = {m})",
            f"{task_axes.value!r}, rank {best_rank}: the joints cannot move it along "
            f"{_describe_directions(lost, TASK_COORDINATE_NAMES[task_axes])}",
        )


def _describe_directions(directions: np.ndarray, names: tuple[str, ...]) -> str:
    """Unit task directions (columns) in words: a coordinate's name, or the rounded vector."""
    words = []
    for direction in directions.T:
        index = int(np.argmax(np.abs(direction)))
        if abs(direction[index]) > 0.999:
            words.append(names[index])
        else:
            words.append(str(np.round(direction, 3).tolist()))
    return ", ".join(words)


__all__ = ["TASK_COORDINATE_NAMES", "TASK_RANK_RTOL", "check_task_rank"]
