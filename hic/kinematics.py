"""Inverse kinematics for initial configurations (not used in the control step)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector, check_count, check_positive, check_rotation
from hic.exceptions import InverseKinematicsFailed
from hic.robot import RobotModel


def solve_position_ik(
    robot: RobotModel,
    position: npt.ArrayLike,
    q_initial: npt.ArrayLike | None = None,
    *,
    tolerance: float = 1e-9,
    max_iterations: int = 200,
    damping: float = 1e-6,
) -> np.ndarray:
    """Configuration placing the end effector at ``position`` (damped least squares).

    Uses the task axes' translational rows only (orientation is free).

    Args:
        robot: Robot model.
        position: Target, world frame, shape (k,) [m], k = 2 or 3.
        q_initial: Start of the iteration (selects the IK branch).
        tolerance: Position tolerance [m].
        max_iterations: Iteration cap.
        damping: Levenberg-Marquardt damping.

    Returns:
        Joint configuration, shape (nq,).

    Raises:
        InverseKinematicsFailed: If the target is not reached.
    """
    k = robot.task_axes.translation_dimension
    target = as_vector("position", position, k)
    rows = slice(0, k)

    def error(placement: pin.SE3) -> np.ndarray:
        return target - placement.translation[:k]

    return _damped_least_squares(
        robot, error, rows, target, q_initial, tolerance, max_iterations, damping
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
) -> np.ndarray:
    """Configuration placing the end-effector frame at a full pose (damped least squares).

    The error is ``(p_d − p, log3(R_d Rᵀ))`` in the world frame, as in the
    task error of Eq. (13) for pose tasks.

    Args:
        robot: Robot model (any task axes; the full 6-D frame Jacobian is used).
        position: Target position, world frame, shape (3,) [m].
        rotation: Target orientation, shape (3, 3).
        q_initial: Start of the iteration (selects the IK branch).
        tolerance: Tolerance on the 6-D error norm [m, rad].
        max_iterations: Iteration cap.
        damping: Levenberg-Marquardt damping.

    Returns:
        Joint configuration, shape (nq,).

    Raises:
        InverseKinematicsFailed: If the pose is not reached (the residual
            combines metres and radians).
    """
    target = as_vector("position", position, 3)
    target_rotation = check_rotation("rotation", rotation)

    def error(placement: pin.SE3) -> np.ndarray:
        return np.concatenate(
            [target - placement.translation, pin.log3(target_rotation @ placement.rotation.T)]
        )

    return _damped_least_squares(
        robot, error, slice(0, 6), target, q_initial, tolerance, max_iterations, damping
    )


def _damped_least_squares(
    robot: RobotModel,
    error_of: Callable[[pin.SE3], np.ndarray],
    rows: slice,
    target: np.ndarray,
    q_initial: npt.ArrayLike | None,
    tolerance: float,
    max_iterations: int,
    damping: float,
) -> np.ndarray:
    """Levenberg-Marquardt on the end-effector frame: ``error_of(placement)`` → 0.

    ``rows`` selects the rows of the ``LOCAL_WORLD_ALIGNED`` frame Jacobian
    that match the error (linear, then angular).
    """
    iterations = check_count("max_iterations", max_iterations)
    check_positive("tolerance", tolerance)
    check_positive("damping", damping)
    model = robot.model
    data = model.createData()
    q = (
        robot.neutral_configuration()
        if q_initial is None
        else as_vector("q_initial", q_initial, robot.nq).copy()
    )
    size = rows.stop - rows.start
    residual = np.inf
    for _ in range(iterations):
        pin.forwardKinematics(model, data, q)
        error = error_of(pin.updateFramePlacement(model, data, robot.frame_id))
        residual = float(np.linalg.norm(error))
        if residual < tolerance:
            return q
        jacobian = pin.computeFrameJacobian(
            model, data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
        )[rows]
        step = jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + damping * np.eye(size), error)
        q = pin.integrate(model, q, step)
    raise InverseKinematicsFailed(target.tolist(), residual)


__all__ = ["solve_pose_ik", "solve_position_ik"]
