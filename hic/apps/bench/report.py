"""The benchmark's report: frozen dataclasses, their JSON form and the Markdown tables."""

from __future__ import annotations

import json
import os
import platform
from dataclasses import asdict, dataclass, fields
from importlib.metadata import PackageNotFoundError, version
from typing import Any

from hic.apps.bench.timing import Spread


def _package_version(name: str) -> str | None:
    try:
        return version(name)
    except PackageNotFoundError:
        return None


def _core_compiler() -> str:
    """``hic._core.COMPILER``: what compiled the extension, and with which flags."""
    from hic import _core

    return _core.COMPILER


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


@dataclass(frozen=True)
class MachineInfo:
    """Where the benchmark ran.

    Attributes:
        cpu: CPU model (``/proc/cpuinfo``).
        cores: Logical cores this process may use.
        python: Python version.
        numpy: NumPy version.
        pinocchio: Pinocchio version.
        compiler: The compiler that built ``hic._core`` (the compiled step and plant).
        mujoco: MuJoCo version, or None (no MuJoCo plant).
        platform: OS and architecture.
    """

    cpu: str
    cores: int
    python: str
    numpy: str | None
    pinocchio: str | None
    compiler: str
    mujoco: str | None
    platform: str

    @classmethod
    def current(cls) -> MachineInfo:
        """This machine (versions from the installed distributions; nothing is imported)."""
        affinity = getattr(os, "sched_getaffinity", None)
        cores = len(affinity(0)) if affinity is not None else (os.cpu_count() or 1)
        return cls(
            cpu=_cpu_model(),
            cores=cores,
            python=platform.python_version(),
            numpy=_package_version("numpy"),
            pinocchio=_package_version("pin") or _package_version("pinocchio"),
            compiler=_core_compiler(),
            mujoco=_package_version("mujoco"),
            platform=f"{platform.system()} {platform.machine()}",
        )


@dataclass(frozen=True)
class CaseReport:
    """The timings of one case.

    Attributes:
        case: The case's name.
        robot: Robot and task axes.
        nv: Joints.
        task_dimension: m.
        law: ``"model_based"`` or ``"dob"``.
        inputs: Recorded ticks in the window (calls per block).
        rotation_rate_ticks: Window ticks with Ṙ ≠ 0.
        force_error_n: Largest |λ − λ_d| over the window [N].
        replay_error: max |τ − τ_run| of the reference step's replay [N m].
        native_replay_error: The same for the compiled step, or None.
        step_reference: ``compute`` of the reference path [µs per call].
        step_native: ``compute`` with ``backend="native"`` [µs], or None.
        native_note: Why there is no compiled step, or None.
        floor: The bare Pinocchio floor [µs per call].
        ratio_reference: Median per-round ratio reference / floor.
        ratio_native: Median per-round ratio native / floor, or None.
        substep: hic's plant per dynamics evaluation (an RK4 stage or an Euler
            substep), in contact [µs].
        aba: Bare ``pin.aba`` plus the contact kinematics on the same states [µs].
        ratio_substep: Median per-round ratio substep / aba.
        substeps: Plant substeps per control period.
        plant_in_contact: Whether the timed plant stayed in contact throughout.
        realtime_hic: Wall time per simulated second of the whole run, hic's plant.
        realtime_mujoco: The same with the MuJoCo plant, or None.
        simulated_s: Simulated time of those runs [s].
    """

    case: str
    robot: str
    nv: int
    task_dimension: int
    law: str
    inputs: int
    rotation_rate_ticks: int
    force_error_n: float
    replay_error: float
    native_replay_error: float | None
    step_reference: Spread
    step_native: Spread | None
    native_note: str | None
    floor: Spread
    ratio_reference: float
    ratio_native: float | None
    substep: Spread
    aba: Spread
    ratio_substep: float
    substeps: int
    plant_in_contact: bool
    realtime_hic: float
    realtime_mujoco: float | None
    simulated_s: float


@dataclass(frozen=True)
class GrowthRow:
    """How a robot's step and substep compare with the smallest robot's.

    Attributes:
        robot: Robot and task axes.
        nv: Joints.
        step_reference: Median reference step [µs].
        step_native: Median compiled step [µs], or None.
        floor: Median floor [µs].
        substep: Median plant substep [µs].
        aba: Median ``pin.aba`` [µs].
        growth_reference: ``step_reference`` over the smallest robot's.
        growth_native: ``step_native`` over the smallest robot's, or None.
        growth_floor: ``floor`` over the smallest robot's (Pinocchio's growth).
        growth_substep: ``substep`` over the smallest robot's.
        growth_aba: ``aba`` over the smallest robot's (Pinocchio's growth).
    """

    robot: str
    nv: int
    step_reference: float
    step_native: float | None
    floor: float
    substep: float
    aba: float
    growth_reference: float
    growth_native: float | None
    growth_floor: float
    growth_substep: float
    growth_aba: float


@dataclass(frozen=True)
class BenchmarkReport:
    """What :func:`hic.apps.bench.run_benchmark` measured.

    Attributes:
        machine: Where it ran.
        rounds: Rounds of every interleaved timing.
        calls: Requested recorded inputs per case (a block's calls).
        plant_periods: Control periods of a plant block.
        seed: Seed of the candidates' order.
        clock: ``"cpu"`` (thread CPU time) or ``"wall"``: the clock of the µs.
        cases: One report per case.
        growth: One row per robot (model-based law, perfect model), by nv.
        notes: Anything left out, and why.
    """

    machine: MachineInfo
    rounds: int
    calls: int
    plant_periods: int
    seed: int
    clock: str
    cases: tuple[CaseReport, ...]
    growth: tuple[GrowthRow, ...]
    notes: tuple[str, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """JSON form (nested dicts and lists; :meth:`from_dict` reads it back)."""
        converted: dict[str, Any] = json.loads(json.dumps(asdict(self)))
        return converted

    @classmethod
    def from_dict(cls, data: dict[str, Any]) -> BenchmarkReport:
        """The report of :meth:`to_dict`'s output (e.g. read from ``--json``)."""
        spreads = {f.name for f in fields(CaseReport) if "Spread" in str(f.type)}
        cases = []
        for case in data["cases"]:
            values: dict[str, Any] = {
                key: (Spread(**value) if key in spreads and value is not None else value)
                for key, value in case.items()
            }
            cases.append(CaseReport(**values))
        return cls(
            machine=MachineInfo(**data["machine"]),
            rounds=data["rounds"],
            calls=data["calls"],
            plant_periods=data["plant_periods"],
            seed=data["seed"],
            clock=data["clock"],
            cases=tuple(cases),
            growth=tuple(GrowthRow(**row) for row in data["growth"]),
            notes=tuple(data["notes"]),
        )

    def format_markdown(self) -> str:
        """The tables ``hic bench`` prints: robot × law, the growth, the machine."""
        return "\n".join([*_case_table(self), "", *_growth_table(self), "", *_machine_lines(self)])


def _maybe(value: float | None, digits: int = 2, suffix: str = "") -> str:
    return "—" if value is None else f"{value:.{digits}f}{suffix}"


def _case_table(report: BenchmarkReport) -> list[str]:
    lines = [
        "| case | robot | law | step µs (python) | step µs (native) | floor µs "
        "| ratio python / native | plant stage µs vs aba + kinematics µs "
        "| real-time factor hic / MuJoCo |",
        "|" + "---|" * 9,
    ]
    for case in report.cases:
        native = "—" if case.step_native is None else case.step_native.format()
        lines.append(
            f"| {case.case} | {case.robot} | {case.law} | {case.step_reference.format()} "
            f"| {native} | {case.floor.format(2)} "
            f"| {case.ratio_reference:.1f} / {_maybe(case.ratio_native)} "
            f"| {case.substep.median:.2f} vs {case.aba.median:.2f} ({case.ratio_substep:.1f}×) "
            f"| {case.realtime_hic:.2f} / {_maybe(case.realtime_mujoco)} |"
        )
    return lines


def _growth_table(report: BenchmarkReport) -> list[str]:
    lines = [
        "| robot | nv | step µs python / native (× smallest) | floor µs (×) "
        "| plant stage µs (×) | aba + kinematics µs (×) |",
        "|" + "---|" * 6,
    ]
    for row in report.growth:
        native = "—" if row.step_native is None else f"{row.step_native:.1f}"
        lines.append(
            f"| {row.robot} | {row.nv} | {row.step_reference:.1f} / {native} "
            f"({row.growth_reference:.2f} / {_maybe(row.growth_native)}) "
            f"| {row.floor:.2f} ({row.growth_floor:.2f}) "
            f"| {row.substep:.2f} ({row.growth_substep:.2f}) "
            f"| {row.aba:.2f} ({row.growth_aba:.2f}) |"
        )
    return lines


def _machine_lines(report: BenchmarkReport) -> list[str]:
    m = report.machine
    clock = "this thread's CPU time" if report.clock == "cpu" else "wall time"
    lines = [
        f"machine: {m.cpu}, {m.cores} cores, {m.platform}; Python {m.python}, numpy {m.numpy}, "
        f"pinocchio {m.pinocchio}, hic._core built by {m.compiler}, "
        f"mujoco {m.mujoco or 'not installed'}",
        f"timing: {report.rounds} rounds interleaved, up to {report.calls} recorded inputs in "
        f"contact per case, {report.plant_periods} control periods per plant block, "
        f"seed {report.seed}; medians [p25–p75] per call of "
        f"{clock}; "
        "real-time factors in wall time",
    ]
    lines += [f"note: {note}" for note in report.notes]
    return lines


__all__ = ["BenchmarkReport", "CaseReport", "GrowthRow", "MachineInfo"]
