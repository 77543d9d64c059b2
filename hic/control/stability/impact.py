"""The first impact: how long an elastic bounce lasts against the control period."""

from __future__ import annotations

import math

from hic._validation import check_positive
from hic.exceptions import InvalidParameter

MIN_IMPACT_TICKS = 2.0
"""Control periods an elastic first impact must last for the controller to catch it."""
DOB_MIN_IMPACT_TICKS = 3.0
"""The same for the DOB law without ``ObserverParams.hold_at_switch``: Eq. (16) reads the
impact as a disturbance on the first two ticks of contact (f^c at the end of a period
in which λ jumped), and Q turns it into a pull off the surface."""


def impact_duration(environment_stiffness: float, normal_inertia: float) -> float:
    """How long a free elastic impact on the wall lasts: half its period, π √(W_nn / k_e) [s].

    The linear analysis (:mod:`hic.control.stability.loop`) holds while the
    end effector stays in contact. A first impact under position control is an
    elastic bounce that lasts this long; if that is under
    :data:`MIN_IMPACT_TICKS` control periods the controller sees the contact
    at most once before the arm has left the wall, and no gain at that rate
    can stop the rebound (e.g. the paper's arm, W_nn = 0.37 kg, on k_e = 1e6
    N/m: 1.9 ms, under one 2 ms period). A faster loop, a softer wall or a
    heavier contact inertia can.

    Args:
        environment_stiffness: k_e [N/m], > 0.
        normal_inertia: W_nn of the contact mode [kg], > 0.

    Returns:
        The impact's duration [s].
    """
    stiffness = check_positive("environment_stiffness", environment_stiffness, InvalidParameter)
    inertia = check_positive("normal_inertia", normal_inertia, InvalidParameter)
    return math.pi * math.sqrt(inertia / stiffness)


def describe_impact_limit(
    environment_stiffness: float,
    normal_inertia: float,
    control_period: float,
    min_ticks: float = MIN_IMPACT_TICKS,
) -> str | None:
    """Why the first impact would rebound faster than the loop can act, or None.

    Args:
        environment_stiffness: k_e [N/m].
        normal_inertia: W_nn of the contact mode [kg] (the smallest met).
        control_period: T [s].
        min_ticks: The periods the impact must last (:data:`DOB_MIN_IMPACT_TICKS`
            for a DOB that does not hold its estimate at the switch).

    Returns:
        A sentence naming the limit and what would meet it, or None when the
        impact lasts at least :data:`MIN_IMPACT_TICKS` periods.
    """
    duration = impact_duration(environment_stiffness, normal_inertia)
    if duration >= min_ticks * control_period:
        return None
    rate = min_ticks / duration
    softest = environment_stiffness * (duration / (min_ticks * control_period)) ** 2
    return (
        f"a first impact on k_e = {environment_stiffness:.3g} N/m with W_nn = "
        f"{normal_inertia:.3g} kg lasts π√(W_nn/k_e) = {duration * 1e3:.2f} ms, under "
        f"{min_ticks:g} control periods of {control_period * 1e3:.3g} ms: the arm "
        f"rebounds before the loop can act; a control rate of at least {rate:.0f} Hz or "
        f"k_e <= {softest:.3g} N/m would catch it"
    )


__all__ = ["DOB_MIN_IMPACT_TICKS", "MIN_IMPACT_TICKS", "describe_impact_limit", "impact_duration"]
