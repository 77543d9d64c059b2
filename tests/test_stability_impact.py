"""hic.control.stability.impact: the first impact's duration and the limit's message, in numbers.

The message must suggest the right numbers: the softest k_e that a loop at
T catches is the one whose impact lasts exactly MIN_IMPACT_TICKS periods,
k_e = W_nn (π / (MIN_IMPACT_TICKS T))², and the slowest rate that catches
the given wall is MIN_IMPACT_TICKS / duration.
"""

from __future__ import annotations

import math
import re

import pytest

from hic.control.stability.impact import (
    MIN_IMPACT_TICKS,
    describe_impact_limit,
    impact_duration,
)
from hic.exceptions import InvalidParameter

PERIOD = 0.002
"""The paper's control period [s]."""
INERTIA = 0.369
"""W_nn of the paper's arm at first contact [kg]."""
DIGITS_RTOL = 5e-3
"""Relative rounding of a number printed with 3 significant digits."""


def _number(pattern: str, text: str) -> float:
    match = re.search(pattern, text)
    assert match, f"{pattern!r} not in {text!r}"
    return float(match[1])


def test_impact_duration_is_half_the_free_period():
    assert impact_duration(1e6, INERTIA) == pytest.approx(math.pi * math.sqrt(INERTIA / 1e6))
    assert impact_duration(4e6, INERTIA) == pytest.approx(0.5 * impact_duration(1e6, INERTIA))
    assert impact_duration(1e6, 4 * INERTIA) == pytest.approx(2.0 * impact_duration(1e6, INERTIA))


@pytest.mark.parametrize(
    ("name", "stiffness", "inertia"),
    [("environment_stiffness", 0.0, 1.0), ("normal_inertia", 1e5, -1.0)],
)
def test_impact_duration_refuses_non_positive_values(name, stiffness, inertia):
    with pytest.raises(InvalidParameter, match=rf"^{name}"):
        impact_duration(stiffness, inertia)


@pytest.mark.parametrize(
    ("stiffness", "inertia", "period"),
    [(1e6, INERTIA, PERIOD), (1e7, INERTIA, PERIOD), (5e6, 2.0, 0.004), (3e5, 0.05, 0.001)],
)
def test_the_suggested_softest_wall_and_rate_are_the_limit(stiffness, inertia, period):
    message = describe_impact_limit(stiffness, inertia, period)
    assert message is not None and message.startswith("a first impact")
    softest = _number(r"k_e <= ([0-9.e+-]+) N/m", message)
    expected = inertia * (math.pi / (MIN_IMPACT_TICKS * period)) ** 2
    assert softest == pytest.approx(expected, rel=DIGITS_RTOL)
    # That wall's impact lasts MIN_IMPACT_TICKS periods: the loop at T just catches it.
    assert impact_duration(expected, inertia) == pytest.approx(MIN_IMPACT_TICKS * period)
    assert describe_impact_limit(expected * (1 - 1e-9), inertia, period) is None
    assert softest < stiffness
    duration = impact_duration(stiffness, inertia)
    rate = _number(r"control rate of at least ([0-9.]+) Hz", message)
    assert rate == pytest.approx(MIN_IMPACT_TICKS / duration, abs=0.5)
    assert describe_impact_limit(stiffness, inertia, 1.0 / (MIN_IMPACT_TICKS / duration)) is None
    assert _number(r"= ([0-9.]+) ms, under", message) == pytest.approx(duration * 1e3, abs=0.005)
    assert f"under {MIN_IMPACT_TICKS:g} control periods of {period * 1e3:.3g} ms" in message


def test_the_papers_stiff_wall_is_refused_and_its_soft_one_is_not():
    # 1e6 N/m on W_nn = 0.37 kg lasts 1.9 ms, under two 2 ms periods; 1e5 lasts 6 ms.
    message = describe_impact_limit(1e6, INERTIA, PERIOD)
    assert "lasts π√(W_nn/k_e) = 1.91 ms" in message
    assert "k_e <= 2.28e+05 N/m" in message
    assert "at least 1048 Hz" in message
    assert describe_impact_limit(1e5, INERTIA, PERIOD) is None


def test_the_limit_is_at_min_impact_ticks_periods():
    at_limit = INERTIA * (math.pi / (MIN_IMPACT_TICKS * PERIOD)) ** 2
    assert describe_impact_limit(at_limit * 0.999, INERTIA, PERIOD) is None
    assert describe_impact_limit(at_limit * 1.001, INERTIA, PERIOD) is not None


def test_the_message_prints_the_duration_and_period_in_milliseconds():
    # Numbers whose printed digits change with any other scale than 1e3 ms per s.
    slow = describe_impact_limit(1.0, 100.0, 20.0)  # a 31.4 s impact against 20 s periods
    assert f"= {math.pi * 10.0 * 1e3:.2f} ms, under" in slow
    assert "lasts π√(W_nn/k_e) = 31415.93 ms" in slow
    odd_period = describe_impact_limit(1e7, INERTIA, 1.2345e-3)
    assert "control periods of 1.23 ms" in odd_period
