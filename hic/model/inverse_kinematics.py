"""Inverse kinematics for initial configurations, within the joint limits.

Not used in the control step. Both solvers run a damped-least-squares
(Levenberg-Marquardt) iteration projected onto the joint limits, as
:func:`hic.model.description_checks.joint_limits` reads them from the Pinocchio model:

* a bounded revolute or prismatic coordinate is clamped into its limits at
  every iteration. It is never *wrapped* by ±2π while iterating: the
  equivalent angle across a gap in the limits is the same pose, but the
  joint cannot get there continuously, so a wrap would be a jump to another
  branch;
* a continuous joint, Pinocchio's (cos θ, sin θ) coordinates (nq = 2), has
  no limit (Pinocchio's ±1.01 bounds on those coordinates are ignored);
  neither has a one-angle revolute joint whose limits are infinite or beyond
  ±:data:`~hic.model.description_checks.UNBOUNDED_ANGLE`; its angle is returned as the
  equivalent closest to the start (no full turns wound up by the iteration);
* a start ``q_initial`` outside the limits is first projected onto them:
  an angle is replaced by its equivalent inside the limits if there is one
  (7.3 rad on a joint limited to [0, 2.97] becomes 7.3 − 2π = 1.02 rad),
  else clamped to the limit nearer on the circle.

A joint at a limit that the step pushes further out is taken out of the
step (its Jacobian column is zeroed), so that the others keep converging.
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

from hic._validation import as_vector, check_count, check_positive, check_rotation
from hic.exceptions import InvalidInput, InverseKinematicsFailed, OutsideJointLimits
from hic.model.description_checks import (
    CONTINUOUS_JOINTS,
    JointLimits,
    joint_limits,
    sample_configuration,
)
from hic.model.robot import RobotModel

TWO_PI = 2.0 * math.pi

LIMIT_ATOL = 1e-12
"""How close to a limit [rad or m] a coordinate counts as being at it."""

DEFAULT_RESTARTS = 20
"""Random restarts when no ``q_initial`` is given (``restarts=None``)."""

RESTART_MAX_STEP = 0.3
"""Largest joint step of an iteration from a random restart [rad or m].

Far from the target a damped-least-squares step can be large and throw a
joint onto its limit; capping it makes the restarts converge far more often
(the first attempt, from ``q_initial``, is not capped: it follows the
iteration of earlier versions).
"""

STALL_ITERATIONS = 30
"""An attempt stops early when its residual has not dropped by 0.1 % for this many iterations."""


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
        _Settings(tolerance, max_iterations, damping, restarts, seed, q_initial is None),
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
        _Settings(tolerance, max_iterations, damping, restarts, seed, q_initial is None),
    )


def _check_robot(robot: object) -> None:
    """Raise :class:`InvalidInput` naming ``robot`` unless it is a RobotModel."""
    if not isinstance(robot, RobotModel):
        raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)


class _Settings:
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


def wrap_to_limits(q: np.ndarray, limits: JointLimits) -> np.ndarray:
    """Bounded angles outside their limits replaced by an equivalent inside, shape (nq,).

    Each such angle becomes the equivalent θ ± 2π k inside its limits closest
    to it; angles with no equivalent inside, and every other coordinate, are
    left as they are. Used on a start configuration, never while iterating.
    """
    result = q.copy()
    for index in np.flatnonzero(limits.angle):
        theta, low, high = result[index], limits.lower[index], limits.upper[index]
        if low <= theta <= high:
            continue
        k_low = math.ceil((low - theta) / TWO_PI) if math.isfinite(low) else -math.inf
        k_high = math.floor((high - theta) / TWO_PI) if math.isfinite(high) else math.inf
        if k_low <= k_high:
            result[index] = theta + TWO_PI * min(max(0.0, k_low), k_high)
    return result


def project_to_limits(q: np.ndarray, limits: JointLimits) -> np.ndarray:
    """A start configuration moved into the joint limits, shape (nq,).

    Angles are wrapped (:func:`wrap_to_limits`) where possible, else set to
    the limit nearer on the circle; other coordinates are clamped.
    """
    result = wrap_to_limits(q, limits)
    for index in np.flatnonzero(limits.angle):
        theta, low, high = result[index], limits.lower[index], limits.upper[index]
        if low <= theta <= high:
            continue
        to_low = (low - theta) % TWO_PI  # turning up to reach the lower limit
        to_high = (theta - high) % TWO_PI  # turning down to reach the upper limit
        result[index] = low if to_low < to_high else high
    return np.clip(result, limits.lower, limits.upper)


def _solve(
    robot: RobotModel,
    error_of: Callable[[pin.SE3], np.ndarray],
    rows: slice,
    target: np.ndarray,
    q_initial: npt.ArrayLike | None,
    settings: _Settings,
) -> np.ndarray:
    """The attempts of the module docstring, in order."""
    model = robot.model
    data = model.createData()
    limits = joint_limits(model)
    start = _start_configuration(robot, q_initial)

    def attempt(
        q: np.ndarray, bounded: bool, max_step: float = math.inf
    ) -> tuple[np.ndarray, float]:
        q, residual = _damped_least_squares(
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


def _damped_least_squares(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    error_of: Callable[[pin.SE3], np.ndarray],
    rows: slice,
    q: np.ndarray,
    settings: _Settings,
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
        blocked = _blocked_joints(q, step, limits)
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


def _blocked_joints(q: np.ndarray, step: np.ndarray, limits: JointLimits) -> np.ndarray:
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
    "project_to_limits",
    "solve_pose_ik",
    "solve_position_ik",
    "wrap_to_limits",
]
