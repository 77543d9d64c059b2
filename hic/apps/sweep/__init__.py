"""Robustness maps: a base run swept over a grid of its parameters (``hic sweep``).

``hic.apps.sweep.sweep(base, grid, out)`` runs every cell of the grid on Dask (a
LocalCluster on this machine by default, or an existing cluster) and writes
one row per cell under ``out``; after ``import hic.apps.sweep`` the module itself
is callable, ``hic.apps.sweep(base, grid, out)``. Needs the ``sweep`` extra
(``pip install 'hic[sweep]'``: dask[distributed], pyarrow); the figures need
``hic[plot]``. Importing this package imports neither.
"""

import sys
import types
from typing import Any

from hic.apps.sweep.bases import (
    OUTCOMES,
    PAPER_SUBSTEPS,
    SCENARIO_SUBSTEPS,
    OutcomeRule,
    PaperBase,
    ScenarioBase,
    make_base,
)
from hic.apps.sweep.cells import run_cell
from hic.apps.sweep.figures import agreement, plot_agreement, plot_heat_map, plot_heat_maps
from hic.apps.sweep.grid import Axis, Grid, load_grid_toml, make_grid, parse_axis
from hic.apps.sweep.parameters import PARAMETERS, Parameter
from hic.apps.sweep.planar3 import Planar3Base
from hic.apps.sweep.results import COLUMNS, load_results
from hic.apps.sweep.runner import SERIAL, SweepResult, sweep
from hic.apps.sweep.schedule_figure import plot_schedule_sweep, schedule_agreement


class _CallableModule(types.ModuleType):
    """Lets ``hic.apps.sweep(...)`` call :func:`hic.apps.sweep.runner.sweep`."""

    def __call__(self, *args: Any, **kwargs: Any) -> SweepResult:
        return sweep(*args, **kwargs)


sys.modules[__name__].__class__ = _CallableModule

__all__ = [
    "COLUMNS",
    "OUTCOMES",
    "PAPER_SUBSTEPS",
    "PARAMETERS",
    "SCENARIO_SUBSTEPS",
    "SERIAL",
    "Axis",
    "Grid",
    "OutcomeRule",
    "PaperBase",
    "Parameter",
    "Planar3Base",
    "ScenarioBase",
    "SweepResult",
    "agreement",
    "load_grid_toml",
    "load_results",
    "make_base",
    "make_grid",
    "parse_axis",
    "plot_agreement",
    "plot_heat_map",
    "plot_heat_maps",
    "plot_schedule_sweep",
    "run_cell",
    "schedule_agreement",
    "sweep",
]
