"""The desired task motion and force for one control step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hic._validation import as_vector, check_force, check_rotation
from hic.exceptions import InvalidInput
from hic.model.task_space import TaskAxes


@dataclass(frozen=True)
class TaskReference:
    """Desired end-effector motion in the world frame Σ^0 and desired force.

    Attributes:
        position: Desired position x_d, shape (k,) [m], k = 2 for planar
            tasks, else 3.
        velocity: Desired task velocity ẋ_d, shape (m,) [m/s, rad/s].
        acceleration: Desired task acceleration ẍ_d, shape (m,) [m/s², rad/s²].
        force_normal: Desired contact force λ_d along n̂ [N], Eq. (11); a
            unilateral contact pushes, so 0 <= λ_d <= ``MAX_FORCE`` (1e6 N,
            :data:`hic._validation.MAX_FORCE`), checked by
            :func:`validate_reference`.
        rotation: Desired orientation, shape (3, 3), for pose tasks only.
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    force_normal: float = 0.0
    rotation: np.ndarray | None = None


def validate_reference(reference: TaskReference, task_axes: TaskAxes) -> TaskReference:
    """Check a reference against a task and return it with float arrays.

    Args:
        reference: The reference to check.
        task_axes: The controller's task axes.

    Returns:
        A reference whose arrays have the task's shapes.

    Raises:
        InvalidInput: If it is not a :class:`TaskReference`, or a pose
            task's rotation is missing or not a rotation matrix.
        InvalidParameter: If λ_d is not a number in [0, MAX_FORCE] N
            (negative: a contact cannot pull; larger: absurd, see
            :data:`hic._validation.MAX_FORCE`), a boolean or a string.
        InvalidShape: On a wrong shape.
        NonFiniteInput: On NaN or Inf.
    """
    if not isinstance(reference, TaskReference):
        raise InvalidInput("reference", "a hic.TaskReference", type(reference).__name__)
    m, k = task_axes.dimension, task_axes.translation_dimension
    force_normal = check_force("reference.force_normal", reference.force_normal)
    rotation = None
    if task_axes is TaskAxes.POSE:
        if reference.rotation is None:
            raise InvalidInput("reference.rotation", "a (3, 3) rotation for a pose task", "None")
        rotation = check_rotation("reference.rotation", reference.rotation)
    position = as_vector("reference.position", reference.position, k)
    velocity = as_vector("reference.velocity", reference.velocity, m)
    acceleration = as_vector("reference.acceleration", reference.acceleration, m)
    if (
        position is reference.position
        and velocity is reference.velocity
        and acceleration is reference.acceleration
        and force_normal is reference.force_normal
        and (rotation is None) == (reference.rotation is None)
    ):
        return reference  # already checked float arrays: the control step's common case
    return TaskReference(
        position=position,
        velocity=velocity,
        acceleration=acceleration,
        force_normal=force_normal,
        rotation=rotation,
    )


__all__ = ["TaskReference", "validate_reference"]
