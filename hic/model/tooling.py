"""Base and tool: the robot mounted somewhere in the world, and a tool at its flange.

Two "copy with a change" variants of a :class:`~hic.model.robot.RobotModel`
(issue 21 item 2). Where a link's inertia lives in a Pinocchio 4 model: a
link on a fixed joint has it on its ``FIXED_JOINT`` frame (and summed into
the joint's body); the link of a moving joint only in the joint's body, less
every inertia-carrying frame on the joint. The TCP is a ``BODY`` frame
carrying the tool's inertia, so ``with_tool(..., replacing=<the TCP>)``
swaps tools.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Protocol, TypeAlias, TypeVar, runtime_checkable

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import (
    ROTATION_ATOL,
    _as_real_array,
    as_vector,
    check_non_negative,
    check_rotation,
    describe,
)
from hic.exceptions import FrameNotFound, InvalidInput, InvalidParameter, InvalidShape
from hic.model.physical_checks import inertia_problem
from hic.model.task_space import TaskAxes

PlacementLike: TypeAlias = pin.SE3 | npt.ArrayLike | tuple[npt.ArrayLike, npt.ArrayLike]
"""A rigid placement: a ``pinocchio.SE3``, a 4×4 homogeneous transform [m], or
``(position, rotation)``, shape (3,) [m] and (3, 3)."""

Visual: TypeAlias = pin.GeometryModel | Callable[[], pin.GeometryModel | None] | None


@runtime_checkable
class RobotLike(Protocol):
    """What the variants read of a RobotModel: a protocol, so robot.py can bind them as methods."""

    end_effector_frame: str
    task_axes: TaskAxes
    urdf_path: Path | None
    name: str
    max_task_inertia: float
    _visual_model: Visual

    @property
    def model(self) -> pin.Model:
        """The Pinocchio model."""

    def __init__(
        self,
        model: pin.Model,
        end_effector_frame: str,
        task_axes: TaskAxes | str = ...,
        *,
        urdf_path: str | Path | None = ...,
        name: str | None = ...,
        visual_model: Visual = ...,
        max_task_inertia: float = ...,
    ) -> None: ...


RobotT = TypeVar("RobotT", bound=RobotLike)
"""A :class:`~hic.model.robot.RobotModel`; the variants return the robot's own class."""

INERTIA_SYMMETRY_RTOL = 1e-9
"""Largest ``|I - Iᵀ|`` of a tool inertia, relative to its largest entry."""

MASS_RTOL = 1e-9
"""A body whose mass falls to within this fraction of its former mass is left with none."""


def as_placement(name: str, value: object) -> pin.SE3:
    """A new ``pinocchio.SE3`` from an SE3, a 4×4 transform or ``(position, rotation)``.

    The rotation must be one within :data:`~hic._validation.ROTATION_ATOL`
    (then it is made exact by an SVD), a 4×4's last row (0, 0, 0, 1).

    Raises:
        InvalidShape: If ``value`` is neither an SE3, a (4, 4) array nor a pair.
        InvalidInput: If it is not rigid (the message starts with ``name``).
        NonFiniteInput: On NaN or Inf.
    """
    if isinstance(value, pin.SE3):
        position, rotation = np.array(value.translation), np.array(value.rotation)
    elif isinstance(value, (tuple, list)) and len(value) == 2:
        position, rotation = value
    else:
        expected = "a pinocchio.SE3, a (4, 4) homogeneous transform or (position, rotation)"
        matrix = _as_real_array(name, value, expected)
        if matrix.shape != (4, 4):
            raise InvalidShape(name, expected, f"shape {matrix.shape}")
        matrix = as_vector(name, matrix.ravel(), 16).reshape(4, 4)  # NaN: NonFiniteInput
        if np.abs(matrix[3] - (0.0, 0.0, 0.0, 1.0)).max() > ROTATION_ATOL:
            raise InvalidInput(name, "a last row (0, 0, 0, 1)", str(matrix[3].tolist()))
        position, rotation = matrix[:3, 3], matrix[:3, :3]
    position = as_vector(f"{name} position", position, 3).copy()
    rotation = check_rotation(f"{name} rotation", rotation)
    if np.abs(rotation.T @ rotation - np.eye(3)).max() > 1e-12:
        left, _, right = np.linalg.svd(rotation)
        rotation = left @ right
    return pin.SE3(rotation, position)


# ---------------------------------------------------------------------- base
def with_base(robot: RobotT, placement: PlacementLike) -> RobotT:
    """Return the robot mounted at ``placement`` in the world.

    The joints, frames, base inertia and visual geometry on the universe are
    premultiplied by ``placement``, so ``world_T_frame' = placement *
    world_T_frame`` for every frame. M(q) is unchanged, the
    LOCAL_WORLD_ALIGNED Jacobians are rotated, and gravity keeps its world
    direction (a rotated base changes the gravity torques). Mounting twice
    composes, the second placement on the left.

    Args:
        robot: The robot; not modified.
        placement: The base in the world, ``world_T_base`` (:func:`as_placement`) [m].

    Returns:
        A new RobotModel (same end-effector frame, task axes, limits, name...).

    Raises:
        InvalidInput: Naming ``robot`` or ``placement``.
    """
    _check_robot(robot)
    base = as_placement("placement", placement)
    model = pin.Model(robot.model)
    for joint in range(1, model.njoints):
        if model.parents[joint] == 0:
            model.jointPlacements[joint] = base * model.jointPlacements[joint]
    for index in range(1, model.nframes):  # frame 0, "universe", is the world
        frame = model.frames[index]
        if frame.parentJoint == 0:
            frame.placement = base * frame.placement
            model.frames[index] = frame
    model.inertias[0] = base.act(model.inertias[0])

    def move(geometry: pin.GeometryModel) -> None:
        for index, item in enumerate(geometry.geometryObjects):
            if item.parentJoint == 0:
                item.placement = base * item.placement
                geometry.geometryObjects[index] = item

    return _rebuilt(robot, model, robot.end_effector_frame, move)


# ---------------------------------------------------------------------- tool
def with_tool(
    robot: RobotT,
    name: str,
    placement: PlacementLike,
    *,
    mass: float | None = None,
    com: npt.ArrayLike = (0.0, 0.0, 0.0),
    inertia: npt.ArrayLike | None = None,
    replacing: str | Sequence[str] | None = None,
    parent_frame: str | None = None,
) -> RobotT:
    """Return the robot with a tool: a TCP frame as end effector, the tool's inertia for the old.

    The frame ``name`` at ``placement`` in ``parent_frame`` becomes the end
    effector. The links in ``replacing`` (the Panda's ``"panda_hand"``,
    ``"panda_leftfinger"``, ``"panda_rightfinger"``) lose their inertia and
    their visual geometry (their frames stay); the tool's body, in the TCP
    frame, is added to the TCP's joint:
    ``I_joint' = I_joint - Σ joint_T_link I_link + joint_T_tcp I_tool``.

    Args:
        robot: The robot; not modified.
        name: Name of the TCP frame, new in the model.
        placement: The TCP in ``parent_frame``, ``parent_T_tcp`` (:func:`as_placement`) [m].
        mass: Tool mass [kg], >= 0; None for no tool body (nor ``com``, ``inertia``).
        com: Tool centre of mass in the TCP frame, shape (3,) [m].
        inertia: Tool inertia about its centre of mass in TCP axes, shape
            (3, 3) [kg m²], symmetric PSD (triangle inequality); None: a point mass.
        replacing: Link (body frame) name(s) whose inertia the tool replaces.
        parent_frame: Frame of ``placement``; None for the end-effector frame.

    Returns:
        A new RobotModel whose end-effector frame is ``name`` (same task axes, ...).

    Raises:
        FrameNotFound: Naming ``parent_frame``
            or ``replacing``, listing the frames.
        InvalidInput: Naming ``name`` (empty, or taken), ``placement``,
            ``replacing`` (a name twice, not a body frame, on the base),
            ``parent_frame`` (on the base), or ``mass`` (None with ``com`` or
            ``inertia`` given).
        InvalidParameter: Naming ``mass`` (< 0), ``inertia`` (not symmetric,
            PSD, triangle inequality; nonzero at mass 0) or ``replacing`` (a
            body left unphysical); ``model`` if M(q) becomes singular.
        InvalidShape: ``com`` or ``inertia`` of the wrong shape.
    """
    _check_robot(robot)
    model = pin.Model(robot.model)
    names = [frame.name for frame in model.frames]
    if not isinstance(name, str) or not name or model.existFrame(name):
        raise InvalidInput("name", "a new, non-empty frame name (str)", describe(name))
    parent_name = robot.end_effector_frame if parent_frame is None else parent_frame
    parent_id = _frame_id(model, "parent_frame", parent_name, names)
    parent = model.frames[parent_id]
    if parent.parentJoint == 0:
        raise InvalidInput("parent_frame", "a frame on a moving link", f"{parent_name!r}, the base")
    tcp = as_placement("placement", placement)
    tool = _tool_inertia(mass, com, inertia)
    replaced = _replaced_frames(model, replacing, names)
    joint = int(parent.parentJoint)
    joint_t_tcp = parent.placement * tcp
    changed = {joint} | {int(model.frames[index].parentJoint) for index in replaced}
    for index in replaced:
        _remove_link_inertia(model, index)
    tcp_frame = pin.Frame(name, joint, parent_id, joint_t_tcp, pin.FrameType.BODY, tool)
    model.addFrame(tcp_frame, False)
    if tool.mass > 0.0:
        model.inertias[joint] = model.inertias[joint] + joint_t_tcp.act(tool)
    for index in sorted(changed):
        _check_body(model, index)

    def drop(geometry: pin.GeometryModel) -> None:
        for item in [g.name for g in geometry.geometryObjects if g.parentFrame in replaced]:
            geometry.removeGeometryObject(item)

    return _rebuilt(robot, model, name, drop)


def _tool_inertia(
    mass: float | None, com: npt.ArrayLike, inertia: npt.ArrayLike | None
) -> pin.Inertia:
    """The tool's spatial inertia in the TCP frame (zero for ``mass=None``)."""
    com_vector = as_vector("com", com, 3)
    if mass is None:
        if inertia is not None or np.any(com_vector != 0.0):
            given = "inertia" if inertia is not None else "com"
            raise InvalidInput("mass", f"a tool mass [kg] when {given} is given", "None")
        return pin.Inertia.Zero()
    mass_kg = check_non_negative("mass", mass, unit="[kg]")
    if inertia is None:
        rotational = np.zeros((3, 3))
    else:
        rotational = _as_real_array("inertia", inertia, "a (3, 3) rotational inertia [kg m²]")
        if rotational.shape != (3, 3):
            raise InvalidShape("inertia", "shape (3, 3) [kg m²]", f"shape {rotational.shape}")
        rotational = as_vector("inertia", rotational.ravel(), 9).reshape(3, 3)  # NaN
        scale = float(np.abs(rotational).max())
        if np.abs(rotational - rotational.T).max() > INERTIA_SYMMETRY_RTOL * scale:
            raise InvalidParameter(
                "inertia", "a symmetric (3, 3) matrix [kg m²]", str(rotational.tolist())
            )
        rotational = 0.5 * (rotational + rotational.T)
    problem = inertia_problem(mass_kg, rotational)
    if problem is not None:
        raise InvalidParameter("inertia", *problem)
    if mass_kg == 0.0:
        return pin.Inertia.Zero()
    return pin.Inertia(mass_kg, com_vector.copy(), rotational)


def _replaced_frames(
    model: pin.Model, replacing: str | Sequence[str] | None, names: list[str]
) -> list[int]:
    """Frame ids of the links named by ``replacing``, checked."""
    if replacing is None:
        return []
    listed = [replacing] if isinstance(replacing, str) else replacing
    if not isinstance(listed, Sequence) or not all(isinstance(item, str) for item in listed):
        raise InvalidInput("replacing", "a link name or a sequence of them", describe(replacing))
    if len(set(listed)) != len(listed):
        raise InvalidInput("replacing", "each link named once", describe(list(listed)))
    ids = []
    for link in listed:
        index = _frame_id(model, "replacing", link, names)
        frame = model.frames[index]
        if frame.type != pin.FrameType.BODY:
            got = f"{link!r}, a {frame.type.name} frame"
            raise InvalidInput("replacing", "names of links (body frames)", got)
        if frame.parentJoint == 0:
            raise InvalidInput("replacing", "links that a joint moves", f"{link!r}, on the base")
        ids.append(index)
    return ids


def _remove_link_inertia(model: pin.Model, index: int) -> None:
    """Take the inertia of the link of body frame ``index`` out of its joint's body."""
    frame = model.frames[index]
    joint = int(frame.parentJoint)
    carrier = frame if _carries(frame.inertia) else model.frames[frame.parentFrame]
    if carrier is frame or (
        carrier.type == pin.FrameType.FIXED_JOINT and carrier.parentJoint == joint
    ):
        removed = carrier.placement.act(carrier.inertia)
        carrier.inertia = pin.Inertia.Zero()
        model.frames[index if carrier is frame else frame.parentFrame] = carrier
    elif carrier.type == pin.FrameType.JOINT:  # the link the joint itself carries
        removed = model.inertias[joint]
        for other in model.frames:
            if other.parentJoint == joint and _carries(other.inertia):
                removed = _subtracted(removed, other.placement.act(other.inertia), frame.name)
    else:
        return  # a link without inertia of its own in the model
    model.inertias[joint] = _subtracted(model.inertias[joint], removed, frame.name)


def _carries(inertia: pin.Inertia) -> bool:
    return bool(inertia.mass != 0.0 or np.any(np.asarray(inertia.inertia) != 0.0))


def _subtracted(whole: pin.Inertia, part: pin.Inertia, link: str) -> pin.Inertia:
    """``whole - part``; exactly zero when the mass left is rounding."""
    mass = float(whole.mass) - float(part.mass)
    if abs(mass) <= MASS_RTOL * max(float(whole.mass), float(part.mass)):
        return pin.Inertia.Zero()
    if mass < 0.0:
        got = f"{link!r}: {float(part.mass):g} kg out of a body of {float(whole.mass):g} kg"
        raise InvalidParameter("replacing", "links whose joint's body holds their mass", got)
    return whole - part


def _check_body(model: pin.Model, joint: int) -> None:
    """Refuse a joint body left unphysical by the removal (rounding aside)."""
    body = model.inertias[joint]
    problem = inertia_problem(float(body.mass), np.array(body.inertia))
    if problem is not None:
        got = f"the body of joint {str(model.names[joint])!r} left with {problem[1]}"
        raise InvalidParameter("replacing", problem[0], got)


def _check_robot(robot: object) -> None:
    """Refuse what is not a RobotModel (anything with its attributes and constructor passes)."""
    if not isinstance(robot, RobotLike):
        raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)


def _frame_id(model: pin.Model, argument: str, name: object, names: list[str]) -> int:
    if not isinstance(name, str) or not model.existFrame(name):
        raise FrameNotFound(str(name), names, argument)
    return int(model.getFrameId(name))


def _rebuilt(
    robot: RobotT,
    model: pin.Model,
    end_effector_frame: str,
    edit: Callable[[pin.GeometryModel], None],
) -> RobotT:
    """A RobotModel of ``model`` with the rest of ``robot``; its visuals edited when first read."""
    source = robot._visual_model  # the lazy form: robot.visual_model would load the meshes now

    def visual() -> pin.GeometryModel | None:
        geometry = source() if callable(source) else source
        if not isinstance(geometry, pin.GeometryModel):
            return None
        edited = pin.GeometryModel(geometry)
        edit(edited)
        return edited

    return type(robot)(
        model,
        end_effector_frame,
        robot.task_axes,
        urdf_path=robot.urdf_path,
        name=robot.name,
        visual_model=None if source is None else visual,
        max_task_inertia=robot.max_task_inertia,
    )


__all__ = [
    "INERTIA_SYMMETRY_RTOL",
    "MASS_RTOL",
    "PlacementLike",
    "RobotLike",
    "as_placement",
    "with_base",
    "with_tool",
]
