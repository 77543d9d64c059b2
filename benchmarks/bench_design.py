"""Milliseconds per B_fd design (no assertions; prints the median and spread).

``force_damping_for_ratio`` at the paper's point (ζ = 1, α = 0.8,
k_e = 1e5 N/m, W_nn of the paper's arm) and ``design_force_damping`` over
ranges (k_e 1e4-3e5 N/m × W_nn 0.5-3 kg, below the Nyquist wall), for both
laws, repeated round by round in one process. A design runs once per
controller (or once per gain table), not per tick; the figure says what a
user waits for at construction. (It replaces a timed test.)

    python benchmarks/bench_design.py [--rounds 15]
"""

from __future__ import annotations

import argparse
import time
import warnings

import numpy as np

from hic.control.gains import force_damping_for_ratio
from hic.control.stability import design_force_damping

PAPER_INERTIA = 0.369  # W_nn of the paper's arm at its contact [kg]
PERIOD = 1.0 / 500.0  # the paper's control period [s]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=15)
    args = parser.parse_args()
    cases = {
        "point, model-based": lambda: force_damping_for_ratio(1.0, 0.8, 1e5, PAPER_INERTIA),
        "point, DOB": lambda: force_damping_for_ratio(1.0, 0.8, 1e5, PAPER_INERTIA, law="dob"),
        "ranges, model-based": lambda: design_force_damping(
            0.7, 0.8, (1e4, 3e5), (0.5, 3.0), PERIOD
        ),
        "ranges, DOB": lambda: design_force_damping(
            0.7, 0.8, (1e4, 3e5), (0.5, 3.0), PERIOD, law="dob"
        ),
    }
    samples: dict[str, list[float]] = {name: [] for name in cases}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # an unreachable ζ warns; the time is what counts here
        for _ in range(args.rounds):
            for name, design in cases.items():
                start = time.perf_counter()
                design()
                samples[name].append(1e3 * (time.perf_counter() - start))
    for name, values in samples.items():
        p25, p50, p75 = np.percentile(values, [25, 50, 75])
        print(f"{name:22s} {p50:8.2f} ms  [{p25:.2f}-{p75:.2f}]")


if __name__ == "__main__":
    main()
