"""The MuJoCo model of :class:`~hic.sim.mujoco_plant.MujocoPlant`: the robot's URDF, compiled.

:func:`build_model` compiles the URDF the controller loads
(``robot.urdf_path``) with MuJoCo's URDF import, its visual and collision
elements dropped, and adds what hic's spring environment needs:

- Joints: those of the Pinocchio model, by name; joints the model locks
  (the Panda's fingers) are welded where Pinocchio put them. Position limits
  are off (:class:`hic.Plant` does not enforce them). Damping, armature and
  dry friction are the Pinocchio model's, i.e. the URDF's ``<dynamics>``.
  Link inertias are the URDF's, or the Pinocchio model's where they differ
  (a mass-scaled true robot). Gravity is the RobotModel's.
- One torque actuator (``motor``) per joint, control and force range ± the
  effort limit.
- The end effector is a sphere of radius ``tool_radius`` centred at the
  end-effector frame origin, on the body of the frame's parent joint
  (MuJoCo fuses the URDF's fixed links into it). The surface is a MuJoCo
  plane, sphere or cylinder moved ``tool_radius`` into the environment, so
  that MuJoCo's contact distance is exactly −δ, hic's penetration of the
  frame origin. One explicit contact pair (tool, surface) is the only
  collision: links touch nothing, not each other.
- Options: the timestep ``dt``, the integrator, the friction cone.

The pair's stiffness is set afterwards (:mod:`hic.sim.mujoco_contact`).
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any, NamedTuple

import numpy as np
import pinocchio as pin

from hic.exceptions import InvalidInput, InvalidParameter, MissingDependency, RobotDescriptionError
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface
from hic.sim.environment import SpringEnvironment

DEFAULT_TOOL_RADIUS = 0.005
"""Radius of the end-effector collision sphere [m]."""

CYLINDER_HALF_LENGTH_M = 50.0
"""Half-length of the MuJoCo cylinder that stands for hic's infinite one [m]."""

CONES = ("elliptic", "pyramidal")
"""Friction cones :class:`~hic.sim.mujoco_plant.MujocoPlant` accepts; only the elliptic one
keeps k_e."""

INTEGRATORS = ("euler", "implicitfast", "rk4")
"""Integrators :class:`~hic.sim.mujoco_plant.MujocoPlant` accepts (MuJoCo's Euler,
implicitfast, RK4)."""

TOOL, SURFACE, MOTOR = "hic_tool", "hic_surface", "hic_motor_"
"""Names of the tool geom, the surface geom and the actuators' prefix in the MjModel."""

_INERTIA_RTOL = 1e-9


class MujocoModel(NamedTuple):
    """A compiled ``mujoco.MjModel`` and where hic's quantities are in it."""

    model: Any
    """The ``mujoco.MjModel``."""
    qpos_index: np.ndarray
    """Index in ``qpos`` of each Pinocchio joint, shape (nq,)."""
    dof_index: np.ndarray
    """Index in ``qvel`` of each Pinocchio joint, shape (nv,)."""
    actuator_index: np.ndarray
    """Index in ``ctrl`` of each joint's motor, shape (nv,)."""
    tool_geom: int
    """Id of the tool sphere."""
    surface_geom: int
    """Id of the surface geom, −1 in free space."""
    inertias_from_pinocchio: bool
    """True if the URDF's inertias differed from the Pinocchio model's and were replaced."""


def import_mujoco() -> Any:
    """The ``mujoco`` module.

    Raises:
        MissingDependency: If MuJoCo is not installed (the ``mujoco`` extra).
    """
    try:
        import mujoco
    except ImportError as err:
        raise MissingDependency("mujoco", "mujoco") from err
    return mujoco


def build_model(
    mj: Any,
    robot: RobotModel,
    environment: SpringEnvironment | None,
    *,
    effort_limit: np.ndarray,
    tool_radius: float,
    friction: float,
    dt: float,
    integrator: str,
    cone: str,
) -> MujocoModel:
    """Compile the URDF with the tool, the surface, the actuators and the options.

    Args:
        mj: The ``mujoco`` module.
        robot: True robot, loaded from a URDF, with 1-dof joints (nq = nv).
        environment: The spring environment, or None.
        effort_limit: Actuator limits, shape (nv,) [N m].
        tool_radius: Radius of the tool sphere [m].
        friction: μ ≥ 0 of the contact pair.
        dt: MuJoCo's timestep [s].
        integrator: One of :data:`INTEGRATORS`.
        cone: One of :data:`CONES`.

    Raises:
        InvalidInput: ``robot``, on other joints or an end effector on the base.
        InvalidParameter: ``tool_radius`` not below a curved surface's radius.
        RobotDescriptionError: If MuJoCo cannot load or compile the URDF.
    """
    model = robot.model
    path = str(robot.urdf_path)
    if robot.nq != robot.nv or model.njoints - 1 != robot.nv:
        raise InvalidInput(
            "robot",
            "one-degree-of-freedom (revolute or prismatic) joints, nq = nv",
            f"nq = {robot.nq}, nv = {robot.nv}, {model.njoints - 1} joints",
        )
    urdf = _urdf_without_geometry(robot)
    try:
        spec = mj.MjSpec.from_string(urdf)
    except ValueError as err:
        raise RobotDescriptionError(path, f"MuJoCo cannot load it: {err}") from err
    spec.compiler.discardvisual = False  # the tool geom collides only through its pair
    names = [str(name) for name in model.names[1:]]
    _weld_locked_joints(spec, robot, names)
    for body in spec.worldbody.bodies:  # the URDF's root link, where the model mounts it
        if model.existFrame(body.name):  # (RobotModel.with_base moves it)
            placement = model.frames[model.getFrameId(body.name)].placement
            body.pos = np.array(placement.translation)
            body.quat = _quat(placement.rotation)
    for index, name in enumerate(names):
        joint = spec.joint(name)
        if joint is None:
            raise RobotDescriptionError(path, f"MuJoCo has no joint {name!r}")
        joint.limited = mj.mjtLimited.mjLIMITED_FALSE
        damping = float(model.damping[index])  # MuJoCo 4: polynomial coefficients
        size = np.size(joint.damping)
        joint.damping = damping if np.ndim(joint.damping) == 0 else [damping] + [0.0] * (size - 1)
        joint.armature = float(model.armature[index])
        joint.frictionloss = float(model.friction[index])
        actuator = spec.add_actuator(name=MOTOR + name, target=name)
        actuator.trntype = mj.mjtTrn.mjTRN_JOINT
        actuator.set_to_motor()
        limit = float(effort_limit[index])
        limited = bool(np.isfinite(limit))
        flag = mj.mjtLimited.mjLIMITED_TRUE if limited else mj.mjtLimited.mjLIMITED_FALSE
        actuator.ctrllimited = actuator.forcelimited = flag
        if limited:
            actuator.ctrlrange = actuator.forcerange = [-limit, limit]
    frame = model.frames[robot.frame_id]
    if frame.parentJoint == 0:
        raise InvalidInput("robot", "an end-effector frame on a moving link", "the base")
    spec.joint(str(model.names[frame.parentJoint])).parent.add_geom(
        name=TOOL,
        type=mj.mjtGeom.mjGEOM_SPHERE,
        size=[tool_radius, 0.0, 0.0],
        pos=np.array(frame.placement.translation),
        quat=_quat(frame.placement.rotation),
        contype=0,
        conaffinity=0,
        mass=0.0,
    )
    if environment is not None:
        _add_surface(mj, spec, environment.surface, tool_radius, friction)
    option = spec.option
    option.timestep = dt
    option.gravity = np.array(model.gravity.linear)
    option.integrator = {
        "euler": mj.mjtIntegrator.mjINT_EULER,
        "implicitfast": mj.mjtIntegrator.mjINT_IMPLICITFAST,
        "rk4": mj.mjtIntegrator.mjINT_RK4,
    }[integrator]
    option.cone = mj.mjtCone.mjCONE_ELLIPTIC if cone == "elliptic" else mj.mjtCone.mjCONE_PYRAMIDAL
    exact = getattr(mj.mjtEnableBit, "mjENBL_DIAGEXACT", None)  # MuJoCo >= 4
    if exact is not None:
        option.enableflags &= ~int(exact)  # keep Â constant
    try:
        compiled = spec.compile()
    except ValueError as err:
        raise RobotDescriptionError(path, f"MuJoCo cannot compile it: {err}") from err
    joints = [mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_JOINT, name) for name in names]
    replaced = _copy_inertias(compiled, robot, joints)
    if replaced:
        mj.mj_setConst(compiled, mj.MjData(compiled))  # body_invweight0 of the new inertias
    return MujocoModel(
        model=compiled,
        qpos_index=np.array([compiled.jnt_qposadr[j] for j in joints]),
        dof_index=np.array([compiled.jnt_dofadr[j] for j in joints]),
        actuator_index=np.array(
            [mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_ACTUATOR, MOTOR + n) for n in names]
        ),
        tool_geom=mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_GEOM, TOOL),
        surface_geom=mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_GEOM, SURFACE),
        inertias_from_pinocchio=replaced,
    )


def _quat(rotation: np.ndarray) -> np.ndarray:
    """MuJoCo quaternion (w, x, y, z) of a rotation matrix."""
    x, y, z, w = pin.Quaternion(np.asarray(rotation, dtype=float)).coeffs()
    return np.array([w, x, y, z])


def _rotation_with_z(axis: np.ndarray) -> np.ndarray:
    """A rotation matrix whose third column is the unit vector ``axis``."""
    helper = np.array([1.0, 0.0, 0.0]) if abs(axis[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    x_axis = np.cross(helper, axis)
    x_axis /= np.linalg.norm(x_axis)
    return np.column_stack([x_axis, np.cross(axis, x_axis), axis])


def _urdf_without_geometry(robot: RobotModel) -> str:
    """The robot's URDF text without visual and collision elements (meshes MuJoCo cannot load)."""
    if robot.urdf_path is None:
        raise InvalidInput("robot", "a hic.RobotModel loaded from a URDF (urdf_path)", "None")
    try:
        root = ET.parse(robot.urdf_path).getroot()
    except (OSError, ET.ParseError) as err:
        raise RobotDescriptionError(str(robot.urdf_path), f"cannot read it: {err}") from err
    for link in root.iter("link"):
        for element in link.findall("visual") + link.findall("collision"):
            link.remove(element)
    return ET.tostring(root, encoding="unicode")


def _weld_locked_joints(spec: Any, robot: RobotModel, names: list[str]) -> None:
    """Delete URDF joints the Pinocchio model locked; place their links as Pinocchio does."""
    model = robot.model
    data = model.createData()
    pin.framesForwardKinematics(model, data, pin.neutral(model))
    for joint in list(spec.joints):
        if joint.name in names:
            continue
        body, parent = joint.parent, joint.parent.parent
        if not (model.existFrame(body.name) and model.existFrame(parent.name)):
            raise RobotDescriptionError(
                str(robot.urdf_path),
                f"joint {joint.name!r} is not in the Pinocchio model and its links are unknown",
            )
        relative = data.oMf[model.getFrameId(parent.name)].actInv(
            data.oMf[model.getFrameId(body.name)]
        )
        for equality in list(spec.equalities):  # a <mimic> of the locked joint
            if joint.name in (equality.name1, equality.name2):
                spec.delete(equality)
        spec.delete(joint)
        body.pos = np.array(relative.translation)
        body.quat = _quat(relative.rotation)


def _add_surface(mj: Any, spec: Any, surface: Surface, tool_radius: float, friction: float) -> None:
    """The surface moved ``tool_radius`` into the environment, and the contact pair."""
    geom = {"name": SURFACE, "contype": 0, "conaffinity": 0}
    if isinstance(surface, Plane):  # a MuJoCo plane is solid below its +z = −n̂
        normal = surface.normal(np.zeros(3))
        point = (tool_radius - surface.signed_distance(np.zeros(3))) * normal
        geom |= {"type": mj.mjtGeom.mjGEOM_PLANE, "size": [2.0, 2.0, 0.01], "pos": point}
        geom["quat"] = _quat(_rotation_with_z(-normal))
    elif isinstance(surface, Sphere):
        geom |= {"type": mj.mjtGeom.mjGEOM_SPHERE, "pos": surface.center}
        geom["size"] = [_shrunk(surface.radius, tool_radius), 0.0, 0.0]
    elif isinstance(surface, Cylinder):
        geom |= {"type": mj.mjtGeom.mjGEOM_CYLINDER, "pos": surface.point}
        geom["size"] = [_shrunk(surface.radius, tool_radius), CYLINDER_HALF_LENGTH_M, 0.0]
        geom["quat"] = _quat(_rotation_with_z(surface.axis))
    spec.worldbody.add_geom(**geom)
    spec.add_pair(
        geomname1=TOOL,
        geomname2=SURFACE,
        condim=3 if friction > 0.0 else 1,
        friction=[friction, friction, 0.0, 0.0, 0.0],
        margin=0.0,
        gap=0.0,
    )


def _shrunk(radius: float, tool_radius: float) -> float:
    """A curved surface's radius less the tool's, which must be smaller."""
    if radius <= tool_radius:
        raise InvalidParameter(
            "tool_radius", f"less than the surface radius {radius} m", repr(tool_radius)
        )
    return radius - tool_radius


def _copy_inertias(compiled: Any, robot: RobotModel, joints: list[int]) -> bool:
    """Give joint bodies the Pinocchio inertia where the URDF's differs; True if any did."""
    model, changed = robot.model, False
    for index, joint in enumerate(joints):
        body = compiled.jnt_bodyid[joint]
        if compiled.body_jntnum[body] != 1:
            raise RobotDescriptionError(
                str(robot.urdf_path),
                f"a MuJoCo body carries {compiled.body_jntnum[body]} joints",
            )
        inertia = model.inertias[index + 1]
        rotation = pin.Quaternion(*compiled.body_iquat[body]).toRotationMatrix()
        current = rotation @ np.diag(compiled.body_inertia[body]) @ rotation.T
        target = np.array(inertia.inertia)
        if (
            abs(compiled.body_mass[body] - inertia.mass) <= _INERTIA_RTOL * max(inertia.mass, 1.0)
            and np.allclose(compiled.body_ipos[body], inertia.lever, rtol=0.0, atol=1e-12)
            and np.allclose(current, target, rtol=_INERTIA_RTOL, atol=1e-15)
        ):
            continue
        moments, axes = np.linalg.eigh(target)
        if np.linalg.det(axes) < 0.0:
            axes[:, 0] = -axes[:, 0]
        compiled.body_mass[body] = inertia.mass
        compiled.body_ipos[body] = np.array(inertia.lever)
        compiled.body_inertia[body] = moments
        compiled.body_iquat[body] = _quat(axes)
        changed = True
    return changed


__all__ = [
    "CONES",
    "CYLINDER_HALF_LENGTH_M",
    "DEFAULT_TOOL_RADIUS",
    "INTEGRATORS",
    "MujocoModel",
    "build_model",
    "import_mujoco",
]
