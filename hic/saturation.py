"""Actuator saturation that keeps the direction of the task force.

Clipping each joint at its limit turns the task force ``f`` of τ = J_cᵀ f:
one joint saturates, the others do not, and the end effector is pushed
sideways off its path. Here the torque is split as ``τ = τ_task + τ_null``
(the task force's torque and the null-space posture's) and limited by
priority:

1. if ``τ_task`` alone is within the limits, the null-space torque is
   scaled by the largest ``s_null`` ∈ [0, 1] that keeps the sum within them
   (the task is untouched);
2. otherwise the null-space torque is dropped and ``τ_task`` is scaled by
   the largest ``s_task`` ∈ [0, 1] that fits: ``τ = s_task Jᵀ Rᵀ f_c^c``, so
   the applied task force is ``s_task f`` and keeps its direction.

The controller feeds the DOB the task force the limited torque really
produces (:meth:`hic.task_space.TaskDynamics.task_force`), so the observer
does not wind up while the actuators cannot follow.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np


class SaturationResult(NamedTuple):
    """The limited torque and how it was limited."""

    tau: np.ndarray
    """Torque to apply, within the limits, shape (nv,) [N m]."""
    task_scale: float
    """s_task: the fraction of the task torque applied (1: all of it)."""
    null_scale: float
    """s_null: the fraction of the null-space torque applied."""
    saturated: bool
    """True if the commanded torque exceeded a limit."""


def _largest_scale(base: np.ndarray, extra: np.ndarray, limit: np.ndarray) -> float:
    """Largest s ∈ [0, 1] with |base + s extra| ≤ limit, given |base| ≤ limit."""
    scale = 1.0
    with np.errstate(divide="ignore", invalid="ignore"):
        upper = np.where(extra > 0.0, (limit - base) / extra, np.inf)
        lower = np.where(extra < 0.0, (-limit - base) / extra, np.inf)
    scale = min(scale, float(np.min(upper)), float(np.min(lower)))
    return max(scale, 0.0)


def compute_saturated_torque(
    tau_task: np.ndarray, tau_null: np.ndarray, limit: np.ndarray
) -> SaturationResult:
    """Limit ``τ_task + τ_null`` to ``limit`` keeping the task force's direction.

    Args:
        tau_task: Torque of the task force, ``Jᵀ Rᵀ f_c^c``, shape (nv,) [N m].
        tau_null: Null-space posture torque, shape (nv,) [N m].
        limit: Actuator limits, > 0 (may be inf), shape (nv,) [N m].

    Returns:
        The limited torque and the two scales (see the module docstring).
    """
    total = tau_task + tau_null
    if (np.abs(total) <= limit).all():
        return SaturationResult(total, 1.0, 1.0, False)
    if (np.abs(tau_task) <= limit).all():
        null_scale = _largest_scale(tau_task, tau_null, limit)
        tau = np.clip(tau_task + null_scale * tau_null, -limit, limit)  # rounding only
        return SaturationResult(tau, 1.0, null_scale, True)
    task_scale = _largest_scale(np.zeros_like(tau_task), tau_task, limit)
    tau = np.clip(task_scale * tau_task, -limit, limit)  # rounding only
    return SaturationResult(tau, task_scale, 0.0, True)


__all__ = ["SaturationResult", "compute_saturated_torque"]
