"""A robot from MJCF: the arm's subtree of a MuJoCo scene, on Pinocchio's MJCF parser.

:func:`model_from_mjcf` builds the model of a :class:`~hic.model.robot.RobotModel` whose
M(q), h(q, v) and end-effector Jacobian are MuJoCo's:

1. **MuJoCo compiles the MJCF.** Pinocchio's parser alone reads only the
   first ``<worldbody>`` body (a scene starting with a table gives 0 joints)
   and drops its pose, shifts ranges by ``ref`` and knows neither
   ``<frame>``, ``<include>``, ``<attach>`` nor inertias from meshes; the
   compiled model is the one MuJoCo simulates.
2. **The robot's subtree is written as a standalone, explicit MJCF** and read
   by ``pin.buildModelFromMJCF``: one ``world`` body holding the robot's top
   body at its world pose (the base placement, parents included), each body
   with its compiled pose, ``<inertial>``, joints and sites; free and mocap
   bodies (objects) are left out. This sidesteps the parser's first-body and
   free-joint limits, which reducing a parsed scene (``buildReducedModel``)
   cannot undo. The robot's joints are those below ``root_body`` or those in
   ``joints``; other joints of its bodies (fingers) are locked at ``qpos0``.
   Each joint's ``qpos0`` (``ref``) is folded into its body's pose, so hic's
   q *is* MuJoCo's qpos; a body with several joints becomes a chain of
   massless bodies ``"<body>:<joint>"``.
3. **Joint parameters from MuJoCo**: ``armature`` is the joint's plus gear² ×
   its actuators' (MuJoCo 4), as in MuJoCo's M; ``damping`` likewise (linear
   term only); ``friction`` is ``frictionloss``; position limits are the
   ``range`` of limited joints, else ±inf. ``effortLimit`` [N m or N] is the
   bound a symmetric saturation can keep: per joint actuator, |gear| ×
   min(|forcerange|) and, for a motor (fixed gain, no bias, no dynamics),
   |gear| × gain × min(|ctrlrange|), the tighter; summed over the joint's
   actuators, then capped by the joint's ``actuatorfrcrange``. A servo has
   only its ``forcerange``. **A joint with neither gets inf** (no
   saturation); tendon, site and body transmissions are not counted.

Joint order: the robot's joints are in MuJoCo's qpos order
(``robot.model.names[1:]``), but in a scene they do not start ``qpos``: use
:func:`mujoco_joint_order` (``q = data.qpos[order.qpos]``,
``v = data.qvel[order.dof]``, torques to ``data.qfrc_applied[order.dof]``).
"""

from __future__ import annotations

import os
import tempfile
import xml.etree.ElementTree as ET
from collections.abc import Sequence
from pathlib import Path
from typing import Any, NamedTuple, Protocol

import numpy as np
import pinocchio as pin

from hic.exceptions import FrameNotFound, InvalidInput, MissingDependency, RobotDescriptionError
from hic.model.physical_checks import find_model_problem

_FREE, _BALL, _SLIDE, _HINGE = 0, 1, 2, 3  # mjtJoint
_KIND = {_FREE: "free", _BALL: "ball", _SLIDE: "slide", _HINGE: "hinge"}
_JOINT_TRANSMISSIONS = (0, 1)  # mjTRN_JOINT, mjTRN_JOINTINPARENT


class MujocoJointOrder(NamedTuple):
    """Where a robot's joints are in a MuJoCo model, in the robot's order.

    ``q = data.qpos[order.qpos]``, ``v = data.qvel[order.dof]`` and
    ``data.qfrc_applied[order.dof] = tau`` map MuJoCo's state to hic's and back.
    """

    names: tuple[str, ...]
    """Joint names, in the robot's (Pinocchio's) order."""
    qpos: np.ndarray
    """Index in ``qpos`` of each joint, shape (nq,)."""
    dof: np.ndarray
    """Index in ``qvel`` and ``qfrc_*`` of each joint, shape (nv,)."""


def model_from_mjcf(
    source: str | os.PathLike[str],
    end_effector_frame: str,
    *,
    root_body: str | None = None,
    joints: Sequence[str] | None = None,
    mujoco_model: Any = None,
) -> tuple[pin.Model, str]:
    """The Pinocchio model of an MJCF robot or scene, and its name (see the module docstring).

    :meth:`hic.RobotModel.from_mjcf <hic.model.robot.RobotModel.from_mjcf>`
    builds the robot from it; its other arguments are the robot's.

    Args:
        source: Path of an MJCF file, or the XML itself (a string starting
            with ``"<"``).
        end_effector_frame: A body or a site of the robot (MJCF TCPs are sites).
        root_body: The robot's base body: its subtree is the robot, its world
            pose the base placement. None: the lowest body above ``joints``,
            or the world (every hinge and slide joint not on a free body).
        joints: The robot's hinge and slide joints, in any order (the model
            takes MuJoCo's); other joints of its bodies are locked at
            ``qpos0``. None: every joint below ``root_body``.
        mujoco_model: The compiled ``mujoco.MjModel`` of ``source`` if at hand
            (the one simulated, with changes made after compiling); it is
            read instead of compiling ``source``, which then only names it.

    Returns:
        The model (with MuJoCo's ``option/gravity``) and the MJCF model's name.

    Raises:
        MissingDependency: If MuJoCo is not installed.
        RobotDescriptionError: Naming ``source``: a missing file, an MJCF MuJoCo
            cannot compile, a floating base, a ball joint, a physical check.
        InvalidInput: Naming ``source``, ``root_body``, ``joints`` or
            ``mujoco_model`` (unknown names are listed with the valid ones).
        FrameNotFound: If ``end_effector_frame`` is no body or site of the
            robot (the message lists them).
    """
    mj = _import_mujoco()  # the mujoco extra
    compiled, label = _compile(mj, source, mujoco_model)
    top, bodies, selected = _select(mj, compiled, label, root_body, joints)
    sites = np.flatnonzero(np.isin(compiled.site_bodyid, [b for b in bodies if b != 0]))
    frames = [
        _name(mj, compiled, k, i) for k, ids in (("BODY", bodies), ("SITE", sites)) for i in ids
    ]
    if not isinstance(end_effector_frame, str) or end_effector_frame not in frames:
        raise FrameNotFound(str(end_effector_frame), [f for f in frames if f])
    with tempfile.TemporaryDirectory() as directory:  # the parser reads files only
        path = Path(directory) / "robot.xml"
        path.write_text(_standalone_mjcf(mj, compiled, top, bodies, selected))
        try:
            model = pin.buildModelFromMJCF(str(path))
        except (RuntimeError, ValueError) as err:
            raise _description_error(label, f"Pinocchio cannot parse the robot: {err}") from err
    names = [_name(mj, compiled, "JOINT", j) for j in selected]
    if [str(name) for name in model.names[1:]] != names:  # pragma: no cover - a parser change
        raise _description_error(label, f"Pinocchio's joints {list(model.names[1:])} != {names}")
    _set_joint_parameters(compiled, model, selected)
    model.gravity.linear = np.array(compiled.opt.gravity, dtype=float)
    if (problem := find_model_problem(model)) is not None:
        raise _description_error(label, problem.reason)
    return model, bytes(compiled.names).split(b"\0", 1)[0].decode()


class _HasModel(Protocol):
    """A robot (:class:`~hic.model.robot.RobotModel`, which builds on this module)."""

    @property
    def model(self) -> pin.Model:
        """Its Pinocchio model."""


def mujoco_joint_order(robot: _HasModel, mujoco_model: Any) -> MujocoJointOrder:
    """Where ``robot``'s joints are in ``mujoco_model``'s ``qpos`` and ``qvel``, by name.

    Args:
        robot: A robot with 1-dof joints (nq = nv) named as in the MJCF.
        mujoco_model: A ``mujoco.MjModel`` holding those joints (a whole scene).

    Raises:
        InvalidInput: Naming ``robot`` (other joints) or ``mujoco_model`` (a
            joint it lacks, or of another kind).
    """
    mj = _import_mujoco()
    if not isinstance(mujoco_model, mj.MjModel):
        raise InvalidInput("mujoco_model", "a mujoco.MjModel", type(mujoco_model).__name__)
    nq, nv = robot.model.nq, robot.model.nv
    if nq != nv:
        raise InvalidInput("robot", "1-dof joints (nq = nv)", f"nq = {nq}, nv = {nv}")
    names = tuple(str(name) for name in robot.model.names[1:])
    ids = [_id(mj, mujoco_model, "JOINT", name) for name in names]
    for name, joint in zip(names, ids, strict=True):
        if joint < 0 or mujoco_model.jnt_type[joint] not in (_HINGE, _SLIDE):
            got = "no joint" if joint < 0 else f"a {_kind(mujoco_model, joint)} joint"
            raise InvalidInput("mujoco_model", f"a hinge or slide joint {name!r}", got)
    return MujocoJointOrder(
        names,
        np.array([mujoco_model.jnt_qposadr[j] for j in ids], dtype=int),
        np.array([mujoco_model.jnt_dofadr[j] for j in ids], dtype=int),
    )


# ------------------------------------------------------------------ compiling
def _import_mujoco() -> Any:
    try:
        import mujoco
    except ImportError as err:  # pragma: no cover - installed with the mujoco extra
        raise MissingDependency("mujoco", "mujoco") from err
    return mujoco


def _description_error(label: str, reason: str) -> RobotDescriptionError:
    """A :class:`RobotDescriptionError` whose message names ``source`` and MJCF, not URDF."""
    error = RobotDescriptionError(label, reason)
    error.args = (f"source: MJCF {label!r}: {reason}",)
    return error


def _compile(mj: Any, source: object, mujoco_model: Any) -> tuple[Any, str]:
    """The compiled model and a label for messages (the path, or ``"<XML string>"``)."""
    xml = isinstance(source, str) and source.lstrip().startswith("<")
    if not isinstance(source, (str, os.PathLike)):
        raise InvalidInput("source", "an MJCF path or XML string", type(source).__name__)
    label = "<XML string>" if xml else os.fspath(source)
    if mujoco_model is not None:
        if not isinstance(mujoco_model, mj.MjModel):
            raise InvalidInput("mujoco_model", "a mujoco.MjModel", type(mujoco_model).__name__)
        return mujoco_model, label
    if not xml and not Path(source).is_file():
        raise _description_error(label, "file not found")
    try:
        load = mj.MjModel.from_xml_string if xml else mj.MjModel.from_xml_path
        return load(str(source) if xml else label), label
    except ValueError as err:
        raise _description_error(label, f"MuJoCo cannot compile it: {err}") from err


def _name(mj: Any, compiled: Any, kind: str, index: Any) -> str:
    return mj.mj_id2name(compiled, getattr(mj.mjtObj, f"mjOBJ_{kind}"), int(index)) or ""


def _id(mj: Any, compiled: Any, kind: str, name: object) -> int:
    """The id of a named body or joint; −1 if there is none (or ``name`` is no str)."""
    kind_id = getattr(mj.mjtObj, f"mjOBJ_{kind}")
    return int(mj.mj_name2id(compiled, kind_id, name)) if isinstance(name, str) else -1


def _kind(compiled: Any, joint: int) -> str:
    return _KIND[int(compiled.jnt_type[joint])]


# ------------------------------------------------------------------ selection
def _ancestors(compiled: Any, body: int) -> list[int]:
    """``body`` and its parents up to the world (0), from ``body`` up."""
    chain = [int(body)]
    while chain[-1] != 0:
        chain.append(int(compiled.body_parentid[chain[-1]]))
    return chain


def _body_joints(compiled: Any, body: int) -> range:
    start = int(compiled.body_jntadr[body])
    return range(start, start + int(compiled.body_jntnum[body])) if start >= 0 else range(0)


def _subtree(compiled: Any, top: int) -> list[int]:
    """``top``'s subtree (bodies are depth first), less free and mocap bodies and their loads."""
    kept = {top}
    for body in range(top + 1, compiled.nbody):
        floating = compiled.body_mocapid[body] >= 0 or any(
            compiled.jnt_type[j] == _FREE for j in _body_joints(compiled, body)
        )
        if int(compiled.body_parentid[body]) in kept and not floating:
            kept.add(body)
    return sorted(kept)


def _select(
    mj: Any, compiled: Any, label: str, root_body: object, joints: object
) -> tuple[int, list[int], list[int]]:
    """The robot's top body, its bodies and its joints (in MuJoCo's order)."""
    top = 0
    if root_body is not None:
        top = _id(mj, compiled, "BODY", root_body)
        if top < 0:
            names = ", ".join(_name(mj, compiled, "BODY", b) for b in range(compiled.nbody))
            raise InvalidInput("root_body", f"a body of the MJCF ({names})", repr(root_body))
    if joints is None:
        selected = [j for b in _subtree(compiled, top) for j in _body_joints(compiled, b)]
        for j in (j for j in selected if compiled.jnt_type[j] not in (_HINGE, _SLIDE)):
            name = _name(mj, compiled, "JOINT", j)
            reason = f"joint {name!r} is a {_kind(compiled, j)} joint; hic controls hinge and"
            raise _description_error(label, f"{reason} slide joints (name the robot's: joints=)")
    else:
        selected = _named_joints(mj, compiled, joints)
        if root_body is None:  # the lowest common ancestor (parents have smaller ids)
            chains = [set(_ancestors(compiled, compiled.jnt_bodyid[j])) for j in selected]
            top = max(set.intersection(*chains))
    bodies = _subtree(compiled, top)
    for joint in (j for body in _ancestors(compiled, top) for j in _body_joints(compiled, body)):
        if compiled.jnt_type[joint] == _FREE:
            reason = f"the robot hangs from the free joint {_name(mj, compiled, 'JOINT', joint)!r}"
            raise _description_error(label, f"{reason}: hic controls fixed-base arms")
    for joint in selected:
        if compiled.jnt_bodyid[joint] not in bodies:
            where = f"below root_body {root_body!r}" if root_body else "not on a free or mocap body"
            raise InvalidInput(
                "joints", f"joints {where}", repr(_name(mj, compiled, "JOINT", joint))
            )
        if not _name(mj, compiled, "JOINT", joint):
            raise _description_error(label, f"joint {joint} has no name; hic maps joints by name")
    if not selected:
        raise InvalidInput(
            "root_body", "a body with hinge or slide joints below it", repr(root_body)
        )
    return top, bodies, sorted(selected)


def _named_joints(mj: Any, compiled: Any, joints: object) -> list[int]:
    if isinstance(joints, str) or not isinstance(joints, Sequence) or not joints:
        raise InvalidInput("joints", "a non-empty sequence of joint names", repr(joints))
    selected: list[int] = []
    for name in joints:
        joint = _id(mj, compiled, "JOINT", name)
        if joint < 0:
            names = ", ".join(_name(mj, compiled, "JOINT", j) for j in range(compiled.njnt))
            raise InvalidInput("joints", f"joint names of the MJCF ({names})", repr(name))
        if compiled.jnt_type[joint] not in (_HINGE, _SLIDE):
            raise InvalidInput(
                "joints", "hinge or slide joints", f"{name!r}, a {_kind(compiled, joint)} joint"
            )
        if joint in selected:
            raise InvalidInput("joints", "each joint once", f"{name!r} twice")
        selected.append(joint)
    return selected


# ------------------------------------------------------------------ the standalone MJCF
def _numbers(values: Any) -> str:
    return " ".join(repr(float(value)) for value in np.ravel(values))


def _se3(position: Any, quat: Any) -> pin.SE3:
    w, x, y, z = (float(c) for c in quat)
    return pin.SE3(pin.Quaternion(w, x, y, z).normalized().toRotationMatrix(), np.array(position))


def _ref_offset(compiled: Any, joint: int) -> pin.SE3:
    """C with J(qpos − qpos0) = C J(qpos): MuJoCo's ``qpos0`` (``ref``) folded into the pose."""
    ref = float(compiled.qpos0[compiled.jnt_qposadr[joint]])
    axis, anchor = np.array(compiled.jnt_axis[joint]), np.array(compiled.jnt_pos[joint])
    if compiled.jnt_type[joint] == _SLIDE:
        return pin.SE3(np.eye(3), -ref * axis)
    rotation = pin.AngleAxis(-ref, axis).toRotationMatrix()
    return pin.SE3(rotation, anchor - rotation @ anchor)


def _standalone_mjcf(
    mj: Any, compiled: Any, top: int, bodies: list[int], selected: list[int]
) -> str:
    """The robot's bodies as an explicit MJCF that Pinocchio's parser reads exactly."""
    data = mj.MjData(compiled)
    mj.mj_kinematics(compiled, data)  # at qpos0: the base placement
    root = ET.Element("mujoco", model="robot")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    world = ET.SubElement(ET.SubElement(root, "worldbody"), "body", name="world")
    elements = {0: world}
    for body in bodies[1:] if top == 0 else bodies:
        if body == top:  # the base placement
            pose, element = _se3(data.xpos[body], data.xquat[body]), world
        else:
            pose = _se3(compiled.body_pos[body], compiled.body_quat[body])
            element = elements[int(compiled.body_parentid[body])]
        name = _name(mj, compiled, "BODY", body) or f"body{body}"
        moving = [j for j in _body_joints(compiled, body) if j in selected]
        for index, joint in enumerate(moving or [-1]):
            if joint >= 0:
                pose = pose * _ref_offset(compiled, joint)
            last = index == max(len(moving) - 1, 0)
            joint_name = _name(mj, compiled, "JOINT", joint)
            element = _body_or_site(element, "body", name if last else f"{name}:{joint_name}", pose)
            if joint >= 0:  # limits, armature, damping: set on the model afterwards
                position, axis = compiled.jnt_pos[joint], compiled.jnt_axis[joint]
                kind, pos, axis = _kind(compiled, joint), _numbers(position), _numbers(axis)
                ET.SubElement(element, "joint", name=joint_name, type=kind, pos=pos, axis=axis)
            pose = pin.SE3.Identity()
        fields = {"pos": "ipos", "quat": "iquat", "mass": "mass", "diaginertia": "inertia"}
        inertial = {
            key: _numbers(getattr(compiled, f"body_{f}")[body]) for key, f in fields.items()
        }
        ET.SubElement(element, "inertial", inertial)
        elements[body] = element
        for site in np.flatnonzero(compiled.site_bodyid == body):
            pose = _se3(compiled.site_pos[site], compiled.site_quat[site])
            if _name(mj, compiled, "SITE", site):
                _body_or_site(element, "site", _name(mj, compiled, "SITE", site), pose)
    return ET.tostring(root, encoding="unicode")


def _body_or_site(parent: ET.Element, tag: str, name: str, pose: pin.SE3) -> ET.Element:
    x, y, z, w = pin.Quaternion(pose.rotation).coeffs()
    quat = _numbers([w, x, y, z])
    return ET.SubElement(parent, tag, name=name, pos=_numbers(pose.translation), quat=quat)


# ------------------------------------------------------------------ joint parameters
def _set_joint_parameters(compiled: Any, model: pin.Model, selected: list[int]) -> None:
    """Armature, damping, friction, position and effort limits of MuJoCo (module docstring)."""
    joints, nu = np.array(selected, dtype=int), int(compiled.nu)
    dofs = compiled.jnt_dofadr[joints]
    gear = np.abs(compiled.actuator_gear[:, 0])
    force = np.abs(compiled.actuator_forcerange).min(axis=1, initial=np.inf)
    force[~compiled.actuator_forcelimited.astype(bool)] = np.inf
    motor = (compiled.actuator_gaintype == 0) & (compiled.actuator_biastype == 0)  # fixed, none
    motor &= (compiled.actuator_dyntype == 0) & compiled.actuator_ctrllimited.astype(bool)
    ctrl = np.abs(compiled.actuator_ctrlrange).min(axis=1, initial=np.inf)
    ctrl = np.abs(compiled.actuator_gainprm[:, 0]) * ctrl
    torque = np.where(gear > 0.0, gear * np.minimum(force, np.where(motor, ctrl, np.inf)), 0.0)
    extra = [  # MuJoCo 4: an actuator's armature and damping act as gear² x them on the joint
        np.atleast_2d(np.asarray(getattr(compiled, f"actuator_{name}", np.zeros(nu))).T).T[:, 0]
        for name in ("armature", "damping")
    ]
    armature = np.array(compiled.dof_armature[dofs], dtype=float)
    damping = np.array(compiled.dof_damping[dofs], dtype=float)
    effort = np.full(len(joints), np.inf)
    for index, joint in enumerate(joints):
        mine = np.isin(compiled.actuator_trntype, _JOINT_TRANSMISSIONS)
        mine &= compiled.actuator_trnid[:, 0] == joint
        effort[index] = torque[mine].sum() if mine.any() else np.inf
        armature[index] += float(gear[mine] ** 2 @ extra[0][mine])
        damping[index] += float(gear[mine] ** 2 @ extra[1][mine])
    joint_bound = np.abs(compiled.jnt_actfrcrange[joints]).min(axis=1, initial=np.inf)
    joint_bound[~compiled.jnt_actfrclimited[joints].astype(bool)] = np.inf
    effort = np.minimum(effort, joint_bound)
    limited, ranges = compiled.jnt_limited[joints].astype(bool), compiled.jnt_range[joints]
    friction = np.array(compiled.dof_frictionloss[dofs], dtype=float)
    model.armature, model.damping = armature, damping
    model.upperDryFrictionLimit, model.lowerDryFrictionLimit = friction, -friction
    model.upperEffortLimit, model.lowerEffortLimit = effort, -effort
    model.lowerPositionLimit = np.where(limited, ranges[:, 0], -np.inf)
    model.upperPositionLimit = np.where(limited, ranges[:, 1], np.inf)


__all__ = ["MujocoJointOrder", "model_from_mjcf", "mujoco_joint_order"]
