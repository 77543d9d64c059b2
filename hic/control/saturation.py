"""Actuator saturation by priority: the path first, then the contact force, then the posture.

Clipping each joint at its limit turns the task force ``f`` of τ = J_cᵀ f:
one joint saturates, the others do not, and the end effector is pushed
sideways off its path. Here the torque is a sum of parts in order of
priority, ``τ = τ_1 + τ_2 + …``, and each part is scaled by the largest
``s_i`` ∈ [0, 1] that still fits the limits beside the parts before it:

    |s_1 τ_1 + … + s_i τ_i| ≤ τ_max.

A part is never turned, only shortened, so the force it stands for keeps
its direction. The controller passes, in contact, the tangential and
rotational rows of the task force in Σ^c (the path and the orientation),
then the normal row (the contact force along n̂, which is what a λ_d the
actuators cannot follow asks too much of), then the null-space posture; in
free motion, the whole task force then the posture. So when the normal
force demand exceeds the actuators, the arm presses as hard as it can along
n̂ and still follows its path. The scales are continuous in the torques: the
applied torque does not jump when saturation begins or ends. A dynamically
consistent null-space torque adds no task force.

The controller feeds the DOB the task force the limited torque really
produces (:meth:`hic.model.task_space.TaskDynamics.task_force`), so the observer
does not wind up while the actuators cannot follow.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np


class SaturationResult(NamedTuple):
    """The limited torque and how it was limited."""

    tau: np.ndarray
    """Torque to apply, within the limits, shape (nv,) [N m]."""
    scales: tuple[float, ...]
    """s_i of each part, in the order given (1: all of it)."""
    saturated: bool
    """True if the commanded torque exceeded a limit."""


def _largest_scale(base: np.ndarray, extra: np.ndarray, limit: np.ndarray) -> float:
    """Largest s ∈ [0, 1] with |base + s extra| ≤ limit, given |base| ≤ limit."""
    with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
        upper = np.where(extra > 0.0, (limit - base) / extra, np.inf)
        lower = np.where(extra < 0.0, (-limit - base) / extra, np.inf)
    return max(min(1.0, float(np.min(upper)), float(np.min(lower))), 0.0)


def compute_saturated_torque(parts: Sequence[np.ndarray], limit: np.ndarray) -> SaturationResult:
    """Limit the sum of ``parts`` to ``limit``, scaling the parts in order of priority.

    Args:
        parts: Torques in order of priority, each shape (nv,) [N m].
        limit: Actuator limits, > 0 (may be inf), shape (nv,) [N m].

    Returns:
        The limited torque and the scale of each part (module docstring).
    """
    total = parts[0]
    for part in parts[1:]:  # the order of np.sum(parts, axis=0), without stacking them
        total = total + part
    if len(parts) == 1:
        total = total.copy()
    if (np.abs(total) <= limit).all():
        return SaturationResult(total, (1.0,) * len(parts), False)
    applied = np.zeros_like(total)
    scales = []
    for part in parts:
        scale = _largest_scale(applied, part, limit)
        applied = applied + scale * part
        scales.append(scale)
    return SaturationResult(np.clip(applied, -limit, limit), tuple(scales), True)  # clip: rounding


__all__ = ["SaturationResult", "compute_saturated_torque"]
