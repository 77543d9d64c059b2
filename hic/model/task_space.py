"""Task spaces: which end-effector coordinates are controlled, and their dynamics.

:class:`TaskAxes` names the task coordinates (planar, translational, pose);
:class:`TaskDynamics` holds the task-space state and the operational-space
model of Eq. (9) at one configuration, as computed by
:meth:`hic.model.robot.RobotModel.compute_task_dynamics`.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from hic.exceptions import InvalidInput


class TaskAxes(str, enum.Enum):
    """Which end-effector coordinates form the task space.

    Attributes:
        XY: Planar position (x, y), m = 2.
        XYZ: Spatial position (x, y, z), m = 3.
        POSE: Position and orientation, m = 6; rows (x, y, z, ωx, ωy, ωz).
    """

    XY = "xy"
    XYZ = "xyz"
    POSE = "pose"

    @classmethod
    def parse(cls, value: TaskAxes | str) -> TaskAxes:
        """The task axes named by ``value``.

        Raises:
            InvalidInput: If ``value`` names no task axes (the message lists them).
        """
        try:
            return cls(value)
        except ValueError as err:
            raise InvalidInput(
                "task_axes", f"one of {[axes.value for axes in cls]}", repr(value)
            ) from err

    @property
    def dimension(self) -> int:
        """Task-space dimension m."""
        return {TaskAxes.XY: 2, TaskAxes.XYZ: 3, TaskAxes.POSE: 6}[self]

    @property
    def translation_dimension(self) -> int:
        """Number of translational task coordinates (2 or 3)."""
        return 2 if self is TaskAxes.XY else 3


TASK_ROWS: dict[TaskAxes, slice] = {
    TaskAxes.XY: slice(0, 2),
    TaskAxes.XYZ: slice(0, 3),
    TaskAxes.POSE: slice(0, 6),
}
"""Rows of Pinocchio's 6-row frame Jacobian (linear, then angular) in each task."""


@dataclass(frozen=True)
class TaskDynamics:
    """Task-space state and dynamics at one configuration, world frame Σ^0.

    Attributes:
        q: Joint configuration, shape (nq,).
        v: Joint velocity, shape (nv,) [rad/s or m/s].
        position: End-effector frame origin, shape (3,) [m].
        rotation: End-effector orientation, shape (3, 3).
        velocity: Task velocity ``ẋ = J q̇``, shape (m,) [m/s, rad/s].
        jacobian: Task Jacobian J, shape (m, nv).
        jacobian_dot_v: Drift ``J̇ q̇``, shape (m,) [m/s², rad/s²].
        mass_matrix: Joint-space inertia M, shape (nv, nv).
        nonlinear_effects: Coriolis, centrifugal and gravity torques, shape (nv,) [N m].
        inertia: Operational-space inertia ``W = (J M⁻¹ Jᵀ)⁻¹`` of Eq. (9), shape (m, m).
        bias_force: Operational-space nonlinear force η of Eq. (9), shape (m,) [N].
        mass_matrix_inv_jacobian_t: ``M⁻¹ Jᵀ``, shape (nv, m).
        inertia_regularized: True if the singularity cap on W acted at this
            configuration (see ``RobotModel.max_task_inertia``).
    """

    q: np.ndarray
    v: np.ndarray
    position: np.ndarray
    rotation: np.ndarray
    velocity: np.ndarray
    jacobian: np.ndarray
    jacobian_dot_v: np.ndarray
    mass_matrix: np.ndarray
    nonlinear_effects: np.ndarray
    inertia: np.ndarray
    bias_force: np.ndarray
    mass_matrix_inv_jacobian_t: np.ndarray
    inertia_regularized: bool = False

    def task_force(self, tau: np.ndarray) -> np.ndarray:
        """Task force that the joint torque ``tau`` produces, ``W J M⁻¹ τ``.

        The inverse of ``τ = Jᵀ f`` in the sense of Eq. (9); the DOB uses it to
        learn the force actually applied under saturation.

        This is the dynamically consistent map from joint torque to task force;
        for a square, invertible J it equals ``J⁻ᵀ τ``.

        Args:
            tau: Joint torque, shape (nv,) [N m].

        Returns:
            Task force, shape (m,) [N, N m].
        """
        return self.inertia @ (self.mass_matrix_inv_jacobian_t.T @ tau)

    def inertia_along(self, direction: np.ndarray) -> float:
        """Task inertia along a unit direction, ``dᵀ W d`` [kg].

        E.g. W_nn, the inertia along the surface normal that sets the contact
        mode of Eq. (10) (see :func:`hic.control.gains.force_damping_for_ratio`).

        Args:
            direction: Unit vector in task coordinates, shape (m,) or, for
                the translational rows only, shape (k,).
        """
        size = direction.shape[0]
        block = self.inertia[:size, :size]
        return float(direction @ block @ direction)


__all__ = ["TASK_ROWS", "TaskAxes", "TaskDynamics"]
