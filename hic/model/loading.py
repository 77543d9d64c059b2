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
from hic.model.joint_types import FLOATING_JOINTS
from hic.model.meshless_loading import load_example_robot_data as _load_example_robot_data
from hic.model.physical_checks import find_model_problem
from hic.model.robot import RobotModel
from hic.model.task_space import TaskAxes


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
    "planar_3link": ShippedRobot(
        urdf="planar_3link/planar_3link.urdf",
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
    "kinova": "j2s6s200_end_effector",
    "xarm7": "link_eef",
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


EXAMPLE_ROBOT_DATA_REFUSED: dict[str, str] = {
    "alex_psyonic_hands": "hand link inertias break the triangle inequality (by 9 %)",
    "allegro_left_hand": "finger link inertias break the triangle inequality (by 20 %)",
    "allegro_right_hand": "finger link inertias break the triangle inequality (by 20 %)",
    "bravo7_gripper": "its finger joints move no mass (M is singular)",
    "double_pendulum": "its URDF gives effort limits of 0 N m",
    "double_pendulum_continuous": "its URDF gives effort limits of 0 N m",
    "double_pendulum_simple": "its URDF gives effort limits of 0 N m",
    "tiago": "the antenna link inertias are not positive semi-definite",
    "tiago_dual": "the antenna link inertias are not positive semi-definite",
    "tiago_no_hand": "the antenna link inertias are not positive semi-definite",
}
"""Fixed-base example-robot-data robots whose descriptions break hic's load-time
checks (:mod:`hic.model.description_checks`), with the reason; :func:`available_robots` leaves them
out and :func:`load_robot` refuses them with the precise error. Found by
loading every fixed-base robot of example-robot-data 4.x."""


def available_robots() -> list[str]:
    """Names that :func:`load_robot` accepts: shipped robots, then example-robot-data.

    The example-robot-data robots listed are the fixed-base ones according to
    the package's own metadata (its loaders' ``free_flyer``), less those in
    :data:`EXAMPLE_ROBOT_DATA_REFUSED`; nothing is loaded, so this is fast.
    Robots without a default end effector (not in
    :data:`EXAMPLE_ROBOT_DATA_FRAMES`) need ``end_effector_frame``.
    """
    return sorted(SHIPPED_ROBOTS) + sorted(
        name
        for name, floating in _example_robot_data_bases().items()
        if not floating and name not in EXAMPLE_ROBOT_DATA_REFUSED
    )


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
        InvalidInput: If ``name`` is not a string; if an example-robot-data
            robot without a default end effector (see
            :data:`EXAMPLE_ROBOT_DATA_FRAMES`) is loaded without
            ``end_effector_frame`` (the message lists its frames); or if the
            task does not fit the robot (``task_axes``, see
            :class:`~hic.model.robot.RobotModel`).
        RobotNotFound: If ``name`` is unknown (the message lists known names).
        FrameNotFound: If the frame is not in the model.
        RobotDescriptionError: If the robot has a floating base (known from
            example-robot-data's metadata, before anything is loaded) or its
            description breaks a check of :mod:`hic.model.description_checks`.
    """
    if not isinstance(name, str):
        raise InvalidInput("name", "a robot name (str), see hic.available_robots()", repr(name))
    if name in SHIPPED_ROBOTS:
        spec = SHIPPED_ROBOTS[name]
        return RobotModel.from_urdf(
            shipped_urdf_path(name),
            spec.end_effector_frame if end_effector_frame is None else end_effector_frame,
            spec.task_axes if task_axes is None else task_axes,
            gravity=spec.gravity if gravity is None else gravity,
            name=name,
            check_urdf=False,  # shipped: validated by tests/test_robot_descriptions.py
        )
    bases = _example_robot_data_bases()
    if name not in bases:
        raise RobotNotFound(name, available_robots())
    if bases[name]:
        raise _floating_base_error(name, "JointModelFreeFlyer")
    try:
        loaded = _load_example_robot_data(name)
    except Exception as err:  # the loaders raise whatever Pinocchio or the parser raise
        raise RobotDescriptionError(name, f"example-robot-data cannot load it: {err}") from err
    # The packaged URDF is validated with yourdfpy by the test suite
    # (tests/test_robot_descriptions.py), not here: yourdfpy costs 0.7 s of
    # imports. Pinocchio's model is checked below.
    urdf_path = loaded.urdf
    locked = EXAMPLE_ROBOT_DATA_LOCKED_JOINTS.get(name, ())
    if locked:
        loaded = loaded.reduced(locked)
    model = loaded.model
    if model.njoints > 1 and model.joints[1].shortname() in FLOATING_JOINTS:
        raise _floating_base_error(name, model.joints[1].shortname())
    problem = find_model_problem(model)
    if problem is not None:
        raise RobotDescriptionError(urdf_path or name, problem.reason)
    frame = (
        EXAMPLE_ROBOT_DATA_FRAMES.get(name) if end_effector_frame is None else end_effector_frame
    )
    if frame is None:
        raise InvalidInput(
            "end_effector_frame",
            f"a frame name for {name!r}, which has no default end effector; its frames: "
            f"{', '.join(f.name for f in model.frames)}",
            "None",
        )
    return RobotModel(
        model,
        frame,
        TaskAxes.XYZ if task_axes is None else task_axes,
        gravity=gravity,
        urdf_path=urdf_path,
        name=name,
        visual_model=loaded.visual_model,
    )


def _floating_base_error(name: str, root_joint: str) -> RobotDescriptionError:
    return RobotDescriptionError(
        name,
        f"a floating-base robot (root joint {root_joint}); hic controls fixed-base arms "
        f"such as {', '.join(sorted(EXAMPLE_ROBOT_DATA_FRAMES))}",
    )


def _example_robot_data_bases() -> dict[str, bool]:
    """Each example-robot-data robot's name and whether its loader adds a floating base."""
    try:
        from example_robot_data.robots_loader import ROBOTS
    except ImportError:  # pragma: no cover - the dependency is declared
        return {}
    return {name: bool(getattr(loader, "free_flyer", False)) for name, loader in ROBOTS.items()}


__all__ = [
    "EXAMPLE_ROBOT_DATA_FRAMES",
    "EXAMPLE_ROBOT_DATA_LOCKED_JOINTS",
    "EXAMPLE_ROBOT_DATA_REFUSED",
    "SHIPPED_ROBOTS",
    "ShippedRobot",
    "available_robots",
    "load_robot",
    "shipped_urdf_path",
]
