"""Figures of the README's "Robustness maps" section, from hic sweep.

    python docs/make_sweep_figures.py      # about three minutes on two cores

1. The paper's DOB law over k_e × nominal mass scale (2-link arm, 20 plant
   substeps per 2 ms tick): ``docs/sweep_paper_dob_map.png``,
   ``docs/sweep_paper_dob_agreement.png`` and ``docs/sweep_paper_dob.csv``
   (the sweep's own directory, ``docs/sweep_paper_dob/``, is not committed).
2. The Panda on the sphere (DOB, 0.7x model, 10 substeps) over k_e × force
   noise σ: ``docs/sweep_panda_sphere_map.png``, ``_agreement.png`` and ``.csv``.
3. The benchmark: cells per second of one grid run in one process and on a
   LocalCluster of this machine's cores; ``docs/sweep_benchmark.png`` and
   ``docs/sweep_benchmark.json`` with the sizing of a 10⁶-cell sweep.

Each sweep resumes from its directory; delete it to recompute.
Needs ``pip install 'hic[sweep,plot]'``.
"""

from __future__ import annotations

import json
import os
import shutil
import statistics
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt

from hic.apps.sweep import PaperBase, load_results, make_grid, plot_agreement, plot_heat_map, sweep

DOCS = Path(__file__).resolve().parent
PAPER_GRID = ["environment_stiffness=1e4:1e7:7:log", "mass_scale=0.25,0.5,1.0,2.0,3.0,4.0"]
PANDA_GRID = ["environment_stiffness=3e4:1e6:6:log", "force_noise=0,0.5,1,2,4"]
BENCH_GRID = ["environment_stiffness=1e4:1e6:8:log", "alpha=0.4,0.6,0.8,1.0,1.2,1.4"]
CELLS = 1_000_000


def robustness_map(name: str, base, axes: list[str], title: str) -> dict[str, int]:
    kind = "paper" if isinstance(base, PaperBase) else "scenario"
    grid = make_grid(axes, kind)
    directory = DOCS / name
    result = sweep(base, grid, directory, progress=True)
    x, y = grid.names
    plot_heat_map(result.table, grid, x, y, DOCS / f"{name}_map.png", title=title)
    plot_agreement(result.table, grid, directory / "agreement.png")
    shutil.copy(directory / "cells.csv", DOCS / f"{name}.csv")
    shutil.copy(directory / "agreement.png", DOCS / f"{name}_agreement.png")
    print(name, result.counts)
    return result.counts


def benchmark() -> dict[str, object]:
    scratch = DOCS / ".sweep_benchmark"
    shutil.rmtree(scratch, ignore_errors=True)
    base = PaperBase()
    serial = sweep(base, BENCH_GRID, scratch / "serial", scheduler="serial", progress=False)
    cores = os.cpu_count() or 1
    cluster = sweep(base, BENCH_GRID, scratch / "cluster", workers=cores, progress=False)
    cost = statistics.median(load_results(scratch / "serial").column("wall_time_s").to_pylist())
    shutil.rmtree(scratch)
    speedup = cluster.cells_per_second / serial.cells_per_second
    # 10^6 cells on W single-core workers at the measured per-core cost and efficiency.
    efficiency = speedup / cores
    sizing = {str(w): CELLS * cost / (w * min(1.0, efficiency)) / 3600.0 for w in (64, 256, 1024)}
    ideal = {str(w): CELLS * cost / w / 3600.0 for w in (64, 256, 1024)}
    report = {
        "cells": serial.ran,
        "cores": cores,
        "serial_cells_per_s": serial.cells_per_second,
        "cluster_cells_per_s": cluster.cells_per_second,
        "cluster_wall_time_s": cluster.wall_time_s,
        "serial_wall_time_s": serial.wall_time_s,
        "speedup": speedup,
        "median_cell_s": cost,
        "core_hours_for_1e6_cells": CELLS * cost / 3600.0,
        "parallel_efficiency": efficiency,
        "load_average_1min_at_end": os.getloadavg()[0],
        "hours_for_1e6_cells_by_workers_ideal": ideal,
        "hours_for_1e6_cells_by_workers_at_measured_efficiency": sizing,
    }
    figure, (left, right) = plt.subplots(1, 2, figsize=(10, 3.6))
    left.bar(
        ["1 process", f"LocalCluster\n{cores} workers"],
        [serial.cells_per_second, cluster.cells_per_second],
        color=["tab:grey", "tab:blue"],
    )
    left.set_ylabel("cells per second")
    left.set_title(f"{serial.ran} paper cells (20 substeps): speed-up {speedup:.2f}x", fontsize=9)
    workers = [16, 64, 256, 1024, 4096]
    right.loglog(workers, [CELLS * cost / w / 3600 for w in workers], "o-", label="ideal")
    right.loglog(
        workers,
        [CELLS * cost / (w * min(1.0, efficiency)) / 3600 for w in workers],
        "s--",
        label=f"at the efficiency measured here ({efficiency:.0%})",
    )
    right.legend(fontsize=8)
    right.set_xlabel("single-core workers")
    right.set_ylabel("hours")
    right.set_title(f"10⁶ cells at {cost:.2f} s per cell per core", fontsize=9)
    right.grid(True, which="both", alpha=0.3)
    figure.tight_layout()
    figure.savefig(DOCS / "sweep_benchmark.png", dpi=110)
    plt.close(figure)
    (DOCS / "sweep_benchmark.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))
    return report


def main() -> None:
    robustness_map(
        "sweep_paper_dob",
        PaperBase(law="dob"),
        PAPER_GRID,
        "paper 2-link arm, DOB law: outcome over k_e × nominal mass scale (Ŵ/W)",
    )
    robustness_map(
        "sweep_panda_sphere",
        "panda_sphere_circle",
        PANDA_GRID,
        "Panda on the sphere, DOB (0.7x model): outcome over k_e × force noise σ",
    )
    benchmark()


if __name__ == "__main__":
    main()
