"""Per-call cost of estimating the surface online (issue 23; no assertions).

``controller.compute(q, v, force, reference)`` on inputs recorded from each
case's real closed loop in contact and sliding (hic's plant:
:func:`hic.apps.bench.recording.record_inputs`), for two candidates on both
backends:

1. ``known``: the controller exactly as the case's run builds it (the baseline);
2. ``estimated``: the same controller given ``hic.EstimatedSurface`` of the
   true surface's tangent plane at the path's centre (10°, 1 cm of stated
   uncertainty, anchored there), so that the step also runs the estimate,
   its gate and the local sphere's normal every tick.

Each controller is driven through every recorded tick in order before it is
timed (its estimate is then the run's). Then, as ``hic bench`` does
(:func:`hic.apps.bench.timing.interleave_groups`), every round times one
block of ``calls`` calls of every candidate on both backends of every case,
in orders that rotate each round, on this thread's CPU time. The table gives
the median µs per call with its interquartile range and the ratio to
``known`` on the same backend (median and IQR of the per-round ratios).

    python benchmarks/bench_surface_estimate.py [--rounds 15] [--calls 400] [--json PATH]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import warnings
from pathlib import Path

import numpy as np

import hic
from hic.apps.bench.case import BenchCase, rebuild_controller
from hic.apps.bench.cases import build_cases, select_cases
from hic.apps.bench.recording import RecordedInputs, record_inputs
from hic.apps.bench.report import MachineInfo
from hic.apps.bench.timing import Spread, interleave_groups, step_block
from hic.apps.surface_error import RoughSurface, SurfaceError
from hic.trajectory import LineTrajectory

CANDIDATES = ("known", "estimated")
HEADER = "| candidate | native µs/call [IQR] | ratio [IQR] | python µs/call [IQR] | ratio [IQR] |"
BACKENDS = ("native", "python")
DEFAULT_CASES = (
    "ideal-model-based",
    "panda_sphere_circle/model-based",
    "ur5_tilted_plane/model-based",
)
"""The paper's arm (m = 2), the Panda on its sphere (m = 3), the UR5 (m = 6)."""


def _estimated(
    base: hic.HybridImpedanceController, recorded: RecordedInputs, backend: str
) -> hic.HybridImpedanceController:
    """``base`` given an EstimatedSurface of its surface's tangent plane along the recording."""
    k = base.translation_dimension
    points = [np.asarray(t.reference.position, dtype=float)[:k] for t in recorded.window]
    path = LineTrajectory(points[0], points[-1], 1.0)
    rough = RoughSurface.of(base.surface, path, SurfaceError(), k)
    surface = hic.EstimatedSurface(rough.prior, 10.0 + rough.spread_deg, 0.01, anchor=rough.pivot)
    return rebuild_controller(base, surface=surface, backend=backend)


def _drive(controller: hic.HybridImpedanceController, recorded: RecordedInputs) -> None:
    for tick in recorded.ticks:
        controller.compute(tick.q, tick.v, tick.force, tick.reference)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--calls", type=int, default=400)
    parser.add_argument("--cases", nargs="+", default=list(DEFAULT_CASES))
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--json", type=Path, default=None)
    args = parser.parse_args()

    cases: list[BenchCase] = build_cases(select_cases(args.cases))
    groups, recordings = {}, {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for case in cases:
            print(f"{case.name}: recording the closed loop", flush=True)
            recorded = record_inputs(case, args.calls)
            recordings[case.name] = recorded
            group = {}
            for backend in BACKENDS:
                known = case.make_controller(backend)
                estimated = _estimated(known, recorded, backend)
                for name, controller in (("known", known), ("estimated", estimated)):
                    if controller.backend != backend:
                        raise RuntimeError(f"{case.name}/{name}: got {controller.backend}")
                    _drive(controller, recorded)
                    group[f"{backend}/{name}"] = step_block(controller, recorded.window)
            groups[case.name] = group
        print(f"timing {args.rounds} rounds x {args.calls} calls, interleaved (CPU time)")
        samples = interleave_groups(groups, args.rounds, args.seed, "cpu")
    machine = MachineInfo.current()
    report: dict[str, object] = {
        "machine": dataclasses.asdict(machine),
        "load_average": os.getloadavg(),
        "cases": {},
    }
    for case in cases:
        print(f"\n## {case.name}: {len(recordings[case.name].window)} calls in contact\n")
        print(HEADER)
        print("|---|---|---|---|---|")
        figures: dict[str, object] = {}
        for name in CANDIDATES:
            cells = []
            for backend in BACKENDS:
                mine = samples[case.name][f"{backend}/{name}"]
                base = samples[case.name][f"{backend}/known"]
                spread = Spread.of(mine)
                ratio = Spread.of(list(np.asarray(mine) / np.asarray(base)))
                cells += [spread.format(1), ratio.format(3)]
                figures[f"{backend}/{name}"] = {
                    "median_us": spread.median,
                    "p25_us": spread.p25,
                    "p75_us": spread.p75,
                    "ratio_median": ratio.median,
                    "samples_us": mine,
                }
            print(f"| {name} | " + " | ".join(cells) + " |")
        report["cases"][case.name] = figures  # type: ignore[index]
    if args.json is not None:
        args.json.write_text(json.dumps(report, indent=1) + "\n")
        print(f"\nwrote {args.json}")


if __name__ == "__main__":
    main()
