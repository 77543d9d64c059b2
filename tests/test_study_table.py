"""The study's Markdown table shows each metric in the unit of its column header."""

from __future__ import annotations

import dataclasses

from hic.apps.study import Case, CaseResult, format_table
from hic.logs.metrics import RunMetrics


def result(name: str, **overrides) -> CaseResult:
    values = {
        "first_contact_time_s": 0.2834,
        "peak_force_n": 23.456,
        "steady_force_error_n": 0.01234,
        "impact_speed_m_s": 0.0456,
        "contact_losses": 2,
        "max_tangential_error_contact_m": 0.0012345,
        "rms_tracking_error_free_m": 0.000789,
        "peak_torque_nm": [12.345, 6.789],
        "saturated": True,
    }
    values.update(overrides)
    # Metrics added after these tests get 0, so the columns checked here stay comparable.
    names = [field.name for field in dataclasses.fields(RunMetrics)]
    metrics = RunMetrics(**{name: values.get(name, 0) for name in names})
    return CaseResult(Case(name, "dob", 0.5), metrics, log=None)


def cells(table: str, row: int) -> list[str]:
    return [cell.strip() for cell in table.splitlines()[row].strip("|").split("|")]


def test_each_column_holds_its_metric_in_its_unit():
    table = format_table([result("case-a")])
    header = cells(table, 0)
    row = dict(zip(header, cells(table, 2), strict=True))
    expected = {
        "case": "case-a",
        "law": "dob",
        "mass scale": "0.5",
        "first contact [s]": "0.283",
        "peak λ [N]": "23.46",
        "steady force error [N]": "0.0123",
        "impact speed [m/s]": "0.046",
        "contact losses": "2",
        "max tangential error [mm]": "1.234",  # 0.0012345 m
        "RMS free error [mm]": "0.789",  # 0.000789 m
        "peak torque [N m]": "12.35, 6.79",
        "saturated": "yes",
    }
    assert {column: row.get(column) for column in expected} == expected


def test_metrics_without_contact_are_dashes():
    no_contact = result(
        "free",
        first_contact_time_s=None,
        steady_force_error_n=None,
        impact_speed_m_s=None,
        max_tangential_error_contact_m=None,
        contact_losses=0,
        saturated=False,
    )
    table = format_table([result("a"), no_contact])
    row = dict(zip(cells(table, 0), cells(table, 3), strict=True))
    for column in (
        "first contact [s]",
        "steady force error [N]",
        "impact speed [m/s]",
        "max tangential error [mm]",
    ):
        assert row[column] == "—"
    assert row["saturated"] == "no"
    assert len(table.splitlines()) == 4  # header, rule, one row per case
