"""Inverse kinematics for initial configurations, within the joint limits.

Not used in the control step. Both solvers run a damped-least-squares
(Levenberg-Marquardt) iteration projected onto the joint limits, as
:func:`hic.model.joint_limits.joint_limits` reads them from the Pinocchio model:

* a bounded revolute or prismatic coordinate is clamped into its limits at
  every iteration. It is never *wrapped* by ±2π while iterating: the
  equivalent angle across a gap in the limits is the same pose, but the
  joint cannot get there continuously, so a wrap would be a jump to another
  branch;
* a continuous joint, Pinocchio's (cos θ, sin θ) coordinates (nq = 2), has
  no limit (Pinocchio's ±1.01 bounds on those coordinates are ignored);
  neither has a one-angle revolute joint whose limits are infinite or beyond
  ±:data:`~hic.model.joint_limits.UNBOUNDED_ANGLE`; its angle is returned as the
  equivalent closest to the start (no full turns wound up by the iteration);
* a start ``q_initial`` outside the limits is first projected onto them:
  an angle is replaced by its equivalent inside the limits if there is one
  (7.3 rad on a joint limited to [0, 2.97] becomes 7.3 − 2π = 1.02 rad),
  else clamped to the limit nearer on the circle.

A joint at a limit that the step pushes further out is taken out of the
step (its Jacobian column is zeroed, :mod:`hic.model.ik_iteration`), so that
the others keep converging.
The first attempt starts from ``q_initial`` (which selects the IK branch);
if it fails, the unconstrained iteration of earlier versions is tried from
the same start and kept if its result lies within the limits; then
``restarts`` attempts start from seeded random configurations within the
limits. By default there are :data:`DEFAULT_RESTARTS` of them without
``q_initial`` and none with it: a given start selects the branch (a path is
checked point by point from the previous solution), and a random restart
could jump to another. When none converges,
:class:`~hic.exceptions.OutsideJointLimits` is raised if the unconstrained
iteration reached the target (it names the joints it took outside their
limits), else :class:`~hic.exceptions.InverseKinematicsFailed`; both are
``InverseKinematicsFailed``.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector, check_rotation
from hic.exceptions import InvalidInput, InverseKinematicsFailed, OutsideJointLimits
from hic.model.ik_iteration import (
    DEFAULT_RESTARTS,
    IterationSettings,
    damped_least_squares,
)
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


def solve_position_ik(
    robot: RobotModel,
    position: npt.ArrayLike,
    q_initial: npt.ArrayLike | None = None,
    *,
    tolerance: float = 1e-9,
    max_iterations: int = 200,
    damping: float = 1e-6,
    restarts: int | None = None,
    seed: int = 0,
) -> np.ndarray:
    """Configuration within the joint limits placing the end effector at ``position``.

    Uses the task axes' translational rows only (orientation is free). See
    the module docstring for the method.

    Args:
        robot: Robot model.
        position: Target, world frame, shape (k,) [m], k = 2 or 3.
        q_initial: Start of the iteration (selects the IK branch); projected
            onto the limits first. None starts from the neutral configuration.
        tolerance: Position tolerance [m].
        max_iterations: Iteration cap of each attempt.
        damping: Levenberg-Marquardt damping.
        restarts: Attempts from random configurations within the limits
            after the first one fails, >= 0; None for :data:`DEFAULT_RESTARTS`
            without ``q_initial`` and 0 with it (keep the selected branch).
        seed: Seed of those random configurations, >= 0.

    Returns:
        Joint configuration within the joint limits, shape (nq,).

    Raises:
        OutsideJointLimits: If the target is reached only outside the joint
            limits (an :class:`InverseKinematicsFailed` and a
            :class:`~hic.exceptions.WorkspaceError`).
        InverseKinematicsFailed: If the target is not reached.
        InvalidInput: On a bad argument (named in the message).
    """
    _check_robot(robot)
    k = robot.task_axes.translation_dimension
    target = as_vector("position", position, k)

    def error(placement: pin.SE3) -> np.ndarray:
        return target - placement.translation[:k]

    return _solve(
        robot,
        error,
        slice(0, k),
        target,
        q_initial,
        IterationSettings(tolerance, max_iterations, damping, restarts, seed, q_initial is None),
    )


def solve_pose_ik(
    robot: RobotModel,
    position: npt.ArrayLike,
    rotation: npt.ArrayLike,
    q_initial: npt.ArrayLike | None = None,
    *,
    tolerance: float = 1e-7,
    max_iterations: int = 300,
    damping: float = 1e-6,
    restarts: int | None = None,
    seed: int = 0,
) -> np.ndarray:
    """Configuration within the joint limits placing the end-effector frame at a full pose.

    The error is ``(p_d − p, log3(R_d Rᵀ))`` in the world frame, as in the
    task error of Eq. (13) for pose tasks. See the module docstring for the
    method.

    Args:
        robot: Robot model (any task axes; the full 6-D frame Jacobian is used).
        position: Target position, world frame, shape (3,) [m].
        rotation: Target orientation, shape (3, 3).
        q_initial: Start of the iteration (selects the IK branch).
        tolerance: Tolerance on the 6-D error norm [m, rad].
        max_iterations: Iteration cap of each attempt.
        damping: Levenberg-Marquardt damping.
        restarts: Attempts from random configurations within the limits,
            >= 0; None for :data:`DEFAULT_RESTARTS` without ``q_initial`` and
            0 with it.
        seed: Seed of those random configurations, >= 0.

    Returns:
        Joint configuration within the joint limits, shape (nq,).

    Raises:
        OutsideJointLimits: If the pose is reached only outside the limits.
        InverseKinematicsFailed: If the pose is not reached (the residual
            combines metres and radians).
        InvalidInput: On a bad argument (named in the message).
    """
    _check_robot(robot)
    target = as_vector("position", position, 3)
    target_rotation = check_rotation("rotation", rotation)

    def error(placement: pin.SE3) -> np.ndarray:
        return np.concatenate(
            [target - placement.translation, pin.log3(target_rotation @ placement.rotation.T)]
        )

    return _solve(
        robot,
        error,
        slice(0, 6),
        target,
        q_initial,
        IterationSettings(tolerance, max_iterations, damping, restarts, seed, q_initial is None),
    )


def _check_robot(robot: object) -> None:
    """Raise :class:`InvalidInput` naming ``robot`` unless it is a RobotModel."""
    if not isinstance(robot, RobotModel):
        raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)


def _solve(
    robot: RobotModel,
    error_of: Callable[[pin.SE3], np.ndarray],
    rows: slice,
    target: np.ndarray,
    q_initial: npt.ArrayLike | None,
    settings: IterationSettings,
) -> np.ndarray:
    """The attempts of the module docstring, in order."""
    model = robot.model
    data = model.createData()
    limits = joint_limits(model)
    start = _start_configuration(robot, q_initial)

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
        return _unwind(q, start, limits), residual

    q, residual = attempt(project_to_limits(start, limits), True)
    if residual < settings.tolerance:
        return q
    best = residual
    q_free, residual_free = attempt(start, False)
    if residual_free < settings.tolerance and _within(q_free, limits):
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


def _start_configuration(robot: RobotModel, q_initial: npt.ArrayLike | None) -> np.ndarray:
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


def _unwind(q: np.ndarray, start: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Unbounded revolute angles of ``q`` as the equivalents closest to ``start``."""
    if not limits.turn.any():
        return q
    result = q.copy()
    for index in np.flatnonzero(limits.turn):
        result[index] = start[index] + math.remainder(q[index] - start[index], TWO_PI)
    return result


def _within(q: np.ndarray, limits: JointLimits) -> bool:
    return bool(np.all((q >= limits.lower) & (q <= limits.upper)))


__all__ = [
    "DEFAULT_RESTARTS",
    "project_to_limits",
    "solve_pose_ik",
    "solve_position_ik",
    "wrap_to_limits",
]
