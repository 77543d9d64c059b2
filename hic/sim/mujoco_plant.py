"""A second plant on MuJoCo, behind the plant interface (:class:`MujocoPlant`).

:class:`MujocoPlant` simulates the robot's URDF on MuJoCo against the
surface of a :class:`~hic.sim.environment.SpringEnvironment`: an
independent engine to cross-check :class:`hic.Plant` with. Both implement
:class:`~hic.sim.base.SimulatedPlant` (same :class:`~hic.sim.base.PlantState`,
same ``step``); :func:`hic.simulate` runs either unchanged.

- The model (:mod:`hic.sim.mujoco_model`): the URDF compiled by MuJoCo, the
  joints of the Pinocchio model (locked ones welded), their damping,
  armature and dry friction (the Panda's damping 0.003 N m s/rad, which
  :class:`hic.Plant` ignores unless ``joint_damping="urdf"``), one torque
  motor per joint within ± the effort limit, a tool sphere at the
  end-effector frame and the surface offset by its radius.
- The contact (:mod:`hic.sim.mujoco_contact`): MuJoCo's soft contact with
  a static force of exactly k_e δ, a virtual normal mass of
  ``d / ((1 − d) Â)`` (0.37 g on the planar arm), frictionless or an
  elliptic cone of μ (the environment's ``friction`` unless given).
- Integration: ``substeps`` MuJoCo steps of ``control_period / substeps``,
  ``Euler`` by default (semi-implicit, the scheme of :class:`hic.Plant`).
- A held time other than the control period (``step(tau, duration=…)``,
  :func:`hic.simulate` with ``period_jitter``) is spanned by the same
  ``substeps`` MuJoCo steps, each of ``duration / substeps``: MuJoCo's
  timestep is set for that call and restored after it. This is what
  :class:`hic.Plant` does (its substeps span ``duration``), so the two
  plants see the same held times, a tick costs the same whatever its
  length, and the clock advances by exactly ``duration``. Rounding the
  number of steps instead would hold the torque for a multiple of the
  timestep, up to half a timestep off the jittered period, and the clock
  would drift from it. The contact law does not change with the timestep
  (both references are direct); a timestep at most (1 + jitter) times the
  nominal one keeps Euler within twice its step.

Install with ``pip install 'hic[mujoco]'``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import numpy.typing as npt

from hic._validation import as_effort_limit, as_vector, check_count, check_positive
from hic.exceptions import InvalidInput
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, Plane, Sphere
from hic.sim.base import PlantState, SimulatedPlant
from hic.sim.environment import SpringEnvironment
from hic.sim.mujoco_contact import (
    DEFAULT_CONTACT_IMPEDANCE,
    FRICTION_REGULARIZATION,
    FRICTION_TIME_CONSTANT_S,
    ContactModel,
    ContactReading,
    check_contact_impedance,
    check_friction,
    read_contact,
    set_contact_parameters,
)
from hic.sim.mujoco_model import (
    CONES,
    CYLINDER_HALF_LENGTH_M,
    DEFAULT_TOOL_RADIUS,
    INTEGRATORS,
    build_model,
    import_mujoco,
)

_EVALUATIONS_PER_STEP = {"euler": 1, "implicitfast": 1, "rk4": 4}
"""Dynamics evaluations per MuJoCo step, by integrator (RK4: four stages)."""


class MujocoPlant(SimulatedPlant):
    """Simulated robot on MuJoCo: the *true* model, held torques, soft contact.

    Args:
        robot: True robot, loaded from a URDF (``robot.urdf_path``), with
            revolute or prismatic joints (nq = nv).
        environment: Spring environment on a Plane, Sphere or Cylinder, or
            None for free space.
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if None.
        control_period: Time a torque is held [s].
        substeps: MuJoCo steps per control period (and per ``duration`` of
            :meth:`step`).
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
        """MuJoCo steps per control period."""
        self.dt = self.control_period / self.substeps
        """MuJoCo's timestep [s]."""
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        if friction is None:
            friction = 0.0 if environment is None else environment.friction
        self.friction = check_friction(friction)
        self.tool_radius = check_positive("tool_radius", tool_radius)
        if integrator not in INTEGRATORS:
            raise InvalidInput("integrator", f"one of {list(INTEGRATORS)}", repr(integrator))
        self.integrator = integrator
        if cone not in CONES:
            raise InvalidInput("cone", f"one of {list(CONES)}", repr(cone))
        self.cone = cone
        impedance = check_contact_impedance(check_positive("contact_impedance", contact_impedance))
        q_start = as_vector("q0", q0, robot.nq).copy()
        v_start = np.zeros(robot.nv) if v0 is None else as_vector("v0", v0, robot.nv).copy()
        self._mj = import_mujoco()
        built = build_model(
            self._mj,
            robot,
            environment,
            effort_limit=self.effort_limit,
            tool_radius=self.tool_radius,
            friction=self.friction,
            dt=self.dt,
            integrator=self.integrator,
            cone=self.cone,
        )
        self.inertias_from_pinocchio = built.inertias_from_pinocchio
        """True if the URDF's inertias differed from the Pinocchio model's and were replaced."""
        self._model = built.model
        self._qpos_index, self._dof_index = built.qpos_index, built.dof_index
        self._actuator_index = built.actuator_index
        self._tool_geom, self._surface_geom = built.tool_geom, built.surface_geom
        self._data = self._mj.MjData(self._model)
        self.contact_model: ContactModel | None = set_contact_parameters(
            self._model, self._tool_geom, environment, self.friction, impedance
        )
        """The k_e mapping, or None in free space."""
        self._data.qpos[self._qpos_index] = q_start
        self._data.qvel[self._dof_index] = v_start
        self._time = 0.0
        self._saturated = False
        self._force_buffer = np.zeros(6)
        self._mj.mj_forward(self._model, self._data)
        self._contact = self._read_contact()

    @property
    def mj_model(self) -> Any:
        """The compiled ``mujoco.MjModel`` (treat as read-only)."""
        return self._model

    @property
    def mj_data(self) -> Any:
        """The ``mujoco.MjData`` (treat as read-only)."""
        return self._data

    @property
    def evaluations_per_period(self) -> int:
        """Dynamics evaluations per control period: substeps, × 4 with MuJoCo's RK4."""
        return self.substeps * _EVALUATIONS_PER_STEP[self.integrator]

    def _read_contact(self) -> ContactReading:
        """λ, the force on the environment (world), δ and the tool position, from MuJoCo."""
        return read_contact(
            self._mj,
            self._model,
            self._data,
            self._tool_geom,
            self._surface_geom,
            self._force_buffer,
        )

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

    def step(self, tau: npt.ArrayLike, duration: float | None = None) -> PlantState:
        """Hold ``tau`` for one control period (or ``duration``) and integrate.

        Args:
            tau: Commanded joint torque, shape (nv,) [N m]; saturated here at
                the actuator limits (reported in the returned state).
            duration: How long the torque is held [s]; the control period if
                None. The same ``substeps`` MuJoCo steps span it, each of
                ``duration / substeps`` (see the module docstring).

        Returns:
            The state at the next control tick.

        Raises:
            InvalidInput: ``tau`` of the wrong shape or not finite.
            InvalidParameter: ``duration`` not a positive number.
        """
        command = as_vector("tau", tau, self.robot.nv)
        held = self.control_period if duration is None else check_positive("duration", duration)
        limit = self.effort_limit
        self._saturated = bool(np.any(np.abs(command) > limit))
        applied = np.clip(command, -limit, limit) if self._saturated else command
        mj, model, data = self._mj, self._model, self._data
        data.ctrl[self._actuator_index] = applied
        if duration is None:
            mj.mj_step(model, data, self.substeps)
        else:
            model.opt.timestep = held / self.substeps
            try:
                mj.mj_step(model, data, self.substeps)
            finally:
                model.opt.timestep = self.dt
        mj.mj_forward(model, data)  # contacts and their forces at the new state
        self._contact = self._read_contact()
        self._time += held
        return self.state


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
