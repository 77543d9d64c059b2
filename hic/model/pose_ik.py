"""Pose inverse kinematics within the joint limits, and W_nn along a pose path in one call.

:func:`solve_pose_ik` places the end-effector frame at a full pose (position
and orientation, m = 6) with every joint within its limits;
:func:`solve_pose_path` does it along a list of poses, each warm-started
from the previous solution, and :func:`normal_inertia_along` returns the
contact-mode inertia ``W_nn = 1 / (n̂ᵀ W⁻¹ n̂)`` at each of them.

Method
------
hic's damped least squares of :mod:`hic.model.inverse_kinematics`, extended:

* the error is ``(p_d − p, w log3(R_d Rᵀ))`` in the world frame, with the
  matching rows of the ``LOCAL_WORLD_ALIGNED`` frame Jacobian (as in the
  task error of Eq. (13)); the weight ``w = tolerance_m / tolerance_rad``
  [m/rad] counts the rotation in metres, so that one residual
  ``‖(e_p, w e_R)‖ < tolerance_m`` guarantees both ``‖e_p‖ < tolerance_m``
  and ``‖e_R‖ < tolerance_rad``. On a full-rank Jacobian the weight does not
  change the step (the minimum-norm solution is invariant to row scaling);
  it only sets the compromise when joints are blocked or near a singularity;
* the damping is ``λ + ‖e‖²`` (:data:`ERROR_DAMPING`), Sugihara's
  Levenberg-Marquardt damping: far from the target it keeps the steps from
  overshooting near singular poses; near it the iteration is Gauss-Newton;
* once within the tolerances, up to :data:`POLISH_STEPS` more steps are
  taken while they lower the error (the error is then far below them);
* each step of a bounded joint is limited to :data:`LIMIT_GAIN` of its
  distance to the limits, ``g (q_min − q) ≤ Δq ≤ g (q_max − q)``, the
  ``ConfigurationLimit`` of pink, solved by an active set
  (:func:`hic.model.ik_iteration.bounded_step`) instead of a QP.

The attempts, the limits (clamping, continuous joints, a start projected
into them), the branch kept from ``q_initial`` and the errors
(:class:`~hic.exceptions.OutsideJointLimits`,
:class:`~hic.exceptions.InverseKinematicsFailed`) are those of
:func:`~hic.model.inverse_kinematics.solve_position_ik`.

Why hic's solver and not pink
-----------------------------
pink (``pin-pink``, differential IK on Pinocchio) was evaluated in a scratch
virtual environment, on 50 targets per arm (forward kinematics of seeded
random configurations within the limits; Panda, UR5, Kinova Gen2, xArm7 of
example-robot-data), with the same stopping rule (1e-6 m, 1e-5 rad):

* **Dependencies.** ``pin-pink==4.4.0`` resolves with ``pin==4.1.0``
  unchanged (it asks ``pin>=2.6.3``), and brings ``qpsolvers`` 4.13 (with
  scipy), ``loop-rate-limiters`` and ``typing-extensions``. qpsolvers
  installs no QP solver: the joint limits need one more extra
  (``qpsolvers[daqp]``, ``[proxqp]`` or ``[quadprog]``, compiled wheels of
  0.6-1.5 MB).
* **Solvers.** With daqp, 10 of the 200 cold solves stopped on
  ``NoSolutionFound`` (6 on the Panda, 4 on the xArm7); with proxqp, one
  did, and results left the limits by up to 4.7e-9 rad (its tolerance), so
  they would need clamping; quadprog was clean.
* **What pink does not do.** pink computes one velocity per call; the loop
  to a converged pose, the stopping rule, the projection of a start outside
  the limits (pink's QP is infeasible there: the Panda's neutral
  configuration has joint 4 at 0, outside [−3.07, −0.07]), restarts, the
  branch kept from ``q_initial``, the unwinding of continuous joints and
  the :class:`~hic.exceptions.OutsideJointLimits` diagnosis would all stay
  in hic. pink replaces only the step, some 25 lines here.
* **Results** (Panda/UR5/Kinova/xArm7, of 50 each). One attempt from the
  neutral configuration: pink 30/44/49/44 (daqp), 31/43/49/48 (quadprog),
  34/44/48/45 (proxqp); this solver 35/45/46/47, where the clamped
  iteration it replaces reached 3/13/38/21. Warm-started 0.1 rad away: both
  200/200 in 1.5-3 ms per pose. With its restarts (no ``q_initial``) this
  solver reaches 200/200 in 7-31 ms, every result within the limits, the
  largest errors 7e-8 m and 9e-7 rad.
* **Who needs it.** The pose IK is core, not optional: the scenarios'
  path checks (:mod:`hic.apps.scenarios.reach`) run it for every pose task
  (with the earlier ``tolerance``, hence the earlier iteration and their
  recorded results). Behind an extra, pose tasks would need pink, a QP
  solver and scipy, or hic would keep two solvers.

So the house rule (a well-kept library made for the job, behind an extra)
gives way here: pink would add four packages (pin-pink, qpsolvers, scipy,
loop-rate-limiters) and a compiled QP solver to the core for the step
alone, and hic's solver already matches it on these arms. Pink's idea is
kept (the step bound towards the limits). Revisit if hic needs several
tasks at once (posture, collision avoidance): that is what pink's QP is for.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TypeAlias

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector, check_positive, check_rotation
from hic.exceptions import InvalidInput, InvalidShape, SingularConfiguration
from hic.model.ik_attempts import check_robot, solve_with_attempts
from hic.model.ik_iteration import IterationSettings
from hic.model.robot import RobotModel

LIMIT_GAIN = 0.5
"""Fraction of the distance to a limit that one step may cover (pink's default)."""

ERROR_DAMPING = 1.0
"""Factor on ``‖e‖²`` [m²] added to the damping of ``J Jᵀ`` (Sugihara's Levenberg-Marquardt)."""

POLISH_STEPS = 2
"""Steps taken once within the tolerance, each kept if it lowers the error.

The iteration converges fast near the target: on the four arms of the
module docstring the median result is 1e-15 m and 5e-14 rad off, the worst
7e-8 m and 9e-7 rad, for tolerances of 1e-6 m and 1e-5 rad.
"""

Pose: TypeAlias = "pin.SE3 | tuple[npt.ArrayLike, npt.ArrayLike]"
"""A pose: a ``pinocchio.SE3`` or a pair (position [m], shape (3,); rotation, shape (3, 3))."""


def solve_pose_ik(
    robot: RobotModel,
    position: npt.ArrayLike,
    rotation: npt.ArrayLike,
    q_initial: npt.ArrayLike | None = None,
    *,
    tolerance_m: float = 1e-6,
    tolerance_rad: float = 1e-5,
    tolerance: float | None = None,
    max_iterations: int = 300,
    damping: float = 1e-6,
    restarts: int | None = None,
    seed: int = 0,
) -> np.ndarray:
    """Configuration within the joint limits placing the end-effector frame at a full pose.

    See the module docstring for the method. Converges when the position
    error is below ``tolerance_m`` and the rotation error ``‖log3(R_d Rᵀ)‖``
    below ``tolerance_rad`` (both at once, through the weighted residual).

    Args:
        robot: Robot model (any task axes; the full 6-D frame Jacobian is used).
        position: Target position, world frame, shape (3,) [m].
        rotation: Target orientation, world frame, shape (3, 3).
        q_initial: Start of the iteration (selects the IK branch); projected
            onto the limits first. None starts from the neutral configuration.
        tolerance_m: Position tolerance [m], > 0.
        tolerance_rad: Orientation tolerance [rad], > 0.
        tolerance: The criterion of earlier versions: a bound on the norm of
            the 6-D error (p_d − p, log3(R_d Rᵀ)) [m, rad], 1 m counted as
            1 rad. When given, it replaces ``tolerance_m`` and
            ``tolerance_rad``, and the iteration is that of earlier versions
            too (clamped steps, constant damping, no polishing), so that
            results computed with it do not change; new code should not
            pass it.
        max_iterations: Iteration cap of each attempt.
        damping: Levenberg-Marquardt damping (the constant part).
        restarts: Attempts from random configurations within the limits,
            >= 0; None for :data:`~hic.model.ik_iteration.DEFAULT_RESTARTS`
            without ``q_initial`` and 0 with it (keep the selected branch).
        seed: Seed of those random configurations, >= 0.

    Returns:
        Joint configuration within the joint limits, shape (nq,).

    Raises:
        OutsideJointLimits: If the pose is reached only outside the limits.
        InverseKinematicsFailed: If the pose is not reached; its residual is
            the weighted one, in metres (the rotation counted at
            ``tolerance_m / tolerance_rad`` m per rad).
        InvalidInput: On a bad argument (named in the message).
    """
    check_robot(robot)
    target = as_vector("position", position, 3)
    target_rotation = check_rotation("rotation", rotation)

    def error(placement: pin.SE3) -> np.ndarray:
        return np.concatenate(
            [target - placement.translation, pin.log3(target_rotation @ placement.rotation.T)]
        )

    no_start = q_initial is None
    if tolerance is not None:  # the criterion and the iteration of earlier versions
        bound = check_positive("tolerance", tolerance)
        settings = IterationSettings(bound, max_iterations, damping, restarts, seed, no_start)
        return solve_with_attempts(robot, error, slice(0, 6), target, q_initial, settings)
    bound = check_positive("tolerance_m", tolerance_m)
    weight = bound / check_positive("tolerance_rad", tolerance_rad)
    settings = IterationSettings(
        bound,
        max_iterations,
        damping,
        restarts,
        seed,
        no_start,
        limit_gain=LIMIT_GAIN,
        error_damping=ERROR_DAMPING,
        row_weights=np.array([1.0, 1.0, 1.0, weight, weight, weight]),
        polish=POLISH_STEPS,
    )
    return solve_with_attempts(robot, error, slice(0, 6), target, q_initial, settings)


def solve_pose_path(
    robot: RobotModel,
    poses: Sequence[Pose],
    q_initial: npt.ArrayLike | None = None,
    *,
    tolerance_m: float = 1e-6,
    tolerance_rad: float = 1e-5,
    max_iterations: int = 300,
    restarts: int | None = None,
    seed: int = 0,
) -> np.ndarray:
    """Configurations within the joint limits along a list of poses, one branch throughout.

    The first pose starts from ``q_initial`` (with ``restarts``), each later
    one from the previous solution with no restarts: a restart could jump to
    another branch mid-path. Sample the path densely enough that each pose
    is near the previous one.

    Args:
        robot: Robot model.
        poses: The poses, world frame, at least one: ``pinocchio.SE3`` or
            (position [m], shape (3,); rotation, shape (3, 3)) pairs.
        q_initial: Start of the first pose's iteration; None for the neutral
            configuration (and :data:`~hic.model.ik_iteration.DEFAULT_RESTARTS`
            restarts).
        tolerance_m: Position tolerance [m].
        tolerance_rad: Orientation tolerance [rad].
        max_iterations: Iteration cap of each attempt.
        restarts: Restarts for the first pose (see :func:`solve_pose_ik`).
        seed: Seed of those restarts.

    Returns:
        One configuration per pose, shape (N, nq).

    Raises:
        OutsideJointLimits: If a pose is reached only outside the limits
            (its message names the pose's position).
        InverseKinematicsFailed: If a pose is not reached.
        InvalidInput: On a bad argument (named in the message).
    """
    check_robot(robot)
    targets = _as_poses(poses)
    configurations = np.empty((len(targets), robot.nq))
    q = q_initial
    for index, (position, rotation) in enumerate(targets):
        q = solve_pose_ik(
            robot,
            position,
            rotation,
            q,
            tolerance_m=tolerance_m,
            tolerance_rad=tolerance_rad,
            max_iterations=max_iterations,
            restarts=restarts if index == 0 else 0,
            seed=seed,
        )
        configurations[index] = q
    return configurations


def normal_inertia_along(
    robot: RobotModel,
    poses: Sequence[Pose],
    normal: npt.ArrayLike,
    q_initial: npt.ArrayLike | None = None,
    *,
    tolerance_m: float = 1e-6,
    tolerance_rad: float = 1e-5,
    max_iterations: int = 300,
    restarts: int | None = None,
    seed: int = 0,
) -> np.ndarray:
    """Contact-mode inertia ``W_nn = 1 / (n̂ᵀ W⁻¹ n̂)`` at each pose of a path [kg].

    The configurations come from :func:`solve_pose_path` (each pose
    warm-started from the previous one), W from the robot's task dynamics at
    rest (Eq. (9), with the robot's singularity cap); n̂ fills the
    translational rows of the task. This is the inertia that
    :func:`hic.control.stability.effective_normal_inertia` computes from W.

    Args:
        robot: Robot model; its task axes set W (``"pose"``: 6 × 6).
        poses: The poses, world frame (see :func:`solve_pose_path`).
        normal: Surface normal n̂ in the world frame, shape (k,) for every
            pose or (N, k) one per pose, k the task's translational
            dimension; normalised here, must not be zero.
        q_initial: Start of the first pose's iteration (selects the branch).
        tolerance_m: Position tolerance of the IK [m].
        tolerance_rad: Orientation tolerance of the IK [rad].
        max_iterations: Iteration cap of each IK attempt.
        restarts: Restarts for the first pose (see :func:`solve_pose_ik`).
        seed: Seed of those restarts.

    Returns:
        W_nn at each pose, shape (N,) [kg].

    Raises:
        OutsideJointLimits: If a pose is reached only outside the limits.
        InverseKinematicsFailed: If a pose is not reached.
        SingularConfiguration: If W is singular at a pose (the cap is off).
        InvalidInput: On a bad argument (named in the message).
        InvalidShape: If ``normal`` has the wrong shape.
    """
    check_robot(robot)
    count = len(_as_poses(poses))
    directions = _unit_normals(normal, count, robot.task_axes.translation_dimension)
    configurations = solve_pose_path(
        robot,
        poses,
        q_initial,
        tolerance_m=tolerance_m,
        tolerance_rad=tolerance_rad,
        max_iterations=max_iterations,
        restarts=restarts,
        seed=seed,
    )
    at_rest = np.zeros(robot.nv)
    padded = np.zeros(robot.task_dimension)
    inertias = np.empty(count)
    for index, q in enumerate(configurations):
        inertia = robot.compute_task_dynamics(q, at_rest).inertia
        padded[: directions.shape[1]] = directions[index]
        try:
            inverse_nn = float(padded @ np.linalg.solve(inertia, padded))
        except np.linalg.LinAlgError as err:
            raise SingularConfiguration(q, "the task inertia W is singular") from err
        if not inverse_nn > 0.0:
            raise SingularConfiguration(q, f"n̂ᵀ W⁻¹ n̂ = {inverse_nn:.3g} is not positive")
        inertias[index] = 1.0 / inverse_nn
    return inertias


def _as_poses(poses: Sequence[Pose]) -> list[tuple[np.ndarray, np.ndarray]]:
    """``poses`` checked, as (position, rotation) pairs.

    Raises:
        InvalidInput: Naming ``poses`` or the bad entry.
    """
    if isinstance(poses, (str, bytes, pin.SE3)) or not isinstance(poses, Sequence) or not poses:
        raise InvalidInput(
            "poses",
            "a non-empty sequence of pinocchio.SE3 or (position, rotation) pairs",
            type(poses).__name__ if not isinstance(poses, Sequence) else repr(poses)[:60],
        )
    checked = []
    for index, pose in enumerate(poses):
        name = f"poses[{index}]"
        if isinstance(pose, pin.SE3):
            position, rotation = pose.translation, pose.rotation
        elif isinstance(pose, (tuple, list)) and len(pose) == 2:
            position, rotation = pose
        else:
            raise InvalidInput(
                name, "a pinocchio.SE3 or a (position, rotation) pair", type(pose).__name__
            )
        checked.append(
            (
                as_vector(f"{name} position", position, 3),
                check_rotation(f"{name} rotation", rotation),
            )
        )
    return checked


def _unit_normals(normal: npt.ArrayLike, count: int, size: int) -> np.ndarray:
    """``normal`` as ``count`` unit rows of ``size`` components.

    Raises:
        InvalidShape: If it is neither (size,) nor (count, size).
        InvalidInput: If a normal is zero or not finite.
    """
    array = np.asarray(normal, dtype=float)
    if array.shape == (size,):
        array = np.broadcast_to(array, (count, size))
    elif array.shape != (count, size):
        raise InvalidShape("normal", f"shape ({size},) or ({count}, {size})", str(array.shape))
    lengths = np.linalg.norm(array, axis=1)
    if not np.all(np.isfinite(lengths) & (lengths > 0.0)):
        raise InvalidInput("normal", "finite, non-zero normals", str(array.tolist()))
    return array / lengths[:, None]


__all__ = [
    "ERROR_DAMPING",
    "LIMIT_GAIN",
    "Pose",
    "normal_inertia_along",
    "solve_pose_ik",
    "solve_pose_path",
]
