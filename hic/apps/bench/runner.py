"""``run_benchmark``: record each case's inputs, time step, floor and plant, interleaved."""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from hic._validation import check_count
from hic.apps.bench.case import BenchCase
from hic.apps.bench.cases import build_cases, select_cases
from hic.apps.bench.growth import growth_rows
from hic.apps.bench.recording import RecordedInputs, record_inputs, replay
from hic.apps.bench.report import BenchmarkReport, CaseReport, MachineInfo
from hic.apps.bench.timing import (
    CLOCKS,
    Block,
    Spread,
    aba_block,
    floor_block,
    interleave_groups,
    median_ratio,
    plant_block,
    step_block,
)
from hic.exceptions import HicError, InvalidInput, InvalidParameter, MissingDependency
from hic.model.robot import RobotModel
from hic.sim.plant import Plant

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


@dataclass(frozen=True)
class _Prepared:
    """A case ready to time: its inputs, its controllers replayed, its blocks."""

    case: BenchCase
    recorded: RecordedInputs
    robot: RobotModel
    blocks: dict[str, Block]
    replay_error: float
    native_replay_error: float | None
    native_note: str | None
    substeps: int
    plant_in_contact: bool


def _prepare_case(
    case: BenchCase, recorded: RecordedInputs, plant_periods: int, notes: list[str]
) -> _Prepared:
    """Replay the inputs into fresh controllers; the blocks of step, floor, plant and aba."""
    window = recorded.window
    reference = case.make_controller("python")
    replay_error = replay(reference, recorded)
    native, native_note, native_error = None, None, None
    try:
        native = case.make_controller("native")
    except InvalidInput as err:  # a controller the compiled step refuses
        native_note = str(err)
        notes.append(f"{case.name}: no compiled step: {err}")
    if native is not None:
        native_error = replay(native, recorded)  # untimed
    periods = window[: min(plant_periods, len(window))]

    def make_plant() -> Plant:
        return Plant(
            case.true_robot,
            case.environment,
            periods[0].q,
            v0=periods[0].v,
            control_period=case.control_period,
            substeps=case.substeps,
            check_start=False,  # a state of the run (whose start was checked)
        )

    check = make_plant()
    in_contact = all(check.step(tick.tau).force_normal > 0.0 for tick in periods)
    blocks: dict[str, Block] = {
        "reference": step_block(reference, window),
        "floor": floor_block(reference.robot, window),
        "substep": plant_block(make_plant, periods),
        "aba": aba_block(case.true_robot, window),
    }
    if native is not None:
        blocks["native"] = step_block(native, window)
    return _Prepared(
        case=case,
        recorded=recorded,
        robot=reference.robot,
        blocks=blocks,
        replay_error=replay_error,
        native_replay_error=native_error,
        native_note=native_note,
        substeps=int(check.substeps),
        plant_in_contact=in_contact,
    )


def _realtime_factors(
    case: BenchCase, duration_s: float | None, mujoco: bool, notes: list[str]
) -> tuple[float, float | None]:
    """The real-time factors of the case's whole run on hic's plant and on MuJoCo's."""
    realtime_mujoco = None
    if mujoco:
        try:
            realtime_mujoco = _realtime(case, "mujoco", duration_s)
        except MissingDependency:
            notes.append(f"{case.name}: no MuJoCo real-time factor: mujoco is not installed")
        except HicError as err:
            notes.append(f"{case.name}: no MuJoCo real-time factor: {err}")
    return _realtime(case, "hic", duration_s), realtime_mujoco


def _case_report(
    prepared: _Prepared,
    samples: dict[str, list[float]],
    realtime: tuple[float, float | None],
    duration_s: float | None,
) -> CaseReport:
    """The report of one case from its timing samples and real-time factors."""
    case, window, robot = prepared.case, prepared.recorded.window, prepared.robot
    native = samples.get("native")
    return CaseReport(
        case=case.name,
        robot=case.robot,
        nv=robot.nv,
        task_dimension=robot.task_dimension,
        law=case.law,
        inputs=len(window),
        rotation_rate_ticks=sum(tick.rotation_rate > 0.0 for tick in window),
        force_error_n=max(abs(t.force_normal - t.reference.force_normal) for t in window),
        replay_error=prepared.replay_error,
        native_replay_error=prepared.native_replay_error,
        step_reference=Spread.of(samples["reference"]),
        step_native=None if native is None else Spread.of(native),
        native_note=prepared.native_note,
        floor=Spread.of(samples["floor"]),
        ratio_reference=median_ratio(samples["reference"], samples["floor"]),
        ratio_native=None if native is None else median_ratio(native, samples["floor"]),
        substep=Spread.of(samples["substep"]),
        aba=Spread.of(samples["aba"]),
        ratio_substep=median_ratio(samples["substep"], samples["aba"]),
        substeps=prepared.substeps,
        plant_in_contact=prepared.plant_in_contact,
        realtime_hic=realtime[0],
        realtime_mujoco=realtime[1],
        simulated_s=duration_s or case.duration_s,
    )


def run_benchmark(
    cases: Sequence[str] | None = None,
    *,
    rounds: int | None = None,
    calls: int | None = None,
    plant_periods: int | None = None,
    seed: int = 0,
    clock: str = "cpu",
    quick: bool = False,
    mujoco: bool = True,
    progress: Callable[[str], None] | None = None,
) -> BenchmarkReport:
    """Time the control step, its Pinocchio floor and the plant on recorded contact inputs.

    For every case: record the real closed loop's inputs up to a window of
    ``calls`` ticks in contact and sliding (:mod:`hic.apps.bench.recording`);
    drive a fresh controller, built as the run's, through them in order
    (the readable step, ``backend="python"``, and the compiled one, ``"native"``). Then
    time, interleaved in ``rounds`` rounds that each visit every case
    (:func:`hic.apps.bench.timing.interleave_groups`), one block of each
    candidate: ``compute`` over the ``calls`` inputs, the bare Pinocchio
    floor on them, hic's plant in contact (per substep) and bare ``pin.aba``.
    Last, time the whole closed loop per simulated second with hic's plant
    and MuJoCo's. Prints nothing (``progress`` gets a line per
    stage); no timing is asserted anywhere.

    Args:
        cases: Case or group names (:func:`hic.apps.bench.cases.select_cases`),
            or one such name; None for all.
        rounds: Rounds per timing; :data:`DEFAULT_ROUNDS` (or the quick one).
        calls: Recorded inputs per case; :data:`DEFAULT_CALLS` (or the quick one).
        plant_periods: Control periods per plant block; :data:`DEFAULT_PLANT_PERIODS`.
        seed: Seeds the candidates' order in the rounds (the inputs are
            deterministic closed-loop runs).
        clock: ``"cpu"``, this thread's CPU time (robust on a shared
            machine), or ``"wall"`` (:data:`hic.apps.bench.timing.CLOCKS`).
            The real-time factors are always wall time.
        quick: Few rounds and calls, and real-time runs of
            ``QUICK["duration_s"]`` instead of the whole run: for tests.
        mujoco: Also time the closed loop on MuJoCo's plant (if installed).
        progress: Called with one line per stage, or None.

    Returns:
        The report (:class:`~hic.apps.bench.report.BenchmarkReport`).

    Raises:
        InvalidInput: ``cases`` on an unknown name; ``rounds``, ``calls`` or
            ``plant_periods`` not an integer >= 1; ``quick`` or ``mujoco`` not
            a bool; an unknown ``clock``.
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
    if clock not in CLOCKS:
        raise InvalidInput("clock", f"one of {list(CLOCKS)}", repr(clock))
    duration_s = defaults.get("duration_s")
    names = select_cases(
        None if cases is None else [cases] if isinstance(cases, str) else list(cases)
    )
    say = progress or (lambda line: None)
    notes: list[str] = []
    prepared: list[_Prepared] = []
    realtime: dict[str, tuple[float, float | None]] = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # hic run reports the scenarios' warnings
        built = build_cases(names)
        for case in built:
            say(f"{case.name}: recording the closed loop and replaying it")
            recorded = record_inputs(case, calls)
            if len(recorded.window) < calls:
                notes.append(
                    f"{case.name}: {len(recorded.window)} ticks slide in contact, "
                    f"fewer than the {calls} asked"
                )
            prepared.append(_prepare_case(case, recorded, plant_periods, notes))
        say(f"timing {rounds} rounds, every case in each, interleaved ({clock} time)")
        samples = interleave_groups(
            {item.case.name: item.blocks for item in prepared}, rounds, seed, clock
        )
        for case in built:
            say(f"{case.name}: whole runs for the real-time factor")
            realtime[case.name] = _realtime_factors(case, duration_s, mujoco, notes)
    reports = [
        _case_report(item, samples[item.case.name], realtime[item.case.name], duration_s)
        for item in prepared
    ]
    growth = growth_rows(reports, [case.name for case in built if case.reference_case])
    return BenchmarkReport(
        machine=MachineInfo.current(),
        rounds=rounds,
        calls=calls,
        plant_periods=plant_periods,
        seed=seed,
        clock=clock,
        cases=tuple(reports),
        growth=tuple(growth),
        notes=tuple(notes),
    )


__all__ = [
    "DEFAULT_CALLS",
    "DEFAULT_PLANT_PERIODS",
    "DEFAULT_ROUNDS",
    "QUICK",
    "run_benchmark",
]
