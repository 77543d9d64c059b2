"""hic sweep through --scheduler on a real dask scheduler and two workers, one killed mid-sweep.

Everything binds to 127.0.0.1 on free ports; every wait is bounded; the
processes started here are killed (by their own id) however the test ends.
"""

from __future__ import annotations

import csv
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

pytest.importorskip("distributed")
pytest.importorskip("pyarrow")

from hic.apps.study import StudyConfig
from hic.apps.sweep import PaperBase, sweep

BASE = PaperBase(StudyConfig(substeps=10, duration_s=2.6))
GRID = ["environment_stiffness=1e4,1e5,1e6", "alpha=0.4,0.7,1.0"]
CELLS = 9
START_TIMEOUT_S = 40.0
SWEEP_TIMEOUT_S = 60.0


def free_port() -> int:
    with socket.socket() as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


def csv_rows(directory: Path) -> list[dict[str, str]]:
    path = directory / "cells.csv"
    if not path.exists():
        return []
    with open(path, newline="") as stream:
        return list(csv.DictReader(stream))


def wait_for(condition, timeout_s: float, what: str) -> None:
    deadline = time.monotonic() + timeout_s
    while not condition():
        if time.monotonic() > deadline:
            raise TimeoutError(what)
        time.sleep(0.05)


def start(args: list[str], log: Path) -> subprocess.Popen:
    with open(log, "w") as stream:
        return subprocess.Popen([sys.executable, "-m", *args], stdout=stream, stderr=stream)


@pytest.fixture
def cluster(tmp_path):
    """A dask scheduler and two dask workers (no nanny) on 127.0.0.1; yields (address, workers)."""
    from distributed import Client

    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    processes: list[subprocess.Popen] = []
    try:
        processes.append(
            start(
                [
                    "distributed.cli.dask_scheduler",
                    "--host",
                    "127.0.0.1",
                    "--port",
                    str(port),
                    "--no-dashboard",
                ],
                tmp_path / "scheduler.log",
            )
        )
        workers = [
            start(
                [
                    "distributed.cli.dask_worker",
                    address,
                    "--host",
                    "127.0.0.1",
                    "--no-nanny",
                    "--nthreads",
                    "1",
                    "--no-dashboard",
                    "--name",
                    f"w{i}",
                ],
                tmp_path / f"worker{i}.log",
            )
            for i in range(2)
        ]
        processes += workers
        with Client(address, timeout=START_TIMEOUT_S) as client:
            client.wait_for_workers(2, timeout=START_TIMEOUT_S)
        yield address, workers
    finally:
        for process in reversed(processes):
            if process.poll() is None:
                process.send_signal(signal.SIGTERM)
        for process in processes:
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=10)


def test_a_worker_killed_mid_sweep_loses_no_cell(cluster, tmp_path):
    address, workers = cluster
    out = tmp_path / "sweep"
    outcome: dict[str, object] = {}

    def run() -> None:
        try:
            outcome["result"] = sweep(BASE, GRID, out, scheduler=address, progress=False)
        except BaseException as err:  # reported below
            outcome["error"] = err

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    wait_for(lambda: len(csv_rows(out)) >= 1, START_TIMEOUT_S, "no cell finished")
    workers[0].kill()  # SIGKILL: its tasks in flight are lost with it
    workers[0].wait(timeout=10)
    done_at_kill = len(csv_rows(out))
    thread.join(SWEEP_TIMEOUT_S)
    assert not thread.is_alive(), "the sweep did not finish"
    assert "error" not in outcome, outcome.get("error")
    result = outcome["result"]
    keys = [row["key"] for row in csv_rows(out)]
    assert len(keys) == len(set(keys)) == CELLS  # every cell, exactly once
    assert result.table.num_rows == CELLS
    assert "failed" not in result.counts
    assert result.ran == CELLS
    assert done_at_kill < CELLS  # the kill came mid-sweep
    after = {row["worker"] for row in csv_rows(out)[done_at_kill:]}
    assert len(after) == 1  # the rest ran on the surviving worker


def test_the_cluster_gives_the_one_process_table(cluster, tmp_path):
    address, _ = cluster
    on_cluster = sweep(BASE, GRID[:1], tmp_path / "cluster", scheduler=address, progress=False)
    serial = sweep(BASE, GRID[:1], tmp_path / "serial", scheduler="serial")
    varying = ["wall_time_s", "worker"]
    assert (
        on_cluster.table.drop_columns(varying).to_pylist()
        == serial.table.drop_columns(varying).to_pylist()
    )
    assert len({row["worker"] for row in on_cluster.table.to_pylist()}) == 2
