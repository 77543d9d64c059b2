"""The pose IK's step: damped least squares bounded towards the joint limits (ik_iteration)."""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hic.model.ik_iteration import bounded_step, step_bounds
from hic.model.joint_limits import joint_limits, sample_configuration
from hic.model.loading import load_robot

STEP_ATOL = 1e-12
"""Same arithmetic, up to round-off."""

DAMPING = 1e-6


def dls(jacobian: np.ndarray, error: np.ndarray) -> np.ndarray:
    regulariser = DAMPING * np.eye(jacobian.shape[0])
    return jacobian.T @ np.linalg.solve(jacobian @ jacobian.T + regulariser, error)


@st.composite
def problems(draw):
    rows = draw(st.integers(1, 6))
    columns = draw(st.integers(rows, 8))
    seed = draw(st.integers(0, 2**32 - 1))
    rng = np.random.default_rng(seed)
    jacobian = rng.normal(size=(rows, columns))
    error = rng.normal(size=rows)
    lower = -rng.uniform(0.0, 1.0, columns)
    upper = rng.uniform(0.0, 1.0, columns)
    return jacobian, error, lower, upper


@settings(max_examples=200, deadline=None)
@given(problems())
def test_the_step_stays_within_its_bounds(problem):
    jacobian, error, lower, upper = problem
    step = bounded_step(jacobian, error, DAMPING * np.eye(len(error)), lower, upper)
    assert np.all(step >= lower)
    assert np.all(step <= upper)


@settings(max_examples=100, deadline=None)
@given(problems())
def test_without_active_bounds_it_is_the_damped_least_squares_step(problem):
    jacobian, error, _, _ = problem
    free = dls(jacobian, error)
    wide = np.abs(free) + 1.0
    step = bounded_step(jacobian, error, DAMPING * np.eye(len(error)), -wide, wide)
    np.testing.assert_allclose(step, free, atol=STEP_ATOL)
    unbounded = np.full(jacobian.shape[1], np.inf)
    step = bounded_step(jacobian, error, DAMPING * np.eye(len(error)), -unbounded, unbounded)
    np.testing.assert_allclose(step, free, atol=STEP_ATOL)


def test_a_joint_at_its_limit_leaves_the_step_as_a_zeroed_column_does():
    rng = np.random.default_rng(31)
    jacobian, error = rng.normal(size=(3, 5)), rng.normal(size=3)
    pushed = int(np.argmax(np.abs(dls(jacobian, error))))
    lower, upper = np.full(5, -np.inf), np.full(5, np.inf)
    if dls(jacobian, error)[pushed] > 0.0:
        upper[pushed] = 0.0  # at its upper limit and pushed up
    else:
        lower[pushed] = 0.0
    blocked = jacobian.copy()
    blocked[:, pushed] = 0.0
    step = bounded_step(jacobian, error, DAMPING * np.eye(3), lower, upper)
    np.testing.assert_allclose(step, dls(blocked, error), atol=STEP_ATOL)
    assert step[pushed] == 0.0


def test_bounds_are_a_fraction_of_the_distance_to_the_limits_and_none_for_continuous_joints():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kinova = load_robot("kinova", "pose", end_effector_frame="j2s6s200_end_effector")
    limits = joint_limits(kinova.model)
    q = sample_configuration(kinova.model, np.random.default_rng(32), limits)
    lower, upper = step_bounds(q, limits, 0.5, kinova.nv)
    bounded = limits.v_index
    np.testing.assert_allclose(lower[bounded], 0.5 * (limits.lower - q)[limits.q_index])
    np.testing.assert_allclose(upper[bounded], 0.5 * (limits.upper - q)[limits.q_index])
    continuous = np.setdiff1d(np.arange(kinova.nv), bounded)
    assert continuous.size == 3  # joints 1, 4 and 6 of the Kinova Gen2
    assert np.all(np.isneginf(lower[continuous]))
    assert np.all(np.isposinf(upper[continuous]))


@pytest.mark.parametrize("side", ["lower", "upper"])
def test_a_coordinate_on_its_limit_cannot_be_pushed_past_it(side):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        kinova = load_robot("kinova", "pose", end_effector_frame="j2s6s200_end_effector")
    limits = joint_limits(kinova.model)
    q = sample_configuration(kinova.model, np.random.default_rng(33), limits)
    index = limits.q_index[0]
    q[index] = limits.lower[index] if side == "lower" else limits.upper[index]
    lower, upper = step_bounds(q, limits, 0.5, kinova.nv)
    velocity = limits.v_index[0]
    assert (lower if side == "lower" else upper)[velocity] == 0.0
