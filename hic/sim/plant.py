"""hic's plant: forward dynamics of the true robot against a spring (:class:`Plant`).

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
run in C++ where the model and the surface allow it (``backend="auto"``,
:mod:`hic.sim.plant_backend`; ``backend="python"`` for the NumPy stage of
:mod:`hic.sim.integrators`).

The plant applies actuator saturation and computes the contact force of the
:class:`~hic.sim.environment.SpringEnvironment`, with its Coulomb friction when
μ > 0 (evaluated at the end effector's velocity J q̇), and, when asked, joint
viscous friction ``τ_f = −D q̇``. It knows nothing of the controller; sensing
is separate (:mod:`hic.sim.sensing`). It implements
:class:`~hic.sim.base.SimulatedPlant`.

Bad input and runaway physics are reported, not simulated: a start outside
the joint limits or deeper in the wall than :data:`MAX_PENETRATION_M`
(:mod:`hic.sim.bounds`; ``check_start=False`` to start there on purpose),
more than :data:`MAX_SUBSTEPS_PER_PERIOD` substeps (:mod:`hic.sim.resource_limits`),
and, checked once per control period, a state no longer finite, above
:data:`MAX_KINETIC_ENERGY_J`, :data:`MAX_PENETRATION_M` or
:data:`~hic._validation.MAX_FORCE`: :class:`~hic.exceptions.PlantDiverged`
then names the likely cause (:mod:`hic.sim.divergence`; usually a wall too
stiff for the substep, ω dt beyond :data:`STABLE_OMEGA_DT`, or stick friction
too stiff, c dt / W beyond :data:`STABLE_DECAY_DT`) and the substeps that
would hold.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_effort_limit, as_vector, check_count, check_positive, describe
from hic.exceptions import HicError, InvalidInput, PlantDiverged
from hic.model.robot import RobotModel
from hic.sim.base import PlantState, SimulatedPlant
from hic.sim.bounds import (
    MAX_KINETIC_ENERGY_J,
    MAX_PENETRATION_M,
    check_plant_start,
    exceeded_bound,
    within_bounds,
)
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
    check_integrator,
    euler_contact,
    euler_steps,
    is_vector_space,
    make_contact_function,
    rk4_steps,
)
from hic.sim.plant_backend import backend_from_compiled, check_backend, choose_backend
from hic.sim.plant_parameters import as_joint_damping, check_environment, default_substeps
from hic.sim.resource_limits import (
    MAX_SUBSTEPS_PER_PERIOD,
    check_substeps_per_period,
    resource_limits,
    resource_limits_enabled,
)

_EVALUATIONS_PER_STEP = {"rk4": 4, "euler": 1}
"""Dynamics evaluations (ABA and contact) per RK4 step or Euler substep."""


class Plant(SimulatedPlant):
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
        resource_limits: False to accept more than
            :data:`MAX_SUBSTEPS_PER_PERIOD` substeps on purpose; None follows
            the enclosing :func:`resource_limits` block (on by default).
        check_start: Refuse a ``q0`` outside the joint limits, or deeper in
            the environment than :data:`MAX_PENETRATION_M` (or pressing
            harder than :data:`~hic._validation.MAX_FORCE`), and a ``v0``
            with kinetic energy above :data:`MAX_KINETIC_ENERGY_J`; False
            starts there on purpose. A start pressed a little into the
            surface is accepted here (the plant is a physics model);
            :func:`hic.simulate` asks a closed-loop run to start in free space.
        joint_damping: Joint viscous friction D of ``τ_f = −D q̇``
            [N m s/rad]: None (default) for none, ``"urdf"`` for the URDF's
            ``<dynamics damping>`` (Pinocchio's ``model.damping``, what
            :class:`~hic.sim.mujoco_plant.MujocoPlant` applies), or an array of
            shape (nv,) (or a scalar for every joint).
        backend: ``"auto"`` (default): the RK4 steps in C++ (``hic._core``)
            wherever they support the plant (RK4, vector-space 1-dof joints,
            no surface or a plane, sphere or cylinder), the NumPy integrators
            otherwise; ``"native"`` or ``"python"`` to force one
            (:mod:`hic.sim.plant_backend`). The two agree to round-off.
        compiled: Deprecated spelling of ``backend``: True is
            ``"native"``, False ``"python"``, None (default) ``"auto"``.

    Attributes:
        backend: The backend that runs: ``"native"`` or ``"python"``.
        backend_reason: Why, in words (e.g. what the compiled RK4 lacks).

    Raises:
        InvalidInput: ``integrator`` not one of ``"rk4"``, ``"euler"``;
            ``backend`` not one of ``"auto"``, ``"native"``, ``"python"``,
            or ``"native"`` on a plant it does not support (the message says
            why).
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
        backend: str = "auto",
        compiled: bool | None = None,
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        if not isinstance(check_start, bool):
            raise InvalidInput("check_start", "True or False", describe(check_start))
        self.robot = robot
        self._model = robot.model
        self._data = self._model.createData()
        self._check_data = self._model.createData()  # the divergence check's own workspace
        self._frame_id = robot.frame_id
        self.control_period = check_positive("control_period", control_period)
        self._environment = check_environment(environment)
        self.integrator = check_integrator(integrator)
        """``"rk4"`` or ``"euler"``."""
        self.joint_damping = as_joint_damping(joint_damping, robot)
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
        check_substeps_per_period(self.substeps, resource_limits)
        self.dt = self.control_period / self.substeps
        """Integration step of a whole control period [s]."""
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        self._time = 0.0
        self._saturated = False
        self._vector_space = is_vector_space(self._model)
        self._contact_at = make_contact_function(
            self._model, self._data, self._frame_id, environment
        )
        self._backend_argument = "backend"
        self._backend_request = check_backend(backend)
        if compiled is not None:
            self._backend_argument = "compiled"
            self._backend_request = backend_from_compiled(compiled, backend, self.integrator)
        self._choose_backend()
        self._contact = Contact(0.0, np.zeros(3), 0.0, np.zeros(3), None)
        self._evaluate_contact()
        if check_start:
            force_normal, _, penetration, _, _ = self._contact
            check_plant_start(
                self._model, self._check_data, self._q, self._v, force_normal, penetration
            )

    def _choose_backend(self) -> None:
        """Set :attr:`backend`, :attr:`backend_reason` and the compiled steps (per environment)."""
        choice = choose_backend(
            self._backend_request,
            self._model,
            self._frame_id,
            self._environment,
            self.integrator,
            self.joint_damping,
            argument=self._backend_argument,
        )
        self.backend = choice.backend
        self.backend_reason = choice.reason
        self._compiled = choice.native

    @property
    def environment(self) -> SpringEnvironment | None:
        """The spring environment, or None; assignable between steps (a moving wall).

        The substeps stay those chosen when the plant was built; the backend
        is chosen again (``backend="auto"`` may change it). With RK4 the
        contact at the current state is evaluated again against the new
        environment; Euler (bit for bit the old plant) starts its next period
        with the contact of the old one, as it did.
        """
        return self._environment

    @environment.setter
    def environment(self, environment: SpringEnvironment | None) -> None:
        self._environment = check_environment(environment)
        self._contact_at = make_contact_function(
            self._model, self._data, self._frame_id, environment
        )
        self._choose_backend()
        if self.integrator == "rk4":
            self._evaluate_contact()

    @property
    def evaluations_per_period(self) -> int:
        """Dynamics evaluations per control period: substeps × 4 (RK4) or × 1 (Euler)."""
        return self.substeps * _EVALUATIONS_PER_STEP[self.integrator]

    def _evaluate_contact(self) -> None:
        """The contact at the current state, as the integrator computes it."""
        if self.integrator == "euler":
            self._contact = euler_contact(
                self._model, self._data, self._frame_id, self._environment, self._q, self._v
            )
        elif self._compiled is not None:
            self._contact = self._compiled.load(self._q, self._v)
        else:
            self._contact = self._contact_at(self._q, self._v)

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
        dt = self.dt if duration is None else held / self.substeps
        q_start, v_start = self._q, self._v  # never written in place: the steps rebind q and v
        try:
            if self._compiled is not None:
                q, v, contact = self._compiled.steps(applied, dt, self.substeps)
            elif self.integrator == "rk4":
                q, v, contact = rk4_steps(
                    self._model,
                    self._data,
                    self._contact_at,
                    q_start,
                    v_start,
                    self._contact,
                    applied,
                    self.joint_damping,
                    dt,
                    self.substeps,
                    self._vector_space,
                )
            else:
                q, v, contact = euler_steps(
                    self._model,
                    self._data,
                    self._frame_id,
                    self._environment,
                    q_start,
                    v_start,
                    self._contact,
                    applied,
                    self.joint_damping,
                    dt,
                    self.substeps,
                )
        except NonFiniteStage as err:
            raise self._diverged(q_start, v_start, held, dt, False, math.nan) from err.__cause__
        except HicError:  # e.g. a surface normal undefined at a finite point
            self._evaluate_contact()  # the data and the contact back at the start
            raise
        self._q, self._v, self._contact = q, v, contact
        energy = pin.computeKineticEnergy(self._model, self._check_data, q, v)
        if not within_bounds(energy, contact.penetration, contact.force_normal):
            finite = bool(np.isfinite(q).all() and np.isfinite(v).all())
            raise self._diverged(q_start, v_start, held, dt, finite, energy)
        self._time += held
        return self.state

    def _diverged(
        self,
        q_start: np.ndarray,
        v_start: np.ndarray,
        held: float,
        dt: float,
        finite: bool,
        energy: float,
    ) -> PlantDiverged:
        """The error for a step that left the bounds; restores the start of the step."""
        what = exceeded_bound(finite, energy, self._contact.penetration, self._contact.force_normal)
        self._q, self._v = q_start, v_start
        self._evaluate_contact()
        cause = likely_cause(
            self._model,
            self._check_data,
            self._frame_id,
            self._environment,
            self._q,
            self._contact.position,
            integrator=self.integrator,
            substeps=self.substeps,
            held=held,
            dt=dt,
        )
        return PlantDiverged(self._time + held, f"{what}; {cause}")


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
