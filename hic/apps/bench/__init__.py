"""``hic bench``: the control step, its Pinocchio floor and the plant, timed on recorded inputs.

The inputs are recorded from each case's real closed loop in contact
(:mod:`hic.apps.bench.recording`); step and floor are timed interleaved,
round by round, in one process (:mod:`hic.apps.bench.timing`); the report is a
frozen dataclass with a JSON form and Markdown tables
(:mod:`hic.apps.bench.report`)::

    report = hic.apps.bench.run_benchmark(["paper"], rounds=15)
    print(report.format_markdown())

Nothing here is imported by ``import hic``.
"""

from hic.apps.bench.case import BenchCase
from hic.apps.bench.cases import build_cases, case_groups, case_names, select_cases
from hic.apps.bench.recording import RecordedInputs, StepInput, record_inputs, replay
from hic.apps.bench.report import BenchmarkReport, CaseReport, GrowthRow, MachineInfo
from hic.apps.bench.runner import run_benchmark
from hic.apps.bench.timing import Spread

__all__ = [
    "BenchCase",
    "BenchmarkReport",
    "CaseReport",
    "GrowthRow",
    "MachineInfo",
    "RecordedInputs",
    "Spread",
    "StepInput",
    "build_cases",
    "case_groups",
    "case_names",
    "record_inputs",
    "replay",
    "run_benchmark",
    "select_cases",
]
