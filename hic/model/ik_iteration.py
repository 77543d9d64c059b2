"""One inverse-kinematics attempt: damped least squares projected onto the joint limits.

The Levenberg-Marquardt iteration behind :mod:`hic.model.inverse_kinematics`,
on the end-effector frame of a Pinocchio model. With joint limits, every
iterate is clamped into them, and a joint at a limit that the step pushes
further out is taken out of the step (its Jacobian column is zeroed), so
that the others keep converging; an attempt stops early when its residual
stalls. Without limits it is the unconstrained iteration of earlier versions,
run as it always was.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import pinocchio as pin

from hic._validation import check_count, check_positive
from hic.model.joint_limits import JointLimits

LIMIT_ATOL = 1e-12
"""How close to a limit [rad or m] a coordinate counts as being at it."""

DEFAULT_RESTARTS = 20
"""Random restarts when no ``q_initial`` is given (``restarts=None``)."""

STALL_ITERATIONS = 30
"""An attempt stops early when its residual has not dropped by 0.1 % for this many iterations."""


class IterationSettings:
    """The checked numerical settings of one IK call."""

    def __init__(
        self,
        tolerance: float,
        max_iterations: int,
        damping: float,
        restarts: int | None,
        seed: int,
        no_start: bool,
    ) -> None:
        self.iterations = check_count("max_iterations", max_iterations)
        self.tolerance = check_positive("tolerance", tolerance)
        self.damping = check_positive("damping", damping)
        if restarts is None:
            self.restarts = DEFAULT_RESTARTS if no_start else 0
        else:
            self.restarts = check_count("restarts", restarts, minimum=0)
        self.seed = check_count("seed", seed, minimum=0)


def damped_least_squares(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    error_of: Callable[[pin.SE3], np.ndarray],
    rows: slice,
    q: np.ndarray,
    settings: IterationSettings,
    limits: JointLimits | None,
    max_step: float = math.inf,
) -> tuple[np.ndarray, float]:
    """Levenberg-Marquardt on the end-effector frame: ``error_of(placement)`` → 0.

    ``rows`` selects the rows of the ``LOCAL_WORLD_ALIGNED`` frame Jacobian
    that match the error (linear, then angular). With ``limits``, every
    iterate is clamped into them and joints blocked at a limit leave the
    step; without, this is the unconstrained iteration of earlier versions.

    Returns:
        The last configuration and its residual (the error's norm).
    """
    size = rows.stop - rows.start
    regulariser = settings.damping * np.eye(size)
    best, stalled = math.inf, 0
    for _ in range(settings.iterations):
        pin.forwardKinematics(model, data, q)
        error = error_of(pin.updateFramePlacement(model, data, frame_id))
        residual = float(np.linalg.norm(error))
        if residual < settings.tolerance:
            return q, residual
        if residual < 0.999 * best:
            best, stalled = residual, 0
        elif limits is not None:  # the unconstrained iteration runs as it always did
            stalled += 1
            if stalled >= STALL_ITERATIONS:
                break
        jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)[rows]
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + regulariser, error)
        if limits is None:
            q = pin.integrate(model, q, step)
            continue
        blocked = blocked_joints(q, step, limits)
        if blocked.any():
            jacobian = jacobian.copy()
            jacobian[:, blocked] = 0.0
            step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + regulariser, error)
        largest = float(np.abs(step).max())
        if largest > max_step:
            step = step * (max_step / largest)
        q = np.clip(pin.integrate(model, q, step), limits.lower, limits.upper)
    pin.forwardKinematics(model, data, q)
    residual = float(np.linalg.norm(error_of(pin.updateFramePlacement(model, data, frame_id))))
    return q, residual


def blocked_joints(q: np.ndarray, step: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Velocity mask of the bounded one-coordinate joints at a limit that ``step`` pushes out."""
    blocked = np.zeros(step.shape[0], dtype=bool)
    q_at, push = q[limits.q_index], step[limits.v_index]
    outwards = ((q_at <= limits.lower[limits.q_index] + LIMIT_ATOL) & (push < 0.0)) | (
        (q_at >= limits.upper[limits.q_index] - LIMIT_ATOL) & (push > 0.0)
    )
    blocked[limits.v_index[outwards]] = True
    return blocked


__all__ = [
    "DEFAULT_RESTARTS",
    "LIMIT_ATOL",
    "STALL_ITERATIONS",
    "IterationSettings",
    "blocked_joints",
    "damped_least_squares",
]
