"""Run a sweep: every cell one task on Dask (or in this process), results as they finish.

:func:`sweep` starts a ``distributed.LocalCluster`` on this machine's cores
(one single-threaded worker process per core) unless given the address of an
existing Dask scheduler (``dask scheduler`` / ``dask worker``, or a cluster
manager's), where the same sweep runs unchanged; the workers must be able to
``import hic`` (the same version as here). At most a few tasks per worker
thread are in flight at once, so that a sweep of a million cells neither
floods the scheduler nor holds every future in memory. A task lost with its
worker is run again by the scheduler; a cell whose run raises becomes a
``failed`` row (:func:`hic.apps.sweep.cells.run_cell`) and the sweep goes on.
"""

from __future__ import annotations

import hashlib
import os
import sys
import time
from collections import Counter
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hic.apps.scenarios import Scenario
from hic.apps.study import StudyConfig
from hic.apps.sweep.bases import Base, OutcomeRule, make_base
from hic.apps.sweep.cells import run_cell
from hic.apps.sweep.grid import Axis, Grid, Value, cell_key, make_grid
from hic.apps.sweep.results import ResultStore
from hic.exceptions import InvalidParameter, MissingDependency

TASKS_PER_THREAD = 4
"""Tasks in flight per worker thread of the cluster."""

SERIAL = "serial"
"""The ``scheduler`` that runs every cell in this process, one after the other, without Dask."""


@dataclass(frozen=True)
class SweepResult:
    """What a sweep did.

    Attributes:
        directory: Where the table is (:mod:`hic.apps.sweep.results`).
        table: Every finished cell of the directory, a ``pyarrow.Table`` sorted by cell.
        cells: Cells of the grid.
        ran: Cells run by this call.
        skipped: Cells found finished in the directory and not run again.
        counts: Rows of the table per outcome.
        wall_time_s: Time this call took [s].
        workers: Worker threads the cells ran on (1 for ``"serial"``).
    """

    directory: Path
    table: Any
    cells: int
    ran: int
    skipped: int
    counts: dict[str, int]
    wall_time_s: float
    workers: int

    @property
    def cells_per_second(self) -> float:
        """Cells run per second of wall time (0 if none ran)."""
        return self.ran / self.wall_time_s if self.ran and self.wall_time_s > 0.0 else 0.0


def _dask() -> Any:
    try:
        import distributed
    except ImportError as err:
        raise MissingDependency("dask[distributed]", "sweep") from err
    return distributed


def base_token(base: Base) -> str:
    """A hash of the base's content (the workers' cache key of prepared scenarios)."""
    import cloudpickle

    return hashlib.sha1(cloudpickle.dumps(base)).hexdigest()


def _as_grid(grid: Grid | Sequence[str | Axis] | Mapping[str, Sequence[Value]], kind: str) -> Grid:
    if isinstance(grid, Grid):
        return grid
    if isinstance(grid, Mapping):
        return Grid(tuple(Axis(name, tuple(values)) for name, values in grid.items()))
    return make_grid(grid, kind)


def _progress(total: int, enabled: bool) -> Any:
    from tqdm import tqdm

    return tqdm(total=total, unit="cell", file=sys.stderr, disable=not enabled, smoothing=0.1)


def _serial(tasks: Iterator[tuple[int, str, dict[str, Value]]], run: Any) -> Iterator[Any]:
    for cell, key, values in tasks:
        yield cell, key, values, run(values)


def _on_dask(
    client: Any, tasks: Iterator[tuple[int, str, dict[str, Value]]], run: Any, token: str
) -> Iterator[Any]:
    """Submit the cells, a window at a time; yield ``(cell, key, values, row)`` as they finish."""
    distributed = _dask()
    threads = max(1, sum(client.nthreads().values()))
    window = TASKS_PER_THREAD * threads
    pending = distributed.as_completed()
    meta: dict[str, tuple[int, str, dict[str, Value]]] = {}

    def submit() -> bool:
        for cell, key, values in tasks:
            future = client.submit(run, values, key=f"hic-cell-{token[:10]}-{key}", retries=2)
            meta[future.key] = (cell, key, values)
            pending.add(future)
            return True
        return False

    for _ in range(window):
        if not submit():
            break
    for future in pending:
        cell, key, values = meta.pop(future.key)
        try:
            row = future.result()
        except Exception as err:  # e.g. KilledWorker: the task killed every worker it ran on
            row = {"outcome": "failed", "error": f"{type(err).__name__}: {err}"}
        future.release()
        submit()
        yield cell, key, values, row


def sweep(
    base: str | Base | Scenario | StudyConfig,
    grid: Grid | Sequence[str | Axis] | Mapping[str, Sequence[Value]],
    out: str | Path,
    *,
    scheduler: str | None = None,
    workers: int | None = None,
    rule: OutcomeRule | None = None,
    simulate_refused: bool = True,
    progress: bool | None = None,
) -> SweepResult:
    """Run every cell of ``grid`` on ``base``; write the table under ``out`` as cells finish.

    Cells already in ``out`` (a sweep of the same base and parameters) are
    skipped, so a sweep interrupted, crashed or short of a worker resumes
    when run again.

    Args:
        base: ``"paper"``, ``"planar3"``, a scenario's name, a Scenario, a StudyConfig, or a
            :class:`~hic.apps.sweep.bases.PaperBase` / :class:`~hic.apps.sweep.bases.ScenarioBase`
            / :class:`~hic.apps.sweep.planar3.Planar3Base`.
        grid: A :class:`~hic.apps.sweep.grid.Grid`, axes (``"NAME=SPEC"`` strings or
            :class:`~hic.apps.sweep.grid.Axis`), or ``{name: values}``.
        out: The sweep's directory.
        scheduler: None: a LocalCluster on this machine; ``"tcp://HOST:PORT"``:
            an existing Dask scheduler; ``"serial"``: this process, no Dask.
        workers: Worker processes of the LocalCluster (default: the cores).
        rule: How runs are classified (:class:`~hic.apps.sweep.bases.OutcomeRule`).
        simulate_refused: Simulate the cells :mod:`hic.control.stability` refuses too.
        progress: Show a progress bar (default: when stderr is a terminal).

    Returns:
        The table and counts.

    Raises:
        InvalidParameter: On a bad grid (a planar3 base checks every value
            first), or an ``out`` holding another sweep.
        MissingDependency: Without the ``sweep`` extra (dask[distributed], pyarrow).
    """
    started = time.perf_counter()
    base = make_base(base)
    grid = _as_grid(grid, base.kind)
    check = getattr(base, "check_values", None)
    if check is not None:  # a base that can tell a bad value before any cell runs
        check({axis.name: axis.values for axis in grid.axes})
    if workers is not None and (isinstance(workers, bool) or workers < 1):
        raise InvalidParameter("workers", "an integer >= 1", repr(workers))
    if scheduler != SERIAL:
        _dask()
    store = ResultStore(out, grid, base.describe())
    tasks = (
        (cell, key, values)
        for cell, values in enumerate(grid.cells())
        if (key := cell_key(values)) not in store.finished
    )
    todo = grid.size - store.reindex(cell_key(values) for values in grid.cells())
    token = base_token(base)

    def run(values: dict[str, Value]) -> dict[str, Any]:
        return run_cell(base, values, rule=rule, simulate_refused=simulate_refused, token=token)

    cluster = client = None
    threads = 1
    bar = _progress(todo, sys.stderr.isatty() if progress is None else progress)
    failed = ran = 0
    try:
        if scheduler == SERIAL or todo == 0:
            finished = _serial(tasks, run)
        else:
            distributed = _dask()
            if scheduler is None:
                cluster = distributed.LocalCluster(
                    n_workers=workers or os.cpu_count() or 1,
                    threads_per_worker=1,
                    processes=True,
                    dashboard_address=None,
                )
                client = distributed.Client(cluster)
            else:
                client = distributed.Client(scheduler)
            threads = max(1, sum(client.nthreads().values()))
            finished = _on_dask(client, tasks, run, token)
        for cell, key, values, row in finished:
            store.add({"cell": cell, "key": key, **values, **row})
            ran += 1
            failed += row.get("outcome") == "failed"
            bar.set_postfix(failed=failed, refresh=False)
            bar.update(1)
    finally:
        bar.close()
        store.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    table = store.table()
    return SweepResult(
        directory=store.directory,
        table=table,
        cells=grid.size,
        ran=ran,
        skipped=grid.size - todo,
        counts=dict(Counter(table.column("outcome").to_pylist())),
        wall_time_s=time.perf_counter() - started,
        workers=threads,
    )


__all__ = ["SERIAL", "TASKS_PER_THREAD", "SweepResult", "base_token", "sweep"]
