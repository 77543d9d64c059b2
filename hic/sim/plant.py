"""The simulated plant: forward dynamics of the true robot against a spring.

Torques are held constant over a control period (zero-order hold) and the
state is integrated with Pinocchio's ABA by one of two integrators
(:mod:`hic.sim.integrators`):

* ``integrator="rk4"`` (the default): classical fourth-order Runge–Kutta,
  ``substeps`` steps per control period, by default 4 (16 ABA calls per
  2 ms tick), more when the wall is stiff, the friction stiff or the joints
  damped (:func:`~hic.sim.integrators.automatic_substeps` keeps ω dt ≤ 0.3 and
  c dt / W ≤ 1). The contact force, friction and joint damping are
  evaluated at every stage.
* ``integrator="euler"``: semi-implicit Euler, by default 100 substeps per
  control period: the paper's "integration 100 times faster" than the
  500 Hz control (Section 4), and hic's plant before RK4, kept bit for bit.

Judged against a converged reference (RK4 at 64 steps per control period,
which halving moves by at most 2e-4 N), the default RK4 follows the contact
force λ of the paper's three cases to within 0.01 N (0.004–0.006 N, the max
over the 3-s runs; ``tests/test_plant_accuracy.py``); the paper's 100 Euler
substeps are 0.05–0.07 N off, for six times the ABA calls. The RK4 steps
run in C++ where the model and the surface allow it (``hic._core``,
:mod:`hic.sim.compiled_rk4`; ``compiled=False`` for the NumPy stage of
:mod:`hic.sim.integrators`).

The plant applies actuator saturation and computes the contact force of the
:class:`~hic.sim.environment.SpringEnvironment`, with its Coulomb friction when
μ > 0 (evaluated at the end effector's velocity J q̇), and, when asked, joint
viscous friction ``τ_f = −D q̇``. It knows nothing of the controller; sensing
is separate (:mod:`hic.sim.sensing`).

Bad input and runaway physics are reported, not simulated:

* a start outside the joint limits, or deeper in the environment than the
  spring model holds (:data:`MAX_PENETRATION_M`), is refused when the plant
  is built (``check_start=False`` to start there on purpose);
* more than :data:`MAX_SUBSTEPS_PER_PERIOD` substeps per control period is
  refused (:class:`~hic.exceptions.ResourceLimitExceeded`;
  ``resource_limits=False`` or :func:`resource_limits` to go past it);
* once per control period, after the substeps, the plant checks that it has
  not diverged: a finite state, kinetic energy at most
  :data:`MAX_KINETIC_ENERGY_J`, penetration at most :data:`MAX_PENETRATION_M`
  and λ at most :data:`~hic._validation.MAX_FORCE`; otherwise
  :class:`~hic.exceptions.PlantDiverged` names the likely cause (usually a
  wall too stiff for the substep, ω dt = √(k_e / W_nn) dt beyond the
  integrator's limit :data:`STABLE_OMEGA_DT`, or stick friction too stiff,
  c dt / W beyond :data:`STABLE_DECAY_DT`) and the substeps that would hold.
"""

from __future__ import annotations

import contextvars
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import (
    MAX_FORCE,
    as_effort_limit,
    as_vector,
    check_count,
    check_positive,
    describe,
    joint_limit_violation,
)
from hic.exceptions import (
    HicError,
    InvalidInput,
    InvalidParameter,
    PlantDiverged,
    ResourceLimitExceeded,
)
from hic.model.robot import RobotModel
from hic.sim.divergence import likely_cause
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import (
    DEFAULT_INTEGRATOR,
    DEFAULT_SUBSTEPS,
    INTEGRATORS,
    STABLE_DECAY_DT,
    STABLE_OMEGA_DT,
    Contact,
    NonFiniteStage,
    automatic_substeps,
    check_integrator,
    is_vector_space,
    make_contact_function,
    rk4_steps,
)

if TYPE_CHECKING:
    from hic.sim.compiled_rk4 import CompiledRk4

MAX_SUBSTEPS_PER_PERIOD = 100_000
"""Most integration substeps per control period a :class:`Plant` accepts by default.

The paper uses 100 (Euler); RK4 needs 4, a dozen for a stiff wall, and Euler
on stiff walls a few thousand (ω dt = √(k_e / W_nn) dt small, see
:class:`~hic.exceptions.PlantDiverged`). At about 6 µs per Euler substep
(measured, 2-link arm and Panda; an RK4 step is four such evaluations), 1e5
substeps make one control period last 0.6 s of wall time: a 3 s run at
500 Hz would take 15 minutes.
Beyond that a value is a typo (``--substeps 1000000000`` would take hours
per control period). ``resource_limits=False`` goes past it.
"""

MAX_PENETRATION_M = 0.1
"""Deepest penetration of the spring environment before the plant is said to diverge [m].

The spring λ = k_e δ models a stiff environment deflecting a little; an end
effector 10 cm inside the surface is a simulation that has left its model
(the paper's 20 N on 1e5 N/m is 0.2 mm). Also the deepest start accepted.
"""

MAX_KINETIC_ENERGY_J = 1.0e6
"""Largest kinetic energy ½ vᵀ M(q) v before the plant is said to diverge [J].

A megajoule is a tonne at 160 km/h, far beyond any arm hic drives (the
Panda at full speed has tens of joules); the state is also checked finite.
"""


_RESOURCE_LIMITS: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "hic_resource_limits", default=True
)


@contextmanager
def resource_limits(enabled: bool) -> Iterator[None]:
    """Turn hic's resource limits on or off inside a ``with`` block.

    The limits (:data:`MAX_SUBSTEPS_PER_PERIOD`,
    :data:`hic.sim.loop.MAX_PLANT_SUBSTEPS`,
    :data:`hic.sim.loop.MAX_LOG_BYTES`) apply to every :class:`Plant` built
    and every :func:`hic.simulate` run in the block that does not pass
    ``resource_limits=`` itself; code that builds them for you
    (:func:`hic.apps.study.run_case`, :func:`hic.apps.scenarios.run_scenario`) thus
    follows the block. ``hic --no-resource-limits`` runs inside
    ``resource_limits(False)``. The setting is per thread and per asyncio
    task (a :class:`contextvars.ContextVar`).

    Args:
        enabled: False to go past the limits on purpose.

    Raises:
        InvalidInput: If ``enabled`` is not a bool.
    """
    if not isinstance(enabled, bool):
        raise InvalidInput("enabled", "True or False", describe(enabled))
    token = _RESOURCE_LIMITS.set(enabled)
    try:
        yield
    finally:
        _RESOURCE_LIMITS.reset(token)


def resource_limits_enabled(resource_limits: bool | None = None) -> bool:
    """Whether the resource limits apply: ``resource_limits`` if given, else the block's.

    Args:
        resource_limits: A caller's explicit choice, or None for the setting
            of the enclosing :func:`resource_limits` block (on by default).

    Raises:
        InvalidInput: If ``resource_limits`` is neither None nor a bool.
    """
    if resource_limits is None:
        return _RESOURCE_LIMITS.get()
    if not isinstance(resource_limits, bool):
        raise InvalidInput("resource_limits", "True, False or None", describe(resource_limits))
    return resource_limits


@dataclass(frozen=True)
class PlantState:
    """State of the plant at a control tick.

    Attributes:
        time: Simulated time [s].
        q: Joint configuration, shape (nq,).
        v: Joint velocity, shape (nv,) [rad/s].
        position: End-effector position, world, shape (3,) [m].
        contact_force: Force the end effector exerts on the environment,
            world, shape (3,) [N].
        force_normal: λ = k_e δ [N].
        penetration: δ [m], ≥ 0.
        saturated: True if the last applied torque hit an actuator limit.
    """

    time: float
    q: np.ndarray
    v: np.ndarray
    position: np.ndarray
    contact_force: np.ndarray
    force_normal: float
    penetration: float
    saturated: bool


class Plant:
    """Simulated robot: the *true* model, held torques, spring contact.

    Args:
        robot: True robot (may differ from the controller's nominal model);
            only its Pinocchio model and end-effector frame are used.
        environment: Spring environment, or None for free space.
        q0: Initial configuration, shape (nq,), within the joint limits.
        v0: Initial velocity, shape (nv,); zero if None.
        control_period: Time a torque is held [s].
        substeps: Integration steps per control period, at most
            :data:`MAX_SUBSTEPS_PER_PERIOD` unless the resource limits are
            off; None (default) for the integrator's: RK4 4, or more for a
            stiff wall, friction or joint damping
            (:func:`~hic.sim.integrators.automatic_substeps`: ω dt ≤ 0.3 and
            c dt / W ≤ 1 at ``q0``), Euler 100 (the paper's).
        integrator: ``"rk4"`` (default, classical Runge–Kutta, the stage
            forces evaluated at every stage) or ``"euler"`` (semi-implicit
            Euler, hic's plant before RK4, bit for bit); see
            :mod:`hic.sim.integrators`.
        effort_limit: Actuator limits [N m]; the URDF's if None.
        joint_damping: Joint viscous friction D of ``τ_f = −D q̇``
            [N m s/rad]: None (default) for none, ``"urdf"`` for the URDF's
            ``<dynamics damping>`` (Pinocchio's ``model.damping``, what
            :class:`~hic.sim.mujoco_plant.MujocoPlant` applies), or an array of
            shape (nv,) (or a scalar for every joint).
        resource_limits: False to accept more than
            :data:`MAX_SUBSTEPS_PER_PERIOD` substeps on purpose; None follows
            the enclosing :func:`resource_limits` block (on by default).
        compiled: RK4 steps in C++ (``hic._core``, :mod:`hic.sim.compiled_rk4`),
            the same steps as the NumPy path to round-off: None (default)
            whenever the model and surface allow it (vector-space 1-dof
            joints; no surface or a plane, sphere or cylinder), False for
            the NumPy path, True to insist.
        check_start: Refuse a ``q0`` outside the joint limits, or deeper in
            the environment than :data:`MAX_PENETRATION_M` (or pressing
            harder than :data:`~hic._validation.MAX_FORCE`), and a ``v0``
            with kinetic energy above :data:`MAX_KINETIC_ENERGY_J`; False
            starts there on purpose. A start pressed a little into the
            surface is accepted here (the plant is a physics model);
            :func:`hic.simulate` asks a closed-loop run to start in free space.

    Raises:
        InvalidInput: ``integrator`` not one of ``"rk4"``, ``"euler"``.
        InvalidParameter: ``q0`` naming the joint outside its limits or the
            penetration depth; ``v0`` naming the kinetic energy.
        ResourceLimitExceeded: ``substeps`` above the limit.
    """

    def __init__(
        self,
        robot: RobotModel,
        environment: SpringEnvironment | None,
        q0: npt.ArrayLike,
        v0: npt.ArrayLike | None = None,
        *,
        control_period: float = 1.0 / 500.0,
        substeps: int | None = None,
        integrator: str = DEFAULT_INTEGRATOR,
        effort_limit: npt.ArrayLike | None = None,
        resource_limits: bool | None = None,
        check_start: bool = True,
        joint_damping: str | npt.ArrayLike | None = None,
        compiled: bool | None = None,
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        if not isinstance(check_start, bool):
            raise InvalidInput("check_start", "True or False", describe(check_start))
        self.robot = robot
        self._environment = environment
        self._model = robot.model
        self._data = self._model.createData()
        self._check_data = self._model.createData()  # the divergence check's own workspace
        self._frame_id = robot.frame_id
        self.control_period = check_positive("control_period", control_period)
        if environment is not None and not isinstance(environment, SpringEnvironment):
            raise InvalidInput(
                "environment", "a hic.SpringEnvironment or None", type(environment).__name__
            )
        self.integrator = check_integrator(integrator)
        """``"rk4"`` or ``"euler"``."""
        self.joint_damping = _joint_damping(joint_damping, robot)
        """D [N m s/rad], shape (nv,), or None (no joint friction)."""
        self._q = as_vector("q0", q0, robot.nq).copy()
        self._v = np.zeros(robot.nv) if v0 is None else as_vector("v0", v0, robot.nv).copy()
        if substeps is None:
            substeps = default_substeps(
                robot,
                environment,
                self._q,
                control_period=self.control_period,
                integrator=self.integrator,
                joint_damping=self.joint_damping,
            )
        self.substeps = check_count("substeps", substeps)
        """Integration steps per control period (RK4 steps or Euler substeps)."""
        limited = resource_limits_enabled(resource_limits)
        if self.substeps > MAX_SUBSTEPS_PER_PERIOD and limited:
            raise ResourceLimitExceeded(
                "substeps",
                f"at most {MAX_SUBSTEPS_PER_PERIOD:,} substeps per control period "
                "(hic.sim.plant.MAX_SUBSTEPS_PER_PERIOD; pass resource_limits=False to go past it)",
                f"{self.substeps:,}",
            )
        self.dt = self.control_period / self.substeps
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        self._time = 0.0
        self._saturated = False
        self._vector_space = is_vector_space(self._model)
        self._contact_at = make_contact_function(
            self._model, self._data, self._frame_id, environment
        )
        self._compiled_choice = compiled
        self._compiled = _compiled_rk4(self, compiled)
        self._contact = Contact(0.0, np.zeros(3), 0.0, np.zeros(3), None)
        self._evaluate_contact()
        if check_start:
            self._check_start()

    @property
    def environment(self) -> SpringEnvironment | None:
        """The spring environment, or None; assignable between steps (a moving wall).

        The substeps stay those chosen when the plant was built. With RK4
        the contact at the current state is evaluated again against the new
        environment; Euler (bit for bit the old plant) starts its next period
        with the contact of the old one, as it did.
        """
        return self._environment

    @environment.setter
    def environment(self, environment: SpringEnvironment | None) -> None:
        if environment is not None and not isinstance(environment, SpringEnvironment):
            raise InvalidInput(
                "environment", "a hic.SpringEnvironment or None", type(environment).__name__
            )
        self._environment = environment
        self._contact_at = make_contact_function(
            self._model, self._data, self._frame_id, environment
        )
        self._compiled = _compiled_rk4(self, self._compiled_choice)
        if self.integrator == "rk4":
            self._evaluate_contact()

    def _check_start(self) -> None:
        """Refuse a start outside the joint limits, too deep in the wall, or too fast."""
        hint = "; pass check_start=False to start there on purpose"
        violation = joint_limit_violation(self._model, self._q)
        if violation is not None:
            raise InvalidParameter(
                "q0", f"a configuration within the joint limits{hint}", violation
            )
        force_normal, _, penetration, _, _ = self._contact
        if not (penetration <= MAX_PENETRATION_M and force_normal <= MAX_FORCE):
            raise InvalidParameter(
                "q0",
                f"a start the spring environment can hold: penetration <= {MAX_PENETRATION_M:g} m "
                f"(hic.sim.plant.MAX_PENETRATION_M) and λ <= {MAX_FORCE:g} N{hint}",
                f"the end effector {penetration:.4g} m inside the surface "
                f"(λ = k_e δ = {force_normal:.4g} N)",
            )
        energy = pin.computeKineticEnergy(self._model, self._check_data, self._q, self._v)
        if not energy <= MAX_KINETIC_ENERGY_J:
            raise InvalidParameter(
                "v0",
                f"a start with kinetic energy <= {MAX_KINETIC_ENERGY_J:g} J "
                f"(hic.sim.plant.MAX_KINETIC_ENERGY_J){hint}",
                f"{energy:.4g} J",
            )

    def _evaluate_contact(self) -> None:
        """The contact at the current state, as the integrator computes it."""
        if self.integrator == "euler":
            self._update_contact()
        elif self._compiled is not None:
            self._contact = self._compiled.load(self._q, self._v)
        else:
            self._contact = self._contact_at(self._q, self._v)

    def _update_contact(self) -> None:
        """Kinematics, contact force and (in contact) Jacobians at the current q (Euler)."""
        model, data, frame_id = self._model, self._data, self._frame_id
        pin.forwardKinematics(model, data, self._q)
        position = pin.updateFramePlacement(model, data, frame_id).translation.copy()
        if self.environment is None:
            self._contact = Contact(0.0, np.zeros(3), 0.0, position, None)
            return
        force_normal, force = self.environment.contact_force(position)
        penetration = force_normal / self.environment.stiffness
        if force_normal > 0.0:
            pin.computeJointJacobians(model, data)  # placements from the pass above
            if self.environment.friction > 0.0:
                # Coulomb friction at the contact point's velocity J q̇.
                jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
                force_normal, force = self.environment.contact_force(
                    position, jacobian[:3] @ self._v
                )
        self._contact = Contact(force_normal, force, penetration, position, None)

    @property
    def state(self) -> PlantState:
        """The current state."""
        force_normal, force, penetration, position, _ = self._contact
        return PlantState(
            time=self._time,
            q=self._q.copy(),
            v=self._v.copy(),
            position=position.copy(),
            contact_force=force.copy(),
            force_normal=force_normal,
            penetration=penetration,
            saturated=self._saturated,
        )

    def step(self, tau: npt.ArrayLike, duration: float | None = None) -> PlantState:
        """Hold ``tau`` for one control period (or ``duration``) and integrate.

        After the substeps (once per call, not per substep) the plant checks
        that it has not diverged (see the module docstring).

        Args:
            tau: Commanded joint torque, shape (nv,) [N m]; saturated here at
                the actuator limits (reported in the returned state).
            duration: How long the torque is held [s]; the control period if
                None (a jittery loop holds it longer or shorter). The same
                number of substeps spans it.

        Returns:
            The state at the next control tick.

        Raises:
            PlantDiverged: If the state left the physical bounds; the plant
                is then back at its state at the start of this call.
        """
        command = as_vector("tau", tau, self.robot.nv)
        held = self.control_period if duration is None else check_positive("duration", duration)
        limit = self.effort_limit
        self._saturated = bool(np.any(np.abs(command) > limit))
        applied = np.clip(command, -limit, limit) if self._saturated else command
        model, data, frame_id = self._model, self._data, self._frame_id
        dt = self.dt if duration is None else held / self.substeps
        q, v = self._q, self._v
        q_start, v_start = q, v  # never written in place: the loop rebinds q and v
        if self._compiled is not None:
            try:
                q, v, self._contact = self._compiled.steps(applied, dt, self.substeps)
            except HicError:  # a surface normal undefined at a finite point
                self._q, self._v = q_start, v_start
                self._evaluate_contact()
                raise
            self._q, self._v = q, v
            return self._finish(q_start, v_start, held, dt)
        if self.integrator == "rk4":
            try:
                q, v, self._contact = rk4_steps(
                    model,
                    data,
                    self._contact_at,
                    q,
                    v,
                    self._contact,
                    applied,
                    self.joint_damping,
                    dt,
                    self.substeps,
                    self._vector_space,
                )
            except NonFiniteStage as err:
                raise self._diverged(q_start, v_start, held, dt, math.nan) from err.__cause__
            self._q, self._v = q, v
            return self._finish(q_start, v_start, held, dt)
        try:
            for _ in range(self.substeps):
                force = self._contact[1]
                if self._contact[0] > 0.0:
                    jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
                    total = applied - jacobian[:3].T @ force
                else:
                    total = applied
                if self.joint_damping is not None:
                    total = total - self.joint_damping * v
                acceleration = pin.aba(model, data, q, v, total)
                v = v + dt * acceleration
                q = pin.integrate(model, q, dt * v)
                self._q, self._v = q, v
                self._update_contact()
        except HicError as err:  # e.g. a surface normal at a non-finite point
            if np.isfinite(self._q).all() and np.isfinite(self._v).all():
                raise
            raise self._diverged(q_start, v_start, held, dt, math.nan) from err
        return self._finish(q_start, v_start, held, dt)

    def _finish(
        self, q_start: np.ndarray, v_start: np.ndarray, held: float, dt: float
    ) -> PlantState:
        """The divergence check, once per control period; then the clock and the state."""
        energy = pin.computeKineticEnergy(self._model, self._check_data, self._q, self._v)
        if not (
            energy <= MAX_KINETIC_ENERGY_J
            and self._contact[2] <= MAX_PENETRATION_M
            and self._contact[0] <= MAX_FORCE
        ):
            raise self._diverged(q_start, v_start, held, dt, energy)
        self._time += held
        return self.state

    # ------------------------------------------------------------- divergence
    def _diverged(
        self, q_start: np.ndarray, v_start: np.ndarray, held: float, dt: float, energy: float
    ) -> PlantDiverged:
        """The error for a step that left the bounds; restores the start of the step."""
        force_normal, _, penetration, _, _ = self._contact
        finite = bool(np.isfinite(self._q).all() and np.isfinite(self._v).all())
        if not finite or math.isnan(energy):
            what = "the joint state (positions, velocities) is no longer finite"
        elif not energy <= MAX_KINETIC_ENERGY_J:
            what = (
                f"kinetic energy {energy:.3g} J above {MAX_KINETIC_ENERGY_J:g} J "
                "(hic.sim.plant.MAX_KINETIC_ENERGY_J)"
            )
        elif not penetration <= MAX_PENETRATION_M:
            what = (
                f"penetration {penetration:.3g} m deeper than {MAX_PENETRATION_M:g} m "
                "(hic.sim.plant.MAX_PENETRATION_M)"
            )
        else:
            what = (
                f"contact force λ = {force_normal:.3g} N above {MAX_FORCE:g} N "
                "(hic._validation.MAX_FORCE)"
            )
        self._q, self._v = q_start, v_start
        self._evaluate_contact()
        return PlantDiverged(self._time + held, f"{what}; {likely_cause(self, held, dt)}")


def default_substeps(
    robot: RobotModel,
    environment: SpringEnvironment | None,
    q0: npt.ArrayLike,
    *,
    control_period: float = 1.0 / 500.0,
    integrator: str = DEFAULT_INTEGRATOR,
    joint_damping: str | npt.ArrayLike | None = None,
) -> int:
    """The substeps a :class:`Plant` built with ``substeps=None`` uses.

    Euler: 100 (the paper's). RK4: 4, or more so that at ``q0`` the wall's
    ω dt ≤ 0.3, friction's c dt / W ≤ 1 and the joint damping's
    dt λ_max(M⁻¹ D) ≤ 1 (:func:`hic.sim.integrators.automatic_substeps`), e.g.
    4 for the paper's 1e5 N/m, 12 for 1e6 N/m, 12 with the paper's arm on
    friction of slope 2000 N s/m; at most 100
    (:data:`~hic.sim.integrators.AUTOMATIC_SUBSTEPS_MAX`: a stiffer wall asks
    for ``substeps`` explicitly).

    Args:
        robot: The true robot.
        environment: The spring environment, or None.
        q0: Start configuration, shape (nq,).
        control_period: Time a torque is held [s].
        integrator: ``"rk4"`` or ``"euler"``.
        joint_damping: As :class:`Plant`'s.

    Raises:
        InvalidInput: On an unknown integrator or a malformed argument.
    """
    integrator = check_integrator(integrator)
    if integrator == "euler":
        return DEFAULT_SUBSTEPS["euler"]
    if environment is not None and not isinstance(environment, SpringEnvironment):
        raise InvalidInput(
            "environment", "a hic.SpringEnvironment or None", type(environment).__name__
        )
    q = as_vector("q0", q0, robot.nq)
    damping = _joint_damping(joint_damping, robot)
    period = check_positive("control_period", control_period)
    try:
        return automatic_substeps(robot.model, robot.frame_id, environment, q, damping, period)
    except (HicError, np.linalg.LinAlgError):  # e.g. a singular M: the plant reports it
        return DEFAULT_SUBSTEPS["rk4"]


def _compiled_rk4(plant: Plant, compiled: bool | None) -> CompiledRk4 | None:
    """The compiled RK4 for ``plant`` if asked for (or allowed, None) and possible."""
    if compiled is not None and not isinstance(compiled, bool):
        raise InvalidInput("compiled", "True, False or None", describe(compiled))
    if plant.integrator != "rk4" or compiled is False:
        return None
    from hic.sim.compiled_rk4 import CompiledRk4, supports

    if not supports(plant._model, plant.environment):
        if compiled:
            raise InvalidInput(
                "compiled",
                "hic._core built, vector-space 1-dof joints (revolute or prismatic) and no "
                "surface or a plane, sphere or cylinder",
                "a plant the compiled RK4 does not support",
            )
        return None
    return CompiledRk4(plant._model, plant._frame_id, plant.environment, plant.joint_damping)


def _joint_damping(value: str | npt.ArrayLike | None, robot: RobotModel) -> np.ndarray | None:
    """D of ``τ_f = −D q̇`` [N m s/rad], shape (nv,), or None."""
    if value is None:
        return None
    if isinstance(value, str):
        if value != "urdf":
            raise InvalidInput("joint_damping", "None, 'urdf' or D [N m s/rad]", repr(value))
        damping = np.array(robot.model.damping, dtype=float)
    else:
        array = np.asarray(value, dtype=float)
        damping = np.full(robot.nv, float(array)) if array.ndim == 0 else array
        damping = as_vector("joint_damping", damping, robot.nv).copy()
    if not np.all(np.isfinite(damping)) or np.any(damping < 0.0):
        raise InvalidInput("joint_damping", "finite values >= 0 [N m s/rad]", repr(value))
    return damping


__all__ = [
    "DEFAULT_INTEGRATOR",
    "DEFAULT_SUBSTEPS",
    "INTEGRATORS",
    "MAX_KINETIC_ENERGY_J",
    "MAX_PENETRATION_M",
    "MAX_SUBSTEPS_PER_PERIOD",
    "STABLE_DECAY_DT",
    "STABLE_OMEGA_DT",
    "Plant",
    "PlantState",
    "default_substeps",
    "resource_limits",
    "resource_limits_enabled",
]
