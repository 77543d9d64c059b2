"""The attempts of one IK call, shared by the position and the pose IK.

:func:`solve_with_attempts` runs the attempts that
:mod:`hic.model.inverse_kinematics` describes, in order: from ``q_initial``
projected onto the joint limits; the unconstrained iteration from the same
start (kept if its result lies within the limits); then seeded random
restarts within the limits. It raises
:class:`~hic.exceptions.OutsideJointLimits` when only the unconstrained
iteration reached the target, else
:class:`~hic.exceptions.InverseKinematicsFailed`. One attempt is
:func:`hic.model.ik_iteration.damped_least_squares`.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector
from hic.exceptions import InvalidInput, InverseKinematicsFailed, OutsideJointLimits
from hic.model.ik_iteration import IterationSettings, damped_least_squares
from hic.model.joint_limits import (
    TWO_PI,
    JointLimits,
    joint_limits,
    project_to_limits,
    sample_configuration,
    wrap_to_limits,
)
from hic.model.joint_types import CONTINUOUS_JOINTS
from hic.model.robot import RobotModel

RESTART_MAX_STEP = 0.3
"""Largest joint step of an iteration from a random restart [rad or m].

Far from the target a damped-least-squares step can be large and throw a
joint onto its limit; capping it makes the restarts converge far more often
(the first attempt, from ``q_initial``, is not capped: it follows the
iteration of earlier versions).
"""


def check_robot(robot: object) -> None:
    """Raise :class:`InvalidInput` naming ``robot`` unless it is a RobotModel."""
    if not isinstance(robot, RobotModel):
        raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)


def solve_with_attempts(
    robot: RobotModel,
    error_of: Callable[[pin.SE3], np.ndarray],
    rows: slice,
    target: np.ndarray,
    q_initial: npt.ArrayLike | None,
    settings: IterationSettings,
) -> np.ndarray:
    """The attempts of the module docstring, in order.

    Args:
        robot: Robot model.
        error_of: Task error of an end-effector placement (unweighted).
        rows: Rows of the frame Jacobian matching the error.
        target: The target position, for the error messages [m].
        q_initial: Start configuration, or None for the neutral one.
        settings: The checked settings.

    Returns:
        Configuration within the joint limits, shape (nq,).

    Raises:
        OutsideJointLimits: If only the unconstrained iteration reaches the target.
        InverseKinematicsFailed: If no attempt reaches it.
        InvalidInput: If ``q_initial`` is not a configuration.
    """
    model = robot.model
    data = model.createData()
    limits = joint_limits(model)
    start = start_configuration(robot, q_initial)

    def attempt(
        q: np.ndarray, bounded: bool, max_step: float = math.inf
    ) -> tuple[np.ndarray, float]:
        q, residual = damped_least_squares(
            model,
            data,
            robot.frame_id,
            error_of,
            rows,
            q,
            settings,
            limits if bounded else None,
            max_step,
        )
        return unwind(q, start, limits), residual

    q, residual = attempt(project_to_limits(start, limits), True)
    if residual < settings.tolerance:
        return q
    best = residual
    q_free, residual_free = attempt(start, False)
    if residual_free < settings.tolerance and within_limits(q_free, limits):
        return q_free
    rng = np.random.default_rng(settings.seed)
    for _ in range(settings.restarts):
        q, residual = attempt(sample_configuration(model, rng, limits), True, RESTART_MAX_STEP)
        if residual < settings.tolerance:
            return q
        best = min(best, residual)
    if residual_free < settings.tolerance:
        outside = np.flatnonzero((q_free < limits.lower) | (q_free > limits.upper))
        wrapped = wrap_to_limits(q_free, limits)
        details = ", ".join(
            f"joint {limits.names[index]!r} at {q_free[index]:.4g} "
            f"(limits [{limits.lower[index]:.4g}, {limits.upper[index]:.4g}]"
            + (
                f"; the same angle as {wrapped[index]:.4g} inside them, on another branch)"
                if limits.lower[index] <= wrapped[index] <= limits.upper[index]
                else ")"
            )
            for index in outside
        )
        joints = [limits.names[index] for index in outside]
        raise OutsideJointLimits(target.tolist(), best, joints, details)
    raise InverseKinematicsFailed(target.tolist(), best)


def start_configuration(robot: RobotModel, q_initial: npt.ArrayLike | None) -> np.ndarray:
    """``q_initial`` checked (continuous joints' (cos θ, sin θ) normalised), or the neutral pose.

    Raises:
        InvalidInput: Naming ``q_initial``.
    """
    if q_initial is None:
        return robot.neutral_configuration()
    q = as_vector("q_initial", q_initial, robot.nq).copy()
    model = robot.model
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        if joint.shortname() not in CONTINUOUS_JOINTS:
            continue
        start = int(joint.idx_q)
        norm = math.hypot(q[start], q[start + 1])
        if norm == 0.0:
            raise InvalidInput(
                "q_initial",
                f"a configuration whose continuous joint {str(model.names[joint_id])!r} has "
                "(cos θ, sin θ) not both zero",
                str(q.tolist()),
            )
        q[start : start + 2] /= norm
    return q


def unwind(q: np.ndarray, start: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Unbounded revolute angles of ``q`` as the equivalents closest to ``start``."""
    if not limits.turn.any():
        return q
    result = q.copy()
    for index in np.flatnonzero(limits.turn):
        result[index] = start[index] + math.remainder(q[index] - start[index], TWO_PI)
    return result


def within_limits(q: np.ndarray, limits: JointLimits) -> bool:
    """True if every coordinate of ``q`` lies within ``limits`` (bounds included)."""
    return bool(np.all((q >= limits.lower) & (q <= limits.upper)))


__all__ = [
    "RESTART_MAX_STEP",
    "check_robot",
    "solve_with_attempts",
    "start_configuration",
    "unwind",
    "within_limits",
]
