"""The constraint frame Σ^c from the surface normal and the desired velocity.

Implements Eqs. (3)-(5) of the paper: with n̂ the unit surface normal of
Eq. (2) and ẋ_d the desired velocity, both in the world frame Σ^0,

    t̂2 = n̂ × ẋ_d / ‖n̂ × ẋ_d‖          (3)
    t̂1 = t̂2 × n̂                        (4)
    R  = [t̂1 t̂2 n̂]ᵀ                    (5)

so that a world vector v is ``R @ v`` in Σ^c (Eqs. (6), (7), (13)). For a
planar task (m = 2) the reduction is ``R = [t̂ n̂]ᵀ`` with t̂ along the
tangential part of ẋ_d, which is t̂1 of the spatial construction; its
determinant is ±1, the sign of t̂ following ẋ_d (with diagonal gains the
sign does not change the control). For a pose
task (m = 6) the 6×6 rotation is ``blockdiag(R, R)``: forces and moments,
linear and angular velocities are all expressed in Σ^c.

Degenerate cases: when ẋ_d is zero or parallel to n̂, the cross product of
Eq. (3) vanishes. :class:`ConstraintFrame` then keeps the last valid
tangent, re-orthogonalised against the current normal, so R stays
continuous; with no history it uses a deterministic fallback (below). R is
never NaN.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector
from hic.exceptions import DegenerateSurface, InvalidInput, InvalidParameter
from hic.model.task_space import TaskAxes

DEFAULT_MIN_TANGENTIAL_SPEED = 1e-6
"""Below this ‖n̂ × ẋ_d‖ [m/s], Eq. (3) is treated as degenerate."""


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (``np.cross`` costs ~10 µs of overhead)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def fallback_tangent(normal: np.ndarray) -> np.ndarray:
    """Deterministic tangent for a degenerate Eq. (3).

    For a 3-D normal: ``t̂2 = n̂ × e / ‖n̂ × e‖`` with ``e`` the world axis least
    aligned with n̂ (the first one on ties). For a 2-D normal: ``t̂ = (n_y, −n_x)``,
    which gives ``det R = +1``.

    Args:
        normal: Unit normal, shape (2,) or (3,).

    Returns:
        Unit tangent, same shape: t̂2 in 3-D, t̂ in 2-D.
    """
    if normal.shape == (2,):
        return np.array([normal[1], -normal[0]])
    axis = np.zeros(3)
    axis[int(np.argmin(np.abs(normal)))] = 1.0
    tangent = _cross(normal, axis)
    return tangent / np.linalg.norm(tangent)


class ConstraintRotation(NamedTuple):
    """Result of :func:`compute_constraint_rotation`."""

    rotation: np.ndarray
    """R from Σ^0 to Σ^c, shape (k, k), Eq. (5)."""
    tangent: np.ndarray
    """t̂2 (3-D) or t̂ (2-D), to pass back as ``previous_tangent``."""


def compute_constraint_rotation(
    normal: np.ndarray,
    velocity_desired: np.ndarray,
    previous_tangent: np.ndarray | None = None,
    min_tangential_speed: float = DEFAULT_MIN_TANGENTIAL_SPEED,
) -> ConstraintRotation:
    """Rotation from the world frame to the constraint frame, Eqs. (3)-(5).

    Args:
        normal: Unit surface normal n̂ of Eq. (2) in the world frame, shape (k,)
            with k = 2 (planar) or 3; a float array of unit norm (not checked:
            this is the control step's path).
        velocity_desired: Desired translational velocity ẋ_d, world frame,
            shape (k,) [m/s].
        previous_tangent: Tangent returned by the previous call (t̂2 in 3-D,
            t̂ in 2-D), used when Eq. (3) is degenerate; None for no history.
        min_tangential_speed: Threshold on ‖n̂ × ẋ_d‖ [m/s] below which Eq. (3)
            is degenerate.

    Returns:
        R of shape (k, k) with rows (t̂1, t̂2, n̂) or (t̂, n̂), and the tangent
        to pass back as ``previous_tangent``.
    """
    if normal.shape == (2,):
        tangential = velocity_desired - (velocity_desired @ normal) * normal
        speed = float(np.hypot(tangential[0], tangential[1]))
        if speed > min_tangential_speed:
            tangent = tangential / speed
        else:
            tangent = _held_tangent(normal, previous_tangent)
        return ConstraintRotation(np.array([tangent, normal]), tangent)
    cross = _cross(normal, velocity_desired)
    speed = math.sqrt(cross @ cross)
    if speed > min_tangential_speed:
        t2 = cross / speed  # Eq. (3)
    else:
        t2 = _held_tangent(normal, previous_tangent)
    t1 = _cross(t2, normal)  # Eq. (4)
    return ConstraintRotation(np.array([t1, t2, normal]), t2)  # Eq. (5)


def compute_constraint_rotation_rate(
    rotation: np.ndarray,
    normal_rate: np.ndarray,
    velocity_desired: np.ndarray,
    acceleration_desired: np.ndarray,
    min_tangential_speed: float = DEFAULT_MIN_TANGENTIAL_SPEED,
) -> np.ndarray:
    """Time derivative Ṙ of the constraint rotation of Eqs. (3)-(5).

    On a curved surface, or when ẋ_d turns, Σ^c rotates and the derivative of
    Eq. (6) gains a term: ``r̈ = R ẍ + Ṙ ẋ`` (and ``J̇_c = R J̇ + Ṙ J`` in
    Eq. (8)). Differentiating Eqs. (3)-(5) with ``c = n̂ × ẋ_d``:

        ċ  = ṅ × ẋ_d + n̂ × ẍ_d
        ṫ2 = (I − t̂2 t̂2ᵀ) ċ / ‖c‖          (Eq. (3))
        ṫ1 = ṫ2 × n̂ + t̂2 × ṅ               (Eq. (4))
        Ṙ  = [ṫ1 ṫ2 ṅ]ᵀ                     (Eq. (5))

    When Eq. (3) is degenerate the held tangent is fixed in the world and only
    re-projected, so ``ṫ2 = −(t̂2 · ṅ) n̂``. Planar tasks (k = 2): t̂ = ±n̂⊥, so
    ``ṫ = ±ṅ⊥`` with the sign of R.

    Args:
        rotation: R of this step, shape (k, k), from
            :func:`compute_constraint_rotation` (rows t̂1, t̂2, n̂ or t̂, n̂).
        normal_rate: dn̂/dt in the task's translational axes, shape (k,)
            [1/s] (:meth:`hic.model.surfaces.Surface.normal_rate`; for planar tasks
            its x-y part, the normal being horizontal).
        velocity_desired: ẋ_d, shape (k,) [m/s].
        acceleration_desired: ẍ_d, shape (k,) [m/s²].
        min_tangential_speed: The degeneracy threshold of Eq. (3) [m/s].

    Returns:
        Ṙ, shape (k, k) [1/s].
    """
    if rotation.shape == (2, 2):
        tangent, normal = rotation[0], rotation[1]
        # t̂ = s (n_y, −n_x) with s = t̂ × n̂ = ±1, so ṫ = s (ṅ_y, −ṅ_x).
        sign = 1.0 if tangent[0] * normal[1] - tangent[1] * normal[0] > 0.0 else -1.0
        return np.array([[sign * normal_rate[1], -sign * normal_rate[0]], normal_rate])
    t2, normal = rotation[1], rotation[2]
    cross = _cross(normal, velocity_desired)
    speed = math.sqrt(cross @ cross)
    if speed > min_tangential_speed:
        cross_rate = _cross(normal_rate, velocity_desired) + _cross(normal, acceleration_desired)
        t2_rate = (cross_rate - (t2 @ cross_rate) * t2) / speed
    else:
        t2_rate = -(t2 @ normal_rate) * normal
    t1_rate = _cross(t2_rate, normal) + _cross(t2, normal_rate)
    return np.array([t1_rate, t2_rate, normal_rate])


def _held_tangent(normal: np.ndarray, previous: np.ndarray | None) -> np.ndarray:
    """Previous tangent projected onto the plane normal to ``normal``."""
    if previous is not None:
        projected = previous - (previous @ normal) * normal
        norm = float(np.linalg.norm(projected))
        if norm > 1e-6:
            return projected / norm
    return fallback_tangent(normal)


def task_normal(normal_world: np.ndarray, task_axes: TaskAxes) -> np.ndarray:
    """The unit normal n̂ of Eq. (2) restricted to the task's translational axes.

    Args:
        normal_world: Unit normal, shape (3,).
        task_axes: Task axes of the controller.

    Returns:
        Shape (2,) for planar tasks (x-y part renormalised), else (3,).

    Raises:
        DegenerateSurface: If a planar task's normal has no x-y component.
    """
    if task_axes is not TaskAxes.XY:
        return normal_world
    planar = normal_world[:2]
    norm = float(np.hypot(planar[0], planar[1]))
    if norm < 1e-9:
        raise DegenerateSurface(normal_world.tolist(), norm)
    return planar / norm


def task_normal_rate(
    normal_world: np.ndarray, normal_rate_world: np.ndarray, task_axes: TaskAxes
) -> np.ndarray:
    """dn̂/dt of :func:`task_normal`: the world rate, or for planar tasks the rate of n̂_xy/‖n̂_xy‖.

    Args:
        normal_world: Unit normal, shape (3,).
        normal_rate_world: Its rate, shape (3,) [1/s].
        task_axes: Task axes of the controller.

    Returns:
        Shape (2,) for planar tasks, else (3,) [1/s].
    """
    if task_axes is not TaskAxes.XY:
        return normal_rate_world
    planar, rate = normal_world[:2], normal_rate_world[:2]
    norm = float(np.hypot(planar[0], planar[1]))
    unit = planar / norm
    return (rate - (unit @ rate) * unit) / norm


def expand_to_task(rotation: np.ndarray, task_axes: TaskAxes) -> np.ndarray:
    """The m×m rotation acting on task vectors: R of Eq. (5), ``blockdiag(R, R)`` for poses."""
    if task_axes is not TaskAxes.POSE:
        return rotation
    full = np.zeros((6, 6))
    full[:3, :3] = rotation
    full[3:, 3:] = rotation
    return full


class ConstraintFrame:
    """Stateful constraint frame that stays defined through degenerate cases.

    Holds the last valid tangent so that R is continuous when ẋ_d stops or
    becomes parallel to n̂ (see the module docstring).

    Args:
        task_axes: Task axes of the controller.
        min_tangential_speed: Degeneracy threshold on ‖n̂ × ẋ_d‖ [m/s].
    """

    def __init__(
        self,
        task_axes: TaskAxes | str,
        min_tangential_speed: float = DEFAULT_MIN_TANGENTIAL_SPEED,
    ) -> None:
        self.task_axes = TaskAxes.parse(task_axes)
        try:
            speed = float(min_tangential_speed)
        except (TypeError, ValueError):
            speed = math.nan
        if not math.isfinite(speed) or speed < 0.0:
            raise InvalidParameter(
                "min_tangential_speed", "a finite speed >= 0 [m/s]", repr(min_tangential_speed)
            )
        self.min_tangential_speed = speed
        self._tangent: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the held tangent."""
        self._tangent = None

    @property
    def tangent(self) -> np.ndarray | None:
        """The held tangent (shape (k,), read it, do not write it), or None before any."""
        return self._tangent

    def seed(self, tangent: npt.ArrayLike) -> None:
        """Hold ``tangent`` as if it came from a previous valid ẋ_d.

        Without history, a degenerate first step uses
        :func:`fallback_tangent`, and R re-seats about n̂ once ẋ_d becomes
        valid. The control is unaffected when the tangential gains are equal;
        with per-axis tangential gains, seed the frame with the direction the
        motion will take (t̂2 in 3-D, t̂ in 2-D).

        Args:
            tangent: Shape (k,) with k the task's translational dimension; it
                is projected onto the plane normal to n̂ at the next update.

        Raises:
            InvalidShape: On a wrong shape.
            InvalidInput: If ``tangent`` is zero.
        """
        k = self.task_axes.translation_dimension
        vector = as_vector("tangent", tangent, k).copy()
        norm = float(np.linalg.norm(vector))
        if norm < 1e-12:
            raise InvalidInput("tangent", "a non-zero direction", str(vector.tolist()))
        self._tangent = vector / norm

    def propose(self, normal_world: np.ndarray, velocity_desired: np.ndarray) -> ConstraintRotation:
        """R for this step, Eqs. (3)-(5), without changing the held tangent.

        Args:
            normal_world: Unit normal n̂ of Eq. (2), world frame, shape (3,).
            velocity_desired: Desired translational velocity, world frame,
                shape (k,) [m/s] with k = 2 (planar) or 3.

        Returns:
            The m×m rotation from Σ^0 to Σ^c and the tangent to
            :meth:`commit` once the step has succeeded.
        """
        normal = task_normal(normal_world, self.task_axes)
        rotation, tangent = compute_constraint_rotation(
            normal, velocity_desired, self._tangent, self.min_tangential_speed
        )
        return ConstraintRotation(expand_to_task(rotation, self.task_axes), tangent)

    def rate(
        self,
        rotation: np.ndarray,
        normal_world: np.ndarray,
        normal_rate_world: np.ndarray,
        velocity_desired: np.ndarray,
        acceleration_desired: np.ndarray,
    ) -> np.ndarray:
        """Ṙ for this step (see :func:`compute_constraint_rotation_rate`).

        Args:
            rotation: The m×m rotation returned by :meth:`propose`.
            normal_world: Unit normal n̂, world frame, shape (3,).
            normal_rate_world: dn̂/dt at the measured motion, shape (3,) [1/s].
            velocity_desired: Translational ẋ_d, shape (k,) [m/s].
            acceleration_desired: Translational ẍ_d, shape (k,) [m/s²].

        Returns:
            Ṙ, shape (m, m) [1/s] (``blockdiag(Ṙ, Ṙ)`` for pose tasks).
        """
        k = self.task_axes.translation_dimension
        rate = compute_constraint_rotation_rate(
            rotation[:k, :k],
            task_normal_rate(normal_world, normal_rate_world, self.task_axes),
            velocity_desired,
            acceleration_desired,
            self.min_tangential_speed,
        )
        return expand_to_task(rate, self.task_axes)

    def commit(self, tangent: np.ndarray) -> None:
        """Hold the tangent of a successful step (from :meth:`propose`)."""
        self._tangent = tangent

    def update(self, normal_world: np.ndarray, velocity_desired: np.ndarray) -> np.ndarray:
        """:meth:`propose` then :meth:`commit`: R for this step, remembered.

        Returns:
            The m×m rotation from Σ^0 to Σ^c.
        """
        rotation, tangent = self.propose(normal_world, velocity_desired)
        self.commit(tangent)
        return rotation


__all__ = [
    "DEFAULT_MIN_TANGENTIAL_SPEED",
    "ConstraintFrame",
    "ConstraintRotation",
    "compute_constraint_rotation",
    "compute_constraint_rotation_rate",
    "expand_to_task",
    "fallback_tangent",
    "task_normal",
    "task_normal_rate",
]
