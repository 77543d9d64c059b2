"""A second plant on MuJoCo, behind the interface of :class:`hic.Plant`.

:class:`MujocoPlant` compiles the URDF the controller loads
(``robot.urdf_path``) with MuJoCo's URDF import, its visual and collision
elements dropped, and simulates it against the surface of a
:class:`~hic.sim.environment.SpringEnvironment`: an independent engine to
cross-check :class:`hic.Plant` with. Same constructor and
:class:`~hic.sim.plant.PlantState`; :func:`hic.simulate` runs it unchanged.

The model:

- Joints: those of the Pinocchio model, by name; joints the model locks
  (the Panda's fingers) are welded where Pinocchio put them. Position limits
  are off (:class:`hic.Plant` does not enforce them). Damping, armature and
  dry friction are the Pinocchio model's, i.e. the URDF's ``<dynamics>``
  (the Panda's damping 0.003 N m s/rad, which :class:`hic.Plant` ignores).
  Link inertias are the URDF's, or the Pinocchio model's where they differ
  (a mass-scaled true robot). Gravity is the RobotModel's.
- One torque actuator (``motor``) per joint, control and force range ± the
  effort limit; ``step`` saturates and reports it like :class:`hic.Plant`.
- The end effector is a sphere of radius ``tool_radius`` centred at the
  end-effector frame origin, on the body of the frame's parent joint
  (MuJoCo fuses the URDF's fixed links into it). The surface is a MuJoCo
  plane, sphere or cylinder moved ``tool_radius`` into the environment, so
  that MuJoCo's contact distance is exactly −δ, hic's penetration of the
  frame origin. One explicit contact pair (tool, surface) is the only
  collision: links touch nothing, not each other.
- Contact: direct ``solref = (−S, 0)`` and a constant impedance d
  (``solimp = (d, d, …)``). A MuJoCo contact then obeys
  ``(1 − d) Â f = S δ + d δ̈`` with Â its approximate inverse inertia
  (``efc_diagA``: the tool body's ``body_invweight0``, computed once at the
  reference pose and independent of the configuration). ``S = k_e (1 − d) Â``
  makes the static force exactly ``k_e δ`` everywhere; what remains is the
  virtual normal mass ``d / ((1 − d) Â)``, 0.37 g on the planar arm at the
  default ``d = 1e-4``. No damping, as hic's spring.
- Friction μ = 0: frictionless, ``condim 1``. μ > 0: ``condim 3``, elliptic
  cone, stiff friction rows (:data:`FRICTION_REGULARIZATION`); μ is the
  environment's ``friction`` unless given. A pyramidal cone (``cone=``) breaks
  the k_e mapping (docs/friction_notes.md).
- Integration: ``substeps`` MuJoCo steps of ``control_period / substeps``,
  ``Euler`` by default (semi-implicit, the scheme of :class:`hic.Plant`).

Install with ``pip install 'hic[mujoco]'``.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET
from typing import Any, NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_effort_limit, as_vector, check_count, check_positive
from hic.exceptions import InvalidInput, InvalidParameter, MissingDependency, RobotDescriptionError
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import PlantState

DEFAULT_TOOL_RADIUS = 0.005
"""Radius of the end-effector collision sphere [m]."""

DEFAULT_CONTACT_IMPEDANCE = 1.0e-4
"""Constant impedance d of the contact: MuJoCo's smallest (mjMINIMP)."""

FRICTION_REGULARIZATION = 1.0e-2
"""μ > 0: regularisation of the friction rows as a fraction of Â (stiff friction)."""

FRICTION_TIME_CONSTANT_S = 0.01
"""μ > 0: time constant with which a sticking contact nulls its slip velocity [s]."""

CYLINDER_HALF_LENGTH_M = 50.0
"""Half-length of the MuJoCo cylinder that stands for hic's infinite one [m]."""

CONES = ("elliptic", "pyramidal")
"""Friction cones :class:`MujocoPlant` accepts; only the elliptic one keeps k_e."""

INTEGRATORS = ("euler", "implicitfast", "rk4")
"""Integrators :class:`MujocoPlant` accepts (MuJoCo's Euler, implicitfast, RK4)."""

_TOOL, _SURFACE, _MOTOR = "hic_tool", "hic_surface", "hic_motor_"
_INERTIA_RTOL = 1e-9


class ContactModel(NamedTuple):
    """How k_e maps onto MuJoCo's contact parameters (see the module docstring).

    Attributes:
        stiffness: k_e [N/m].
        impedance: d, the constant solimp impedance.
        inverse_weight: Â, MuJoCo's approximate inverse inertia of the contact [1/kg].
        solref: ``(−S, 0)``, ``S = k_e (1 − d) Â`` [1/s²].
        virtual_mass: ``d / ((1 − d) Â)``, the mass the soft contact adds along n̂ [kg].
        impratio: MuJoCo's ``impratio``: 1, or for μ > 0 such that the friction
            rows' regularisation is :data:`FRICTION_REGULARIZATION` Â.
    """

    stiffness: float
    impedance: float
    inverse_weight: float
    solref: tuple[float, float]
    virtual_mass: float
    impratio: float


def _import_mujoco() -> Any:
    try:
        import mujoco
    except ImportError as err:
        raise MissingDependency("mujoco", "mujoco") from err
    return mujoco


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


class MujocoPlant:
    """Simulated robot on MuJoCo: the *true* model, held torques, soft contact.

    Args:
        robot: True robot, loaded from a URDF (``robot.urdf_path``), with
            revolute or prismatic joints (nq = nv).
        environment: Spring environment on a Plane, Sphere or Cylinder, or
            None for free space.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if None.
        control_period: Time a torque is held [s].
        substeps: MuJoCo steps per control period.
        effort_limit: Actuator limits [N m]; the URDF's if None.
        friction: Coulomb coefficient μ ≥ 0; 0 is frictionless, like hic's spring.
            None (default) takes the environment's ``friction`` (0 unless set).
        tool_radius: Radius of the end-effector collision sphere [m]; it does
            not change δ (the surface is offset by it).
        integrator: ``"euler"`` (semi-implicit, as :class:`hic.Plant`),
            ``"implicitfast"`` or ``"rk4"``.
        contact_impedance: The impedance d, in [1e-4, 0.9999]: the virtual
            normal mass grows with it.
        cone: MuJoCo's friction cone for μ > 0: ``"elliptic"`` (default) or
            ``"pyramidal"``. The k_e mapping holds for the elliptic cone only:
            a pyramidal cone's rows mix normal and friction, and with the
            stiff friction rows the contact is about 1000 times stiffer than
            k_e (the contact chatters; docs/friction_notes.md).

    Raises:
        InvalidInput: On a robot without URDF or with other joints, or a
            surface other than Plane, Sphere or Cylinder (naming ``environment``).
        InvalidParameter: On a bad number (``tool_radius`` not below a curved
            surface's radius, ``friction`` < 0, ``contact_impedance``, ...).
        RobotDescriptionError: If MuJoCo cannot load or compile the URDF.
        MissingDependency: If MuJoCo is not installed.
    """

    def __init__(
        self,
        robot: RobotModel,
        environment: SpringEnvironment | None,
        q0: npt.ArrayLike,
        v0: npt.ArrayLike | None = None,
        *,
        control_period: float = 1.0 / 500.0,
        substeps: int = 100,
        effort_limit: npt.ArrayLike | None = None,
        friction: float | None = None,
        tool_radius: float = DEFAULT_TOOL_RADIUS,
        integrator: str = "euler",
        contact_impedance: float = DEFAULT_CONTACT_IMPEDANCE,
        cone: str = "elliptic",
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        if environment is not None and not isinstance(environment, SpringEnvironment):
            raise InvalidInput(
                "environment", "a hic.SpringEnvironment or None", type(environment).__name__
            )
        if environment is not None and not isinstance(
            environment.surface, (Plane, Sphere, Cylinder)
        ):
            raise InvalidInput(
                "environment",
                "a Plane, Sphere or Cylinder for the MuJoCo plant",
                type(environment.surface).__name__,
            )
        self.robot = robot
        self.environment = environment
        self.control_period = check_positive("control_period", control_period)
        self.substeps = check_count("substeps", substeps)
        self.dt = self.control_period / self.substeps
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        if friction is None:
            friction = 0.0 if environment is None else environment.friction
        self.friction = _check_friction(friction)
        self.tool_radius = check_positive("tool_radius", tool_radius)
        if integrator not in INTEGRATORS:
            raise InvalidInput("integrator", f"one of {list(INTEGRATORS)}", repr(integrator))
        self.integrator = integrator
        if cone not in CONES:
            raise InvalidInput("cone", f"one of {list(CONES)}", repr(cone))
        self.cone = cone
        impedance = check_positive("contact_impedance", contact_impedance)
        if not 1e-4 <= impedance <= 0.9999:
            raise InvalidParameter(
                "contact_impedance", "a number in [1e-4, 0.9999]", repr(impedance)
            )
        q_start = as_vector("q0", q0, robot.nq).copy()
        v_start = np.zeros(robot.nv) if v0 is None else as_vector("v0", v0, robot.nv).copy()
        self._mj = _import_mujoco()
        self.inertias_from_pinocchio = False
        """True if the URDF's inertias differed from the Pinocchio model's and were replaced."""
        self._model = self._build_model()
        self._data = self._mj.MjData(self._model)
        self.contact_model = self._set_contact_parameters(impedance)
        """The k_e mapping, or None in free space."""
        self._data.qpos[self._qpos_index] = q_start
        self._data.qvel[self._dof_index] = v_start
        self._time = 0.0
        self._saturated = False
        self._force_buffer = np.zeros(6)
        self._mj.mj_forward(self._model, self._data)
        self._contact = self._read_contact()

    # ---------------------------------------------------------------- building
    def _build_model(self) -> Any:
        """Compile the URDF with the tool, the surface, the actuators and the options."""
        mj, robot, model = self._mj, self.robot, self.robot.model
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
        self._weld_locked_joints(spec, names)
        for index, name in enumerate(names):
            joint = spec.joint(name)
            if joint is None:
                raise RobotDescriptionError(path, f"MuJoCo has no joint {name!r}")
            joint.limited = mj.mjtLimited.mjLIMITED_FALSE
            damping = float(model.damping[index])  # MuJoCo 4: polynomial coefficients
            size = np.size(joint.damping)
            joint.damping = (
                damping if np.ndim(joint.damping) == 0 else [damping] + [0.0] * (size - 1)
            )
            joint.armature = float(model.armature[index])
            joint.frictionloss = float(model.friction[index])
            actuator = spec.add_actuator(name=_MOTOR + name, target=name)
            actuator.trntype = mj.mjtTrn.mjTRN_JOINT
            actuator.set_to_motor()
            limit = float(self.effort_limit[index])
            limited = bool(np.isfinite(limit))
            flag = mj.mjtLimited.mjLIMITED_TRUE if limited else mj.mjtLimited.mjLIMITED_FALSE
            actuator.ctrllimited = actuator.forcelimited = flag
            if limited:
                actuator.ctrlrange = actuator.forcerange = [-limit, limit]
        frame = model.frames[robot.frame_id]
        if frame.parentJoint == 0:
            raise InvalidInput("robot", "an end-effector frame on a moving link", "the base")
        spec.joint(str(model.names[frame.parentJoint])).parent.add_geom(
            name=_TOOL,
            type=mj.mjtGeom.mjGEOM_SPHERE,
            size=[self.tool_radius, 0.0, 0.0],
            pos=np.array(frame.placement.translation),
            quat=_quat(frame.placement.rotation),
            contype=0,
            conaffinity=0,
            mass=0.0,
        )
        if self.environment is not None:
            self._add_surface(spec, self.environment.surface)
        option = spec.option
        option.timestep = self.dt
        option.gravity = np.array(model.gravity.linear)
        option.integrator = {
            "euler": mj.mjtIntegrator.mjINT_EULER,
            "implicitfast": mj.mjtIntegrator.mjINT_IMPLICITFAST,
            "rk4": mj.mjtIntegrator.mjINT_RK4,
        }[self.integrator]
        option.cone = (
            mj.mjtCone.mjCONE_ELLIPTIC if self.cone == "elliptic" else mj.mjtCone.mjCONE_PYRAMIDAL
        )
        exact = getattr(mj.mjtEnableBit, "mjENBL_DIAGEXACT", None)  # MuJoCo >= 4
        if exact is not None:
            option.enableflags &= ~int(exact)  # keep Â constant
        try:
            compiled = spec.compile()
        except ValueError as err:
            raise RobotDescriptionError(path, f"MuJoCo cannot compile it: {err}") from err
        joints = [mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_JOINT, name) for name in names]
        self._qpos_index = np.array([compiled.jnt_qposadr[j] for j in joints])
        self._dof_index = np.array([compiled.jnt_dofadr[j] for j in joints])
        self._actuator_index = np.array(
            [mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_ACTUATOR, _MOTOR + n) for n in names]
        )
        self._tool_geom = mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_GEOM, _TOOL)
        self._surface_geom = mj.mj_name2id(compiled, mj.mjtObj.mjOBJ_GEOM, _SURFACE)
        if self._copy_inertias(compiled, joints):
            self.inertias_from_pinocchio = True
            mj.mj_setConst(compiled, mj.MjData(compiled))  # body_invweight0 of the new inertias
        return compiled

    def _weld_locked_joints(self, spec: Any, names: list[str]) -> None:
        """Delete URDF joints the Pinocchio model locked; place their links as Pinocchio does."""
        model = self.robot.model
        data = model.createData()
        pin.framesForwardKinematics(model, data, pin.neutral(model))
        for joint in list(spec.joints):
            if joint.name in names:
                continue
            body, parent = joint.parent, joint.parent.parent
            if not (model.existFrame(body.name) and model.existFrame(parent.name)):
                raise RobotDescriptionError(
                    str(self.robot.urdf_path),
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

    def _add_surface(self, spec: Any, surface: Surface) -> None:
        """The surface moved ``tool_radius`` into the environment, and the contact pair."""
        mj, radius = self._mj, self.tool_radius
        geom = {"name": _SURFACE, "contype": 0, "conaffinity": 0}
        if isinstance(surface, Plane):  # a MuJoCo plane is solid below its +z = −n̂
            normal = surface.normal(np.zeros(3))
            point = (radius - surface.signed_distance(np.zeros(3))) * normal
            geom |= {"type": mj.mjtGeom.mjGEOM_PLANE, "size": [2.0, 2.0, 0.01], "pos": point}
            geom["quat"] = _quat(_rotation_with_z(-normal))
        elif isinstance(surface, Sphere):
            geom |= {"type": mj.mjtGeom.mjGEOM_SPHERE, "pos": surface.center}
            geom["size"] = [self._shrunk(surface.radius), 0.0, 0.0]
        elif isinstance(surface, Cylinder):
            geom |= {"type": mj.mjtGeom.mjGEOM_CYLINDER, "pos": surface.point}
            geom["size"] = [self._shrunk(surface.radius), CYLINDER_HALF_LENGTH_M, 0.0]
            geom["quat"] = _quat(_rotation_with_z(surface.axis))
        spec.worldbody.add_geom(**geom)
        spec.add_pair(
            geomname1=_TOOL,
            geomname2=_SURFACE,
            condim=3 if self.friction > 0.0 else 1,
            friction=[self.friction, self.friction, 0.0, 0.0, 0.0],
            margin=0.0,
            gap=0.0,
        )

    def _shrunk(self, radius: float) -> float:
        """A curved surface's radius less the tool's, which must be smaller."""
        if radius <= self.tool_radius:
            raise InvalidParameter(
                "tool_radius", f"less than the surface radius {radius} m", repr(self.tool_radius)
            )
        return radius - self.tool_radius

    def _copy_inertias(self, compiled: Any, joints: list[int]) -> bool:
        """Give joint bodies the Pinocchio inertia where the URDF's differs; True if any did."""
        model, changed = self.robot.model, False
        for index, joint in enumerate(joints):
            body = compiled.jnt_bodyid[joint]
            if compiled.body_jntnum[body] != 1:
                raise RobotDescriptionError(
                    str(self.robot.urdf_path),
                    f"a MuJoCo body carries {compiled.body_jntnum[body]} joints",
                )
            inertia = model.inertias[index + 1]
            rotation = pin.Quaternion(*compiled.body_iquat[body]).toRotationMatrix()
            current = rotation @ np.diag(compiled.body_inertia[body]) @ rotation.T
            target = np.array(inertia.inertia)
            if (
                abs(compiled.body_mass[body] - inertia.mass)
                <= _INERTIA_RTOL * max(inertia.mass, 1.0)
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

    def _set_contact_parameters(self, impedance: float) -> ContactModel | None:
        """Map k_e onto the pair's solref and solimp, S = k_e (1 − d) Â."""
        if self.environment is None:
            return None
        compiled = self._model
        inverse_weight = float(compiled.body_invweight0[compiled.geom_bodyid[self._tool_geom], 0])
        stiffness = self.environment.stiffness
        solref = (-stiffness * (1.0 - impedance) * inverse_weight, 0.0)
        compiled.pair_solref[0] = solref
        compiled.pair_solimp[0] = [impedance, impedance, 0.001, 0.5, 2.0]
        impratio = 1.0
        if self.friction > 0.0:
            # Friction rows: R_t = R / impratio with R = (1 − d) Â / d, and a
            # reference acceleration −v_t / FRICTION_TIME_CONSTANT_S.
            impratio = (1.0 - impedance) / (impedance * FRICTION_REGULARIZATION)
            compiled.opt.impratio = impratio
            compiled.pair_solreffriction[0] = (0.0, -impedance / FRICTION_TIME_CONSTANT_S)
        return ContactModel(
            stiffness=stiffness,
            impedance=impedance,
            inverse_weight=inverse_weight,
            solref=solref,
            virtual_mass=impedance / ((1.0 - impedance) * inverse_weight),
            impratio=impratio,
        )

    # ---------------------------------------------------------------- stepping
    @property
    def mj_model(self) -> Any:
        """The compiled ``mujoco.MjModel`` (treat as read-only)."""
        return self._model

    @property
    def mj_data(self) -> Any:
        """The ``mujoco.MjData`` (treat as read-only)."""
        return self._data

    def _read_contact(self) -> tuple[float, np.ndarray, float, np.ndarray]:
        """λ, the force on the environment (world), δ and the tool position, from MuJoCo."""
        mj, model, data = self._mj, self._model, self._data
        position = np.array(data.geom_xpos[self._tool_geom])
        force = np.zeros(3)
        force_normal = penetration = 0.0
        buffer, tool, surface = self._force_buffer, self._tool_geom, self._surface_geom
        for index in range(data.ncon):
            contact = data.contact[index]
            if surface not in contact.geom or tool not in contact.geom:
                continue
            mj.mj_contactForce(model, data, index, buffer)
            # Rows of the contact frame are its axes, the normal first, from
            # geom1 to geom2; the force is the one geom1 exerts on geom2.
            on_geom2 = contact.frame.reshape(3, 3).T @ buffer[:3]
            force += on_geom2 if contact.geom[1] == surface else -on_geom2
            force_normal += float(buffer[0])
            penetration = max(penetration, -float(contact.dist))
        return force_normal, force, penetration, position

    @property
    def state(self) -> PlantState:
        """The current state; contact force and δ are MuJoCo's, at this state."""
        force_normal, force, penetration, position = self._contact
        return PlantState(
            time=self._time,
            q=np.array(self._data.qpos[self._qpos_index]),
            v=np.array(self._data.qvel[self._dof_index]),
            position=position.copy(),
            contact_force=force.copy(),
            force_normal=force_normal,
            penetration=penetration,
            saturated=self._saturated,
        )

    def step(self, tau: npt.ArrayLike) -> PlantState:
        """Hold ``tau`` for one control period and integrate.

        Args:
            tau: Commanded joint torque, shape (nv,) [N m]; saturated here at
                the actuator limits (reported in the returned state).

        Returns:
            The state at the next control tick.
        """
        command = as_vector("tau", tau, self.robot.nv)
        limit = self.effort_limit
        self._saturated = bool(np.any(np.abs(command) > limit))
        applied = np.clip(command, -limit, limit) if self._saturated else command
        mj, model, data = self._mj, self._model, self._data
        data.ctrl[self._actuator_index] = applied
        mj.mj_step(model, data, self.substeps)
        mj.mj_forward(model, data)  # contacts and their forces at the new state
        self._contact = self._read_contact()
        self._time += self.control_period
        return self.state


def _check_friction(friction: float) -> float:
    """μ as a float ≥ 0."""
    try:
        value = float(friction)
    except (TypeError, ValueError) as err:
        raise InvalidParameter("friction", "a finite number >= 0", repr(friction)) from err
    if isinstance(friction, bool) or not np.isfinite(value) or value < 0.0:
        raise InvalidParameter("friction", "a finite number >= 0", repr(friction))
    return value


__all__ = [
    "CONES",
    "CYLINDER_HALF_LENGTH_M",
    "DEFAULT_CONTACT_IMPEDANCE",
    "DEFAULT_TOOL_RADIUS",
    "FRICTION_REGULARIZATION",
    "FRICTION_TIME_CONSTANT_S",
    "INTEGRATORS",
    "ContactModel",
    "MujocoPlant",
]
