"""The posture error on a joint whose configuration is not a plain angle.

A continuous (unbounded revolute) joint stores (cos θ, sin θ) in q, so
``q_0 ⊖ q`` is Pinocchio's ``difference``, not ``q_0 − q``. The arms of the
suite have only bounded joints and take the vector path; this arm takes the
other: a continuous joint about z, then a revolute joint about y, and the
posture must pull each joint the short way towards q_0.
"""

from __future__ import annotations

import numpy as np
import pytest
from _continuous_arm import continuous_arm

from hic.control.posture import NullSpacePosture

ATOL = 1e-12


def configuration(turntable: float, elbow: float) -> np.ndarray:
    return np.array([np.cos(turntable), np.sin(turntable), elbow])


@pytest.mark.parametrize(
    ("start", "target", "expected"),
    [
        ((0.2, 0.1), (0.5, -0.3), (0.3, -0.4)),
        ((3.0, 0.0), (-3.0, 0.0), (2.0 * np.pi - 6.0, 0.0)),  # across ±π: +0.28 rad, not −6
        ((-2.5, 0.4), (2.5, 0.4), (5.0 - 2.0 * np.pi, 0.0)),
    ],
)
def test_posture_error_of_a_continuous_joint_is_the_short_way(start, target, expected):
    robot = continuous_arm()
    assert (robot.nq, robot.nv) == (3, 2)
    posture = NullSpacePosture(robot, configuration(*target))
    np.testing.assert_allclose(posture.posture_error(configuration(*start)), expected, atol=ATOL)
