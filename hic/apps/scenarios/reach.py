"""Whether a scenario's path can be met: inverse kinematics within the joint limits."""

from __future__ import annotations

import numpy as np

from hic.control.stability import effective_normal_inertia
from hic.exceptions import InverseKinematicsFailed, OutsideJointLimits, WorkspaceError
from hic.model.inverse_kinematics import solve_pose_ik, solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface
from hic.trajectory import Trajectory

PATH_SURFACE_TOLERANCE_M = 0.02
"""How far a path point may be from the surface [m] before the path is said to miss it."""

PATH_SAMPLES = 24
"""Path points checked for reachability before a run."""


def _reach(
    robot: RobotModel,
    point: np.ndarray,
    q_guess: np.ndarray,
    what: str,
    rotation: np.ndarray | None = None,
) -> np.ndarray:
    """IK to ``point`` (and ``rotation``, for pose tasks) within the joint limits.

    Raises:
        WorkspaceError: Naming ``what``, if the IK fails or leaves the limits.
    """
    try:
        if rotation is None:
            q = solve_position_ik(robot, point, q_guess, tolerance=1e-7)
        else:
            q = solve_pose_ik(robot, point, rotation, q_guess, tolerance=1e-7)
    except OutsideJointLimits as err:
        raise WorkspaceError(
            f"{what} {np.round(point, 4).tolist()} m",
            f"reachable only outside the joint limits of {', '.join(err.joints)}",
        ) from err
    except InverseKinematicsFailed as err:
        unit = "mm" if rotation is None else "mm and mrad"
        raise WorkspaceError(
            f"{what} {np.round(point, 4).tolist()} m",
            f"out of the {robot.name}'s reach "
            f"{'' if rotation is None else 'with the desired orientation '}"
            f"(IK residual {err.residual * 1e3:.1f} {unit})",
        ) from err
    model = robot.model
    outside = (q < model.lowerPositionLimit) | (q > model.upperPositionLimit)
    if outside.any():
        joints = [str(model.names[int(index) + 1]) for index in np.flatnonzero(outside)]
        raise WorkspaceError(
            f"{what} {np.round(point, 4).tolist()} m",
            f"reachable only outside the joint limits of {', '.join(joints)}",
        )
    return q


def _check_path(
    robot: RobotModel,
    surface: Surface,
    path: Trajectory,
    q_start: np.ndarray,
    start_time: float,
    end_time: float,
) -> list[float]:
    """Every sampled path point lies on the surface and is reachable; W_nn at each."""
    q = q_start
    inertias = []
    for time in np.linspace(start_time, end_time, PATH_SAMPLES):
        sample = path.sample(float(time))
        point = sample.position
        distance = surface.signed_distance(point)
        if abs(distance) > PATH_SURFACE_TOLERANCE_M:
            raise WorkspaceError(
                f"path point at t = {time:.2f} s",
                f"{abs(distance) * 1e3:.0f} mm {'inside' if distance > 0 else 'away from'} "
                f"the surface (at most {PATH_SURFACE_TOLERANCE_M * 1e3:.0f} mm): the path "
                "does not follow the surface it is to press on",
            )
        q = _reach(robot, point, q, f"path point at t = {time:.2f} s", sample.rotation)
        dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
        inertias.append(effective_normal_inertia(dynamics.inertia, surface.normal(point)))
    return inertias


__all__ = ["PATH_SAMPLES", "PATH_SURFACE_TOLERANCE_M"]
