"""Target-impedance parameters of Eq. (10) and the observer's of Eq. (19).

Defaults are the values of the paper's Section 4 study.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic._validation import as_positive_diagonal, check_non_negative, check_positive
from hic.control.stability.design import _design
from hic.exceptions import InvalidGains

Gain = float | tuple[float, ...]
"""A gain: one value for every task axis, or one per axis of Σ^c."""


def _normalise_gain(name: str, value: object) -> Gain:
    """A gain as a float > 0 or a tuple of them, under hic's type policy (no bools or strings)."""
    try:
        shape = np.shape(value)  # type: ignore[call-overload]
    except (TypeError, ValueError) as err:  # ragged nested sequences
        raise InvalidGains(name, "a number or a 1-D sequence of numbers", repr(value)) from err
    if shape == ():
        return check_positive(name, value, InvalidGains)  # type: ignore[arg-type]
    if len(shape) != 1 or shape[0] == 0:
        raise InvalidGains(name, "a scalar or a 1-D sequence", f"shape {shape}")
    return tuple(float(x) for x in as_positive_diagonal(name, value, shape[0]))  # type: ignore[arg-type]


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
        object.__setattr__(self, "alpha", check_positive("alpha", self.alpha, InvalidGains))
        for name in ("damping_position", "damping_force", "stiffness"):
            object.__setattr__(self, name, _normalise_gain(name, getattr(self, name)))
        object.__setattr__(
            self,
            "contact_threshold",
            check_non_negative("contact_threshold", self.contact_threshold, InvalidGains, "[N]"),
        )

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
    environment_stiffness: float | tuple[float, float],
    normal_inertia: float | tuple[float, float],
    *,
    control_period: float = 1.0 / 500.0,
    law: str = "model_based",
    nominal_inertia_ratio: float = 1.0,
    q_cutoff_hz: float = 60.0,
    delay_ticks: int = 0,
) -> float:
    """B_fd that gives the sampled contact mode of Eq. (10) a damping ratio ζ.

    In contact, along n̂ Eq. (10) with ``M_d = W_c`` and the spring
    ``λ = k_e δ`` reads ``W_nn δ̈ + B_fd δ̇ + α k_e δ = α λ_d``: in continuous
    time a mass–spring–damper with ``ω_n = √(α k_e / W_nn)``, hence
    ``B_fd = 2 ζ √(α k_e W_nn)``. That formula is only the limit T → 0: the
    controller samples δ̇ and λ every T and holds its force while the wall
    acts continuously, and once ω_n T is of order one (a stiff wall at the
    paper's 500 Hz) it is off, up to unstable.

    This returns the discrete design of
    :func:`hic.control.stability.design_force_damping`: the smallest B_fd whose
    least damped closed-loop mode at T has the discrete damping ratio ζ,
    worst case over the ranges of k_e and W_nn; if no B_fd reaches ζ, the
    one with the best worst-case ζ, with a
    :class:`~hic.exceptions.ContactStabilityWarning`; never an unstable
    gain. E.g. the paper's 2-link arm at first contact, α = 0.8,
    k_e = 10⁵ N/m, 500 Hz, model-based law: its contact mode has the inertia
    ``1/(n̂ᵀ W⁻¹ n̂) = 0.369`` kg (:func:`hic.control.stability.effective_normal_inertia`;
    ``n̂ᵀ W n̂`` is 0.494 kg), B_fd is stable below 335 N s/m (the simulated
    arm loses contact between 330 and 360), ζ = 1 gives 198 N s/m, the
    continuous formula 344 (398 with ``n̂ᵀ W n̂``): unstable.

    W_nn is the inertia the contact mode meets: for a multi-axis arm pass
    ``1/(n̂ᵀ W⁻¹ n̂)``, not ``TaskDynamics.inertia_along(n̂) = n̂ᵀ W n̂``, which
    over-estimates it (the tangential axes are soft on the contact's time
    scale).

    Args:
        damping_ratio: ζ in (0, 1] (1: critical, every mode real and positive).
        alpha: α of Eq. (10), > 0.
        environment_stiffness: k_e [N/m], > 0 (an estimate), or a range
            ``(low, high)``.
        normal_inertia: W_nn, the inertia of the contact mode [kg], > 0:
            ``effective_normal_inertia(dynamics.inertia, normal)`` at the
            contact pose, or a range ``(low, high)``.
        control_period: Control period T [s].
        law: ``"model_based"`` (Eq. (14)) or ``"dob"`` (Eqs. (15)-(19)).
        nominal_inertia_ratio: Ŵ/W of the DOB's nominal model.
        q_cutoff_hz: Q-filter cut-off of the DOB, Eq. (19) [Hz].
        delay_ticks: Force-sample delay [control periods].

    Returns:
        B_fd [N s/m].

    Raises:
        InvalidGains: If ζ, α, k_e or W_nn is not a finite number > 0 (and ζ ≤ 1).
        InvalidParameter: On a bad period, law, ratio or delay.
        UnstableContact: If no B_fd gives a stable contact (the message says
            which α or T would).
    """
    return _design(
        damping_ratio,
        alpha,
        environment_stiffness,
        normal_inertia,
        control_period,
        law,
        nominal_inertia_ratio,
        q_cutoff_hz,
        delay_ticks,
        True,
        stacklevel=3,
    ).damping_force


@dataclass(frozen=True)
class ObserverParams:
    """Disturbance-observer parameters, Eqs. (15)-(19).

    Attributes:
        cutoff_hz: −3 dB frequency f_c of the Q-filter ``Q = a²/(s+a)²`` of
            Eq. (19) [Hz]; the paper uses about 60 Hz.
        prewarp: Pre-warp the bilinear transform so that the discrete filter's
            −3 dB frequency is exactly ``cutoff_hz``: the pole is then
            ``a = (2/T) tan(π f_c T) / √(√2 − 1)``, else ``2π f_c / √(√2 − 1)``.
        hold_at_switch: On a tick where σ of Eq. (11) changes, keep the last
            Q f_dist and do not feed that tick's f_dist to Q. Eq. (16) takes
            r̈ from a backward difference over the last period but f^c at its
            end; across a touch-down λ jumps inside the period (an impact of
            2-3 ticks on k_e = 1e6 N/m), so f_dist of that tick is the
            impact, tens of newtons, not a disturbance, and Q passes it on
            as a pull off the surface. None (default): the controller
            decides, on with :class:`~hic.ScheduledGains`, off with fixed
            gains (the paper's observer as printed); True or False: always.
            A law stepped outside a controller takes None as False.
    """

    cutoff_hz: float = 60.0
    prewarp: bool = True
    hold_at_switch: bool | None = None

    def __post_init__(self) -> None:
        object.__setattr__(
            self, "cutoff_hz", check_positive("cutoff_hz", self.cutoff_hz, InvalidGains)
        )
        if not isinstance(self.prewarp, bool):
            raise InvalidGains("prewarp", "True or False", repr(self.prewarp))
        if self.hold_at_switch is not None and not isinstance(self.hold_at_switch, bool):
            raise InvalidGains("hold_at_switch", "True, False or None", repr(self.hold_at_switch))


__all__ = [
    "Gain",
    "GainDiagonals",
    "ImpedanceGains",
    "ObserverParams",
    "force_damping_for_ratio",
]
