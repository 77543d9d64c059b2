"""The interface between the controller and a control law."""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

from hic.control.selection import Selection
from hic.model.task_space import TaskDynamics


@dataclass(frozen=True)
class LawInputs:
    """Everything a law needs at one control step.

    Vectors with a ``_c`` suffix are in the constraint frame Σ^c, the others
    in the world frame Σ^0.

    Attributes:
        dynamics: Task dynamics of the controller's (nominal) model.
        rotation: R from Σ^0 to Σ^c, shape (m, m), Eq. (5).
        selection: S and S̃ of Eq. (11).
        acceleration_desired_c: r̈_d, shape (m,) [m/s²].
        impedance_force_c: The bracket of Eq. (12), shape (m,) [N].
        force_c: Measured contact force f^c, shape (m,) [N], Eq. (7).
        force_world: The same force in Σ^0, shape (m,) [N].
        frame_rate_velocity: ``Ṙ ẋ``, shape (m,) [m/s²]: the part of
            ``r̈ = R ẍ + Ṙ ẋ`` due to the rotation of Σ^c (zero when R is
            constant or the rotating-frame terms are off). A law that maps
            a command r̈_c to a force through an inertia W_c subtracts
            ``W_c Ṙ ẋ``.
    """

    dynamics: TaskDynamics
    rotation: np.ndarray
    selection: Selection
    acceleration_desired_c: np.ndarray
    impedance_force_c: np.ndarray
    force_c: np.ndarray
    force_world: np.ndarray
    frame_rate_velocity: np.ndarray


class ControlLaw(abc.ABC):
    """A law turning :class:`LawInputs` into the task input force ``f_c^c``."""

    name: str = "law"

    def setup(self, task_dimension: int, control_period: float) -> None:  # noqa: B027
        """Allocate state for an m-dimensional task sampled every ``control_period`` [s]."""

    def reset(self) -> None:  # noqa: B027
        """Forget all internal state (start of a new run)."""

    @abc.abstractmethod
    def compute_task_force(self, inputs: LawInputs) -> np.ndarray:
        """Task input force ``f_c^c`` in Σ^c, shape (m,) [N]."""

    def record_applied(self, task_force_world: np.ndarray) -> None:  # noqa: B027
        """Commit the step: the task force actually applied (after saturation), Σ^0 [N].

        The controller calls this only once the torque is valid, so a law
        keeps its state unchanged until then.
        """

    @property
    def disturbance_estimate(self) -> np.ndarray | None:
        """The law's current disturbance estimate in Σ^0 [N], if it has one."""
        return None
