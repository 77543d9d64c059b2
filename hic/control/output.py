"""The result of one control step: :class:`ControlOutput`."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hic.control.gain_schedule import ScheduledRows
from hic.control.selection import Selection
from hic.control.surface_estimate import SurfaceEstimate
from hic.model.task_space import TaskDynamics


@dataclass(frozen=True)
class ControlOutput:
    """Result of one control step.

    Attributes:
        tau: Joint torque to apply, saturated, shape (nv,) [N m].
        tau_unsaturated: τ = J_cᵀ f_c^c + τ_null before saturation, shape (nv,) [N m].
        tau_null: The null-space posture torque τ_null included above,
            shape (nv,) [N m] (zero without a posture).
        saturated: True if any joint hit its limit this step; None when no
            joint has a finite effort limit (no saturation is possible).
        task_scale: The smallest scale applied to a part of the task torque
            under saturation (1 without it; :mod:`hic.control.saturation`).
        task_force_c: Input force f_c^c in Σ^c, shape (m,) [N].
        rotation: R from Σ^0 to Σ^c, shape (m, m).
        rotation_rate: Ṙ, shape (m, m) [1/s] (zero when the rotating-frame
            terms are off).
        in_contact: σ(λ) of Eq. (11), from the contact detector
            (:mod:`hic.control.contact`).
        force_normal: Measured λ along n̂, tared [N].
        selection: S and S̃.
        error_world: x_d − x in Σ^0, shape (m,) [m, rad].
        dynamics: Task dynamics of the controller's model at this step.
        disturbance_estimate: DOB estimate Q f_dist in Σ^0 [N], or None.
        force_held: True if the force sample was missing or not finite and
            the last valid one was used instead.
        contact_gated: True if λ was above the threshold but the end
            effector was farther from the surface than the distance gate.
        gains: The damping of this tick, the inertia of each row and its
            stable interval (:mod:`hic.control.gain_schedule`), or None
            when the controller neither schedules nor checks its gains.
        unstable_rows: Bit i set when row i's damping is outside its stable
            interval at this W (0: all inside, or unchecked).
        stiffness_estimate: The controller's online k_e estimate [N/m]
            (``stiffness_estimator=``), or None.
        surface_estimate: The local surface estimated after this tick
            (a :class:`~hic.model.estimated_surface.EstimatedSurface`
            controller, :mod:`hic.control.surface_estimate`), or None.
    """

    tau: np.ndarray
    tau_unsaturated: np.ndarray
    tau_null: np.ndarray
    saturated: bool | None
    task_force_c: np.ndarray
    rotation: np.ndarray
    rotation_rate: np.ndarray
    in_contact: bool
    force_normal: float
    selection: Selection
    error_world: np.ndarray
    dynamics: TaskDynamics
    disturbance_estimate: np.ndarray | None
    task_scale: float = 1.0
    force_held: bool = False
    contact_gated: bool = False
    gains: ScheduledRows | None = None
    unstable_rows: int = 0
    stiffness_estimate: float | None = None
    surface_estimate: SurfaceEstimate | None = None


# No class attribute for ``gains`` or ``surface_estimate`` (their defaults
# stay in ``__init__``): the compiled step's LazyControlOutput builds them on
# first access (hic.control.backends.native_shell), which a class attribute
# would shadow.
del ControlOutput.gains
del ControlOutput.surface_estimate

__all__ = ["ControlOutput"]
