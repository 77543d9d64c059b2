"""Per-call cost of issue 20's run-time check, scheduled gains and watchdog (no assertions).

``controller.compute(q, v, force, reference)`` on inputs recorded from each
case's real closed loop in contact and sliding (hic's plant, the ideal
sensor: :func:`hic.apps.bench.recording.record_inputs`), for five
candidates on both backends (``"native"``, ``"python"``):

1. ``no check``: ``stability_check=False``, the step before issue 20 (the baseline);
2. ``check``: the default (``stability_check=True``, fixed gains, no k_e):
   the controller exactly as the case's run builds it;
3. ``check + k_e``: the default with ``environment_stiffness=`` the plant's
   k_e, so that the force row is checked too;
4. ``scheduled``: ``hic.ScheduledGains(k_e)`` with the case's K_d, α and
   contact threshold (its dampings re-designed every tick from the table);
5. ``watchdog``: the default with ``watchdog=hic.WatchdogSettings()``.

Every other argument of candidates 1 and 3-5 is copied from a fresh
controller built as the run builds its own (:attr:`BenchCase.make_controller`).
Each controller is driven through every recorded tick in order before it is
timed, so that its state (contact detector, held tangent, DOB, watchdog
history) is the run's at the window. Then, as ``hic bench`` does
(:func:`hic.apps.bench.timing.interleave_groups`), every round times one
block of ``calls`` calls of every candidate on both backends of every case,
in orders that rotate each round, on this thread's CPU time. The table gives
the median µs per call over the rounds with its interquartile range, and the
ratio to candidate 1 on the same backend (median of the per-round ratios,
with their IQR).

Candidates 1-3 (and 5, whose reaction ``"warn"`` changes no torque) must give
bit-identical torques on the recorded inputs: the check only reads W(q).
The script prints that comparison, and each candidate's torque against the
run's.

    python benchmarks/bench_gain_check.py [--rounds 15] [--calls 400] [--json PATH]
"""

from __future__ import annotations

import argparse
import json
import os
import time
import warnings
from dataclasses import dataclass

import numpy as np

import hic
from hic.apps.bench.case import BenchCase, rebuild_controller
from hic.apps.bench.cases import build_cases, select_cases
from hic.apps.bench.recording import RecordedInputs, record_inputs
from hic.apps.bench.report import MachineInfo
from hic.apps.bench.timing import Block, Spread, interleave_groups, step_block

CANDIDATES = ("no check", "check", "check + k_e", "scheduled", "watchdog")
"""The candidates, in table order; the first is the baseline of the ratios."""

SAME_TORQUE = ("check", "check + k_e", "watchdog")
"""Candidates whose torques must equal the baseline's bit for bit."""

BACKENDS = ("native", "python")

DEFAULT_CASES = (
    "ideal-model-based",
    "dob-model-error",
    "panda_sphere_circle/model-based",
    "ur5_tilted_plane/model-based",
)
"""The paper's ideal and DOB model-error cases; the sphere (m = 3) and the UR5 (m = 6)."""


def _controller(case: BenchCase, backend: str, candidate: str) -> hic.HybridImpedanceController:
    """A fresh controller of ``candidate``: the run's, with the candidate's options."""
    base = case.make_controller(backend)
    if candidate == "check":
        return base  # the default, exactly as the run builds it
    stiffness = case.environment.stiffness  # k_e of the plant [N/m]
    gains = base.gains
    options: dict[str, object] = {}
    if candidate == "no check":
        options["stability_check"] = False
    elif candidate == "check + k_e":
        options["environment_stiffness"] = stiffness
    elif candidate == "scheduled":
        gains = hic.ScheduledGains(
            stiffness,
            stiffness=gains.stiffness,
            alpha=gains.alpha,
            contact_threshold=gains.contact_threshold,
        )
    elif candidate == "watchdog":
        options["watchdog"] = hic.WatchdogSettings()
    else:
        raise ValueError(f"unknown candidate {candidate!r}; choose from {list(CANDIDATES)}")
    return rebuild_controller(base, gains=gains, backend=backend, **options)


@dataclass
class _Prepared:
    """One candidate on one backend of one case, driven to the run's state at the window."""

    controller: hic.HybridImpedanceController
    torques: np.ndarray  # every recorded tick's τ, shape (ticks, nv) [N m]
    built_warnings: list[str]  # categories of the warnings its construction gave
    run_warnings: list[str]  # those met while driving it through the recorded ticks
    block: Block


def _prepare(case: BenchCase, recorded: RecordedInputs, backend: str, candidate: str) -> _Prepared:
    """Build the candidate and feed it every recorded tick in order (untimed)."""
    with warnings.catch_warnings(record=True) as built:
        warnings.simplefilter("always")
        controller = _controller(case, backend, candidate)
    if controller.backend != backend:
        raise RuntimeError(f"{case.name}/{candidate}: asked {backend}, got {controller.backend}")
    with warnings.catch_warnings(record=True) as driven:
        warnings.simplefilter("always")
        compute = controller.compute
        torques = np.array(
            [compute(t.q, t.v, t.force, t.reference).tau for t in recorded.ticks], dtype=float
        )
    return _Prepared(
        controller,
        torques,
        [type(w.message).__name__ for w in built],
        [type(w.message).__name__ for w in driven],
        step_block(controller, recorded.window),
    )


def _torque_checks(
    recorded: RecordedInputs, prepared: dict[str, _Prepared], backend: str
) -> dict[str, dict[str, float | bool]]:
    """Each candidate's τ against the baseline's (every tick) and the run's (the window)."""
    baseline = prepared[f"{backend}/{CANDIDATES[0]}"].torques
    run = np.array([t.tau for t in recorded.window])
    start = recorded.window_start
    checks: dict[str, dict[str, float | bool]] = {}
    for candidate in CANDIDATES:
        torques = prepared[f"{backend}/{candidate}"].torques
        checks[candidate] = {
            "identical_to_baseline": bool(np.array_equal(torques, baseline)),
            "max_diff_baseline_nm": float(np.abs(torques - baseline).max()),
            "max_diff_run_nm": float(np.abs(torques[start:] - run).max()),
        }
    return checks


def _ratio_spread(samples: list[float], baseline: list[float]) -> Spread:
    """The spread of the per-round ratios ``samples / baseline``."""
    return Spread.of(list(np.asarray(samples) / np.asarray(baseline)))


def _say(line: str) -> None:
    print(line, flush=True)


@dataclass
class _Measured:
    """The recordings, the prepared candidates and their timing samples, by case."""

    recordings: dict[str, RecordedInputs]
    prepared: dict[str, dict[str, _Prepared]]
    samples: dict[str, dict[str, list[float]]]
    events_before_timing: dict[str, dict[str, int]]


def _measure(cases: list[BenchCase], rounds: int, calls: int, seed: int) -> _Measured:
    """Record every case, drive every candidate through it, time them interleaved."""
    recordings: dict[str, RecordedInputs] = {}
    prepared: dict[str, dict[str, _Prepared]] = {}
    for case in cases:
        _say(f"{case.name}: recording the closed loop, driving {2 * len(CANDIDATES)} controllers")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # hic run reports the scenarios' warnings
            recorded = record_inputs(case, calls)
        recordings[case.name] = recorded
        prepared[case.name] = {
            f"{backend}/{candidate}": _prepare(case, recorded, backend, candidate)
            for backend in BACKENDS
            for candidate in CANDIDATES
        }
    events = {
        case: {name: len(p.controller.instability_events) for name, p in group.items()}
        for case, group in prepared.items()
    }
    _say(f"timing {rounds} rounds x {calls} calls, interleaved (CPU time)")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        samples = interleave_groups(
            {case: {n: p.block for n, p in group.items()} for case, group in prepared.items()},
            rounds,
            seed,
            "cpu",
        )
    return _Measured(recordings, prepared, samples, events)


def _timing_table(samples: dict[str, list[float]]) -> dict[str, dict[str, object]]:
    """Print one case's table; its figures by ``backend/candidate``."""
    print("| candidate | native µs/call [IQR] | ratio [IQR] | python µs/call [IQR] | ratio [IQR] |")
    print("|---|---|---|---|---|")
    timing: dict[str, dict[str, object]] = {}
    for candidate in CANDIDATES:
        cells = []
        for backend in BACKENDS:
            mine = samples[f"{backend}/{candidate}"]
            spread = Spread.of(mine)
            ratio = _ratio_spread(mine, samples[f"{backend}/{CANDIDATES[0]}"])
            cells += [spread.format(1), ratio.format(3)]
            timing[f"{backend}/{candidate}"] = {
                "median_us": spread.median,
                "p25_us": spread.p25,
                "p75_us": spread.p75,
                "min_us": min(mine),
                "max_us": max(mine),
                "ratio_median": ratio.median,
                "ratio_p25": ratio.p25,
                "ratio_p75": ratio.p75,
                "samples_us": mine,
            }
        print(f"| {candidate} | " + " | ".join(cells) + " |")
    return timing


def _report_case(case: BenchCase, measured: _Measured) -> dict[str, object]:
    """Print one case's table and checks; its JSON entry."""
    recorded, group = measured.recordings[case.name], measured.prepared[case.name]
    window = recorded.window
    m = group["python/check"].controller.task_dimension
    stiffness = case.environment.stiffness
    print()
    print(
        f"## {case.name} ({case.robot}, m = {m}, {case.law}, k_e = {stiffness:g} N/m): "
        f"{len(window)} calls in contact, {sum(t.rotation_rate > 0.0 for t in window)} with Ṙ ≠ 0"
    )
    print()
    timing = _timing_table(measured.samples[case.name])
    print()
    checks = {backend: _torque_checks(recorded, group, backend) for backend in BACKENDS}
    for backend in BACKENDS:
        parts = []
        for candidate in CANDIDATES[1:]:
            check = checks[backend][candidate]
            same = "identical" if check["identical_to_baseline"] else "differs"
            parts.append(f"{candidate} {same} (max {check['max_diff_baseline_nm']:.2g})")
        print(f"τ vs no check, {backend}, all {len(recorded.ticks)} ticks: " + "; ".join(parts))
    print(
        "max |τ − τ_run| over the window [N m]: "
        + ", ".join(
            f"{b}/{c} {checks[b][c]['max_diff_run_nm']:.2g}" for b in BACKENDS for c in CANDIDATES
        )
    )
    built = {n: sorted(set(p.built_warnings)) for n, p in group.items() if p.built_warnings}
    met = {n: sorted(set(p.run_warnings)) for n, p in group.items() if p.run_warnings}
    before = measured.events_before_timing[case.name]
    during = {
        b: len(group[f"{b}/watchdog"].controller.instability_events) - before[f"{b}/watchdog"]
        for b in BACKENDS
    }
    print(f"warnings at construction: {built or 'none'}")
    print(f"warnings while driving the recorded ticks: {met or 'none'}")
    print(
        "watchdog events: recorded ticks "
        + ", ".join(f"{b} {before[f'{b}/watchdog']}" for b in BACKENDS)
        + "; timing rounds "
        + ", ".join(f"{b} {during[b]}" for b in BACKENDS)
    )
    return {
        "robot": case.robot,
        "law": case.law,
        "task_dimension": m,
        "environment_stiffness_n_per_m": stiffness,
        "calls": len(window),
        "recorded_ticks": len(recorded.ticks),
        "timing": timing,
        "torque_checks": checks,
        "candidates_1_to_3_identical": all(
            checks[b][c]["identical_to_baseline"] for b in BACKENDS for c in SAME_TORQUE[:2]
        ),
        "warnings_at_construction": built,
        "warnings_while_driving": met,
        "watchdog_events": {"recorded": before, "timing": during},
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=15, help="interleaved rounds")
    parser.add_argument("--calls", type=int, default=400, help="recorded calls per block")
    parser.add_argument("--cases", nargs="+", default=list(DEFAULT_CASES), help="hic bench cases")
    parser.add_argument("--seed", type=int, default=0, help="seeds the order of the blocks")
    parser.add_argument("--json", metavar="PATH", help="also write the results as JSON")
    args = parser.parse_args()
    started = time.perf_counter()
    load_before = os.getloadavg()
    machine = MachineInfo.current()
    _say(f"machine: {machine.cpu}, {machine.cores} cores; load average {load_before}")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hic run reports the scenarios' warnings
        cases = build_cases(select_cases(args.cases))
    measured = _measure(cases, args.rounds, args.calls, args.seed)
    load_after = os.getloadavg()
    results = {case.name: _report_case(case, measured) for case in cases}
    elapsed = time.perf_counter() - started
    print()
    print(
        f"{args.rounds} rounds x {args.calls} calls, this thread's CPU time; µs/call is the "
        "median over the rounds [IQR]; ratios are medians [IQR] of per-round ratios to "
        "'no check' on the same backend."
    )
    print(
        f"load average (1, 5, 15 min) before {load_before}, after {load_after} "
        f"on {machine.cores} cores; total {elapsed:.0f} s wall"
    )
    if args.json:
        document = {
            "machine": {
                "cpu": machine.cpu,
                "cores": machine.cores,
                "python": machine.python,
                "numpy": machine.numpy,
                "pinocchio": machine.pinocchio,
                "compiler": machine.compiler,
                "load_before": load_before,
                "load_after": load_after,
            },
            "rounds": args.rounds,
            "calls": args.calls,
            "seed": args.seed,
            "clock": "cpu",
            "candidates": list(CANDIDATES),
            "wall_s": elapsed,
            "cases": results,
        }
        with open(args.json, "w", encoding="utf-8") as handle:
            json.dump(document, handle, indent=2)
        print(f"wrote {args.json}")


if __name__ == "__main__":
    main()
