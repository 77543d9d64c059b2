"""Saturation by priority (hic.control.saturation)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hic.control.saturation import compute_saturated_torque

ATOL = 1e-12
LIMIT = np.array([45.0, 15.0])


def test_within_limits_nothing_changes():
    result = compute_saturated_torque([np.array([10.0, -5.0]), np.array([1.0, 1.0])], LIMIT)
    np.testing.assert_allclose(result.tau, [11.0, -4.0])
    assert not result.saturated and result.scales == (1.0, 1.0)


def test_only_the_second_joint_over_its_own_limit_scales_the_part():
    tau_task = np.array([30.0, 20.0])  # joint 2 over 15 N m, joint 1 under 45 N m
    result = compute_saturated_torque([tau_task, np.zeros(2)], LIMIT)
    assert result.saturated
    np.testing.assert_allclose(result.tau, tau_task * 0.75, atol=ATOL)
    assert result.scales[0] == pytest.approx(0.75)
    # The direction is kept (per-joint clipping would give (30, 15)).
    assert result.tau[0] * tau_task[1] - result.tau[1] * tau_task[0] == pytest.approx(0.0, abs=ATOL)


def test_lower_priority_parts_give_way_first():
    first = np.array([40.0, 10.0])
    second = np.array([10.0, 0.0])
    third = np.array([0.0, 10.0])
    result = compute_saturated_torque([first, second, third], LIMIT)
    np.testing.assert_allclose(result.tau, [45.0, 15.0], atol=ATOL)
    assert result.scales == pytest.approx((1.0, 0.5, 0.5))


def test_scales_are_continuous_where_saturation_begins():
    second = np.array([-5.0, 3.0])
    direction = np.array([1.0, 0.2])
    just_in = compute_saturated_torque([direction * 44.999999, second], LIMIT)
    just_out = compute_saturated_torque([direction * 45.000001, second], LIMIT)
    np.testing.assert_allclose(just_in.tau, just_out.tau, atol=1e-5)


@settings(max_examples=200, deadline=None)
@given(
    st.lists(st.floats(-500, 500), min_size=3, max_size=3),
    st.lists(st.floats(-100, 100), min_size=3, max_size=3),
    st.lists(st.floats(-300, 300), min_size=3, max_size=3),
)
def test_limits_always_hold_and_each_part_keeps_its_direction(a, b, c):
    limit = np.array([87.0, 12.0, 30.0])
    parts = [np.array(a), np.array(b), np.array(c)]
    result = compute_saturated_torque(parts, limit)
    assert (np.abs(result.tau) <= limit).all()
    assert all(0.0 <= s <= 1.0 for s in result.scales)
    expected = sum(s * p for s, p in zip(result.scales, parts, strict=True))
    np.testing.assert_allclose(result.tau, expected, atol=1e-9)
    if (np.abs(sum(parts)) <= limit).all():
        assert not result.saturated
