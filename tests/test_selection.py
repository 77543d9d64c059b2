"""Tests of hic.control.selection: S, S̃ = I − S and f_d^c of Eq. (11)."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hic.control.selection import Selection, compute_selection, contact_step, desired_force_vector

SETTINGS = settings(max_examples=100, deadline=None, derandomize=True, database=None)


@st.composite
def selection_cases(draw) -> tuple[int, int, bool]:
    dimension = draw(st.sampled_from([2, 3, 6]))
    normal_row = draw(st.integers(min_value=0, max_value=dimension - 1))
    return dimension, normal_row, draw(st.booleans())


@SETTINGS
@given(case=selection_cases())
def test_selection_and_complement_sum_to_identity(case):
    dimension, normal_row, in_contact = case
    selection = compute_selection(dimension, normal_row, in_contact)
    assert isinstance(selection, Selection)
    assert selection.position.shape == selection.force.shape == (dimension,)
    np.testing.assert_array_equal(selection.position + selection.force, np.ones(dimension))
    np.testing.assert_array_equal(selection.position * selection.force, np.zeros(dimension))


@SETTINGS
@given(case=selection_cases())
def test_normal_row_holds_one_minus_sigma(case):
    dimension, normal_row, in_contact = case
    selection = compute_selection(dimension, normal_row, in_contact)
    expected = np.ones(dimension)
    expected[normal_row] = 1.0 - float(in_contact)
    np.testing.assert_array_equal(selection.position, expected)


def test_paper_planar_and_spatial_selections():
    # Free motion: S = I, S̃ = 0.
    free = compute_selection(3, 2, in_contact=False)
    np.testing.assert_array_equal(free.position, [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(free.force, [0.0, 0.0, 0.0])
    # Contact: S = diag(1, 1, 0), S̃ = diag(0, 0, 1).
    contact = compute_selection(3, 2, in_contact=True)
    np.testing.assert_array_equal(contact.position, [1.0, 1.0, 0.0])
    np.testing.assert_array_equal(contact.force, [0.0, 0.0, 1.0])
    planar = compute_selection(2, 1, in_contact=True)
    np.testing.assert_array_equal(planar.position, [1.0, 0.0])
    # Pose task: the normal is row 2, the rotational rows stay position-controlled.
    pose = compute_selection(6, 2, in_contact=True)
    np.testing.assert_array_equal(pose.position, [1.0, 1.0, 0.0, 1.0, 1.0, 1.0])


@pytest.mark.parametrize(
    ("force_normal", "threshold", "expected"),
    [
        (0.0, 0.0, False),  # σ(0) = 0: touching without force is free motion
        (-5.0, 0.0, False),
        (1e-12, 0.0, True),
        (20.0, 0.0, True),
        (5.0, 5.0, False),  # strictly above the threshold
        (5.000001, 5.0, True),
        (4.9, 5.0, False),
    ],
)
def test_contact_step_is_strict_threshold(force_normal, threshold, expected):
    assert contact_step(force_normal, threshold) is expected


def test_contact_step_default_threshold_is_zero():
    assert contact_step(1e-9) is True
    assert contact_step(0.0) is False


@pytest.mark.parametrize(
    ("dimension", "normal_row", "expected"),
    [(2, 1, [0.0, 20.0]), (3, 2, [0.0, 0.0, 20.0]), (6, 2, [0.0, 0.0, 20.0, 0.0, 0.0, 0.0])],
)
def test_desired_force_vector(dimension, normal_row, expected):
    np.testing.assert_array_equal(desired_force_vector(dimension, normal_row, 20.0), expected)


def test_desired_force_vector_is_filtered_by_complement():
    force = desired_force_vector(3, 2, 20.0)
    np.testing.assert_array_equal(compute_selection(3, 2, False).force * force, [0.0, 0.0, 0.0])
    np.testing.assert_array_equal(compute_selection(3, 2, True).force * force, [0.0, 0.0, 20.0])
