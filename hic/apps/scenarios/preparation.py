"""A scenario checked against its robot: start, trajectory, W_nn along the path and gains.

Before a run, :func:`prepare_scenario` checks the task: the approach must
start in free space, the path must meet the surface, and every sampled
path point must be reachable within the joint limits, with the desired
orientation for pose tasks (:class:`~hic.exceptions.WorkspaceError`
otherwise).
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from hic.apps.scenarios.design import _scenario_gains, scenario_contact_limit
from hic.apps.scenarios.reach import _check_path, _reach
from hic.apps.scenarios.scenario import Scenario
from hic.control.gains import ImpedanceGains
from hic.control.stability import effective_normal_inertia
from hic.exceptions import ContactStabilityWarning, WorkspaceError
from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.trajectory import Trajectory, approach_then


@dataclass(frozen=True)
class PreparedScenario:
    """A scenario checked against its robot and ready to run.

    Attributes:
        scenario: The scenario.
        robot: The true robot (task axes set).
        q_start: Start configuration, shape (nq,) [rad].
        trajectory: Approach, then the contact path.
        path: The contact path alone.
        gains: Target impedance, with B_fd from the damping ratio.
        normal_inertia: W_nn at the first contact point [kg], the contact
            mode's inertia 1 / (n̂ᵀ W⁻¹ n̂) (:func:`hic.control.stability.effective_normal_inertia`).
        normal_inertia_range: The smallest and largest W_nn along the path
            [kg]; B_fd is designed over this range (:mod:`hic.control.stability`).
        contact_limit: Why contact cannot be held at the control period
            (the first impact rebounds faster than the loop, or the best
            B_fd leaves the contact mode with ζ below
            :data:`~hic.apps.scenarios.design.MIN_DESIGN_DAMPING_RATIO`), or
            None. ``hic run`` refuses such a scenario; :func:`prepare_scenario`
            warns.
        damping_ratios: The worst discrete ζ of the contact mode that each
            law's designed B_fd reaches over the W_nn range (the DOB's is
            often below the requested ζ: its best, which is what it gets).
        steady_interval_s: The sliding window ``(start, end)`` [s].
        duration_s: Simulated time [s].
    """

    scenario: Scenario
    robot: RobotModel
    q_start: np.ndarray
    trajectory: Trajectory
    path: Trajectory
    gains: ImpedanceGains
    normal_inertia: float
    normal_inertia_range: tuple[float, float]
    contact_limit: str | None
    damping_ratios: dict[str, float]
    steady_interval_s: tuple[float, float]
    duration_s: float


def _path_times(path: Trajectory) -> tuple[float, float]:
    start = float(getattr(path, "start_time", 0.0))
    return start, float(getattr(path, "end_time", start))


def prepare_scenario(scenario: Scenario) -> PreparedScenario:
    """Check a scenario against its robot and build its trajectory and gains.

    Raises:
        RobotNotFound: If the robot is unknown.
        WorkspaceError: If the path misses the surface, or a path point is out
            of reach or needs a configuration outside the joint limits.
    """
    robot = load_robot(scenario.robot, scenario.task_axes)
    surface = scenario.surface
    first_path = scenario.make_path(None)
    start_time, end_time = _path_times(first_path)
    contact_point = first_path.sample(start_time).position
    normal = surface.normal(contact_point)
    approach_from = contact_point - scenario.approach_distance_m * normal
    if surface.signed_distance(approach_from) >= 0.0:
        raise WorkspaceError(
            f"start {np.round(approach_from, 4).tolist()} m",
            "inside the environment: the approach must start in free space (φ < 0)",
        )
    q_start = _reach(robot, approach_from, np.asarray(scenario.q_guess, dtype=float), "start")
    rotation = robot.frame_placement(q_start).rotation if scenario.task_axes == "pose" else None
    path = scenario.make_path(rotation)
    inertias = _check_path(robot, surface, path, q_start, start_time, end_time)
    trajectory = approach_then(
        path, approach_from, scenario.approach_duration_s, start_time=scenario.approach_start_s
    )
    q_contact = _reach(robot, contact_point, q_start, "first contact point")
    normal_inertia = effective_normal_inertia(
        robot.compute_task_dynamics(q_contact, np.zeros(robot.nv)).inertia, normal
    )
    inertia_range = (min(*inertias, normal_inertia), max(*inertias, normal_inertia))
    gains, design = _scenario_gains(scenario, inertia_range, "model_based", 1.0)
    _, dob_design = _scenario_gains(scenario, inertia_range, "dob", scenario.dob_mass_scale)
    contact_limit = scenario_contact_limit(
        scenario, inertia_range, "model_based", design
    ) or scenario_contact_limit(scenario, inertia_range, "dob", dob_design)
    if contact_limit is not None:
        warnings.warn(contact_limit, ContactStabilityWarning, stacklevel=2)
    return PreparedScenario(
        scenario=scenario,
        robot=robot,
        q_start=q_start,
        trajectory=trajectory,
        path=path,
        gains=gains,
        normal_inertia=normal_inertia,
        normal_inertia_range=inertia_range,
        contact_limit=contact_limit,
        damping_ratios={"model_based": design.damping_ratio, "dob": dob_design.damping_ratio},
        steady_interval_s=(start_time + scenario.settle_s, end_time),
        duration_s=end_time + scenario.hold_s,
    )


__all__ = ["PreparedScenario", "prepare_scenario"]
