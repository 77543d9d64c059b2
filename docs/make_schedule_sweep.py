"""Issue 20's sweep: random 3-link planar arms, fixed against scheduled gains (hic sweep planar3).

    python docs/make_schedule_sweep.py            # 1200 cells, about 10 minutes on two cores

The same as the command line::

    hic sweep planar3 --grid arm_seed=0:29:30 --grid path=0,1 \\
        --grid environment_stiffness=1e4:1e6:5:log --grid law=model_based,dob \\
        --grid gains=fixed,scheduled --out build/sweep_schedule

Every cell is one random arm (link masses U(0.2, 5) kg, lengths U(0.1, 0.5) m,
:mod:`hic.apps.sweep.random_arms`) landing on a floor at λ_d = 15 N and sliding
10 cm along it (path 0 outwards on a shallow floor, path 1 inwards on a deep
one), 500 Hz, posture held, with the issue's fixed gains (B_fd of
``force_damping_for_ratio(1.0, 0.8, k_e, W_nn at the start pose)``) or
``ScheduledGains(k_e)`` (:mod:`hic.apps.sweep.planar3`). It writes

- ``docs/sweep_schedule.csv``: one row per cell, sorted by cell;
- ``docs/sweep_schedule.png``: the hold rate of scheduled gains in the
  feasible cells, the fixed gains' losses by warning, and the map of the
  cells over W_nn and k_e (:mod:`hic.apps.sweep.schedule_figure`);

and prints the two targets' counts. The sweep's directory
(``build/sweep_schedule``) lets a rerun resume; delete it to recompute.
Needs ``pip install 'hic[sweep,plot]'``.
"""

from __future__ import annotations

import argparse
from pathlib import Path

from hic.apps.sweep import sweep
from hic.apps.sweep.planar3 import Planar3Base
from hic.apps.sweep.schedule_figure import plot_schedule_sweep, schedule_agreement

DOCS = Path(__file__).resolve().parent
ARMS = 30  # random arms, seeds 0..ARMS-1
STIFFNESS = "1e4:1e6:5:log"  # k_e [N/m]: 1e4, 3.2e4, 1e5, 3.2e5, 1e6


def grid(arms: int) -> list[str]:
    """The sweep's axes (the last varies fastest)."""
    return [
        f"arm_seed=0:{arms - 1}:{arms}" if arms > 1 else "arm_seed=0",
        "path=0,1",
        f"environment_stiffness={STIFFNESS}",
        "law=model_based,dob",
        "gains=fixed,scheduled",
    ]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--arms", type=int, default=ARMS, help="random arms (seeds 0..N-1)")
    parser.add_argument("--out", type=Path, default=DOCS.parent / "build" / "sweep_schedule")
    parser.add_argument("--csv", type=Path, default=DOCS / "sweep_schedule.csv")
    parser.add_argument("--figure", type=Path, default=DOCS / "sweep_schedule.png")
    parser.add_argument("--workers", type=int, default=None, help="LocalCluster workers (cores)")
    parser.add_argument("--serial", action="store_true", help="run in this process")
    parser.add_argument("--duration", type=float, default=3.0, help="simulated time per cell [s]")
    args = parser.parse_args()

    import pyarrow.csv

    base = Planar3Base(duration_s=args.duration)
    result = sweep(
        base,
        grid(args.arms),
        args.out,
        scheduler="serial" if args.serial else None,
        workers=args.workers,
        progress=True,
    )
    print(
        f"{result.cells} cells ({result.ran} run, {result.skipped} resumed) in "
        f"{result.wall_time_s:.0f} s on {result.workers} worker(s): {result.counts}"
    )
    args.csv.parent.mkdir(parents=True, exist_ok=True)
    pyarrow.csv.write_csv(result.table, args.csv)
    print(f"wrote {args.csv}")
    print(f"wrote {plot_schedule_sweep(result.table, args.figure, base)}")
    for line in schedule_agreement(result.table, base).lines():
        print(line)


if __name__ == "__main__":
    main()
