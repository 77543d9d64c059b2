"""The robot and its world: Pinocchio model, task spaces, loading, checks, IK, surfaces.

The lowest layer: it imports nothing of hic but :mod:`hic.exceptions` and
the input checks.
"""

from hic.model.estimated_surface import EstimatedSurface
from hic.model.inverse_kinematics import solve_pose_ik, solve_position_ik
from hic.model.loading import available_robots, load_robot
from hic.model.pose_ik import normal_inertia_along, solve_pose_path
from hic.model.robot import JointState, RobotModel
from hic.model.surfaces import Cylinder, ImplicitSurface, Plane, Sphere, Surface
from hic.model.task_space import TaskAxes, TaskDynamics
from hic.model.wrist_sensor import ToolEstimate, WristSensor, identify_tool

__all__ = [
    "Cylinder",
    "EstimatedSurface",
    "ImplicitSurface",
    "JointState",
    "Plane",
    "RobotModel",
    "Sphere",
    "Surface",
    "TaskAxes",
    "TaskDynamics",
    "ToolEstimate",
    "WristSensor",
    "available_robots",
    "identify_tool",
    "load_robot",
    "normal_inertia_along",
    "solve_pose_ik",
    "solve_pose_path",
    "solve_position_ik",
]
