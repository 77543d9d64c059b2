"""The plant interface: what :func:`hic.simulate` needs of a simulated robot.

One small abstract class, one file per backend (as Pinocchio's
``visualize/base_visualizer.py``): :class:`hic.Plant`
(:mod:`hic.sim.plant`, Pinocchio's ABA against hic's spring) and
:class:`~hic.sim.mujoco_plant.MujocoPlant` (:mod:`hic.sim.mujoco_plant`,
the same robot on MuJoCo) implement :class:`SimulatedPlant`, and
:func:`hic.simulate` uses nothing else of them. A plant of one's own (a
real robot's driver, another engine) closes the same loop by implementing
these four members:

* :attr:`SimulatedPlant.control_period`: the time a torque is held [s];
* :attr:`SimulatedPlant.state`: a :class:`PlantState` at the current tick;
* :meth:`SimulatedPlant.step`: hold a torque for one control period, or
  for ``duration`` (a loop with period jitter holds it longer or shorter),
  and return the next state;
* :attr:`SimulatedPlant.evaluations_per_period`: the dynamics evaluations
  one period costs, for the run-size estimate of :func:`hic.simulate`.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt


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


class SimulatedPlant(abc.ABC):
    """A simulated robot that :func:`hic.simulate` closes the loop on.

    Torques are held constant between two control ticks (zero-order hold);
    the plant saturates them at its actuator limits and reports it in
    :attr:`PlantState.saturated`. It knows nothing of the controller.

    Attributes:
        control_period: Time a torque is held by :meth:`step` without a
            ``duration`` [s]; :func:`hic.simulate` checks that it is the
            controller's.
    """

    control_period: float

    @property
    @abc.abstractmethod
    def state(self) -> PlantState:
        """The current state (a copy: later steps do not change it)."""

    @abc.abstractmethod
    def step(self, tau: npt.ArrayLike, duration: float | None = None) -> PlantState:
        """Hold ``tau`` for one control period (or ``duration``) and integrate.

        Args:
            tau: Commanded joint torque, shape (nv,) [N m]; saturated at the
                actuator limits.
            duration: How long the torque is held [s], > 0; the control
                period if None. :func:`hic.simulate` passes it when the
                period jitters (``period_jitter > 0``).

        Returns:
            The state at the next control tick, ``duration`` (or the control
            period) later.

        Raises:
            InvalidInput: ``tau`` of the wrong shape or not finite.
            InvalidParameter: ``duration`` not a positive number.
        """

    @property
    @abc.abstractmethod
    def evaluations_per_period(self) -> int:
        """Dynamics evaluations one :meth:`step` takes, for run-size estimates.

        One evaluation costs about one forward-dynamics call and the contact
        (:data:`hic.sim.resource_limits.SECONDS_PER_SUBSTEP`): an Euler
        substep, or one of the four stages of an RK4 step.
        """


__all__ = ["PlantState", "SimulatedPlant"]
