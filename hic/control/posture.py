"""Null-space posture control for redundant arms (m < nv).

Not part of the paper, whose arm has m = nv. When the task has fewer
coordinates than the arm has joints (the Panda with m = 3 or 6, the UR5
with m = 3), τ = J_cᵀ f_c^c leaves nv − m directions of joint motion
uncontrolled and the arm drifts. :class:`NullSpacePosture` adds

    τ_null = Nᵀ (M̂ [K_q (q_0 ⊖ q) − D_q q̇] + ĥ),   Nᵀ = I − Jᵀ W J M̂⁻¹,

an inertia-weighted joint-space PD toward a posture q_0 plus the nominal
nonlinear effects ĥ (gravity, Coriolis), projected with the dynamically
consistent null-space projector (Khatib, 1987). Since ``J M̂⁻¹ Nᵀ = 0``,
the term produces no task acceleration under the nominal model: the
task-space closed loop of Eq. (10) is unchanged, and the posture converges
within the null space. The ĥ term is needed because the laws compensate
only the task-range part ``Jᵀ W J M̂⁻¹ h`` of h (η of Eq. (9); the DOB
estimates task forces only): without ``Nᵀ ĥ`` gravity would pull the
redundant joints off q_0 by an offset that scales as 1/K_q.

Weighting by M̂ makes K_q and D_q rates (1/s², 1/s) independent of the
link inertias: each joint direction behaves like ``q̈ = a_0``, so one
natural frequency ω fits every joint, with ``K_q = ω²`` and
``D_q = 2ζω``. A PD with constant joint gains instead sees inertias that
differ by 100× between the shoulder and the wrist, and at 500 Hz a stiff
enough one goes unstable on the light wrist joints.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector
from hic.exceptions import InvalidGains, InvalidInput
from hic.model.robot import RobotModel
from hic.model.task_space import TaskDynamics

_GainValue = float | tuple[float, ...]


def _per_joint(name: str, value: _GainValue, count: int, allow_zero: bool) -> np.ndarray:
    """A gain as a length-``count`` array of finite numbers > 0 (or ≥ 0)."""
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidGains(name, "a number or one number per joint", repr(value)) from err
    if array.ndim == 0:
        array = np.full(count, float(array))
    if array.shape != (count,):
        raise InvalidGains(name, f"a number or {count} numbers (one per joint)", repr(value))
    low = (array >= 0.0) if allow_zero else (array > 0.0)
    if not (np.isfinite(array).all() and low.all()):
        bound = ">= 0" if allow_zero else "> 0"
        raise InvalidGains(name, f"finite numbers {bound}", repr(value))
    return array


@dataclass(frozen=True)
class PostureGains:
    """Gains of the inertia-weighted posture PD, ``a_0 = K_q (q_0 ⊖ q) − D_q q̇``.

    Attributes:
        stiffness: K_q [1/s²], one value or one per joint (> 0).
        damping: D_q [1/s], one value or one per joint (≥ 0).

    The defaults are ω = 12 rad/s, ζ = 1 (K_q = 144, D_q = 24): well inside
    the 500 Hz sampling limit (D_q T ≈ 0.05), and stiff enough to keep the
    Panda 0.4 rad inside its joint limits in every scenario of
    :mod:`hic.apps.scenarios` (at ω = 6 the DOB run on the cylinder saturates a
    joint).
    """

    stiffness: _GainValue = 144.0
    damping: _GainValue = 24.0

    def __post_init__(self) -> None:
        # Values are checked now; the per-joint count when the arm is known.
        for name, allow_zero in (("stiffness", False), ("damping", True)):
            value = getattr(self, name)
            count = max(int(np.size(value)), 1) if np.ndim(value) <= 1 else 0
            _per_joint(name, value, count, allow_zero)

    @classmethod
    def from_frequency(cls, natural_frequency: float, damping_ratio: float = 1.0) -> PostureGains:
        """Gains for ``q̈ + 2ζω q̇ + ω² q = 0`` in each null-space direction.

        Args:
            natural_frequency: ω [rad/s], > 0.
            damping_ratio: ζ, ≥ 0.

        Raises:
            InvalidGains: On a non-finite or out-of-range value.
        """
        omega = _per_joint("natural_frequency", natural_frequency, 1, False)[0]
        zeta = _per_joint("damping_ratio", damping_ratio, 1, True)[0]
        return cls(stiffness=omega * omega, damping=2.0 * zeta * omega)

    def diagonals(self, joint_count: int) -> tuple[np.ndarray, np.ndarray]:
        """K_q and D_q as arrays of shape (nv,).

        Raises:
            InvalidGains: If a per-joint tuple does not have ``joint_count`` entries.
        """
        return (
            _per_joint("stiffness", self.stiffness, joint_count, False),
            _per_joint("damping", self.damping, joint_count, True),
        )


def compute_null_space_torque(dynamics: TaskDynamics, torque: np.ndarray) -> np.ndarray:
    """Project a joint torque into the dynamically consistent null space: ``Nᵀ τ_0``.

    ``Nᵀ τ_0 = τ_0 − Jᵀ W J M⁻¹ τ_0 = τ_0 − Jᵀ (task force of τ_0)``, so that
    ``J M⁻¹ Nᵀ τ_0 = 0``: no task acceleration.

    Args:
        dynamics: Task dynamics of the controller's model.
        torque: τ_0, shape (nv,) [N m].

    Returns:
        Nᵀ τ_0, shape (nv,) [N m].
    """
    return torque - dynamics.jacobian.T @ dynamics.task_force(torque)


class NullSpacePosture:
    """Holds a redundant arm near a posture q_0 without disturbing the task.

    See the module docstring for the law. Pass it to
    :class:`~hic.control.controller.HybridImpedanceController` as ``posture=``.

    Args:
        robot: The controller's model (for the configuration space).
        configuration: The posture q_0, shape (nq,).
        gains: K_q and D_q; :class:`PostureGains` defaults if None.

    Raises:
        InvalidShape: If ``configuration`` has the wrong shape.
        NonFiniteInput: If it is not finite.
        InvalidGains: On bad gains.
    """

    def __init__(
        self,
        robot: RobotModel,
        configuration: npt.ArrayLike,
        gains: PostureGains | None = None,
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        if gains is not None and not isinstance(gains, PostureGains):
            raise InvalidInput("gains", "a hic.PostureGains or None", type(gains).__name__)
        self.configuration = as_vector("configuration", configuration, robot.nq).copy()
        self.gains = gains or PostureGains()
        self.nq, self.nv = robot.nq, robot.nv
        self._stiffness, self._damping = self.gains.diagonals(robot.nv)
        self._model = robot.model
        self._vector_space = robot.nq == robot.nv and all(
            joint.shortname() in _VECTOR_JOINTS for joint in robot.model.joints[1:]
        )

    @property
    def stiffness(self) -> np.ndarray:
        """K_q per joint, shape (nv,) [1/s²] (a copy)."""
        return self._stiffness.copy()

    @property
    def damping(self) -> np.ndarray:
        """D_q per joint, shape (nv,) [1/s] (a copy)."""
        return self._damping.copy()

    @property
    def vector_space(self) -> bool:
        """True if every joint's configuration is a plain vector (q_0 ⊖ q = q_0 − q)."""
        return self._vector_space

    def posture_error(self, q: np.ndarray) -> np.ndarray:
        """``q_0 ⊖ q``, shape (nv,) [rad or m]: ``q_0 − q`` on vector-space joints."""
        if self._vector_space:
            return self.configuration - q
        return np.asarray(pin.difference(self._model, q, self.configuration))

    def compute_torque(self, dynamics: TaskDynamics) -> np.ndarray:
        """``τ_null = Nᵀ (M̂ [K_q (q_0 ⊖ q) − D_q q̇] + ĥ)``, shape (nv,) [N m].

        Args:
            dynamics: Task dynamics of the controller's model at this step
                (its q, q̇, M̂, ĥ, J, W).
        """
        acceleration = self._stiffness * self.posture_error(dynamics.q) - self._damping * dynamics.v
        torque = dynamics.mass_matrix @ acceleration + dynamics.nonlinear_effects
        return compute_null_space_torque(dynamics, torque)

    def __repr__(self) -> str:
        return f"NullSpacePosture(configuration={self.configuration.tolist()}, gains={self.gains})"


_VECTOR_JOINTS = frozenset(
    {
        "JointModelRX",
        "JointModelRY",
        "JointModelRZ",
        "JointModelRevoluteUnaligned",
        "JointModelPX",
        "JointModelPY",
        "JointModelPZ",
        "JointModelPrismaticUnaligned",
    }
)
"""Pinocchio joints whose configuration is a plain vector (q_0 ⊖ q = q_0 − q)."""


__all__ = ["NullSpacePosture", "PostureGains", "compute_null_space_torque"]
