"""The desired task motion and force for one control step."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class TaskReference:
    """Desired end-effector motion in the world frame Σ^0 and desired force.

    Attributes:
        position: Desired position x_d, shape (k,) [m], k = 2 for planar
            tasks, else 3.
        velocity: Desired task velocity ẋ_d, shape (m,) [m/s, rad/s].
        acceleration: Desired task acceleration ẍ_d, shape (m,) [m/s², rad/s²].
        force_normal: Desired contact force λ_d along n̂ [N], Eq. (11).
        rotation: Desired orientation, shape (3, 3), for pose tasks only.
    """

    position: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    force_normal: float = 0.0
    rotation: np.ndarray | None = None


__all__ = ["TaskReference"]
