"""hic.model.joint_limits.wrap_to_limits: angles below, above and inside their limits.

tests/test_kinematics_limits.py wraps angles above the upper limit; here an
angle below the lower limit with an equivalent inside (−5 rad on [0, 2.97]
becomes 2π − 5 = 1.28 rad), several turns away, and the cases left alone.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from hic.model.joint_limits import TWO_PI, JointLimits, project_to_limits, wrap_to_limits

ATOL = 1e-12
"""Exact arithmetic on a few angles [rad]."""


def _limits(lower, upper, angle) -> JointLimits:
    n = len(lower)
    return JointLimits(
        np.array(lower, dtype=float),
        np.array(upper, dtype=float),
        np.array(angle, dtype=bool),
        np.zeros(n, dtype=bool),
        np.arange(n),
        np.arange(n),
        tuple(f"j{i}" for i in range(n)),
    )


def test_an_angle_below_its_lower_limit_is_wrapped_up_inside():
    wrapped = wrap_to_limits(np.array([-5.0]), _limits([0.0], [2.97], [True]))
    np.testing.assert_allclose(wrapped, [TWO_PI - 5.0], atol=ATOL)
    assert wrapped[0] == pytest.approx(1.28, abs=5e-3)


@pytest.mark.parametrize(
    ("theta", "expected"),
    [
        (-5.0, TWO_PI - 5.0),  # one turn up
        (-5.0 - 2 * TWO_PI, TWO_PI - 5.0),  # three turns up
        (1.0 + 2 * TWO_PI, 1.0),  # two turns down
        (-0.5, None),  # one turn up is 5.78, above 2.97: no equivalent inside
    ],
)
def test_wrapping_picks_the_equivalent_inside(theta, expected):
    limits = _limits([0.0], [2.97], [True])
    wrapped = wrap_to_limits(np.array([theta]), limits)
    if expected is None:  # left as it is
        np.testing.assert_array_equal(wrapped, [theta])
    else:
        np.testing.assert_allclose(wrapped, [expected], atol=ATOL)


def test_the_equivalent_closest_to_the_angle_is_chosen_on_a_wide_range():
    # [−3, 10] holds two equivalents of −4 (2.28 and 8.57): the nearer, 2.28, is chosen.
    limits = _limits([-3.0], [10.0], [True])
    np.testing.assert_allclose(wrap_to_limits(np.array([-4.0]), limits), [-4.0 + TWO_PI], atol=ATOL)
    # 11 (above) has 4.72 and −1.57 inside: the nearer, 4.72.
    np.testing.assert_allclose(wrap_to_limits(np.array([11.0]), limits), [11.0 - TWO_PI], atol=ATOL)


def test_angles_inside_and_non_angles_are_left_alone():
    limits = _limits([0.0, -1.0, 0.0], [2.97, 1.0, 2.97], [True, False, True])
    q = np.array([0.0, -5.0, 2.97])  # both limits are inside (inclusive); a prismatic one
    np.testing.assert_array_equal(wrap_to_limits(q, limits), q)
    assert wrap_to_limits(q, limits) is not q  # a copy


def test_a_half_bounded_angle_is_wrapped_into_its_bounded_side():
    below = _limits([0.0], [math.inf], [True])
    np.testing.assert_allclose(wrap_to_limits(np.array([-5.0]), below), [TWO_PI - 5.0], atol=ATOL)
    above = _limits([-math.inf], [0.0], [True])
    np.testing.assert_allclose(wrap_to_limits(np.array([5.0]), above), [5.0 - TWO_PI], atol=ATOL)


def test_projection_of_an_angle_below_uses_the_wrap():
    limits = _limits([0.0], [2.97], [True])
    np.testing.assert_allclose(
        project_to_limits(np.array([-5.0]), limits), [TWO_PI - 5.0], atol=ATOL
    )
