"""The large robot of the growth table: a 19-joint Baxter pressing on a plane.

The Baxter of example-robot-data has nv = 19 (the head, both arms and their
grippers). The task is the left gripper's position (m = 3); the other 16
joints are held by the null-space posture at the start, both arms bent in
front of the robot. The gripper approaches a horizontal plane 4 cm below it,
presses 20 N and slides 10 cm along x; B_fd is designed for ζ = 1 with W_nn
at the contact point (:func:`hic.control.stability.design_force_damping`).
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin

from hic.apps.bench.case import BenchCase
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.control.posture import NullSpacePosture
from hic.control.stability import design_force_damping, effective_normal_inertia
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.surfaces import Plane, Surface
from hic.sim.environment import SpringEnvironment
from hic.sim.factory import make_plant
from hic.sim.loop import TickCallback, simulate
from hic.trajectory import LineTrajectory, Trajectory, approach_then

LARGE_ARM_CASE = "baxter_plane/model-based"
"""Name of the large-robot case of the growth table."""

_BAXTER_BENT = {"s0": 0.6, "s1": -0.6, "e1": 1.6, "w1": 0.9}
"""Baxter's arms bent in front of it [rad] (mirrored for the right arm): the start."""


def large_arm_case() -> BenchCase:
    """The Baxter presses 20 N on a horizontal plane 4 cm below its left gripper and slides."""
    robot = load_robot("baxter", "xyz", end_effector_frame="left_gripper")
    model = robot.model
    q_start = pin.neutral(model)
    for index in range(1, model.njoints):
        name = str(model.names[index])
        for side, sign in (("left_", 1.0), ("right_", -1.0)):
            joint = name.removeprefix(side)
            if name.startswith(side) and joint in _BAXTER_BENT:
                value = _BAXTER_BENT[joint]
                q_start[model.joints[index].idx_q] = sign * value if joint == "s0" else value
    start = robot.frame_position(q_start)
    normal = np.array([0.0, 0.0, -1.0])  # into the table, below the gripper
    contact = start + 0.04 * normal
    surface: Surface = Plane(normal, -float(normal @ contact))
    depth = 0.003 * normal  # the path runs 3 mm inside the surface: λ_d = 20 N needs 0.2 mm
    path: Trajectory = LineTrajectory(
        contact + depth, contact + depth + (0.1, 0.0, 0.0), 2.0, start_time=1.7, force_normal=20.0
    )
    trajectory = approach_then(path, start, 1.5, start_time=0.2)
    stiffness, period, duration = 1.0e5, 1.0 / 500.0, 4.0
    q_contact = solve_position_ik(robot, contact, q_start)
    inertia = effective_normal_inertia(
        robot.compute_task_dynamics(q_contact, np.zeros(robot.nv)).inertia, normal
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        design = design_force_damping(1.0, 0.8, stiffness, (inertia, inertia), period)
    gains = ImpedanceGains(
        alpha=0.8, damping_position=80.0, damping_force=design.damping_force, stiffness=1600.0
    )
    environment = SpringEnvironment(surface, stiffness)

    def make_controller(backend: str) -> HybridImpedanceController:
        return HybridImpedanceController(
            robot,
            surface,
            gains,
            "model_based",
            control_period=period,
            posture=NullSpacePosture(robot, q_start),
            backend=backend,
        )

    def run(plant: str, duration_s: float | None, on_tick: TickCallback | None) -> None:
        controller = make_controller("python")
        simulated = make_plant(
            plant, robot, environment, q_start, control_period=period, substeps=50
        )
        simulate(controller, simulated, trajectory, duration_s or duration, on_tick=on_tick)

    return BenchCase(
        name=LARGE_ARM_CASE,
        group="baxter_plane",
        robot="baxter xyz",
        law="model_based",
        mass_scale=1.0,
        duration_s=duration,
        substeps=50,
        control_period=period,
        true_robot=robot,
        environment=environment,
        make_controller=make_controller,
        run=run,
    )


__all__ = ["LARGE_ARM_CASE", "large_arm_case"]
