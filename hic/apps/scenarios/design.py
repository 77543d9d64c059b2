"""A scenario's gains: B_fd designed in discrete time for a law, and the contact limits."""

from __future__ import annotations

import warnings

from hic.apps.scenarios.scenario import Scenario
from hic.control.gains import ImpedanceGains
from hic.control.stability import ForceDampingDesign, describe_impact_limit, design_force_damping
from hic.exceptions import ContactStabilityWarning

MIN_DESIGN_DAMPING_RATIO = 0.15
"""A scenario whose best B_fd leaves the contact mode less damped than this is refused.

The linear analysis says such a loop is stable, but a first impact excites
it and the one-sided contact then chatters (the Panda on the sphere at
k_e = 1e6 N/m, α = 1: ζ = 0.09, three contact losses)."""


def _scenario_gains(
    scenario: Scenario, inertia_range: tuple[float, float], law: str, mass_scale: float
) -> tuple[ImpedanceGains, ForceDampingDesign]:
    """The scenario's gains, B_fd designed in discrete time for the law over the W_nn range.

    Raises:
        UnstableContact: If no B_fd is stable (:func:`hic.control.stability.design_force_damping`).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)  # reported by the caller
        design = design_force_damping(
            scenario.force_damping_ratio,
            scenario.alpha,
            scenario.environment_stiffness,
            inertia_range,
            scenario.control_period,
            law=law,
            nominal_inertia_ratio=mass_scale,
            q_cutoff_hz=scenario.q_cutoff_hz,
        )
    gains = ImpedanceGains(
        alpha=scenario.alpha,
        damping_position=scenario.damping_position,
        damping_force=design.damping_force,
        stiffness=scenario.stiffness,
    )
    return gains, design


def scenario_contact_limit(
    scenario: Scenario,
    inertia_range: tuple[float, float],
    law: str,
    design: ForceDampingDesign,
) -> str | None:
    """Why a scenario's contact cannot be held with a law's designed B_fd, or None.

    Either the first impact is shorter than two control periods
    (:func:`hic.control.stability.describe_impact_limit`, at the smallest W_nn), or
    the best B_fd leaves the contact mode with ζ below
    :data:`MIN_DESIGN_DAMPING_RATIO`.

    Args:
        scenario: The scenario (k_e, α, control rate).
        inertia_range: The smallest and largest W_nn along the path [kg].
        law: The law the design is for (named in the message).
        design: The law's design (:func:`hic.control.stability.design_force_damping`).
    """
    limit = describe_impact_limit(
        scenario.environment_stiffness, inertia_range[0], scenario.control_period
    )
    if limit is None and design.damping_ratio < MIN_DESIGN_DAMPING_RATIO:
        limit = (
            f"the best B_fd for the {law} law, {design.damping_force:.4g} N s/m, leaves the "
            f"contact mode with ζ = {design.damping_ratio:.3g} < {MIN_DESIGN_DAMPING_RATIO} "
            f"at k_e = {scenario.environment_stiffness:g} N/m, α = {scenario.alpha:g}, "
            f"W_nn = {inertia_range[0]:.3g}–{inertia_range[1]:.3g} kg"
        )
    return limit


__all__ = ["MIN_DESIGN_DAMPING_RATIO", "scenario_contact_limit"]
