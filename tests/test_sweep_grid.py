"""The grid of hic sweep: axis specs, TOML, and the parameter mapping."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hic.apps.scenarios import Scenario
from hic.apps.study import Case, StudyConfig
from hic.apps.sweep.grid import Axis, Grid, cell_key, load_grid_toml, make_grid, parse_axis
from hic.apps.sweep.parameters import PARAMETERS, get_parameter
from hic.exceptions import InvalidParameter
from hic.sim.sensing import SensorFaults

RTOL = 1e-12


def test_list_linear_and_log_axes():
    assert parse_axis("environment_stiffness=1e3,1e4,1e5").values == (1e3, 1e4, 1e5)
    np.testing.assert_allclose(
        parse_axis("alpha=0.2:1.0:5").values, [0.2, 0.4, 0.6, 0.8, 1.0], rtol=RTOL
    )
    axis = parse_axis("environment_stiffness=1e3:1e6:4:log")
    assert axis.log
    np.testing.assert_allclose(axis.values, [1e3, 1e4, 1e5, 1e6], rtol=RTOL)
    assert parse_axis("law=model_based,dob").values == ("model_based", "dob")
    assert parse_axis("force_delay_ticks=0,1,2").values == (0, 1, 2)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("stiffness=1,2", "parameter of a paper base"),
        ("alpha", "NAME=SPEC"),
        ("alpha=0.2:1.0:0", "COUNT"),
        ("alpha=-1:1:3:log", "log spacing"),
        ("alpha=a,b", "grid alpha"),
        ("law=pid", "law"),
        ("force_delay_ticks=0.5", "force_delay_ticks"),
        ("alpha=1,1", "distinct"),
    ],
)
def test_bad_axes_name_the_axis(text, match):
    with pytest.raises(InvalidParameter, match=match):
        parse_axis(text)


def test_scenario_base_refuses_paper_only_parameters():
    with pytest.raises(InvalidParameter, match="damping_force"):
        parse_axis("damping_force=100,200", "scenario")  # scenarios design B_fd (sweep ζ)
    assert parse_axis("control_rate_hz=500,1000", "scenario").values == (500.0, 1000.0)


def test_toml_grid(tmp_path):
    path = tmp_path / "grid.toml"
    path.write_text(
        '[grid]\nenvironment_stiffness = "1e3:1e5:3:log"\nalpha = [0.4, 0.8]\n'
        "mass_scale = {start = 0.5, stop = 1.0, count = 2}\n"
    )
    grid = load_grid_toml(path)
    assert grid.names == ("environment_stiffness", "alpha", "mass_scale")
    assert grid.size == 12
    assert make_grid(["environment_stiffness=1e3:1e5:3:log"]).axes[0] == grid.axes[0]
    (tmp_path / "empty.toml").write_text("x = 1\n")
    with pytest.raises(InvalidParameter, match="grid"):
        load_grid_toml(tmp_path / "empty.toml")


def test_cells_are_the_product_last_axis_fastest():
    grid = Grid((Axis("alpha", (0.4, 0.8)), Axis("law", ("model_based", "dob"))))
    cells = list(grid.cells())
    assert cells[1] == {"alpha": 0.4, "law": "dob"}
    assert len({cell_key(c) for c in cells}) == 4
    assert cell_key({"law": "dob", "alpha": 0.4}) == cell_key(cells[1])
    with pytest.raises(InvalidParameter, match="each parameter"):
        Grid((Axis("alpha", (0.4,)), Axis("alpha", (0.8,))))


def _fields(cls):
    return {f.name for f in dataclasses.fields(cls)}


TARGET_FIELDS = {
    "config": _fields(StudyConfig),
    "scenario": _fields(Scenario),
    "case": _fields(Case),
    "faults": _fields(SensorFaults),
    # run_scenario keywords, and the surface error that the cell turns into its
    # controller_surface (hic.apps.scenarios.rough_surface_settings)
    "run": {
        "substeps",
        "duration_s",
        "plant",
        "friction",
        "surface_tilt_deg",
        "surface_offset_mm",
        "surface_mode",
    },
}


@pytest.mark.parametrize("name", sorted(PARAMETERS))
def test_every_target_is_a_real_field(name):
    parameter = PARAMETERS[name]
    for kind in ("paper", "scenario"):
        target = parameter.target(kind)
        if target is not None:
            part, field = target
            assert field in TARGET_FIELDS[part], (name, kind, target)
            assert get_parameter(name, kind) is parameter
