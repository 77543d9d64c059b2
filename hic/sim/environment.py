"""The spring environment: point contact λ = k_e δ on a surface, optional Coulomb friction.

Friction (off by default, μ = 0) is a regularised Coulomb law at the contact
point. With v_t = v − (v·n̂) n̂ the end effector's velocity tangent to the
surface, the friction force on the robot is

    f_fr = −min(μ λ, c ‖v_t‖) v_t / ‖v_t‖,

i.e. a viscous law of slope c [N s/m] ("stick", ‖f_fr‖ < μλ) that saturates
at the Coulomb bound μλ ("slip"). c → ∞ is ideal Coulomb friction; c = 2000
N s/m is stiff (the arm sticks to within μλ/c = 3 mm/s at μλ = 6 N), c = 300
N s/m soft. The force on the environment is the opposite, ``λ n̂ − f_fr``.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic._validation import check_non_negative, check_positive
from hic.exceptions import InvalidInput
from hic.model.surfaces import Surface

DEFAULT_FRICTION_SLOPE = 2000.0
"""Default slope c of the regularised Coulomb law [N s/m] (stiff)."""


class ContactForce(NamedTuple):
    """Contact force of the spring environment."""

    normal: float
    """λ = k_e δ ≥ 0 [N]."""
    vector: np.ndarray
    """The force on the environment, world frame, shape (3,) [N]: λ n̂, plus the
    friction the robot exerts on the surface (tangent to it) when μ > 0."""


def compute_friction_force(
    force_normal: float,
    normal: np.ndarray,
    velocity: np.ndarray,
    friction: float,
    slope: float,
) -> np.ndarray:
    """Regularised Coulomb friction on the robot, ``−min(μλ, c‖v_t‖) v_t/‖v_t‖``.

    Args:
        force_normal: λ ≥ 0 [N].
        normal: Unit surface normal n̂, shape (3,).
        velocity: Velocity of the contact point, world frame, shape (3,) [m/s].
        friction: μ ≥ 0.
        slope: c > 0 [N s/m].

    Returns:
        The friction force on the robot, tangent to the surface, shape (3,) [N]
        (zero at v_t = 0).
    """
    tangential = velocity - float(velocity @ normal) * normal
    speed = float(np.linalg.norm(tangential))
    bound = friction * force_normal
    if speed == 0.0 or bound <= 0.0:
        return np.zeros(3)
    return -min(bound, slope * speed) / speed * tangential


@dataclass(frozen=True)
class SpringEnvironment:
    """A stiff environment behind a surface, the paper's ``λ = k_e δ``.

    The contact is a point contact at the end-effector frame origin: the
    normal force on the environment is ``λ n̂`` with δ the penetration (the
    positive part of the signed distance) and n̂ the surface normal (into the
    environment). With ``friction`` μ > 0 the regularised Coulomb law of the
    module docstring acts tangentially (the paper assumes none).

    Attributes:
        surface: The contact surface.
        stiffness: k_e [N/m]; the paper's 100 N/mm is 1e5 N/m.
        friction: Coulomb coefficient μ ≥ 0 [1]; 0 (default) is frictionless.
        friction_slope: Slope c of the regularised law [N s/m]
            (:data:`DEFAULT_FRICTION_SLOPE`, stiff).
    """

    surface: Surface
    stiffness: float = 1.0e5
    friction: float = 0.0
    friction_slope: float = DEFAULT_FRICTION_SLOPE

    def __post_init__(self) -> None:
        if not isinstance(self.surface, Surface):
            raise InvalidInput("surface", "a hic.Surface", type(self.surface).__name__)
        object.__setattr__(self, "stiffness", check_positive("stiffness", self.stiffness))
        object.__setattr__(self, "friction", check_non_negative("friction", self.friction))
        object.__setattr__(
            self, "friction_slope", check_positive("friction_slope", self.friction_slope)
        )

    def contact_force(
        self, position: np.ndarray, velocity: np.ndarray | None = None
    ) -> ContactForce:
        """Normal force and force vector that the robot exerts on the environment.

        Args:
            position: End-effector position, world frame, shape (3,) [m].
            velocity: End-effector velocity, world frame, shape (3,) [m/s],
                for the friction; None (or μ = 0) gives the normal force only.

        Returns:
            ``(λ, f)``: λ = k_e δ ≥ 0 [N] and ``f = λ n̂ − f_fr``, shape (3,)
            [N], f_fr the friction on the robot; zero out of contact.
        """
        depth = self.surface.signed_distance(position)
        if depth <= 0.0:
            return ContactForce(0.0, np.zeros(3))
        force_normal = self.stiffness * depth
        normal = self.surface.normal(position)
        force = force_normal * normal
        if self.friction > 0.0 and velocity is not None:
            force = force - compute_friction_force(
                force_normal, normal, velocity, self.friction, self.friction_slope
            )
        return ContactForce(force_normal, force)


__all__ = ["DEFAULT_FRICTION_SLOPE", "ContactForce", "SpringEnvironment", "compute_friction_force"]
