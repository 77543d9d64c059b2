"""One inverse-kinematics attempt: damped least squares projected onto the joint limits.

The Levenberg-Marquardt iteration behind :mod:`hic.model.inverse_kinematics`
and :mod:`hic.model.pose_ik`, on the end-effector frame of a Pinocchio model.
With joint limits, every iterate is clamped into them, and a joint at a
limit that the step pushes further out is taken out of the step (its
Jacobian column is zeroed), so that the others keep converging; an attempt
stops early when its residual stalls. Without limits it is the unconstrained
iteration of earlier versions, run as it always was.

The pose IK sets four more options (:class:`IterationSettings`):

* ``row_weights`` scale the error and the Jacobian rows alike, so that the
  residual is a norm in one unit (the rotation counted in metres);
* ``error_damping`` adds ``‖e‖²`` (times it) to the damping, the
  Levenberg-Marquardt damping of Sugihara (2011): large far from the
  target, where undamped steps overshoot near singular poses, and
  negligible near it, where the iteration is Gauss-Newton;
* ``polish`` steps are taken once the residual is within the tolerance,
  each kept only if it lowers the residual: near the target the iteration
  converges fast, so a result just inside the tolerance ends well inside it;
* ``limit_gain`` bounds each step of a bounded joint to that fraction of
  the distance to its limits, ``g (q_min − q) ≤ Δq ≤ g (q_max − q)``, as
  pink's ``ConfigurationLimit`` does in its QP; :func:`bounded_step` solves
  the damped least squares with those bounds by an active set.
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
    """The checked numerical settings of one IK call.

    ``limit_gain``, ``error_damping``, ``row_weights`` and ``polish`` are the pose IK's
    options (see the module docstring); their defaults give the iteration of
    :func:`~hic.model.inverse_kinematics.solve_position_ik`.
    """

    def __init__(
        self,
        tolerance: float,
        max_iterations: int,
        damping: float,
        restarts: int | None,
        seed: int,
        no_start: bool,
        *,
        limit_gain: float | None = None,
        error_damping: float = 0.0,
        row_weights: np.ndarray | None = None,
        polish: int = 0,
    ) -> None:
        self.iterations = check_count("max_iterations", max_iterations)
        self.tolerance = check_positive("tolerance", tolerance)
        self.damping = check_positive("damping", damping)
        if restarts is None:
            self.restarts = DEFAULT_RESTARTS if no_start else 0
        else:
            self.restarts = check_count("restarts", restarts, minimum=0)
        self.seed = check_count("seed", seed, minimum=0)
        self.limit_gain = limit_gain
        self.error_damping = error_damping
        self.row_weights = row_weights
        self.polish = polish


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
    step (or, with ``settings.limit_gain``, every bounded joint's step is
    bounded, :func:`bounded_step`); without, this is the unconstrained
    iteration of earlier versions.

    Returns:
        The last configuration and its residual (the norm of the error,
        weighted by ``settings.row_weights``).
    """
    identity = np.eye(rows.stop - rows.start)
    weights = settings.row_weights
    best, stalled = math.inf, 0
    kept: tuple[np.ndarray, float] | None = None  # within the tolerance, while polishing
    polish = settings.polish
    for _ in range(settings.iterations):
        pin.forwardKinematics(model, data, q)
        error = error_of(pin.updateFramePlacement(model, data, frame_id))
        if weights is not None:
            error = weights * error
        residual = float(np.linalg.norm(error))
        if kept is not None and residual >= kept[1]:
            return kept  # the polishing step did not help
        if residual < settings.tolerance:
            kept = q, residual
            if polish == 0:
                return kept
            polish -= 1
        if residual < 0.999 * best:
            best, stalled = residual, 0
        elif limits is not None:  # the unconstrained iteration runs as it always did
            stalled += 1
            if stalled >= STALL_ITERATIONS:
                break
        jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)[rows]
        if weights is not None:
            jacobian = weights[:, None] * jacobian
        regulariser = (settings.damping + settings.error_damping * residual * residual) * identity
        if limits is None:
            step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + regulariser, error)
            q = pin.integrate(model, q, step)
            continue
        if settings.limit_gain is None:
            step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + regulariser, error)
            blocked = blocked_joints(q, step, limits)
            if blocked.any():
                jacobian = jacobian.copy()
                jacobian[:, blocked] = 0.0
                step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + regulariser, error)
        else:
            lower, upper = step_bounds(q, limits, settings.limit_gain, model.nv)
            step = bounded_step(jacobian, error, regulariser, lower, upper)
        largest = float(np.abs(step).max())
        if largest > max_step:
            step = step * (max_step / largest)
        q = np.clip(pin.integrate(model, q, step), limits.lower, limits.upper)
    pin.forwardKinematics(model, data, q)
    error = error_of(pin.updateFramePlacement(model, data, frame_id))
    residual = float(np.linalg.norm(error if weights is None else weights * error))
    if kept is not None and kept[1] <= residual:
        return kept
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


def step_bounds(
    q: np.ndarray, limits: JointLimits, gain: float, nv: int
) -> tuple[np.ndarray, np.ndarray]:
    """Bounds on a step from ``q``: ``gain`` times the distance to each limit, shape (nv,) each.

    ``−inf`` and ``+inf`` for the velocity coordinates of unbounded joints.
    """
    lower = np.full(nv, -math.inf)
    upper = np.full(nv, math.inf)
    q_at = q[limits.q_index]
    lower[limits.v_index] = gain * np.minimum(limits.lower[limits.q_index] - q_at, 0.0)
    upper[limits.v_index] = gain * np.maximum(limits.upper[limits.q_index] - q_at, 0.0)
    return lower, upper


def bounded_step(
    jacobian: np.ndarray,
    error: np.ndarray,
    regulariser: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
) -> np.ndarray:
    """Damped least-squares step ``Δq`` with ``lower ≤ Δq ≤ upper``, by an active set.

    The step ``Jᵀ (J Jᵀ + Λ)⁻¹ e`` of the free coordinates is computed; those
    that leave their bounds are fixed at the bound they cross, their part
    ``J_i Δq_i`` is taken off the error, and the rest is solved again, until
    no free coordinate leaves its bounds (at most nv passes). A coordinate
    once fixed stays fixed within one step; the next iteration starts afresh.

    Args:
        jacobian: Task Jacobian (weighted rows), shape (r, nv).
        error: Task error (weighted), shape (r,).
        regulariser: Damping matrix Λ, shape (r, r).
        lower: Lower bounds, shape (nv,), ≤ 0.
        upper: Upper bounds, shape (nv,), ≥ 0.

    Returns:
        The step, shape (nv,).
    """
    free = np.ones(jacobian.shape[1], dtype=bool)
    step = np.zeros(jacobian.shape[1])
    for _ in range(jacobian.shape[1]):
        rest = error - jacobian[:, ~free] @ step[~free]
        columns = jacobian[:, free]
        step[free] = columns.T @ np.linalg.solve(columns @ columns.T + regulariser, rest)
        leaving = free & ((step < lower) | (step > upper))
        if not leaving.any():
            break
        step[leaving] = np.clip(step[leaving], lower[leaving], upper[leaving])
        free &= ~leaving
    return np.clip(step, lower, upper)


__all__ = [
    "DEFAULT_RESTARTS",
    "LIMIT_ATOL",
    "STALL_ITERATIONS",
    "IterationSettings",
    "blocked_joints",
    "bounded_step",
    "damped_least_squares",
    "step_bounds",
]
