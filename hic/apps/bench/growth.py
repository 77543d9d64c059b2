"""The growth table: each robot's step and substep over the smallest robot's, beside Pinocchio's."""

from __future__ import annotations

from collections.abc import Sequence

from hic.apps.bench.report import CaseReport, GrowthRow
from hic.apps.bench.timing import Spread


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
                step_native=None if case.step_native is None else case.step_native.median,
                floor=case.floor.median,
                substep=case.substep.median,
                aba=case.aba.median,
                growth_reference=case.step_reference.median / base.step_reference.median,
                growth_native=over(case.step_native, base.step_native),
                growth_floor=case.floor.median / base.floor.median,
                growth_substep=case.substep.median / base.substep.median,
                growth_aba=case.aba.median / base.aba.median,
            )
        )
    return rows


__all__ = ["growth_rows"]
