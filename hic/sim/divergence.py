"""Why a plant diverged: the wall's ω dt and friction's c dt / W against the integrator's limits.

The message of :class:`~hic.exceptions.PlantDiverged` names the likely
cause: a wall too stiff for the substep (ω dt = √(k_e / W_nn) dt beyond the
integrator's :data:`~hic.sim.integrators.STABLE_OMEGA_DT`), stick friction too
stiff (c dt / W beyond :data:`~hic.sim.integrators.STABLE_DECAY_DT`), or,
within both, the closed loop; and the substeps that would hold. It takes
the model, the state and the integration settings, not the plant (which
imports it).
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from hic.exceptions import HicError
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import (
    STABLE_DECAY_DT,
    STABLE_OMEGA_DT,
    SUGGESTED_DECAY_DT,
    SUGGESTED_OMEGA_DT,
)

_METHOD_NAMES = {"rk4": "RK4", "euler": "semi-implicit Euler"}


def likely_cause(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    environment: SpringEnvironment | None,
    q: np.ndarray,
    position: np.ndarray,
    *,
    integrator: str,
    substeps: int,
    held: float,
    dt: float,
) -> str:
    """The wall's ω dt (and friction's c dt / W) against the integrator's limits, in words.

    Args:
        model: The true robot's model.
        data: A workspace of it (overwritten).
        frame_id: The end-effector frame.
        environment: The spring environment, or None.
        q: Configuration at which the end-effector inertia is evaluated
            (the start of the step that diverged), shape (nq,).
        position: End-effector position there, world, shape (3,) [m].
        integrator: ``"rk4"`` or ``"euler"``.
        substeps: Integration steps per control period.
        held: Time the torque was held [s].
        dt: Integration step [s].
    """
    method = _METHOD_NAMES[integrator]
    if environment is None:
        return (
            f"in free space, so the likely cause is a substep dt = {dt:.3g} s too coarse for "
            f"the arm's dynamics or torques far beyond its actuators: use more substeps "
            f"than {substeps}"
        )
    stiffness = environment.stiffness
    inertias = _inertias(model, data, frame_id, environment, q, position)
    inertia = None if inertias is None else inertias[0]
    omega = math.nan if inertia is None else math.sqrt(stiffness / inertia)
    stable_omega = STABLE_OMEGA_DT[integrator]
    if inertias is not None and omega * dt >= stable_omega:
        needed = math.ceil(omega * held / SUGGESTED_OMEGA_DT[integrator])
        softer = inertias[0] * (SUGGESTED_OMEGA_DT[integrator] / dt) ** 2
        return (
            f"likely cause: the wall is too stiff for the substep: ω dt = √(k_e/W_nn)·dt = "
            f"√({stiffness:.3g} N/m / {inertias[0]:.3g} kg) × {dt:.3g} s = {omega * dt:.3g} "
            f"with {substeps} substeps per control period ({method} needs ω dt < "
            f"{stable_omega:.3g}); use at least {needed:,} substeps (ω dt <= "
            f"{SUGGESTED_OMEGA_DT[integrator]:g}) or a softer wall, k_e <= {softer:.3g} N/m"
        )
    slope = environment.friction_slope
    decay = math.nan if inertias is None else slope / inertias[1]
    stable_decay = STABLE_DECAY_DT[integrator]
    if inertias is not None and environment.friction > 0.0 and decay * dt >= stable_decay:
        needed = math.ceil(decay * held / SUGGESTED_DECAY_DT[integrator])
        return (
            f"likely cause: the stick friction is too stiff for the substep: c dt / W = "
            f"{slope:.3g} N s/m × {dt:.3g} s / {inertias[1]:.3g} kg = {decay * dt:.3g} with "
            f"{substeps} substeps per control period ({method} needs c dt / W < "
            f"{stable_decay:.4g}); use at least {needed:,} substeps (c dt / W <= "
            f"{SUGGESTED_DECAY_DT[integrator]:g}) or a softer friction slope"
        )
    shown = "unknown" if inertia is None else f"{omega * dt:.3g}"
    return (
        f"the wall (k_e = {stiffness:.3g} N/m) gives ω dt = √(k_e/W_nn)·dt = {shown} "
        f"at the substep dt = {dt:.3g} s ({substeps} substeps), within the {method} "
        f"stability limit ({stable_omega:.3g}): the likely cause is the closed loop "
        "(gains, a control period too slow for this wall) or torques beyond the "
        "actuators; more substeps or a softer wall may still help"
    )


def _inertias(
    model: pin.Model,
    data: pin.Data,
    frame_id: int,
    environment: SpringEnvironment,
    q: np.ndarray,
    position: np.ndarray,
) -> tuple[float, float] | None:
    """W_nn = 1 / (n̂ᵀ J M⁻¹ Jᵀ n̂) and the lightest 1 / λ_max(J M⁻¹ Jᵀ) [kg], or None."""
    try:
        normal = environment.surface.normal(position)
        jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        mass = np.array(pin.crba(model, data, q))
        mass = np.triu(mass) + np.triu(mass, 1).T
        mobility_matrix = jacobian @ np.linalg.solve(mass, jacobian.T)
        mobility = float(normal @ mobility_matrix @ normal)
        largest = float(np.linalg.eigvalsh(0.5 * (mobility_matrix + mobility_matrix.T))[-1])
    except (HicError, np.linalg.LinAlgError):
        return None
    if not (math.isfinite(mobility) and mobility > 0.0 and math.isfinite(largest)):
        return None
    return 1.0 / mobility, 1.0 / max(largest, mobility)


__all__ = ["likely_cause"]
