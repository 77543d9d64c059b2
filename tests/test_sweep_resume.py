"""hic.apps.sweep.results: a sweep resumed after ``cells.csv`` was cut in the middle of a row.

A crash can leave the last row half written. The rerun drops that row,
runs its cell again and appends after a complete line: every row of the
file then parses with every column, and every cell appears exactly once.
"""

from __future__ import annotations

import csv

import pytest

pytest.importorskip("pyarrow")

from hic.apps.study import StudyConfig
from hic.apps.sweep import PaperBase, load_results, make_grid, sweep
from hic.apps.sweep.results import ResultStore

BASE = PaperBase(StudyConfig(substeps=4, duration_s=0.2))
"""A cheap base: 0.2 s runs (the table, not the physics, is tested)."""
GRID = ["alpha=0.4,0.6,0.8,1.0"]
CELLS = 4


def _rows(directory):
    with open(directory / "cells.csv", newline="", encoding="utf-8") as stream:
        reader = csv.reader(stream)
        header = next(reader)
        return header, list(reader)


def _cut(directory, keep_bytes_of_last_row: int) -> str:
    """Cut cells.csv inside its last row, keeping that many of its bytes; return its key."""
    path = directory / "cells.csv"
    data = path.read_bytes()
    start = data.rstrip(b"\n").rfind(b"\n") + 1
    assert 0 < keep_bytes_of_last_row < len(data) - start - 1
    path.write_bytes(data[: start + keep_bytes_of_last_row])
    header = data[: data.find(b"\n")].decode().split(",")
    return data[start:].decode().split(",")[header.index("key")]


@pytest.mark.parametrize("keep", [5, 40, -2])
def test_a_resume_after_a_row_cut_short_appends_whole_rows_once(tmp_path, keep):
    first = sweep(BASE, GRID, tmp_path, scheduler="serial")
    assert first.ran == CELLS
    header, before = _rows(tmp_path)
    last_row_bytes = len((tmp_path / "cells.csv").read_bytes().rstrip(b"\n").split(b"\n")[-1])
    key = _cut(tmp_path, keep if keep > 0 else last_row_bytes + keep)
    again = sweep(BASE, GRID, tmp_path, scheduler="serial")
    assert (again.ran, again.skipped) == (1, CELLS - 1)
    header_after, rows = _rows(tmp_path)
    assert header_after == header
    assert all(len(row) == len(header) for row in rows)  # every row parses whole
    keys = [row[header.index("key")] for row in rows]
    assert len(keys) == len(set(keys)) == CELLS
    assert keys[-1] == key  # the cut cell was run again, and appended
    assert sorted(keys) == sorted(row[header.index("key")] for row in before)
    assert load_results(tmp_path).num_rows == CELLS
    assert again.table.num_rows == CELLS
    # A third run finds everything done, reading the appended rows back.
    third = sweep(BASE, GRID, tmp_path, scheduler="serial")
    assert (third.ran, third.skipped) == (0, CELLS)


def test_a_file_cut_inside_its_first_row_resumes_from_nothing(tmp_path):
    sweep(BASE, GRID[:1], tmp_path, scheduler="serial")
    path = tmp_path / "cells.csv"
    data = path.read_bytes()
    path.write_bytes(data[: data.find(b"\n") + 10])  # the header and 10 bytes of the first row
    again = sweep(BASE, GRID, tmp_path, scheduler="serial")
    assert again.ran == CELLS
    header, rows = _rows(tmp_path)
    assert len(rows) == CELLS and all(len(row) == len(header) for row in rows)


def test_the_store_reads_a_cut_file_without_its_partial_row(tmp_path):
    result = sweep(BASE, GRID, tmp_path, scheduler="serial")
    key = _cut(tmp_path, 20)
    store = ResultStore(tmp_path, make_grid(GRID), BASE.describe())
    try:
        assert len(store.rows) == CELLS - 1
        assert key not in store.finished
        assert (tmp_path / "cells.csv").read_bytes().endswith(b"\n")
    finally:
        store.close()
    assert result.ran == CELLS
