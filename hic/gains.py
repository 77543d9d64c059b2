"""Target-impedance parameters of Eq. (10) and the observer's of Eq. (19).

Defaults are the values of the paper's Section 4 study.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic._validation import as_positive_diagonal, check_positive
from hic.exceptions import InvalidGains

Gain = float | tuple[float, ...]
"""A gain: one value for every task axis, or one per axis of Σ^c."""


def _normalise_gain(name: str, value: object) -> Gain:
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidGains(name, "a number or a sequence of numbers", repr(value)) from err
    if array.ndim == 0:
        return check_positive(name, float(array), InvalidGains)
    if array.ndim != 1 or array.size == 0:
        raise InvalidGains(name, "a scalar or a 1-D sequence", f"shape {array.shape}")
    as_positive_diagonal(name, array, array.size)
    return tuple(float(x) for x in array)


class GainDiagonals(NamedTuple):
    """Diagonals of the gain matrices of Eq. (10) for an m-dimensional task."""

    damping_position: np.ndarray
    """B_pd, shape (m,) [N s/m]."""
    damping_force: np.ndarray
    """B_fd, shape (m,) [N s/m]."""
    stiffness: np.ndarray
    """K_d, shape (m,) [N/m]."""


@dataclass(frozen=True)
class ImpedanceGains:
    """Target impedance of Eq. (10), expressed in the constraint frame Σ^c.

    The desired inertia is ``M_d = W_c(q) / α`` in effect: the laws use
    ``M_d = W_c`` and scale the force feedback by α, Eq. (10). Gains are
    diagonal in Σ^c; give a scalar for the same value on every axis, or m
    values ordered as the rows of R (t̂1, t̂2, n̂[, rotational rows]).

    Attributes:
        alpha: Force-feedback scale α of Eq. (10), > 0. Below 1 it raises the
            effective inertia in the force-controlled subspace, which the
            paper recommends for stable contact.
        damping_position: B_pd [N s/m], damping on the position-controlled
            axes (S = 1).
        damping_force: B_fd [N s/m], damping on the force-controlled axis
            (S̃ = 1) once in contact.
        stiffness: K_d [N/m] (and [N m/rad] on rotational rows).
        contact_threshold: σ(λ) of Eq. (11) is 1 when λ exceeds this [N], ≥ 0.
    """

    alpha: float = 0.8
    damping_position: Gain = 40.0
    damping_force: Gain = 100.0
    stiffness: Gain = 400.0
    contact_threshold: float = 0.0

    def __post_init__(self) -> None:
        try:
            alpha = float(self.alpha)
        except (TypeError, ValueError, OverflowError) as err:
            raise InvalidGains("alpha", "a finite number > 0 (Eq. (10))", repr(self.alpha)) from err
        if not math.isfinite(alpha) or alpha <= 0.0:
            raise InvalidGains("alpha", "a finite number > 0 (Eq. (10))", repr(self.alpha))
        object.__setattr__(self, "alpha", alpha)
        for name in ("damping_position", "damping_force", "stiffness"):
            object.__setattr__(self, name, _normalise_gain(name, getattr(self, name)))
        try:
            threshold = float(self.contact_threshold)
        except (TypeError, ValueError, OverflowError) as err:
            raise InvalidGains(
                "contact_threshold", "a finite number >= 0 [N]", repr(self.contact_threshold)
            ) from err
        if not math.isfinite(threshold) or threshold < 0.0:
            raise InvalidGains("contact_threshold", "a finite number >= 0 [N]", repr(threshold))
        object.__setattr__(self, "contact_threshold", threshold)

    def diagonals(self, task_dimension: int) -> GainDiagonals:
        """The diagonals of B_pd, B_fd and K_d for an m-dimensional task.

        Args:
            task_dimension: m.

        Returns:
            ``(damping_position, damping_force, stiffness)``, each shape (m,).

        Raises:
            InvalidGains: If a per-axis gain does not have m entries.
        """
        return GainDiagonals(
            as_positive_diagonal("damping_position", self.damping_position, task_dimension),
            as_positive_diagonal("damping_force", self.damping_force, task_dimension),
            as_positive_diagonal("stiffness", self.stiffness, task_dimension),
        )


def force_damping_for_ratio(
    damping_ratio: float,
    alpha: float,
    environment_stiffness: float,
    normal_inertia: float,
) -> float:
    """B_fd that gives the contact mode of Eq. (10) a damping ratio ζ.

    In contact, along n̂ Eq. (10) with ``M_d = W_c`` and the spring
    ``λ = k_e δ`` reads ``W_nn δ̈ + B_fd δ̇ + α k_e δ = α λ_d``: a mass–spring–
    damper with ``ω_n = √(α k_e / W_nn)``. Hence

        B_fd = 2 ζ √(α k_e W_nn).

    The paper's B_fd = 100 N s/m on its ≈ 1 kg arm with α = 0.8 and
    k_e = 10⁵ N/m is ζ ≈ 0.18; the UR5 and the Panda weigh 3–6 kg along the
    normal, where B_fd = 100 is ζ ≈ 0.1 and the impact overshoots to
    30–33 N at λ_d = 20 N (the DOB scenarios of :mod:`hic.scenarios`; 20.2 N
    at ζ = 1).

    Args:
        damping_ratio: ζ, > 0 (1 for critical damping).
        alpha: α of Eq. (10), > 0.
        environment_stiffness: k_e [N/m], > 0 (an estimate is enough).
        normal_inertia: W_nn = n̂ᵀ W n̂ [kg], > 0, e.g. from
            ``TaskDynamics.inertia_along(normal)`` at the contact pose.

    Returns:
        B_fd [N s/m].

    Raises:
        InvalidGains: If an argument is not a finite number > 0.
    """
    zeta = check_positive("damping_ratio", damping_ratio, InvalidGains)
    scale = check_positive("alpha", alpha, InvalidGains)
    stiffness = check_positive("environment_stiffness", environment_stiffness, InvalidGains)
    inertia = check_positive("normal_inertia", normal_inertia, InvalidGains)
    return 2.0 * zeta * math.sqrt(scale * stiffness * inertia)


@dataclass(frozen=True)
class ObserverParams:
    """Disturbance-observer parameters, Eqs. (15)-(19).

    Attributes:
        cutoff_hz: −3 dB frequency f_c of the Q-filter ``Q = a²/(s+a)²`` of
            Eq. (19) [Hz]; the paper uses about 60 Hz.
        prewarp: Pre-warp the bilinear transform so that the discrete filter's
            −3 dB frequency is exactly ``cutoff_hz``: the pole is then
            ``a = (2/T) tan(π f_c T) / √(√2 − 1)``, else ``2π f_c / √(√2 − 1)``.
    """

    cutoff_hz: float = 60.0
    prewarp: bool = True

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "cutoff_hz", check_positive("cutoff_hz", self.cutoff_hz, InvalidGains)
        )
        if not isinstance(self.prewarp, bool):
            raise InvalidGains("prewarp", "True or False", repr(self.prewarp))


__all__ = [
    "Gain",
    "GainDiagonals",
    "ImpedanceGains",
    "ObserverParams",
    "force_damping_for_ratio",
]
