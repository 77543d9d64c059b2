"""``run_benchmark``: record each case's inputs, time step, floor and plant, interleaved."""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence

from hic._validation import check_count
from hic.benchmark.case import BenchCase
from hic.benchmark.cases import build_cases, select_cases
from hic.benchmark.recording import RecordedInputs, record_inputs, replay
from hic.benchmark.report import BenchmarkReport, CaseReport, GrowthRow, MachineInfo
from hic.benchmark.timing import (
    Block,
    Spread,
    aba_block,
    floor_block,
    interleave,
    median_ratio,
    plant_block,
    step_block,
)
from hic.exceptions import HicError, InvalidInput, InvalidParameter, MissingDependency
from hic.plant import Plant

DEFAULT_ROUNDS = 15
"""Rounds of every interleaved timing."""

DEFAULT_CALLS = 400
"""Recorded inputs in contact per case: the calls of one timed block."""

DEFAULT_PLANT_PERIODS = 20
"""Control periods of one plant block (each ``substeps`` substeps)."""

QUICK = {"rounds": 3, "calls": 40, "plant_periods": 2, "duration_s": 0.4}
"""What ``quick=True`` uses: a few rounds and a short real-time run, to check the command."""


def _realtime(case: BenchCase, plant: str, duration_s: float | None) -> float:
    """Wall time per simulated second of the case's whole closed loop with ``plant``."""
    start = time.perf_counter()
    case.run(plant, duration_s, None)
    return (time.perf_counter() - start) / (duration_s or case.duration_s)


def _measure_case(
    case: BenchCase,
    recorded: RecordedInputs,
    rounds: int,
    plant_periods: int,
    seed: int,
    duration_s: float | None,
    mujoco: bool,
    notes: list[str],
) -> CaseReport:
    """Time one case's step, floor and plant on its recorded window; its real-time factors."""
    window = recorded.window
    reference = case.make_controller(False)
    replay_error = replay(reference, recorded)
    fast, fast_note, fast_error = None, None, None
    try:
        fast = case.make_controller(True)
    except InvalidInput as err:  # numba missing, or a controller the compiled step refuses
        fast_note = str(err)
        notes.append(f"{case.name}: no fast step: {err}")
    if fast is not None:
        fast_error = replay(fast, recorded)
    blocks: dict[str, Block] = {
        "reference": step_block(reference, window),
        "floor": floor_block(reference.robot, window),
    }
    if fast is not None:
        blocks["fast"] = step_block(fast, window)
    steps = interleave(blocks, rounds, seed)

    periods = window[: min(plant_periods, len(window))]

    def make_plant() -> Plant:
        return Plant(
            case.true_robot,
            case.environment,
            periods[0].q,
            periods[0].v,
            control_period=case.control_period,
            substeps=case.substeps,
            check_start=False,  # a state of the run (whose start was checked)
        )

    check = make_plant()
    in_contact = all(check.step(tick.tau).force_normal > 0.0 for tick in periods)
    substeps = int(getattr(check, "substeps", case.substeps))
    plant = interleave(
        {"substep": plant_block(make_plant, periods), "aba": aba_block(case.true_robot, window)},
        rounds,
        seed,
    )
    realtime_mujoco = None
    if mujoco:
        try:
            realtime_mujoco = _realtime(case, "mujoco", duration_s)
        except MissingDependency:
            notes.append(f"{case.name}: no MuJoCo real-time factor: mujoco is not installed")
        except HicError as err:
            notes.append(f"{case.name}: no MuJoCo real-time factor: {err}")
    realtime_hic = _realtime(case, "hic", duration_s)
    robot = reference.robot
    return CaseReport(
        case=case.name,
        robot=case.robot,
        nv=robot.nv,
        task_dimension=robot.task_dimension,
        law=case.law,
        inputs=len(window),
        rotation_rate_ticks=sum(tick.rotation_rate > 0.0 for tick in window),
        force_error_n=max(abs(t.force_normal - t.reference.force_normal) for t in window),
        replay_error=replay_error,
        fast_replay_error=fast_error,
        step_reference=Spread.of(steps["reference"]),
        step_fast=Spread.of(steps["fast"]) if fast is not None else None,
        fast_note=fast_note,
        floor=Spread.of(steps["floor"]),
        ratio_reference=median_ratio(steps["reference"], steps["floor"]),
        ratio_fast=median_ratio(steps["fast"], steps["floor"]) if fast is not None else None,
        substep=Spread.of(plant["substep"]),
        aba=Spread.of(plant["aba"]),
        ratio_substep=median_ratio(plant["substep"], plant["aba"]),
        substeps=substeps,
        plant_in_contact=in_contact,
        realtime_hic=realtime_hic,
        realtime_mujoco=realtime_mujoco,
        simulated_s=duration_s or case.duration_s,
    )


def growth_rows(cases: Sequence[CaseReport], reference_cases: Sequence[str]) -> list[GrowthRow]:
    """One row per robot, its model-based perfect-model case, by nv; growth over the smallest.

    Args:
        cases: The measured cases.
        reference_cases: Names of the cases that stand for their robot.
    """
    chosen: dict[str, CaseReport] = {}
    for case in cases:
        if case.case in reference_cases and case.robot not in chosen:
            chosen[case.robot] = case
    ordered = sorted(chosen.values(), key=lambda case: case.nv)
    if not ordered:
        return []
    base = ordered[0]

    def over(value: Spread | None, of: Spread | None) -> float | None:
        return None if value is None or of is None else value.median / of.median

    rows = []
    for case in ordered:
        rows.append(
            GrowthRow(
                robot=case.robot,
                nv=case.nv,
                step_reference=case.step_reference.median,
                step_fast=None if case.step_fast is None else case.step_fast.median,
                floor=case.floor.median,
                substep=case.substep.median,
                aba=case.aba.median,
                growth_reference=case.step_reference.median / base.step_reference.median,
                growth_fast=over(case.step_fast, base.step_fast),
                growth_floor=case.floor.median / base.floor.median,
                growth_substep=case.substep.median / base.substep.median,
                growth_aba=case.aba.median / base.aba.median,
            )
        )
    return rows


def run_benchmark(
    cases: Sequence[str] | None = None,
    *,
    rounds: int | None = None,
    calls: int | None = None,
    plant_periods: int | None = None,
    seed: int = 0,
    quick: bool = False,
    mujoco: bool = True,
    progress: Callable[[str], None] | None = None,
) -> BenchmarkReport:
    """Time the control step, its Pinocchio floor and the plant on recorded contact inputs.

    For every case: record the real closed loop's inputs up to a window of
    ``calls`` ticks in contact and sliding (:mod:`hic.benchmark.recording`);
    drive a fresh controller, built as the run's, through them in order
    (the reference path and, when numba is installed, ``fast=True``); then
    time ``compute`` and the bare Pinocchio floor interleaved, ``rounds``
    rounds of one block of ``calls`` calls each (:mod:`hic.benchmark.timing`);
    time hic's plant in contact per substep against bare ``pin.aba``, also
    interleaved; and time the whole closed loop per simulated second with
    hic's plant and MuJoCo's. Prints nothing (``progress`` gets a line per
    stage); no timing is asserted anywhere.

    Args:
        cases: Case or group names (:func:`hic.benchmark.cases.select_cases`),
            or one such name; None for all.
        rounds: Rounds per timing; :data:`DEFAULT_ROUNDS` (or the quick one).
        calls: Recorded inputs per case; :data:`DEFAULT_CALLS` (or the quick one).
        plant_periods: Control periods per plant block; :data:`DEFAULT_PLANT_PERIODS`.
        seed: Seeds the candidates' order in the rounds (the inputs are
            deterministic closed-loop runs).
        quick: Few rounds and calls, and real-time runs of
            ``QUICK["duration_s"]`` instead of the whole run: for tests.
        mujoco: Also time the closed loop on MuJoCo's plant (if installed).
        progress: Called with one line per stage, or None.

    Returns:
        The report (:class:`~hic.benchmark.report.BenchmarkReport`).

    Raises:
        InvalidInput: ``cases`` on an unknown name; ``rounds``, ``calls`` or
            ``plant_periods`` not an integer >= 1; ``quick`` or ``mujoco`` not a bool.
        InvalidParameter: ``seed`` not an integer >= 0.
    """
    for name, flag in (("quick", quick), ("mujoco", mujoco)):
        if not isinstance(flag, bool):
            raise InvalidInput(name, "True or False", repr(flag))
    defaults = QUICK if quick else {}

    def count(name: str, value: int | None, default: int) -> int:
        return check_count(name, int(defaults.get(name, default)) if value is None else value)

    rounds = count("rounds", rounds, DEFAULT_ROUNDS)
    calls = count("calls", calls, DEFAULT_CALLS)
    plant_periods = count("plant_periods", plant_periods, DEFAULT_PLANT_PERIODS)
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise InvalidParameter("seed", "an integer >= 0", repr(seed))
    duration_s = defaults.get("duration_s")
    names = select_cases(
        None if cases is None else [cases] if isinstance(cases, str) else list(cases)
    )
    say = progress or (lambda line: None)
    notes: list[str] = []
    reports: list[CaseReport] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hic run reports the scenarios' warnings
        built = build_cases(names)
        for case in built:
            say(f"{case.name}: recording the closed loop")
            recorded = record_inputs(case, calls)
            if len(recorded.window) < calls:
                notes.append(
                    f"{case.name}: {len(recorded.window)} ticks slide in contact, "
                    f"fewer than the {calls} asked"
                )
            say(f"{case.name}: timing {rounds} rounds of {len(recorded.window)} calls")
            reports.append(
                _measure_case(
                    case, recorded, rounds, plant_periods, seed, duration_s, mujoco, notes
                )
            )
    growth = growth_rows(reports, [case.name for case in built if case.reference_case])
    return BenchmarkReport(
        machine=MachineInfo.current(),
        rounds=rounds,
        calls=calls,
        plant_periods=plant_periods,
        seed=seed,
        cases=tuple(reports),
        growth=tuple(growth),
        notes=tuple(notes),
    )


__all__ = [
    "DEFAULT_CALLS",
    "DEFAULT_PLANT_PERIODS",
    "DEFAULT_ROUNDS",
    "QUICK",
    "growth_rows",
    "run_benchmark",
]
