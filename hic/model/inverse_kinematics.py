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

The attempts are :mod:`hic.model.ik_attempts`, one attempt
:mod:`hic.model.ik_iteration`. The pose IK, :func:`solve_pose_ik`, lives in
:mod:`hic.model.pose_ik` (re-exported here); it runs the same attempts on a
weighted 6-D error, with pink's bound on each step towards a limit (its
docstring says why hic keeps its own solver rather than pink's).
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector
from hic.model.ik_attempts import RESTART_MAX_STEP, check_robot, solve_with_attempts
from hic.model.ik_iteration import DEFAULT_RESTARTS, IterationSettings
from hic.model.joint_limits import project_to_limits, wrap_to_limits
from hic.model.pose_ik import solve_pose_ik
from hic.model.robot import RobotModel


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
    check_robot(robot)
    k = robot.task_axes.translation_dimension
    target = as_vector("position", position, k)

    def error(placement: pin.SE3) -> np.ndarray:
        return target - placement.translation[:k]

    return solve_with_attempts(
        robot,
        error,
        slice(0, k),
        target,
        q_initial,
        IterationSettings(tolerance, max_iterations, damping, restarts, seed, q_initial is None),
    )


__all__ = [
    "DEFAULT_RESTARTS",
    "RESTART_MAX_STEP",
    "project_to_limits",
    "solve_pose_ik",
    "solve_position_ik",
    "wrap_to_limits",
]
