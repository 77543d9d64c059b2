"""The model-based hybrid impedance law, Eq. (14)."""

from __future__ import annotations

import numpy as np

from hic.control.laws.base import ControlLaw, LawInputs


def compute_model_based_force(
    inertia_c: np.ndarray,
    selection_position: np.ndarray,
    acceleration_desired_c: np.ndarray,
    impedance_force_c: np.ndarray,
    bias_force_c: np.ndarray,
    force_c: np.ndarray,
) -> np.ndarray:
    """Input force of Eq. (14), in Σ^c.

    ``f_c^c = W_c S r̈_d + [B_d (S ṙ_d − ṙ) + K_d S R (x_d − x) + α (S̃ f_d^c − f^c)]
    + η_c + f^c``, i.e. Eq. (9) evaluated at the command acceleration of
    Eq. (12) with ``M_d = W_c``. With a rotating frame ``η_c = R η − W_c Ṙ ẋ``
    (see :mod:`hic.control.controller`); pass that as ``bias_force_c``.

    Args:
        inertia_c: W_c = R W Rᵀ, shape (m, m) [kg].
        selection_position: Diagonal of S, shape (m,).
        acceleration_desired_c: r̈_d, shape (m,) [m/s²].
        impedance_force_c: The bracket of Eq. (12), shape (m,) [N].
        bias_force_c: η_c = R η − W_c Ṙ ẋ, shape (m,) [N].
        force_c: Measured contact force f^c, shape (m,) [N].

    Returns:
        f_c^c, shape (m,) [N].
    """
    return (
        inertia_c @ (selection_position * acceleration_desired_c)
        + impedance_force_c
        + bias_force_c
        + force_c
    )


class ModelBasedLaw(ControlLaw):
    """Eq. (14): inverse dynamics in Σ^c with ``M_d = W_c``; needs an exact model."""

    name = "model_based"

    def compute_task_force(self, inputs: LawInputs) -> np.ndarray:
        """Eq. (14) with the controller model's W and η (``η_c = R η − W_c Ṙ ẋ``)."""
        rotation = inputs.rotation
        dynamics = inputs.dynamics
        inertia_c = rotation @ dynamics.inertia @ rotation.T
        bias_force_c = rotation @ dynamics.bias_force - inertia_c @ inputs.frame_rate_velocity
        return compute_model_based_force(
            inertia_c,
            inputs.selection.position,
            inputs.acceleration_desired_c,
            inputs.impedance_force_c,
            bias_force_c,
            inputs.force_c,
        )
