"""Target impedance in the constraint frame, Eqs. (10), (12) and (13).

The target impedance of Eq. (10) is

    M_d (r̈ − S r̈_d) + B_d (ṙ − S ṙ_d) + K_d S (r − r_d) = α (S̃ f_d^c − f^c)

with ``B_d = B_pd S + B_fd S̃`` (B_pd on the position-controlled axes, B_fd
on the force-controlled one). Every vector is in Σ^c.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hic.control.selection import Selection
from hic.exceptions import InvalidInput
from hic.model.task_space import TaskAxes


def compute_damping(
    damping_position: np.ndarray, damping_force: np.ndarray, selection: Selection
) -> np.ndarray:
    """Diagonal of ``B_d = B_pd S + B_fd S̃`` of Eq. (10) [N s/m], shape (m,)."""
    return damping_position * selection.position + damping_force * selection.force


def compute_position_error(rotation: np.ndarray, error_world: np.ndarray) -> np.ndarray:
    """``r_d − r = R (x_d − x)`` of Eq. (13).

    Args:
        rotation: R from Σ^0 to Σ^c, shape (m, m).
        error_world: ``x_d − x`` in Σ^0, shape (m,) [m, rad].

    Returns:
        The error in Σ^c, shape (m,).
    """
    return rotation @ error_world


def compute_task_error(
    task_axes: TaskAxes,
    position: np.ndarray,
    rotation: np.ndarray,
    position_desired: np.ndarray,
    rotation_desired: np.ndarray | None,
) -> np.ndarray:
    """World-frame task error ``x_d − x`` that Eq. (13) rotates into Σ^c, shape (m,).

    Translational rows are ``p_d − p`` [m]; for pose tasks the rotational rows
    are ``log3(R_d Rᵀ)`` [rad], the rotation vector from the current to the
    desired orientation in world coordinates.

    Args:
        task_axes: Task axes.
        position: End-effector position, shape (3,) [m].
        rotation: End-effector orientation, shape (3, 3).
        position_desired: Desired position, shape (k,) [m].
        rotation_desired: Desired orientation (pose tasks), shape (3, 3).
    """
    if task_axes is TaskAxes.XY:
        return position_desired - position[:2]
    if task_axes is TaskAxes.XYZ:
        return position_desired - position
    if rotation_desired is None:
        raise InvalidInput("reference.rotation", "a (3, 3) rotation for a pose task", "None")
    error = np.empty(6)
    error[:3] = position_desired - position
    error[3:] = pin.log3(rotation_desired @ rotation.T)
    return error


def compute_impedance_force(
    damping: np.ndarray,
    stiffness: np.ndarray,
    alpha: float,
    selection: Selection,
    velocity_desired: np.ndarray,
    velocity: np.ndarray,
    position_error: np.ndarray,
    force_desired: np.ndarray,
    force: np.ndarray,
) -> np.ndarray:
    """The bracket of Eq. (12), shared by Eqs. (14) and (18).

    ``B_d (S ṙ_d − ṙ) + K_d S (r_d − r) + α (S̃ f_d^c − f^c)``

    Args:
        damping: Diagonal of B_d, shape (m,) [N s/m].
        stiffness: Diagonal of K_d, shape (m,) [N/m].
        alpha: α of Eq. (10).
        selection: S and S̃ of Eq. (11).
        velocity_desired: ṙ_d in Σ^c, shape (m,) [m/s].
        velocity: ṙ in Σ^c, shape (m,) [m/s].
        position_error: ``r_d − r`` of Eq. (13), shape (m,) [m].
        force_desired: f_d^c, shape (m,) [N].
        force: Measured contact force f^c in Σ^c, shape (m,) [N].

    Returns:
        Force in Σ^c, shape (m,) [N].
    """
    s = selection.position
    return (
        damping * (s * velocity_desired - velocity)
        + stiffness * s * position_error
        + alpha * (selection.force * force_desired - force)
    )


def compute_command_acceleration(
    desired_inertia: np.ndarray,
    selection: Selection,
    acceleration_desired: np.ndarray,
    impedance_force: np.ndarray,
) -> np.ndarray:
    """Command acceleration ``r̈_c`` of Eq. (12) in Σ^c.

    ``r̈_c = S r̈_d + M_d⁻¹ [B_d (S ṙ_d − ṙ) + K_d S (r_d − r) + α (S̃ f_d − f)]``

    Args:
        desired_inertia: M_d, shape (m, m) [kg].
        selection: S and S̃ of Eq. (11).
        acceleration_desired: r̈_d in Σ^c, shape (m,) [m/s²].
        impedance_force: The bracket, from :func:`compute_impedance_force` [N].

    Returns:
        r̈_c, shape (m,) [m/s²].
    """
    return selection.position * acceleration_desired + np.linalg.solve(
        desired_inertia, impedance_force
    )


def compute_impedance_residual(
    desired_inertia: np.ndarray,
    damping: np.ndarray,
    stiffness: np.ndarray,
    alpha: float,
    selection: Selection,
    acceleration: np.ndarray,
    acceleration_desired: np.ndarray,
    velocity: np.ndarray,
    velocity_desired: np.ndarray,
    position_error: np.ndarray,
    force_desired: np.ndarray,
    force: np.ndarray,
) -> np.ndarray:
    """Residual of the target impedance Eq. (10): zero when it holds [N].

    ``M_d (r̈ − S r̈_d) + B_d (ṙ − S ṙ_d) + K_d S (r − r_d) − α (S̃ f_d^c − f^c)``
    with ``position_error = r_d − r``. Used to check a closed loop.
    """
    s = selection.position
    return (
        desired_inertia @ (acceleration - s * acceleration_desired)
        + damping * (velocity - s * velocity_desired)
        - stiffness * s * position_error
        - alpha * (selection.force * force_desired - force)
    )


__all__ = [
    "compute_command_acceleration",
    "compute_damping",
    "compute_impedance_force",
    "compute_impedance_residual",
    "compute_position_error",
    "compute_task_error",
]
