"""``hic sweep``: a robustness map of a base run over a grid of its parameters.

    hic sweep paper --grid environment_stiffness=1e3:1e6:4:log --grid alpha=0.2:1.0:5 --out DIR
    hic sweep panda_sphere_circle --grid-file grid.toml --out DIR --scheduler tcp://HOST:8786
    hic sweep planar3 --grid arm_seed=0:39:40 --grid path=0,1 --grid law=model_based,dob \
        --grid environment_stiffness=1e4:1e6:3:log --grid gains=fixed,scheduled --out DIR

Every cell is one Dask task (:mod:`hic.apps.sweep.runner`); the table goes to
``DIR/cells.csv`` and ``DIR/cells.parquet`` as cells finish, the heat maps
and the agreement figure to ``DIR`` at the end (for ``planar3``, random
3-link planar arms with fixed against scheduled gains, ``DIR/schedule.png``
and issue 20's counts instead: :mod:`hic.apps.sweep.schedule_figure`).
Running the same command again skips the finished cells.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from hic.exceptions import InvalidParameter, MissingDependency

if TYPE_CHECKING:
    from hic.apps.sweep.grid import Grid


def add_sweep_parser(commands: argparse._SubParsersAction) -> None:
    """Register the ``sweep`` sub-command on ``commands``."""
    parser = commands.add_parser(
        "sweep",
        help="robustness map: a run swept over a grid of its parameters, on Dask",
        description="Run a base (the paper's study, a scenario of 'hic list', or 'planar3': "
        "random 3-link planar arms, fixed against scheduled gains) at every cell "
        "of a grid of its parameters, each cell one task on Dask: a LocalCluster on this "
        "machine's cores by default, or an existing cluster with --scheduler. Each cell is "
        "predicted by hic.control.stability and simulated with the plant's default integration "
        "(RK4, 4 steps per tick, more for a stiff wall; sweep 'substeps' to change it). One row "
        "per cell goes to DIR/cells.csv and DIR/cells.parquet as cells finish; a rerun with the "
        "same --out skips finished cells. Needs pip install 'hic[sweep]' (figures: 'hic[plot]').",
    )
    add = parser.add_argument
    add("base", help="'paper', 'planar3' or a scenario name (hic list)")
    add(
        "--grid",
        action="append",
        default=[],
        metavar="NAME=SPEC",
        help="a swept parameter: a list 1e3,1e4,1e5, or START:STOP:COUNT (linear), or "
        "START:STOP:COUNT:log; repeat for more axes (see --list-parameters)",
    )
    add("--grid-file", type=Path, default=None, metavar="FILE", help="axes from a TOML [grid]")
    add("--out", type=Path, default=None, metavar="DIR", help="the sweep's directory")
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--scheduler",
        default=None,
        metavar="tcp://HOST:PORT",
        help="run on this Dask scheduler (its workers must import hic) instead of a LocalCluster",
    )
    where.add_argument(
        "--serial", action="store_true", help="run in this process, one cell after the other"
    )
    add("--workers", type=int, default=None, help="LocalCluster worker processes (default: cores)")
    add("--law", choices=("model_based", "dob"), default="dob", help="the base's law (dob)")
    add("--mass-scale", type=float, default=None, help="the base's nominal mass scale")
    add(
        "--skip-refused",
        action="store_true",
        help="do not simulate cells hic.control.stability refuses (outcome 'refused')",
    )
    add("--metric", default=None, help="also draw heat maps of this column (e.g. margin)")
    add("--no-figures", action="store_true", help="write the table only")
    add("--quiet", action="store_true", help="no progress bar")
    add("--list-parameters", action="store_true", help="list the sweepable parameters and exit")


def _list_parameters() -> int:
    from hic.apps.sweep.parameters import PARAMETERS

    print("parameter               unit    paper  scenario planar3")
    for name, parameter in PARAMETERS.items():
        kinds = ("paper", "scenario", "planar3")
        marks = ["yes" if parameter.target(kind) else "—" for kind in kinds]
        print(f"{name:23s} {parameter.unit:7s} {marks[0]:6s} {marks[1]:8s} {marks[2]}")
    return 0


def run_sweep_command(args: argparse.Namespace) -> int:
    """Run ``hic sweep``: 0 when every cell is recorded, 130 if interrupted (rerun resumes)."""
    if args.list_parameters:
        return _list_parameters()
    try:
        import distributed  # noqa: F401
        import pyarrow  # noqa: F401
    except ImportError as err:
        raise MissingDependency(err.name or "dask[distributed]", "sweep") from err
    from hic.apps.sweep.bases import PaperBase, ScenarioBase, make_base
    from hic.apps.sweep.grid import Grid, load_grid_toml, make_grid
    from hic.apps.sweep.planar3 import Planar3Base
    from hic.apps.sweep.runner import SERIAL, sweep

    if args.out is None:
        raise InvalidParameter("--out", "a directory for the results", "nothing")
    base = make_base(args.base)
    if isinstance(base, PaperBase):
        scale = base.mass_scale if args.mass_scale is None else args.mass_scale
        base = PaperBase(base.config, args.law, scale)
    elif isinstance(base, ScenarioBase):
        base = ScenarioBase(base.scenario, args.law, args.mass_scale)
    elif isinstance(base, Planar3Base):
        base = Planar3Base(law=args.law)
    axes = list(make_grid(args.grid, base.kind).axes)
    if args.grid_file is not None:
        axes += load_grid_toml(args.grid_file, base.kind).axes
    if not axes:
        raise InvalidParameter("--grid", "at least one NAME=SPEC (or --grid-file)", "none")
    grid = Grid(tuple(axes))
    if args.workers is not None and args.workers < 1:
        raise InvalidParameter("--workers", "an integer >= 1", repr(args.workers))
    print(f"hic sweep {args.base}: {grid.size} cells over {', '.join(grid.names)} -> {args.out}")
    try:
        result = sweep(
            base,
            grid,
            args.out,
            scheduler=SERIAL if args.serial else args.scheduler,
            workers=args.workers,
            simulate_refused=not args.skip_refused,
            progress=False if args.quiet else None,
        )
    except KeyboardInterrupt:
        print(
            f"hic: interrupted; the finished cells are in {args.out}: run the same command "
            "again to resume",
            file=sys.stderr,
        )
        return 130
    counts = ", ".join(f"{k} {v}" for k, v in sorted(result.counts.items()))
    print(
        f"  ran {result.ran} cells ({result.skipped} already done) in {result.wall_time_s:.1f} s "
        f"on {result.workers} worker thread(s): {counts}"
    )
    print(f"wrote {result.directory / 'cells.csv'}")
    print(f"wrote {result.directory / 'cells.parquet'}")
    if isinstance(base, Planar3Base):
        _schedule_summary(result.table, base, result.directory, not args.no_figures)
    elif not args.no_figures:
        _figures(result.table, grid, result.directory, args.metric)
    return 0


def _schedule_summary(table: Any, base: Any, directory: Path, figure: bool) -> None:
    from hic.apps.sweep.schedule_figure import plot_schedule_sweep, schedule_agreement

    for line in schedule_agreement(table, base).lines():
        print(f"  {line}")
    if not figure:
        return
    try:
        path = plot_schedule_sweep(table, directory / "schedule.png", base)
    except MissingDependency as err:
        print(f"hic: no figures: {err}", file=sys.stderr)
        return
    print(f"wrote {path}")


def _figures(table: Any, grid: Grid, directory: Path, metric: str | None) -> None:
    from hic.apps.sweep.figures import plot_agreement, plot_heat_maps

    try:
        paths = plot_heat_maps(table, grid, directory)
        if metric is not None:
            paths += plot_heat_maps(table, grid, directory, metric=metric)
        paths.append(plot_agreement(table, grid, directory / "agreement.png"))
    except MissingDependency as err:
        print(f"hic: no figures: {err}", file=sys.stderr)
        return
    for path in paths:
        print(f"wrote {path}")


__all__ = ["add_sweep_parser", "run_sweep_command"]
