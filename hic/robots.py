"""Loading robots by name: the arms shipped in ``robots/`` and example-robot-data.

The shipped descriptions are installed with the package as
``hic.robot_files``; example-robot-data robots come from the installed
``example-robot-data`` package. No network access is ever made.
"""

from __future__ import annotations

from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy.typing as npt

from hic.exceptions import InvalidInput, RobotDescriptionError, RobotNotFound
from hic.robot import RobotModel
from hic.task_space import TaskAxes
from hic.urdf import validate_urdf


@dataclass(frozen=True)
class ShippedRobot:
    """A robot description shipped in ``robots/``.

    Attributes:
        urdf: Path of the URDF inside the ``robots/`` directory.
        end_effector_frame: Default end-effector frame.
        task_axes: Default task axes.
        gravity: Gravity in the world frame, shape (3,) [m/s²].
    """

    urdf: str
    end_effector_frame: str
    task_axes: TaskAxes
    gravity: tuple[float, float, float]


SHIPPED_ROBOTS: dict[str, ShippedRobot] = {
    "planar_2link": ShippedRobot(
        urdf="planar_2link/planar_2link.urdf",
        end_effector_frame="ee",
        task_axes=TaskAxes.XY,
        gravity=(0.0, -9.81, 0.0),
    ),
}
"""Robots whose URDF ships with hic."""

EXAMPLE_ROBOT_DATA_FRAMES: dict[str, str] = {
    "ur3": "tool0",
    "ur5": "tool0",
    "ur10": "tool0",
    "panda": "panda_hand_tcp",
}
"""Default end-effector frames of example-robot-data arms; other robots of
example-robot-data load too when a frame is given."""

EXAMPLE_ROBOT_DATA_LOCKED_JOINTS: dict[str, tuple[str, ...]] = {
    "panda": ("panda_finger_joint1", "panda_finger_joint2"),
}
"""Joints locked at their reference position when loading: the Panda's
fingers, so that ``load_robot("panda")`` is the 7-joint arm."""


def shipped_urdf_path(name: str) -> Path:
    """Path of a shipped robot's URDF file.

    Raises:
        RobotNotFound: If ``name`` is not shipped with hic.
    """
    if name not in SHIPPED_ROBOTS:
        raise RobotNotFound(name, sorted(SHIPPED_ROBOTS))
    root = resources.files("hic.robot_files")
    return Path(str(root.joinpath(SHIPPED_ROBOTS[name].urdf)))


def available_robots() -> list[str]:
    """Names accepted by :func:`load_robot`: shipped robots, then example-robot-data."""
    return sorted(SHIPPED_ROBOTS) + sorted(_example_robot_data_names())


def load_robot(
    name: str,
    task_axes: TaskAxes | str | None = None,
    *,
    end_effector_frame: str | None = None,
    gravity: npt.ArrayLike | None = None,
) -> RobotModel:
    """Load a robot by name.

    Args:
        name: A shipped robot (``"planar_2link"``) or an example-robot-data
            robot (``"ur5"``, ``"panda"``, ...). The Panda loads with its
            fingers locked (7 joints, see
            :data:`EXAMPLE_ROBOT_DATA_LOCKED_JOINTS`).
        task_axes: Task coordinates; the shipped default, or ``"xyz"``.
        end_effector_frame: Frame name; the default for known arms.
        gravity: Gravity in the world frame, shape (3,) [m/s²]; the shipped
            default, or Pinocchio's.

    Returns:
        The robot model.

    Raises:
        RobotNotFound: If ``name`` is unknown (the message lists known names).
        FrameNotFound: If the frame is not in the model.
        RobotDescriptionError: If the robot has a floating base.
        InvalidInput: If an example-robot-data robot without a default end
            effector (see :data:`EXAMPLE_ROBOT_DATA_FRAMES`) is loaded
            without ``end_effector_frame`` (the message lists its frames).
    """
    if name in SHIPPED_ROBOTS:
        spec = SHIPPED_ROBOTS[name]
        return RobotModel.from_urdf(
            shipped_urdf_path(name),
            end_effector_frame or spec.end_effector_frame,
            task_axes or spec.task_axes,
            gravity=spec.gravity if gravity is None else gravity,
            name=name,
        )
    if name not in _example_robot_data_names():
        raise RobotNotFound(name, available_robots())
    import example_robot_data

    wrapper = example_robot_data.load(name)
    urdf_path = getattr(wrapper, "urdf", None)
    locked = EXAMPLE_ROBOT_DATA_LOCKED_JOINTS.get(name, ())
    if locked:
        ids = [wrapper.model.getJointId(joint) for joint in locked]
        wrapper = wrapper.buildReducedRobot(ids, wrapper.q0)
    if urdf_path is not None:
        validate_urdf(urdf_path)
    model = wrapper.model
    if model.njoints > 1 and model.joints[1].shortname() in _FLOATING_JOINTS:
        raise RobotDescriptionError(
            name,
            f"a floating-base robot (root joint {model.joints[1].shortname()}); hic controls "
            f"fixed-base arms such as {', '.join(sorted(EXAMPLE_ROBOT_DATA_FRAMES))}",
        )
    frame = end_effector_frame or EXAMPLE_ROBOT_DATA_FRAMES.get(name)
    if frame is None:
        raise InvalidInput(
            "end_effector_frame",
            f"a frame name for {name!r}, which has no default end effector; its frames: "
            f"{', '.join(f.name for f in model.frames)}",
            "None",
        )
    return RobotModel(
        wrapper.model,
        frame,
        task_axes or TaskAxes.XYZ,
        gravity=gravity,
        urdf_path=urdf_path,
        name=name,
        visual_model=wrapper.visual_model,
    )


_FLOATING_JOINTS = frozenset({"JointModelFreeFlyer", "JointModelPlanar", "JointModelSpherical"})
"""Root joints of mobile or legged robots, which hic's fixed-base controller cannot drive."""


def _example_robot_data_names() -> list[str]:
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - the dependency is declared
        return []
    return list(ROBOTS)


__all__ = [
    "EXAMPLE_ROBOT_DATA_FRAMES",
    "EXAMPLE_ROBOT_DATA_LOCKED_JOINTS",
    "SHIPPED_ROBOTS",
    "ShippedRobot",
    "available_robots",
    "load_robot",
    "shipped_urdf_path",
]
