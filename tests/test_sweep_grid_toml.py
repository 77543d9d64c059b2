"""hic.apps.sweep.grid: a grid file's table form, ``{start, stop, count, log}``.

``log = true`` gives a log-spaced axis (values and the axis's ``log`` flag,
which the figures read); without it, or with ``log = false``, a linear one.
The table form equals the string form of the same axis.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.apps.sweep.grid import axis_from_toml, load_grid_toml, parse_axis
from hic.exceptions import InvalidParameter

RTOL = 1e-12
"""Relative tolerance on spaced values (numpy's geomspace and linspace)."""


def _grid(tmp_path, body: str):
    path = tmp_path / "grid.toml"
    path.write_text("[grid]\n" + body)
    return load_grid_toml(path)


def test_a_table_with_log_true_is_a_log_spaced_axis(tmp_path):
    grid = _grid(
        tmp_path, "environment_stiffness = { start = 1e3, stop = 1e6, count = 4, log = true }\n"
    )
    axis = grid.axis("environment_stiffness")
    assert axis.log
    np.testing.assert_allclose(axis.values, [1e3, 1e4, 1e5, 1e6], rtol=RTOL)
    assert axis == parse_axis("environment_stiffness=1e3:1e6:4:log")


def test_a_table_in_its_own_section_with_log_true(tmp_path):
    grid = _grid(tmp_path, "[grid.alpha]\nstart = 0.1\nstop = 1.0\ncount = 3\nlog = true\n")
    axis = grid.axis("alpha")
    assert axis.log
    np.testing.assert_allclose(axis.values, [0.1, np.sqrt(0.1), 1.0], rtol=RTOL)


@pytest.mark.parametrize("log", ["", ", log = false"])
def test_a_table_without_log_is_linear(tmp_path, log):
    grid = _grid(tmp_path, f"alpha = {{ start = 0.2, stop = 1.0, count = 5{log} }}\n")
    axis = grid.axis("alpha")
    assert not axis.log
    np.testing.assert_allclose(axis.values, [0.2, 0.4, 0.6, 0.8, 1.0], rtol=RTOL)
    assert axis == parse_axis("alpha=0.2:1.0:5")


def test_a_log_table_of_an_integer_parameter_converts_each_value(tmp_path):
    grid = _grid(tmp_path, "substeps = { start = 1, stop = 100, count = 3, log = true }\n")
    assert grid.axis("substeps").values == (1, 10, 100)
    assert grid.axis("substeps").log


@pytest.mark.parametrize(
    ("value", "match"),
    [
        ({"start": -1.0, "stop": 1.0, "count": 3, "log": True}, "log spacing"),
        ({"start": 1.0, "stop": 2.0, "count": 0}, "COUNT"),
        ({"start": 1.0, "stop": 2.0, "count": 2.5}, "COUNT"),
        ({"start": 1.0, "stop": 2.0}, "start, stop, count"),
        (3.0, "a list"),
    ],
)
def test_bad_tables_name_the_axis(value, match):
    with pytest.raises(InvalidParameter, match=rf"^grid alpha.*{match}"):
        axis_from_toml("alpha", value)


def test_a_toml_list_and_string_are_the_other_forms():
    assert axis_from_toml("alpha", [0.4, 0.8]).values == (0.4, 0.8)
    assert not axis_from_toml("alpha", [0.4, 0.8]).log
    assert axis_from_toml("alpha", "0.1:1:2:log").log


def test_a_file_that_is_not_toml_is_refused(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text("[grid\nalpha = [")
    with pytest.raises(InvalidParameter, match=r"^grid file: .*valid TOML"):
        load_grid_toml(path)
