"""The results of a sweep on disk: one row per cell, CSV as cells finish, Parquet too.

A sweep's directory holds:

- ``sweep.json``: the base and the grid, to recognise the same sweep when
  it is run again;
- ``cells.csv``: one row per finished cell, appended and flushed as each
  cell finishes (the record a rerun resumes from: finished cells are
  skipped; a row cut short by a crash is dropped);
- ``cells.parquet``: the same table (pyarrow), rewritten every
  :data:`PARQUET_EVERY_S` and when the sweep ends, sorted by cell.

Columns: ``cell`` (index in the grid), ``key`` (:func:`hic.apps.sweep.grid.cell_key`),
the swept parameters, then :data:`COLUMNS`, then the base kind's own
(:data:`KIND_COLUMNS`).
"""

from __future__ import annotations

import csv
import io
import json
import math
import os
import time
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from hic.apps.sweep.grid import Grid
from hic.apps.sweep.parameters import PARAMETERS
from hic.apps.sweep.planar3 import PLANAR3_COLUMNS
from hic.exceptions import InvalidParameter, MissingDependency

PARQUET_EVERY_S = 10.0
"""Shortest interval between two rewrites of ``cells.parquet`` during a sweep [s]."""

COLUMNS: dict[str, str] = {
    "outcome": "string",
    "predicted_stable": "bool",
    "refusal": "string",
    "spectral_radius": "double",
    "margin": "double",
    "normal_inertia": "double",
    "damping_force_used": "double",
    "first_contact_time_s": "double",
    "peak_force_n": "double",
    "steady_force_error_n": "double",
    "steady_force_rms_error_n": "double",
    "impact_speed_m_s": "double",
    "contact_losses": "int64",
    "contact_switches": "int64",
    "false_contact_ticks": "int64",
    "force_held_ticks": "int64",
    "max_tangential_error_contact_m": "double",
    "rms_tracking_error_free_m": "double",
    "peak_torque_nm": "double",
    "saturated": "bool",
    "wall_time_s": "double",
    "worker": "string",
    "error": "string",
}
"""The columns after the parameters, with their Arrow types: the outcome
(:data:`hic.apps.sweep.bases.OUTCOMES`), the prediction of :mod:`hic.control.stability`
(refusal text, spectral radius and margin 1 − ρ of the contact mode, W_nn [kg]
and the B_fd used [N s/m]), every :class:`~hic.logs.metrics.RunMetrics` field
(``peak_torque_nm``: the largest over the joints [N m]), the cell's wall
time [s], the worker (``host:pid``) and the error text of a failed cell."""

KIND_COLUMNS: dict[str, dict[str, str]] = {"planar3": PLANAR3_COLUMNS}
"""Columns after :data:`COLUMNS` by base kind (:data:`hic.apps.sweep.planar3.PLANAR3_COLUMNS`)."""

_KINDS = {"float": "double", "int": "int64", "str": "string"}


def _arrow() -> Any:
    try:
        import pyarrow
        import pyarrow.csv
        import pyarrow.parquet
    except ImportError as err:
        raise MissingDependency("pyarrow", "sweep") from err
    return pyarrow


def schema(grid: Grid, base_kind: str = "paper") -> Any:
    """The Arrow schema of a sweep's table over ``grid`` on a base of ``base_kind``."""
    pa = _arrow()
    types = {"cell": "int64", "key": "string"}
    types.update({name: _KINDS[PARAMETERS[name].kind] for name in grid.names})
    types.update(COLUMNS)
    types.update(KIND_COLUMNS.get(base_kind, {}))
    return pa.schema([(name, pa.type_for_alias(kind)) for name, kind in types.items()])


def _text(value: object) -> str:
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value)  # round-trips exactly
    return " | ".join(str(value).splitlines())  # one line per row


class ResultStore:
    """The table of a sweep in its directory (see the module docstring).

    Args:
        directory: The sweep's directory (created).
        grid: The grid; a directory of an earlier sweep must have swept the same parameters.
        base: The base's JSON form; it must match the earlier sweep's.

    Raises:
        InvalidParameter: Naming ``out``, if the directory holds another sweep.
        MissingDependency: If pyarrow is not installed.
    """

    def __init__(self, directory: str | Path, grid: Grid, base: dict[str, Any]) -> None:
        self._pa = _arrow()
        self.directory = Path(directory)
        self.directory.mkdir(parents=True, exist_ok=True)
        self.schema = schema(grid, str(base.get("kind", "paper")))
        self.names = list(self.schema.names)
        self.csv_path = self.directory / "cells.csv"
        self.parquet_path = self.directory / "cells.parquet"
        self._check_sweep(grid, base)
        self.rows = self._read_csv()
        self.finished = {str(row["key"]) for row in self.rows}
        new = not self.csv_path.exists() or self.csv_path.stat().st_size == 0
        self._stream = open(self.csv_path, "a", newline="", encoding="utf-8")
        self._writer = csv.writer(self._stream)
        if new:
            self._writer.writerow(self.names)
            self._stream.flush()
        self._parquet_time = time.monotonic()

    def _check_sweep(self, grid: Grid, base: dict[str, Any]) -> None:
        path = self.directory / "sweep.json"
        axes = {axis.name: list(axis.values) for axis in grid.axes}
        if path.exists():
            earlier = json.loads(path.read_text())
            if earlier.get("base") != base or sorted(earlier.get("axes", {})) != sorted(axes):
                raise InvalidParameter(
                    "out",
                    "a new directory, or one of a sweep of the same base over the same parameters",
                    f"{self.directory} (holds a sweep of {earlier.get('base', {}).get('kind')} "
                    f"over {sorted(earlier.get('axes', {}))})",
                )
        path.write_text(json.dumps({"base": base, "axes": axes}, indent=2, default=repr) + "\n")

    def _read_csv(self) -> list[dict[str, Any]]:
        """Rows already finished; a last row cut short by a crash is dropped."""
        if not self.csv_path.exists():
            return []
        data = self.csv_path.read_bytes()
        if data and not data.endswith(b"\n"):
            data = data[: data.rfind(b"\n") + 1]
            self.csv_path.write_bytes(data)
        if data.count(b"\n") <= 1:
            return []
        header = data[: data.find(b"\n")].decode().strip().split(",")
        if header != self.names:
            raise InvalidParameter("out", f"cells.csv with columns {self.names}", str(header))
        pa = self._pa
        options = pa.csv.ConvertOptions(
            column_types=self.schema,
            strings_can_be_null=True,
            null_values=[""],
            true_values=["true"],
            false_values=["false"],
        )
        table = pa.csv.read_csv(io.BytesIO(data), convert_options=options)
        rows: dict[str, dict[str, Any]] = {}
        for row in table.to_pylist():
            rows.setdefault(str(row["key"]), row)  # the first record of a cell wins
        return list(rows.values())

    def reindex(self, keys: Iterable[str]) -> int:
        """Number the finished cells by the current grid's ``keys``; return how many are in it.

        A cell finished by an earlier sweep over other values of the same
        parameters, and not in this grid, keeps its row with ``cell`` null.
        """
        index = {}
        for cell, key in enumerate(keys):
            if key in self.finished:
                index[key] = cell
        for row in self.rows:
            row["cell"] = index.get(str(row["key"]))
        return len(index)

    def add(self, row: dict[str, Any]) -> None:
        """Record one finished cell (CSV now, Parquet at the next rewrite)."""
        record = {name: row.get(name) for name in self.names}
        self._writer.writerow([_text(record[name]) for name in self.names])
        self._stream.flush()
        self.rows.append(record)
        self.finished.add(str(record["key"]))
        if time.monotonic() - self._parquet_time >= PARQUET_EVERY_S:
            self.write_parquet()

    def table(self) -> Any:
        """Every finished cell as a ``pyarrow.Table``, sorted by cell."""
        rows = sorted(self.rows, key=lambda row: (row["cell"] is None, row["cell"] or 0))
        return self._pa.Table.from_pylist(rows, schema=self.schema)

    def write_parquet(self) -> Path:
        """Rewrite ``cells.parquet`` (atomically) from every finished cell."""
        started = time.monotonic()
        partial = self.parquet_path.with_name(f".{self.parquet_path.name}.{os.getpid()}.tmp")
        self._pa.parquet.write_table(self.table(), partial)
        os.replace(partial, self.parquet_path)
        # Large tables take long to write: never spend more than 1/5 of the time on it.
        self._parquet_time = time.monotonic() + 4.0 * (time.monotonic() - started)
        return self.parquet_path

    def close(self) -> None:
        """Write the Parquet file and close the CSV."""
        self.write_parquet()
        self._stream.close()


def load_results(directory: str | Path) -> Any:
    """The table of a sweep's directory (``cells.parquet``) as a ``pyarrow.Table``.

    Raises:
        MissingDependency: If pyarrow is not installed.
        OSError: If the directory holds no results.
    """
    pa = _arrow()
    return pa.parquet.read_table(Path(directory) / "cells.parquet")


__all__ = ["COLUMNS", "KIND_COLUMNS", "PARQUET_EVERY_S", "ResultStore", "load_results", "schema"]
