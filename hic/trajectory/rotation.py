"""Orientation interpolation for pose tasks: slerp and rotation-vector curves.

Angular velocities and accelerations are in the world frame Σ^0, as the
pose task's rows (x, y, z, ωx, ωy, ωz) and its error ``log3(R_d Rᵀ)``: a
desired orientation R(t) has Ṙ = [ω]× R.

Both interpolations go through a rotation vector relative to a base
orientation R₀:

* :class:`Slerp` (a line's start and end orientation) turns about one fixed
  axis, the geodesic of SO(3): R(s) = exp3(s r) R₀ with r = R₀ log3(R₀ᵀ R₁),
  ω = ṡ r and ω̇ = s̈ r.
* :class:`RotationVectorCurve` (a spline of poses) has R(t) = R₀ exp3(ρ(t))
  for any C² curve ρ(t) (body rotation vector): ω = R₀ J_l(ρ) ρ̇ and
  ω̇ = R₀ (J̇_l(ρ) ρ̇ + J_l(ρ) ρ̈), with the left Jacobian J_l of SO(3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import check_finite, check_rotation

_SERIES_SQUARED_ANGLE = 1e-2
"""Below this θ² [rad²] the Jacobian's coefficients come from their Taylor series."""


class OrientationSample(NamedTuple):
    """A desired orientation and its world-frame rates."""

    rotation: np.ndarray
    """R, shape (3, 3)."""
    angular_velocity: np.ndarray
    """ω, world frame, shape (3,) [rad/s]."""
    angular_acceleration: np.ndarray
    """ω̇, world frame, shape (3,) [rad/s²]."""


def skew(vector: np.ndarray) -> np.ndarray:
    """The cross-product matrix [v]×, shape (3, 3), of a vector of shape (3,)."""
    x, y, z = float(vector[0]), float(vector[1]), float(vector[2])
    return np.array([[0.0, -z, y], [z, 0.0, -x], [-y, x, 0.0]])


def _coefficients(squared_angle: float) -> tuple[float, float, float, float]:
    """The coefficients a = (1 − cos θ)/θ², b = (θ − sin θ)/θ³ and their x = θ² derivatives."""
    x = squared_angle
    if x < _SERIES_SQUARED_ANGLE:  # the closed forms cancel catastrophically near 0
        a = 1 / 2 - x / 24 + x**2 / 720 - x**3 / 40320 + x**4 / 3628800
        da = -1 / 24 + x / 360 - x**2 / 13440 + x**3 / 907200 - x**4 / 95800320
        b = 1 / 6 - x / 120 + x**2 / 5040 - x**3 / 362880 + x**4 / 39916800
        db = -1 / 120 + x / 2520 - x**2 / 120960 + x**3 / 9979200 - x**4 / 1245404160
        return a, da, b, db
    angle = math.sqrt(x)
    cos, sin = math.cos(angle), math.sin(angle)
    a = (1.0 - cos) / x
    b = (angle - sin) / (x * angle)
    da = (angle * sin - 2.0 + 2.0 * cos) / (2.0 * x * x)
    db = (angle * (1.0 - cos) - 3.0 * angle + 3.0 * sin) / (2.0 * x * x * angle)
    return a, da, b, db


def left_jacobian(rho: np.ndarray) -> np.ndarray:
    """SO(3)'s left Jacobian J_l(ρ) = I + a [ρ]× + b [ρ]×², shape (3, 3).

    d exp3(ρ) = [J_l(ρ) dρ]× exp3(ρ); J_l(ρ) is the transpose of
    Pinocchio's ``Jexp3(ρ)`` (the right Jacobian).

    Args:
        rho: Rotation vector ρ, shape (3,) [rad].
    """
    a, _, b, _ = _coefficients(float(rho @ rho))
    cross = skew(rho)
    return np.eye(3) + a * cross + b * (cross @ cross)


def left_jacobian_rate(rho: np.ndarray, rho_dot: np.ndarray) -> np.ndarray:
    """d/dt J_l(ρ(t)), shape (3, 3), for ρ̇ = ``rho_dot``.

    Args:
        rho: Rotation vector ρ, shape (3,) [rad].
        rho_dot: Its rate ρ̇, shape (3,) [rad/s].
    """
    a, da, b, db = _coefficients(float(rho @ rho))
    rate = 2.0 * float(rho @ rho_dot)  # d(θ²)/dt
    cross, cross_dot = skew(rho), skew(rho_dot)
    return (
        (da * rate) * cross
        + a * cross_dot
        + (db * rate) * (cross @ cross)
        + b * (cross_dot @ cross + cross @ cross_dot)
    )


@dataclass(frozen=True)
class Slerp:
    """The geodesic from ``start`` to ``end``: a constant-axis rotation.

    Attributes:
        start: R₀, shape (3, 3).
        rotation_vector: r = R₀ log3(R₀ᵀ R₁), world frame, shape (3,) [rad];
            |r| ≤ π is the angle between the two orientations.
    """

    start: np.ndarray
    rotation_vector: np.ndarray

    @classmethod
    def between(cls, start: np.ndarray, end: np.ndarray) -> Slerp:
        """The slerp between two checked rotation matrices."""
        return cls(start.copy(), start @ pin.log3(start.T @ end))

    def at(self, s: float, ds: float, dds: float) -> OrientationSample:
        """R(s) and its world-frame rates for s, ṡ [1/s] and s̈ [1/s²]."""
        return OrientationSample(
            pin.exp3(s * self.rotation_vector) @ self.start,
            ds * self.rotation_vector,
            dds * self.rotation_vector,
        )


@dataclass(frozen=True)
class RotationVectorCurve:
    """R(t) = R₀ exp3(ρ(t)) for a body rotation vector ρ(t) given with its derivatives.

    Attributes:
        base: R₀, shape (3, 3).
    """

    base: np.ndarray

    def at(self, rho: np.ndarray, rho_dot: np.ndarray, rho_ddot: np.ndarray) -> OrientationSample:
        """R and its world-frame rates for ρ [rad], ρ̇ [rad/s], ρ̈ [rad/s²], shape (3,) each."""
        # J_l ρ̇ = ρ̇ + a ρ × ρ̇ + b ρ × (ρ × ρ̇), and J̇_l ρ̇ from the product rule:
        # the same terms with ρ̇ for ρ once in each, plus the coefficients' rates.
        a, da, b, db = _coefficients(float(rho @ rho))
        rate = 2.0 * float(rho @ rho_dot)  # d(θ²)/dt
        rho_cross = skew(rho)  # matrix products: np.cross is slow on 3-vectors
        cross = rho_cross @ rho_dot
        double = rho_cross @ cross
        omega_body = rho_dot + a * cross + b * double
        jacobian_dot = (da * rate) * cross + (db * rate) * double + b * (skew(rho_dot) @ cross)
        turn = rho_cross @ rho_ddot
        omega_dot_body = jacobian_dot + rho_ddot + a * turn + b * (rho_cross @ turn)
        return OrientationSample(
            self.base @ pin.exp3(rho), self.base @ omega_body, self.base @ omega_dot_body
        )


def slerp(start: npt.ArrayLike, end: npt.ArrayLike, fraction: float) -> np.ndarray:
    """The rotation a ``fraction`` of the way along the geodesic from ``start`` to ``end``.

    R = exp3(s r) R₀ with r = R₀ log3(R₀ᵀ R₁): 0 gives ``start``, 1 ``end``;
    values outside [0, 1] extrapolate along the same axis.

    Args:
        start: R₀, shape (3, 3).
        end: R₁, shape (3, 3).
        fraction: s [-].

    Returns:
        The rotation, shape (3, 3).

    Raises:
        InvalidInput: If ``start`` or ``end`` is not a rotation matrix or
            ``fraction`` is not finite (naming the argument).
    """
    path = Slerp.between(check_rotation("start", start), check_rotation("end", end))
    return path.at(check_finite("fraction", fraction), 0.0, 0.0).rotation


__all__ = [
    "OrientationSample",
    "RotationVectorCurve",
    "Slerp",
    "left_jacobian",
    "left_jacobian_rate",
    "skew",
    "slerp",
]
