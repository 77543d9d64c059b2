"""hic sweep on a LocalCluster and in one process: same table, resume, interrupt, extras."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from hic.apps.cli import main
from hic.apps.study import StudyConfig
from hic.apps.sweep import PaperBase, load_results, make_grid, sweep
from hic.exceptions import InvalidParameter

BASE = PaperBase(StudyConfig(substeps=10, duration_s=2.6))
GRID = ["environment_stiffness=1e4,1e5,1e6", "alpha=0.4,1.0"]
CLI_GRID = [
    "--grid",
    "environment_stiffness=1e4:1e6:3:log",
    "--grid",
    "alpha=0.4,1.0",
    "--grid",
    "substeps=10",
    "--grid",
    "duration_s=2.6",
]
VARYING = ("wall_time_s", "worker")
TIMEOUT_S = 60.0


def comparable(table):
    """The table without the columns that differ between runs (time, worker)."""
    return table.drop_columns(list(VARYING)).to_pylist()


def csv_keys(directory: Path) -> list[str]:
    with open(directory / "cells.csv", newline="") as stream:
        return [row["key"] for row in csv.DictReader(stream)]


@pytest.fixture(scope="module")
def serial_table(tmp_path_factory):
    return sweep(BASE, GRID, tmp_path_factory.mktemp("serial"), scheduler="serial").table


def test_local_cluster_gives_the_serial_table(serial_table, tmp_path):
    result = sweep(BASE, GRID, tmp_path, workers=2, progress=False)
    assert result.ran == 6 and result.skipped == 0 and result.workers == 2
    assert comparable(result.table) == comparable(serial_table)
    assert comparable(load_results(tmp_path)) == comparable(serial_table)
    assert sorted(csv_keys(tmp_path)) == sorted(serial_table.column("key").to_pylist())
    assert len({row["worker"] for row in result.table.to_pylist()}) == 2
    outcomes = {
        (r["environment_stiffness"], r["alpha"]): r["outcome"] for r in result.table.to_pylist()
    }
    assert outcomes[(1e5, 0.4)] == "settled"


def test_rerun_skips_finished_cells_and_extends_a_grid(serial_table, tmp_path):
    first = sweep(BASE, [*GRID[:1], "alpha=0.4"], tmp_path, scheduler="serial")
    assert first.ran == 3
    again = sweep(BASE, GRID, tmp_path, scheduler="serial")
    assert (again.ran, again.skipped) == (3, 3)
    assert len(csv_keys(tmp_path)) == 6
    assert comparable(again.table) == comparable(serial_table)


def test_a_directory_of_another_sweep_is_refused(tmp_path):
    sweep(BASE, ["alpha=0.8"], tmp_path, scheduler="serial")
    with pytest.raises(InvalidParameter, match="out"):
        sweep(
            PaperBase(BASE.config, law="model_based"), ["alpha=0.8"], tmp_path, scheduler="serial"
        )
    with pytest.raises(InvalidParameter, match="out"):
        sweep(BASE, ["mass_scale=0.8"], tmp_path, scheduler="serial")


def test_a_failed_cell_does_not_stop_the_sweep(tmp_path):
    result = sweep(BASE, ["q_cutoff_hz=60,400"], tmp_path, scheduler="serial")
    rows = {row["q_cutoff_hz"]: row for row in result.table.to_pylist()}
    assert rows[400.0]["outcome"] == "failed" and "Nyquist" in rows[400.0]["error"]
    assert rows[60.0]["outcome"] == "settled"


INTERRUPT_AFTER = 2
"""Cells recorded before the interrupted run gets its Ctrl-C."""
INTERRUPTING_CLI = """
import signal, sys
from hic.apps.cli import main
from hic.apps.sweep.results import ResultStore

after = int(sys.argv[1])
add = ResultStore.add

def add_then_interrupt(self, row):
    add(self, row)
    if len(self.rows) == after:  # a known cell, not a moment: Ctrl-C right after it is recorded
        signal.raise_signal(signal.SIGINT)

ResultStore.add = add_then_interrupt
sys.exit(main(sys.argv[2:]))
"""
"""The CLI in a process whose sweep gets SIGINT as soon as ``after`` cells are in its table."""


def test_cli_interrupted_then_resumed(tmp_path):
    # Deterministic: the SIGINT is raised by the CLI process itself right after its
    # INTERRUPT_AFTER-th cell is recorded (signal.raise_signal runs the handler at once),
    # not sent by this test after watching the file for a while.
    out = tmp_path / "sweep"
    arguments = [
        "sweep",
        "paper",
        *CLI_GRID,
        "--out",
        str(out),
        "--workers",
        "2",
        "--no-figures",
        "--quiet",
    ]
    interrupted = subprocess.run(
        [sys.executable, "-c", INTERRUPTING_CLI, str(INTERRUPT_AFTER), *arguments],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=False,
    )
    assert interrupted.returncode == 130, interrupted.stderr
    assert "resume" in interrupted.stderr
    done = len(csv_keys(out))
    assert done == INTERRUPT_AFTER
    assert (
        load_results(out).num_rows == INTERRUPT_AFTER
    )  # the Parquet file is written on the way out
    rerun = subprocess.run(
        [sys.executable, "-m", "hic", *arguments],
        capture_output=True,
        text=True,
        timeout=TIMEOUT_S,
        check=False,
    )
    assert rerun.returncode == 0, rerun.stderr
    assert f"ran {6 - done} cells ({done} already done)" in rerun.stdout
    keys = csv_keys(out)
    assert len(keys) == len(set(keys)) == 6
    assert load_results(out).num_rows == 6


def test_cli_without_the_extra_names_it(monkeypatch, capsys, tmp_path):
    monkeypatch.setitem(sys.modules, "distributed", None)
    assert main(["sweep", "paper", "--grid", "alpha=0.8", "--out", str(tmp_path)]) == 2
    assert "pip install 'hic[sweep]'" in capsys.readouterr().err


def test_cli_writes_table_and_figures(tmp_path):
    pytest.importorskip("matplotlib")
    code = main(
        [
            "sweep",
            "paper",
            *CLI_GRID,
            "--out",
            str(tmp_path),
            "--serial",
            "--quiet",
            "--metric",
            "margin",
        ]
    )
    assert code == 0
    for name in (
        "cells.csv",
        "cells.parquet",
        "agreement.png",
        "map_environment_stiffness__alpha.png",
        "map_environment_stiffness__alpha__margin.png",
    ):
        assert (tmp_path / name).stat().st_size > 0, name


def test_grid_objects_and_mappings_are_accepted(tmp_path):
    grid = make_grid(["alpha=0.8"])
    assert sweep(BASE, grid, tmp_path / "a", scheduler="serial").ran == 1
    assert sweep(BASE, {"alpha": [0.8]}, tmp_path / "b", scheduler="serial").ran == 1
    assert os.path.exists(tmp_path / "b" / "sweep.json")
