"""Gains given as ratios, designed again for the current W(q) each tick: :class:`ScheduledGains`."""

from __future__ import annotations

from dataclasses import dataclass

from hic._validation import check_non_negative, check_positive
from hic.control.gains import Gain, ImpedanceGains, _normalise_gain
from hic.control.stability.contact_check import stiffness_estimate
from hic.exceptions import InvalidGains

DEFAULT_INERTIA_RANGE = (0.01, 100.0)
"""The W_nn range of the force row's table [kg] (:mod:`hic.control.stability.schedule_table`)."""
MAX_INERTIA_SPAN = 1e10
"""Largest high/low of ``inertia_range``: ten decades, 62 table samples (the compiled
step holds 64)."""


@dataclass(frozen=True)
class ScheduledGains:
    """Target impedance of Eq. (10) as damping ratios, turned into gains for W(q) every tick.

    :class:`~hic.control.gains.ImpedanceGains` holds B_pd and B_fd fixed;
    but W(q) changes along a path (by 3x on a light distal link), and a
    damping that is right at one pose is unstable at another. With these
    gains the controller computes, every tick, from the task inertia of its
    model in Σ^c (:func:`hic.control.gain_schedule.schedule_rows`):

    - the force row in contact: B_fd of the discrete design
      (:func:`~hic.control.stability.design_force_damping`: the law, its
      Q-filter, T, the sensor delay, worst case over the k_e range) for
      ζ_f at the current ``W_nn = 1 / (n̂ᵀ W⁻¹ n̂)``, interpolated in a
      table made at construction
      (:func:`~hic.control.stability.schedule_table.force_row_table`);
    - every motion row i: ``B_i = 2 ζ_p √(K_i w_i)`` with
      ``w_i = 1 / (W_c⁻¹)_ii`` (the inertia the row's mode meets, as W_nn),
      capped at ``w_i / T``, half the sampled loop's limit ``2 w_i / T``
      (:func:`~hic.control.gain_schedule.motion_damping_interval`).

    This is the convention of robosuite's and Isaac Lab's operational-space
    controllers (a stiffness and a damping ratio), with the damping made
    for the sampled loop. Fixed gains stay the default and the paper's.

    Attributes:
        environment_stiffness: k_e [N/m], or a range ``(low, high)``: the
            force row is designed worst case over it.
        stiffness: K_d [N/m] (and [N m/rad] on rotational rows), a scalar or
            one per row of Σ^c.
        position_damping_ratio: ζ_p of the motion rows, > 0 (1: critical).
        force_damping_ratio: ζ_f, the discrete damping ratio of the contact
            mode, in (0, 1].
        alpha: α of Eq. (10), > 0.
        contact_threshold: σ(λ) of Eq. (11) is 1 when λ exceeds this [N], ≥ 0.
        inertia_range: The W_nn range of the force row's table [kg]; a W_nn
            outside it holds the nearest end and is reported by the run-time
            check.
        delay_ticks: The force sensor's delay the design accounts for [ticks].
        nominal_inertia_ratio: Ŵ/W, the DOB's nominal model over the true
            robot, if known (the design then holds for the true inertia
            ``W_nn / nominal_inertia_ratio``); 1: the model is taken as exact.
    """

    environment_stiffness: float | tuple[float, float]
    stiffness: Gain = 400.0
    position_damping_ratio: float = 1.0
    force_damping_ratio: float = 1.0
    alpha: float = 0.8
    contact_threshold: float = 0.0
    inertia_range: tuple[float, float] = DEFAULT_INERTIA_RANGE
    delay_ticks: int = 0
    nominal_inertia_ratio: float = 1.0

    def __post_init__(self) -> None:
        estimate = stiffness_estimate(self.environment_stiffness)
        object.__setattr__(self, "environment_stiffness", estimate)
        object.__setattr__(self, "stiffness", _normalise_gain("stiffness", self.stiffness))
        object.__setattr__(
            self,
            "position_damping_ratio",
            check_positive("position_damping_ratio", self.position_damping_ratio, InvalidGains),
        )
        ratio = check_positive("force_damping_ratio", self.force_damping_ratio, InvalidGains)
        if ratio > 1.0:
            raise InvalidGains(
                "force_damping_ratio", "a discrete damping ratio in (0, 1]", repr(ratio)
            )
        object.__setattr__(self, "force_damping_ratio", ratio)
        object.__setattr__(self, "alpha", check_positive("alpha", self.alpha, InvalidGains))
        object.__setattr__(
            self,
            "contact_threshold",
            check_non_negative("contact_threshold", self.contact_threshold, InvalidGains, "[N]"),
        )
        span = self.inertia_range
        if not (isinstance(span, tuple) and len(span) == 2):
            raise InvalidGains("inertia_range", "a range (low, high) [kg]", repr(span))
        low = check_positive("inertia_range", span[0], InvalidGains)
        high = check_positive("inertia_range", span[1], InvalidGains)
        if not (low < high <= low * MAX_INERTIA_SPAN):
            raise InvalidGains(
                "inertia_range",
                f"a range (low, high) with low < high <= {MAX_INERTIA_SPAN:g} low [kg]",
                repr(span),
            )
        object.__setattr__(self, "inertia_range", (low, high))
        object.__setattr__(
            self,
            "nominal_inertia_ratio",
            check_positive("nominal_inertia_ratio", self.nominal_inertia_ratio, InvalidGains),
        )
        if type(self.delay_ticks) is not int or self.delay_ticks < 0:
            raise InvalidGains("delay_ticks", "an int >= 0", repr(self.delay_ticks))

    def fixed_part(self) -> ImpedanceGains:
        """The parts that are not scheduled (α, K_d, the threshold) as :class:`ImpedanceGains`.

        Its dampings are 1 N s/m: the scheduled step does not use them.
        """
        return ImpedanceGains(
            alpha=self.alpha,
            damping_position=1.0,
            damping_force=1.0,
            stiffness=self.stiffness,
            contact_threshold=self.contact_threshold,
        )


__all__ = ["DEFAULT_INERTIA_RANGE", "MAX_INERTIA_SPAN", "ScheduledGains"]
