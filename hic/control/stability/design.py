"""Design of B_fd: the discrete damping ratio of the contact mode, worst case over ranges."""

from __future__ import annotations

import warnings
from dataclasses import dataclass, replace

import numpy as np

from hic._validation import check_positive
from hic.control.stability.boundary import _SEARCH_PER_DECADE, _boundary, _damping_scale
from hic.control.stability.loop import ContactLoop, _spectrum
from hic.control.stability.report import _alternatives, _loop_text, _period_text, _spec_text
from hic.control.stability.worst_case import _best_damping, _range_samples, _WorstCase
from hic.exceptions import ContactStabilityWarning, InvalidGains, UnstableContact

_RATIO_ATOL = 1e-9
"""Tolerance on an achieved damping ratio."""


@dataclass(frozen=True)
class ForceDampingDesign:
    """Result of :func:`design_force_damping`.

    Attributes:
        damping_force: B_fd [N s/m].
        damping_ratio: Achieved ζ, worst case over the k_e and W_nn ranges.
        requested_ratio: The ζ asked for.
        margin: 1 − spectral radius, worst case over the ranges.
        achieved: True if ``damping_ratio`` reaches ``requested_ratio``.
    """

    damping_force: float
    damping_ratio: float
    requested_ratio: float
    margin: float
    achieved: bool


def _nyquist_walls(
    stiffness: np.ndarray, inertia: np.ndarray, control_period: float
) -> list[tuple[float, float]]:
    """The (k_e, W_nn) pairs of the ranges where the wall rings at the Nyquist rate.

    At k_e = W_nn (π/T)² the free oscillation √(k_e/W_nn) of the arm on the
    wall is π/T: the sampled loop has a pole at −1 that no B_fd moves inside
    the unit circle (:mod:`hic.control.stability.loop`). A log-spaced sample
    of a k_e range steps over that point, and a design on the samples would
    report a margin the range does not have; so each W_nn sample's wall
    inside the k_e range is a sample too.
    """
    low, high = float(stiffness.min()), float(stiffness.max())
    walls = []
    for w in inertia:
        k_wall = float(w) * (np.pi / control_period) ** 2
        if low < k_wall < high:
            walls.append((k_wall, float(w)))
    return walls


def _design(
    damping_ratio: float,
    alpha: float,
    environment_stiffness: float | tuple[float, float],
    normal_inertia: float | tuple[float, float],
    control_period: float,
    law: str,
    nominal_inertia_ratio: float,
    q_cutoff_hz: float,
    delay_ticks: int,
    prewarp: bool,
    stacklevel: int,
) -> ForceDampingDesign:
    """:func:`design_force_damping`, warning at ``stacklevel``."""
    requested = check_positive("damping_ratio", damping_ratio, InvalidGains)
    if requested > 1.0:
        raise InvalidGains(
            "damping_ratio",
            "a number in (0, 1] (the discrete ζ of the least damped mode; over-damped is 1)",
            repr(damping_ratio),
        )
    scale_alpha = check_positive("alpha", alpha, InvalidGains)
    stiffness = _range_samples("environment_stiffness", environment_stiffness, 3.0, 7)
    inertia = _range_samples("normal_inertia", normal_inertia, 3.0, 5)
    loop = ContactLoop(
        control_period,
        float(stiffness[0]),
        scale_alpha,
        1.0,
        float(inertia[0]),
        law,
        nominal_inertia_ratio,
        q_cutoff_hz,
        prewarp,
        delay_ticks,
    )
    worst = _WorstCase(loop, np.repeat(stiffness, inertia.size), np.tile(inertia, stiffness.size))
    dense_k = _range_samples("environment_stiffness", environment_stiffness, 12.0, 25)
    dense_w = _range_samples("normal_inertia", normal_inertia, 8.0, 9)
    dense = _WorstCase(loop, np.repeat(dense_k, dense_w.size), np.tile(dense_w, dense_k.size))
    for wall_k, wall_w in _nyquist_walls(stiffness, dense_w, control_period):
        worst.add(wall_k, wall_w)  # samples between them would step over it
        dense.add(wall_k, wall_w)
    scale = _damping_scale(loop, float(stiffness.max()), float(inertia.max()))
    grid = scale * np.logspace(-6.0, 3.0, 9 * _SEARCH_PER_DECADE + 1)
    for _ in range(4):  # design on the samples, verify on the dense ones
        ratios, _ = worst(grid)
        reach = np.flatnonzero(ratios >= requested - _RATIO_ATOL)
        if reach.size and reach[0] > 0:
            damping = _boundary(
                lambda b: worst.ratio(b) >= requested - _RATIO_ATOL,
                float(grid[reach[0]]),
                float(grid[reach[0] - 1]),
            )
        elif reach.size:
            damping = float(grid[0])
        else:
            damping = _best_damping(worst, grid, ratios)
        coarse_ratio, coarse_margin = (float(x[0]) for x in worst(damping))
        dense_ratio, dense_margin = (float(x[0]) for x in dense(damping))
        ratio, margin = min(coarse_ratio, dense_ratio), min(coarse_margin, dense_margin)
        if dense_ratio >= coarse_ratio - _RATIO_ATOL:
            break
        _, dense_ratios = _spectrum(loop, dense.stiffness, scale_alpha, damping, dense.inertia)
        index = int(np.argmin(dense_ratios))  # design again with the worst dense sample too
        worst.add(float(dense.stiffness[index]), float(dense.inertia[index]))
    if ratio <= 0.0:
        best = replace(loop, damping_force=damping, environment_stiffness=float(worst.stiffness[0]))
        raise UnstableContact(
            "damping_force",
            f"a B_fd with a stable contact at {_loop_text(best)}; none exists (the best, "
            f"{damping:.3g} N s/m, has margin {margin:.3g}); {_alternatives(loop, worst)}",
            f"k_e = {_spec_text(environment_stiffness)} N/m, "
            f"W_nn = {_spec_text(normal_inertia)} kg",
        )
    achieved = ratio >= requested - _RATIO_ATOL
    if not achieved:
        warnings.warn(
            f"damping ratio ζ = {requested:g} is not reachable at T = "
            f"{_period_text(control_period)} for k_e = {_spec_text(environment_stiffness)} N/m, "
            f"W_nn = {_spec_text(normal_inertia)} kg, α = {scale_alpha:g} ({law}): the best is "
            f"ζ = {ratio:.3g} at B_fd = {damping:.4g} N s/m (margin {margin:.3g})",
            ContactStabilityWarning,
            stacklevel=stacklevel,
        )
    return ForceDampingDesign(damping, ratio, requested, margin, achieved)


def design_force_damping(
    damping_ratio: float,
    alpha: float,
    environment_stiffness: float | tuple[float, float],
    normal_inertia: float | tuple[float, float],
    control_period: float,
    *,
    law: str = "model_based",
    nominal_inertia_ratio: float = 1.0,
    q_cutoff_hz: float = 60.0,
    delay_ticks: int = 0,
    prewarp: bool = True,
) -> ForceDampingDesign:
    """B_fd that gives the sampled contact mode a damping ratio ζ, worst case over ranges.

    The discrete counterpart of ``B_fd = 2 ζ √(α k_e W_nn)`` (the T → 0
    limit): the smallest B_fd whose least damped mode of
    :func:`closed_loop_matrix` has ``ζ ≥ damping_ratio`` at every sampled
    k_e and W_nn (ranges are sampled log-spaced, ends included, and the
    result is checked on a denser sampling). When no B_fd reaches ζ, the
    one that maximises the worst-case ζ, with a
    :class:`~hic.exceptions.ContactStabilityWarning`. The gain returned is
    always stable on the samples.

    Args:
        damping_ratio: ζ in (0, 1] (1: critical; the discrete ζ of a real
            positive eigenvalue is 1).
        alpha: α of Eq. (10), > 0.
        environment_stiffness: k_e [N/m], or a ``(low, high)`` range.
        normal_inertia: W_nn of the true robot [kg], or a ``(low, high)`` range.
        control_period: T [s].
        law: ``"model_based"`` or ``"dob"``.
        nominal_inertia_ratio: Ŵ/W of the DOB's nominal model.
        q_cutoff_hz: Q-filter cut-off of the DOB [Hz].
        delay_ticks: Force-sample delay [ticks].
        prewarp: Pre-warp the Q-filter.

    Returns:
        The design.

    Raises:
        InvalidGains: On a bad ζ, α, k_e or W_nn (naming it).
        InvalidParameter: On a bad period, law, ratio or delay.
        UnstableContact: If no B_fd is stable; the message says which α or
            T would be.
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
        prewarp,
        stacklevel=3,
    )


__all__ = ["ForceDampingDesign", "design_force_damping"]
