"""Plane.table and Plane.from_point_normal: planes written with the outward normal."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from hic.exceptions import InvalidInput
from hic.model.surfaces import Plane

ATOL = 1e-12
HEIGHT = 0.4  # [m]

finite = st.floats(-10.0, 10.0, allow_nan=False)
vectors = st.tuples(finite, finite, finite)


def test_above_the_table_is_free_space_below_is_inside():
    table = Plane.table(HEIGHT)
    above, below = np.array([0.3, -0.2, HEIGHT + 0.05]), np.array([0.3, -0.2, HEIGHT - 0.02])
    assert table.signed_distance(above) == pytest.approx(-0.05, abs=ATOL)
    assert table.signed_distance(below) == pytest.approx(0.02, abs=ATOL)
    assert table.phi(above) < 0.0 < table.phi(below)
    assert table.signed_distance(np.array([5.0, 7.0, HEIGHT])) == pytest.approx(0.0, abs=ATOL)


def test_the_table_normal_points_down_into_the_material():
    table = Plane.table(HEIGHT)
    np.testing.assert_array_equal(table.normal(np.zeros(3)), [0.0, 0.0, -1.0])
    np.testing.assert_array_equal(table.gradient(np.zeros(3)), [0.0, 0.0, -1.0])
    np.testing.assert_array_equal(table.normal_rate(np.zeros(3), np.ones(3)), np.zeros(3))
    assert table.flat
    assert repr(table) == f"Plane(normal=[0.0, 0.0, -1.0], offset={HEIGHT})"


def test_from_point_normal_with_an_upward_normal_is_the_table():
    table = Plane.table(HEIGHT)
    plane = Plane.from_point_normal((0.7, -1.2, HEIGHT), (0.0, 0.0, 1.0))
    np.testing.assert_allclose(plane.coefficients, table.coefficients, atol=ATOL)
    assert plane.offset == pytest.approx(table.offset, abs=ATOL)
    # Not unit, same plane: the outward normal is normalised.
    scaled = Plane.from_point_normal((0.0, 0.0, HEIGHT), (0.0, 0.0, 3.0))
    np.testing.assert_allclose(scaled.coefficients, table.coefficients, atol=ATOL)
    assert scaled.offset == pytest.approx(table.offset, abs=ATOL)


def test_the_paper_plane_from_its_outward_normal():
    """φ = 5x + y − 2: the robot at the origin is outside, so outward is −(5, 1, 0)."""
    paper = Plane((5.0, 1.0, 0.0), -2.0)
    plane = Plane.from_point_normal((0.4, 0.0, 0.0), (-5.0, -1.0, 0.0))
    rng = np.random.default_rng(3)
    for point in rng.uniform(-1.0, 1.0, (20, 3)):
        assert plane.signed_distance(point) == pytest.approx(paper.signed_distance(point), abs=ATOL)
    np.testing.assert_allclose(plane.normal(np.zeros(3)), paper.normal(np.zeros(3)), atol=ATOL)


@given(point=vectors, outward=vectors, step=st.floats(0.01, 1.0))
def test_the_outward_side_is_free_space(point, outward, step):
    direction = np.asarray(outward)
    if np.linalg.norm(direction) < 1e-3:
        return
    plane = Plane.from_point_normal(point, outward)
    unit = direction / np.linalg.norm(direction)
    assert plane.signed_distance(np.asarray(point)) == pytest.approx(0.0, abs=1e-9)
    assert plane.signed_distance(np.asarray(point) + step * unit) == pytest.approx(-step, abs=1e-9)
    np.testing.assert_allclose(plane.normal(np.asarray(point)), -unit, atol=ATOL)


def test_bad_arguments_name_themselves():
    with pytest.raises(InvalidInput, match=r"^outward_normal"):
        Plane.from_point_normal((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
    with pytest.raises(InvalidInput, match=r"^outward_normal"):
        Plane.from_point_normal((0.0, 0.0, 0.0), (0.0, 1.0))
    with pytest.raises(InvalidInput, match=r"^point"):
        Plane.from_point_normal((0.0, np.nan, 0.0), (0.0, 0.0, 1.0))
    with pytest.raises(InvalidInput, match=r"^height"):
        Plane.table(float("inf"))
    with pytest.raises(InvalidInput, match=r"^height"):
        Plane.table("0.4")
