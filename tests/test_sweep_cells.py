"""One cell of a sweep: prediction as hic paper's check, simulation, classification."""

from __future__ import annotations

import pytest

from hic.apps.study import StudyConfig, check_case_contact, single_case
from hic.apps.sweep.bases import OutcomeRule, PaperBase, ScenarioBase, make_base
from hic.apps.sweep.cells import run_cell
from hic.apps.sweep.results import COLUMNS
from hic.exceptions import InvalidInput, InvalidParameter
from hic.logs.metrics import RunMetrics

BASE = PaperBase(StudyConfig(substeps=10, duration_s=2.6))


def _metrics(**changes):
    fields = dict(
        first_contact_time_s=1.0,
        peak_force_n=21.0,
        steady_force_error_n=0.1,
        impact_speed_m_s=0.01,
        contact_losses=0,
        max_tangential_error_contact_m=0.001,
        rms_tracking_error_free_m=0.001,
        peak_torque_nm=[1.0, 2.0],
        saturated=False,
        steady_force_rms_error_n=0.1,
    )
    fields.update(changes)
    return RunMetrics(**fields)


@pytest.mark.parametrize(
    ("changes", "outcome"),
    [
        ({}, "settled"),
        ({"steady_force_rms_error_n": 3.0}, "unsettled"),
        ({"contact_losses": 1}, "contact_lost"),
        ({"first_contact_time_s": None}, "contact_lost"),
        ({"contact_losses": 5}, "chattering"),
    ],
)
def test_outcome_rule(changes, outcome):
    assert OutcomeRule().classify(_metrics(**changes), 20.0) == outcome


def test_outcome_rule_checks_fields():
    with pytest.raises(InvalidParameter, match="chatter_losses"):
        OutcomeRule(chatter_losses=0)


def test_stable_cell_settles_and_reports_every_column():
    row = run_cell(BASE, {"environment_stiffness": 1e5, "alpha": 0.8})
    assert row["outcome"] == "settled", row["error"]
    assert row["predicted_stable"] and row["margin"] > 0.0
    assert set(COLUMNS) <= set(row)
    assert row["wall_time_s"] > 0.0


@pytest.mark.parametrize(
    "values", [{"environment_stiffness": 1e6}, {"alpha": 3.0, "damping_force": 400.0}]
)
def test_prediction_is_hic_papers_check(values):
    row = run_cell(BASE, values, simulate_refused=False)
    config = StudyConfig(substeps=10, duration_s=2.6, **values)
    expected = check_case_contact(config, single_case("dob", 0.5))
    assert row["refusal"] == expected
    assert row["outcome"] == "refused" and row.get("peak_force_n") is None


def test_a_failing_cell_is_a_row_with_the_error():
    row = run_cell(BASE, {"q_cutoff_hz": 400.0})
    assert row["outcome"] == "failed"
    assert "q_cutoff_hz" in row["error"] and "Nyquist" in row["error"]


def test_bases_from_names_and_objects():
    assert isinstance(make_base("paper"), PaperBase)
    scenario = make_base("panda_sphere_circle")
    assert isinstance(scenario, ScenarioBase) and scenario.mass_scale == 0.7
    assert make_base(StudyConfig(mass_scale=0.3)).mass_scale == 0.3
    with pytest.raises(InvalidInput, match="law"):
        PaperBase(law="pid")
