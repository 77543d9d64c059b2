"""hic.apps.sweep.grid: each refusal in full words, the edges of a range, the TOML forms.

The messages are checked whole (``argument: expected ..., got ...``): the
axis named, what was expected and what was given, so that a dropped or
swapped argument fails. Ranges are checked at the ends of COUNT's interval,
values at the edges of their forms (blanks, empty items, ``LOG``).
"""

from __future__ import annotations

import hashlib
import json
import re
import sys
from pathlib import Path

import numpy as np
import pytest

from hic.apps.sweep.grid import (
    MAX_AXIS_COUNT,
    Axis,
    Grid,
    axis_from_toml,
    cell_key,
    load_grid_toml,
    make_grid,
    parse_axis,
)
from hic.exceptions import InvalidParameter, MissingDependency

RTOL = 1e-12
"""Relative tolerance on spaced values (numpy's geomspace and linspace)."""


def refused(argument: str, expected: str, got: str):
    """``pytest.raises`` of the whole message of an InvalidParameter."""
    message = f"{argument}: expected {expected}, got {got}"
    return pytest.raises(InvalidParameter, match="^" + re.escape(message) + "$")


# --------------------------------------------------------------------- Axis
def test_an_axis_needs_a_value():
    with refused("grid alpha", "at least one value", "none") as info:
        Axis("alpha", ())
    assert info.value.argument == "grid alpha"


def test_an_axis_needs_distinct_values():
    with refused("grid alpha", "distinct values", "(0.5, 0.25, 0.5)"):
        Axis("alpha", (0.5, 0.25, 0.5))
    assert Axis("alpha", (0.5,)).log is False


# ------------------------------------------------------------------ numbers
def test_a_value_that_is_not_a_number():
    with refused("grid alpha", "a number", "'x'") as info:
        parse_axis("alpha=0.5,x")
    assert isinstance(info.value.__cause__, ValueError)
    with refused("grid alpha", "a number", "'a'"):
        parse_axis("alpha=a:1:3")


@pytest.mark.parametrize("text", ["inf", "nan", "-inf"])
def test_a_value_that_is_not_finite(text):
    with refused("grid alpha", "a finite number", repr(text)):
        parse_axis(f"alpha=0.5,{text}")
    with refused("grid alpha", "a finite number", repr(text)):
        parse_axis(f"alpha=0.5:{text}:3")


# -------------------------------------------------------------------- ranges
@pytest.mark.parametrize("count", ["0", "-1", "2.5", str(MAX_AXIS_COUNT + 1)])
def test_a_count_outside_its_interval_or_not_whole(count):
    with refused("grid alpha", f"a whole COUNT in [1, {MAX_AXIS_COUNT}]", repr(float(count))):
        parse_axis(f"alpha=0.2:1.0:{count}")


def test_the_ends_of_counts_interval_are_allowed():
    assert MAX_AXIS_COUNT == 100_000
    assert parse_axis("alpha=0.5:1.0:1").values == (0.5,)
    axis = parse_axis(f"alpha=0:1:{MAX_AXIS_COUNT}")
    assert len(axis.values) == MAX_AXIS_COUNT
    assert (axis.values[0], axis.values[-1]) == (0.0, 1.0)
    assert parse_axis("alpha=0.2:1.0:2.0").values == (0.2, 1.0)  # 2.0 is whole


@pytest.mark.parametrize(
    ("start", "stop"), [("0", "1"), ("1", "0"), ("-1", "1"), ("1", "-1"), ("0", "0")]
)
def test_log_spacing_needs_positive_ends(start, stop):
    with refused("grid alpha", "START, STOP > 0 for log spacing", f"{float(start)}:{float(stop)}"):
        parse_axis(f"alpha={start}:{stop}:3:log")


def test_linear_and_log_ranges_hold_floats_end_to_end():
    axis = parse_axis("alpha=1:0.5:3")
    assert axis.values == (1.0, 0.75, 0.5)
    assert all(type(v) is float for v in axis.values)
    assert axis.log is False
    axis = parse_axis("environment_stiffness=1e5:1e3:3:log")
    np.testing.assert_allclose(axis.values, [1e5, 1e4, 1e3], rtol=RTOL)
    assert axis.log is True


# ---------------------------------------------------------------- parse_axis
@pytest.mark.parametrize("text", ["alpha", "alpha=", "alpha=  ", "=0.5", "", "alpha 0.5"])
def test_an_axis_without_name_and_spec(text):
    if text == "=0.5":  # a spec without a name: the unknown parameter ''
        with pytest.raises(InvalidParameter, match=r"^grid: expected a parameter .*got ''$"):
            parse_axis(text)
        return
    with refused("grid", "NAME=SPEC, e.g. alpha=0.2:1.0:5", repr(text)):
        parse_axis(text)


def test_blanks_around_the_name_the_spec_and_the_items_are_ignored():
    axis = parse_axis("  alpha =  0.2 : 1.0 : 5 : LOG ")
    assert axis.name == "alpha"
    assert axis.log is True
    np.testing.assert_allclose(axis.values, np.geomspace(0.2, 1.0, 5), rtol=RTOL)
    assert parse_axis(" alpha = 0.5 , 0.75 ,, ").values == (0.5, 0.75)
    assert parse_axis("law= dob ,model_based").values == ("dob", "model_based")


@pytest.mark.parametrize("suffix", ["lin", "logs", ""])
def test_a_fourth_part_other_than_log(suffix):
    with refused("grid alpha", "START:STOP:COUNT[:log]", repr(f"0.2:1.0:3:{suffix}")):
        parse_axis(f"alpha=0.2:1.0:3:{suffix}")


def test_two_or_five_parts_are_a_list_of_one_item():
    with refused("grid alpha", "a number", "'0.2:1.0'"):
        parse_axis("alpha=0.2:1.0")
    with refused("grid alpha", "a number", "'0.2:1.0:3:log:x'"):
        parse_axis("alpha=0.2:1.0:3:log:x")


def test_a_string_parameter_takes_colons_as_part_of_a_value():
    with pytest.raises(InvalidParameter, match="law"):
        parse_axis("law=model_based:dob:3")
    axis = parse_axis("plant=hic,mujoco")
    assert axis.values == ("hic", "mujoco")
    assert axis.log is False


def test_integer_parameters_take_ranges_and_lists():
    axis = parse_axis("force_delay_ticks=0:4:5")
    assert axis.values == (0, 1, 2, 3, 4)
    assert all(type(v) is int for v in axis.values)
    axis = parse_axis("seed=3,1")
    assert axis.values == (3, 1)
    assert all(type(v) is int for v in axis.values)


def test_the_base_kind_is_passed_on():
    with pytest.raises(InvalidParameter, match=r"scenario base.*'damping_force'"):
        parse_axis("damping_force=100,200", "scenario")
    with pytest.raises(InvalidParameter, match=r"scenario base.*'damping_force'"):
        make_grid(["damping_force=100,200"], "scenario")
    with pytest.raises(InvalidParameter, match=r"scenario base.*'damping_force'"):
        axis_from_toml("damping_force", "100,200", "scenario")
    with pytest.raises(InvalidParameter, match=r"scenario base.*'damping_force'"):
        axis_from_toml("damping_force", [100, 200], "scenario")
    assert make_grid(["damping_force=100,200"]).axes[0].values == (100.0, 200.0)


# ------------------------------------------------------------- axis_from_toml
def test_a_toml_string_is_a_spec():
    assert axis_from_toml("alpha", "0.2:1.0:5") == parse_axis("alpha=0.2:1.0:5")
    assert axis_from_toml("alpha", "0.5,0.75").values == (0.5, 0.75)


def test_a_toml_list():
    axis = axis_from_toml("force_delay_ticks", [0, 2])
    assert axis == Axis("force_delay_ticks", (0, 2), False)
    assert all(type(v) is int for v in axis.values)
    axis = axis_from_toml("alpha", [1, 2])
    assert axis.values == (1.0, 2.0) and all(type(v) is float for v in axis.values)


def test_a_toml_table():
    axis = axis_from_toml("alpha", {"start": 1, "stop": 0.5, "count": 3})
    assert axis == Axis("alpha", (1.0, 0.75, 0.5), False)
    axis = axis_from_toml("alpha", {"start": 0.1, "stop": 10, "count": 3, "log": True})
    assert axis.log is True
    np.testing.assert_allclose(axis.values, [0.1, 1.0, 10.0], rtol=RTOL)
    axis = axis_from_toml("force_delay_ticks", {"start": 0, "stop": 2, "count": 3})
    assert axis.values == (0, 1, 2) and all(type(v) is int for v in axis.values)
    with refused("grid alpha", f"a whole COUNT in [1, {MAX_AXIS_COUNT}]", "0"):
        axis_from_toml("alpha", {"start": 0.1, "stop": 1.0, "count": 0})
    with refused("grid alpha", "START, STOP > 0 for log spacing", "0.0:1.0"):
        axis_from_toml("alpha", {"start": 0, "stop": 1, "count": 3, "log": True})


EXPECTED_FORMS = "a list, 'START:STOP:COUNT[:log]' or {start, stop, count, log}"


@pytest.mark.parametrize(
    "value",
    [
        {"start": 0.1, "stop": 1.0},
        {"stop": 1.0, "count": 3},
        {"start": 1, "count": 3},
        0.5,
        None,
        (0.1, 0.2),
    ],
)
def test_other_toml_values_are_refused(value):
    with refused("grid alpha", EXPECTED_FORMS, repr(value)):
        axis_from_toml("alpha", value)


# ---------------------------------------------------------------------- Grid
def test_a_grid_has_names_size_and_cells():
    grid = Grid((Axis("alpha", (0.4, 0.8, 1.0)), Axis("law", ("model_based", "dob"))))
    assert grid.names == ("alpha", "law")
    assert grid.size == 6
    cells = list(grid.cells())
    assert len(cells) == 6
    assert cells[0] == {"alpha": 0.4, "law": "model_based"}
    assert cells[5] == {"alpha": 1.0, "law": "dob"}
    assert grid.axis("law") is grid.axes[1]
    assert grid.axis("alpha") is grid.axes[0]
    assert Grid(()).size == 1


def test_a_parameter_not_swept_is_refused_listing_those_that_are():
    grid = Grid((Axis("alpha", (0.4,)), Axis("law", ("dob",))))
    with refused("axis", "one of ['alpha', 'law']", "'mass_scale'"):
        grid.axis("mass_scale")


def test_a_parameter_on_two_axes():
    with refused("grid", "each parameter on one axis only", "['alpha', 'law', 'alpha']"):
        Grid((Axis("alpha", (0.4,)), Axis("law", ("dob",)), Axis("alpha", (0.8,))))


def test_make_grid_takes_axes_and_specs():
    axis = Axis("law", ("dob",))
    grid = make_grid([axis, "alpha=0.5,1"])
    assert grid.axes[0] is axis
    assert grid.axes[1] == Axis("alpha", (0.5, 1.0))


# ------------------------------------------------------------ load_grid_toml
def test_a_file_that_is_not_toml(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text("[grid\nalpha = [1]\n")
    with pytest.raises(InvalidParameter, match=r"^grid file: expected valid TOML, got ") as info:
        load_grid_toml(path)
    assert str(path) in str(info.value)
    assert info.value.__cause__ is not None


@pytest.mark.parametrize("body", ["x = 1\n", "grid = 1\n", "[grid]\n", "grid = [1]\n"])
def test_a_file_without_a_grid_table(tmp_path, body):
    path = tmp_path / "grid.toml"
    path.write_text(body)
    with refused("grid file", "a [grid] table of NAME = values", str(path)):
        load_grid_toml(path)


def test_a_grid_file_in_order_with_its_base_kind(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text('[grid]\nlaw = ["dob"]\nalpha = "0.5:1:2"\n')
    grid = load_grid_toml(str(path))
    assert grid == Grid((Axis("law", ("dob",)), Axis("alpha", (0.5, 1.0))))
    path.write_text("[grid]\ndamping_force = [100, 200]\n")
    with pytest.raises(InvalidParameter, match="scenario base"):
        load_grid_toml(path, "scenario")
    assert load_grid_toml(Path(path)).names == ("damping_force",)


def test_a_missing_file_is_an_os_error(tmp_path):
    with pytest.raises(OSError):
        load_grid_toml(tmp_path / "missing.toml")


# ------------------------------------------------------------------- cell_key
def test_the_cell_key_is_the_sha1_of_the_sorted_json():
    values = {"law": "dob", "alpha": 0.4}
    text = '{"alpha": 0.4, "law": "dob"}'
    assert cell_key(values) == hashlib.sha1(text.encode()).hexdigest()[:16]
    assert cell_key(values) == "80a06c2b81deffb3"
    assert len(cell_key({"alpha": 1.0})) == 16
    assert cell_key({"alpha": 0.4}) != cell_key({"alpha": 0.8})


def test_a_value_json_cannot_hold_is_keyed_by_its_repr():
    key = cell_key({"where": Path("a")})
    text = json.dumps({"where": repr(Path("a"))}, sort_keys=True)
    assert key == hashlib.sha1(text.encode()).hexdigest()[:16]


# ------------------------------------------------------- Python 3.10's tomli
def test_before_python_3_11_without_tomli_the_sweep_extra_is_named(tmp_path, monkeypatch):
    path = tmp_path / "grid.toml"
    path.write_text("[grid]\nalpha = [0.5]\n")
    monkeypatch.setitem(sys.modules, "tomli", None)  # not installed: import fails
    with monkeypatch.context() as patch:
        patch.setattr(sys, "version_info", (3, 10, 14, "final", 0))
        with pytest.raises(MissingDependency) as info:
            load_grid_toml(path)
    assert (info.value.package, info.value.extra) == ("tomli", "sweep")
    assert str(info.value) == (
        "tomli is required for this; install it with: pip install 'hic[sweep]'"
    )
    assert isinstance(info.value.__cause__, ImportError)
    with monkeypatch.context() as patch:  # 3.11.0 itself has tomllib
        patch.setattr(sys, "version_info", (3, 11, 0, "final", 0))
        grid = load_grid_toml(path)
    assert grid.names == ("alpha",)
