"""The operational-space model of Eq. (9): task-space dynamics from one Pinocchio pass.

:func:`compute_task_dynamics` runs ``computeAllTerms`` once, takes M⁻¹ from
the sparse Cholesky factor of the M just computed, and returns every
task-space quantity the laws need as a :class:`~hic.model.task_space.TaskDynamics`.
Nothing is derived by hand: positions, Jacobians, ``J̇ q̇``, the joint-space
inertia and the nonlinear effects all come from Pinocchio.

Frames: everything is expressed in the world (reference) frame Σ^0 of the
paper; Jacobians use Pinocchio's ``LOCAL_WORLD_ALIGNED`` convention (velocity
of the frame origin and angular velocity, both in world coordinates).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hic.exceptions import SingularConfiguration
from hic.model._linalg import inverse_symmetric, inverse_symmetric_clamped
from hic.model.task_space import TaskDynamics


def compute_task_dynamics(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    rows: slice,
    lower: tuple[np.ndarray, np.ndarray],
    max_task_inertia: float,
    q: np.ndarray,
    v: np.ndarray,
) -> TaskDynamics:
    """Task dynamics at an already validated ``(q, v)``: the control step's path.

    Implements the operational-space model of Eq. (9) in the world frame:
    ``W = (J M⁻¹ Jᵀ)⁻¹`` and ``η = W (J M⁻¹ h − J̇ q̇)`` with ``h`` the
    nonlinear effects, so that ``Jᵀ f = M q̈ + h`` gives
    ``f = W ẍ + η``. The constraint-frame quantities of Eq. (9) follow
    as ``W_c = R W Rᵀ`` and ``η_c = R η``.

    Args:
        model: Pinocchio model.
        data: Its workspace (overwritten).
        frame_id: End-effector frame.
        rows: Rows of the 6-D frame Jacobian that are task coordinates.
        lower: ``np.tril_indices(nv, -1)``, computed once.
        max_task_inertia: Cap on the eigenvalues of W [kg, kg m²]; ``inf``
            for none.
        q: Joint configuration, shape (nq,), float64, finite.
        v: Joint velocity, shape (nv,), float64, finite.

    Returns:
        The task dynamics.

    Raises:
        SingularConfiguration: If J M⁻¹ Jᵀ is numerically singular and
            the cap is off (``max_task_inertia = inf``).
    """
    pin.computeAllTerms(model, data, q, v)
    pin.updateFramePlacement(model, data, frame_id)
    jacobian = pin.getFrameJacobian(model, data, frame_id, pin.LOCAL_WORLD_ALIGNED)[rows]
    drift = pin.getFrameClassicalAcceleration(
        model, data, frame_id, pin.LOCAL_WORLD_ALIGNED
    ).vector[rows]
    mass_matrix = data.M.copy()  # Pinocchio fills the upper triangle only
    mass_matrix[lower] = mass_matrix.T[lower]
    # M⁻¹ from the sparse Cholesky factor of the M just computed: no second pass.
    pin.cholesky.decompose(model, data)
    mass_inv = pin.cholesky.computeMinv(model, data)
    minv_jt = mass_inv @ jacobian.T
    inverse_inertia = jacobian @ minv_jt
    regularized = False
    if max_task_inertia == np.inf:
        inertia = inverse_symmetric(inverse_inertia)
        if inertia is None:
            raise SingularConfiguration(q.tolist(), "J M⁻¹ Jᵀ is not invertible")
    else:
        inertia, regularized = inverse_symmetric_clamped(inverse_inertia, max_task_inertia)
    nle = data.nle.copy()
    bias_force = inertia @ (minv_jt.T @ nle - drift)
    placement = data.oMf[frame_id]
    return TaskDynamics(
        q=q.copy(),
        v=v.copy(),
        position=placement.translation.copy(),
        rotation=placement.rotation.copy(),
        velocity=jacobian @ v,
        jacobian=jacobian,
        jacobian_dot_v=drift,
        mass_matrix=mass_matrix,
        nonlinear_effects=nle,
        inertia=inertia,
        bias_force=bias_force,
        mass_matrix_inv_jacobian_t=minv_jt,
        inertia_regularized=regularized,
    )


__all__ = ["compute_task_dynamics"]
