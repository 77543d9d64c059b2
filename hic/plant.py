"""The simulated plant: forward dynamics of the true robot against a spring.

Torques are held constant over a control period (zero-order hold) and the
state is integrated with ``substeps`` semi-implicit Euler steps of Pinocchio's
ABA (the paper: 500 Hz control, integration 100 times faster). The plant
applies actuator saturation and computes the contact force of the
:class:`~hic.environment.SpringEnvironment`. It knows nothing of the
controller; sensing is separate (:mod:`hic.sensing`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_effort_limit, as_vector, check_count, check_positive
from hic.environment import SpringEnvironment
from hic.exceptions import InvalidInput
from hic.robot import RobotModel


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
        q0: Initial configuration, shape (nq,).
        v0: Initial velocity, shape (nv,); zero if None.
        control_period: Time a torque is held [s].
        substeps: Integration steps per control period.
        effort_limit: Actuator limits [N m]; the URDF's if None.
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
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        self.robot = robot
        self.environment = environment
        self._model = robot.model
        self._data = self._model.createData()
        self._frame_id = robot.frame_id
        self.control_period = check_positive("control_period", control_period)
        if environment is not None and not isinstance(environment, SpringEnvironment):
            raise InvalidInput(
                "environment", "a hic.SpringEnvironment or None", type(environment).__name__
            )
        self.substeps = check_count("substeps", substeps)
        self.dt = self.control_period / self.substeps
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        self._q = as_vector("q0", q0, robot.nq).copy()
        self._v = np.zeros(robot.nv) if v0 is None else as_vector("v0", v0, robot.nv).copy()
        self._time = 0.0
        self._saturated = False
        self._contact = (0.0, np.zeros(3), 0.0, np.zeros(3))
        self._update_contact()

    def _update_contact(self) -> None:
        """Kinematics, contact force and (in contact) Jacobians at the current q."""
        model, data, frame_id = self._model, self._data, self._frame_id
        pin.forwardKinematics(model, data, self._q)
        position = pin.updateFramePlacement(model, data, frame_id).translation.copy()
        if self.environment is None:
            self._contact = (0.0, np.zeros(3), 0.0, position)
            return
        force_normal, force = self.environment.contact_force(position)
        penetration = force_normal / self.environment.stiffness
        if force_normal > 0.0:
            pin.computeJointJacobians(model, data)  # placements from the pass above
        self._contact = (force_normal, force, penetration, position)

    @property
    def state(self) -> PlantState:
        """The current state."""
        force_normal, force, penetration, position = self._contact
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

        Args:
            tau: Commanded joint torque, shape (nv,) [N m]; saturated here at
                the actuator limits (reported in the returned state).
            duration: How long the torque is held [s]; the control period if
                None (a jittery loop holds it longer or shorter). The same
                number of substeps spans it.

        Returns:
            The state at the next control tick.
        """
        command = as_vector("tau", tau, self.robot.nv)
        held = self.control_period if duration is None else check_positive("duration", duration)
        limit = self.effort_limit
        self._saturated = bool(np.any(np.abs(command) > limit))
        applied = np.clip(command, -limit, limit) if self._saturated else command
        model, data, frame_id = self._model, self._data, self._frame_id
        dt = self.dt if duration is None else held / self.substeps
        q, v = self._q, self._v
        for _ in range(self.substeps):
            force = self._contact[1]
            if self._contact[0] > 0.0:
                jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)
                total = applied - jacobian[:3].T @ force
            else:
                total = applied
            acceleration = pin.aba(model, data, q, v, total)
            v = v + dt * acceleration
            q = pin.integrate(model, q, dt * v)
            self._q, self._v = q, v
            self._update_contact()
        self._time += held
        return self.state


__all__ = ["Plant", "PlantState"]
