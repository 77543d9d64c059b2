"""Parameters of :class:`hic.Plant` resolved once: its joint damping and its default substeps."""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hic._validation import as_vector, check_positive
from hic.exceptions import HicError, InvalidInput
from hic.model.robot import RobotModel
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import (
    DEFAULT_INTEGRATOR,
    DEFAULT_SUBSTEPS,
    automatic_substeps,
    check_integrator,
)


def check_environment(environment: object) -> SpringEnvironment | None:
    """``environment`` if it is a :class:`~hic.sim.environment.SpringEnvironment` or None.

    Raises:
        InvalidInput: Naming ``environment`` otherwise.
    """
    if environment is not None and not isinstance(environment, SpringEnvironment):
        raise InvalidInput(
            "environment", "a hic.SpringEnvironment or None", type(environment).__name__
        )
    return environment


def as_joint_damping(value: str | npt.ArrayLike | None, robot: RobotModel) -> np.ndarray | None:
    """D of ``τ_f = −D q̇`` [N m s/rad], shape (nv,), or None.

    Args:
        value: None for no joint friction, ``"urdf"`` for the URDF's
            ``<dynamics damping>`` (Pinocchio's ``model.damping``), or D as
            an array of shape (nv,) or a scalar for every joint [N m s/rad].
        robot: The true robot.

    Raises:
        InvalidInput: ``joint_damping``, on another string or a negative or
            non-finite D.
    """
    if value is None:
        return None
    if isinstance(value, str):
        if value != "urdf":
            raise InvalidInput("joint_damping", "None, 'urdf' or D [N m s/rad]", repr(value))
        damping = np.array(robot.model.damping, dtype=float)
    else:
        array = np.asarray(value, dtype=float)
        damping = np.full(robot.nv, float(array)) if array.ndim == 0 else array
        damping = as_vector("joint_damping", damping, robot.nv).copy()
    if not np.all(np.isfinite(damping)) or np.any(damping < 0.0):
        raise InvalidInput("joint_damping", "finite values >= 0 [N m s/rad]", repr(value))
    return damping


def default_substeps(
    robot: RobotModel,
    environment: SpringEnvironment | None,
    q0: npt.ArrayLike,
    *,
    control_period: float = 1.0 / 500.0,
    integrator: str = DEFAULT_INTEGRATOR,
    joint_damping: str | npt.ArrayLike | None = None,
) -> int:
    """The substeps a :class:`hic.Plant` built with ``substeps=None`` uses.

    Euler: 100 (the paper's). RK4: 4, or more so that at ``q0`` the wall's
    ω dt ≤ 0.3, friction's c dt / W ≤ 1 and the joint damping's
    dt λ_max(M⁻¹ D) ≤ 1 (:func:`hic.sim.integrators.automatic_substeps`), e.g.
    4 for the paper's 1e5 N/m, 12 for 1e6 N/m, 12 with the paper's arm on
    friction of slope 2000 N s/m; at most 100
    (:data:`~hic.sim.integrators.AUTOMATIC_SUBSTEPS_MAX`: a stiffer wall asks
    for ``substeps`` explicitly).

    Args:
        robot: The true robot.
        environment: The spring environment, or None.
        q0: Start configuration, shape (nq,).
        control_period: Time a torque is held [s].
        integrator: ``"rk4"`` or ``"euler"``.
        joint_damping: As :class:`hic.Plant`'s.

    Raises:
        InvalidInput: On an unknown integrator or a malformed argument.
    """
    integrator = check_integrator(integrator)
    if integrator == "euler":
        return DEFAULT_SUBSTEPS["euler"]
    environment = check_environment(environment)
    q = as_vector("q0", q0, robot.nq)
    damping = as_joint_damping(joint_damping, robot)
    period = check_positive("control_period", control_period)
    try:
        return automatic_substeps(robot.model, robot.frame_id, environment, q, damping, period)
    except (HicError, np.linalg.LinAlgError):  # e.g. a singular M: the plant reports it
        return DEFAULT_SUBSTEPS["rk4"]


__all__ = ["as_joint_damping", "check_environment", "default_substeps"]
