"""Sensing: what the controller measures of the plant.

A sensor turns a :class:`~hic.plant.PlantState` into a :class:`Measurement`.
The ideal sensor here reads the state exactly; sensors with noise, bias or
dropouts implement the same :class:`Sensor` interface.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass

import numpy as np

from hic._validation import check_count
from hic.exceptions import InvalidInput
from hic.plant import PlantState


@dataclass(frozen=True)
class Measurement:
    """Measured joint state and contact force.

    Attributes:
        q: Joint configuration, shape (nq,).
        v: Joint velocity, shape (nv,) [rad/s].
        force: Contact force on the environment, world frame, shape (k,) [N].
    """

    q: np.ndarray
    v: np.ndarray
    force: np.ndarray


class Sensor(abc.ABC):
    """Maps the plant state to a measurement.

    Args:
        force_dimension: k, the number of force components the controller
            expects (2 for planar tasks, else 3).
    """

    def __init__(self, force_dimension: int = 3) -> None:
        self.force_dimension = check_count("force_dimension", force_dimension, minimum=2)
        if self.force_dimension > 3:
            raise InvalidInput("force_dimension", "2 or 3", repr(force_dimension))

    @abc.abstractmethod
    def measure(self, state: PlantState) -> Measurement:
        """Measure the plant at a control tick."""

    def reset(self) -> None:  # noqa: B027
        """Reset any internal state (noise generators, filters)."""


class IdealSensor(Sensor):
    """Exact joint encoders and force sensor."""

    def measure(self, state: PlantState) -> Measurement:
        """Return the state unchanged (force cut to ``force_dimension``)."""
        return Measurement(
            q=state.q, v=state.v, force=state.contact_force[: self.force_dimension].copy()
        )


__all__ = ["IdealSensor", "Measurement", "Sensor"]
