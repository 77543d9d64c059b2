"""Compliance selection of Eq. (11): position control in free space, force on contact.

``S = diag(1, …, 1, 1 − σ(λ), 1, …)`` where the entry ``1 − σ(λ)`` sits on
the normal row n̂ of the constraint frame and σ is the unit step of the
measured normal force λ. ``S̃ = I − S``. ``f_d^c`` has λ_d on the normal row
and zeros elsewhere. Diagonal matrices are handled as their diagonals.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np

from hic.exceptions import InvalidInput


class Selection(NamedTuple):
    """Diagonals of S and S̃ = I − S of Eq. (11), each shape (m,)."""

    position: np.ndarray
    """Diagonal of S: 1 on position-controlled axes."""
    force: np.ndarray
    """Diagonal of S̃ = I − S: 1 on the force-controlled axis."""


def contact_step(force_normal: float, threshold: float = 0.0) -> bool:
    """The unit step σ(λ) of Eq. (11): True when ``force_normal`` > ``threshold`` [N]."""
    return force_normal > threshold


def compute_selection(task_dimension: int, normal_row: int, in_contact: bool) -> Selection:
    """S and S̃ of Eq. (11).

    Args:
        task_dimension: m.
        normal_row: Row of n̂ in Σ^c (k − 1 for k translational axes).
        in_contact: σ(λ).

    Returns:
        The selection diagonals.

    Raises:
        InvalidInput: If ``normal_row`` is not a row of an m-dimensional task.
    """
    if not 0 <= normal_row < task_dimension:
        raise InvalidInput("normal_row", f"a row in [0, {task_dimension})", repr(normal_row))
    position = np.ones(task_dimension)
    if in_contact:
        position[normal_row] = 0.0
    return Selection(position=position, force=1.0 - position)


def desired_force_vector(task_dimension: int, normal_row: int, force_desired: float) -> np.ndarray:
    """``f_d^c`` of Eq. (11): λ_d [N] on the normal row, zero elsewhere."""
    force = np.zeros(task_dimension)
    force[normal_row] = force_desired
    return force


__all__ = ["Selection", "compute_selection", "contact_step", "desired_force_vector"]
