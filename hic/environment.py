"""The spring environment: frictionless point contact λ = k_e δ on a surface."""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic._validation import check_positive
from hic.exceptions import InvalidInput
from hic.surfaces import Surface


class ContactForce(NamedTuple):
    """Contact force of the spring environment."""

    normal: float
    """λ = k_e δ ≥ 0 [N]."""
    vector: np.ndarray
    """λ n̂, the force on the environment, world frame, shape (3,) [N]."""


@dataclass(frozen=True)
class SpringEnvironment:
    """A stiff environment behind a surface, the paper's ``λ = k_e δ``.

    The contact is a frictionless point contact at the end-effector frame
    origin: the force on the environment is ``λ n̂`` with δ the penetration
    (the positive part of the signed distance) and n̂ the surface normal
    (into the environment).

    Attributes:
        surface: The contact surface.
        stiffness: k_e [N/m]; the paper's 100 N/mm is 1e5 N/m.
    """

    surface: Surface
    stiffness: float = 1.0e5

    def __post_init__(self) -> None:
        if not isinstance(self.surface, Surface):
            raise InvalidInput("surface", "a hic.Surface", type(self.surface).__name__)
        object.__setattr__(self, "stiffness", check_positive("stiffness", self.stiffness))

    def contact_force(self, position: np.ndarray) -> ContactForce:
        """Normal force and force vector that the robot exerts on the environment.

        Args:
            position: End-effector position, world frame, shape (3,) [m].

        Returns:
            ``(λ, f)``: λ = k_e δ ≥ 0 [N] and ``f = λ n̂``, shape (3,) [N]; zero
            out of contact.
        """
        depth = self.surface.signed_distance(position)
        if depth <= 0.0:
            return ContactForce(0.0, np.zeros(3))
        force_normal = self.stiffness * depth
        return ContactForce(force_normal, force_normal * self.surface.normal(position))


__all__ = ["ContactForce", "SpringEnvironment"]
