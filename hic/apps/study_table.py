"""The study's metrics as a Markdown table."""

from __future__ import annotations

from hic.apps.study_cases import CaseResult


def format_table(results: list[CaseResult]) -> str:
    """The metrics as a Markdown table, one row per case."""
    header = (
        "| case | law | mass scale | first contact [s] | peak λ [N] | steady force error [N] "
        "| impact speed [m/s] | contact losses | max tangential error [mm] "
        "| RMS free error [mm] | peak torque [N m] | saturated |"
    )
    rule = "|" + "---|" * 12
    rows = [header, rule]
    for result in results:
        metric = result.metrics

        def fmt(value: float | None, scale: float = 1.0, digits: int = 3) -> str:
            return "—" if value is None else f"{value * scale:.{digits}f}"

        rows.append(
            f"| {result.case.name} | {result.case.law} | {result.case.mass_scale:g} "
            f"| {fmt(metric.first_contact_time_s)} | {fmt(metric.peak_force_n, digits=2)} "
            f"| {fmt(metric.steady_force_error_n, digits=4)} "
            f"| {fmt(metric.impact_speed_m_s, digits=3)} | {metric.contact_losses} "
            f"| {fmt(metric.max_tangential_error_contact_m, 1e3, 3)} "
            f"| {fmt(metric.rms_tracking_error_free_m, 1e3, 3)} "
            f"| {', '.join(f'{t:.2f}' for t in metric.peak_torque_nm)} "
            f"| {'n/a' if metric.saturated is None else 'yes' if metric.saturated else 'no'} |"
        )
    return "\n".join(rows)


__all__ = ["format_table"]
