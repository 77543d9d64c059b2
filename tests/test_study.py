"""The paper's study: the bounds the issue asks of the three cases."""

from __future__ import annotations

import pytest

from hic.apps.study import Case, StudyConfig, format_table, paper_cases, run_case, single_case
from hic.exceptions import InvalidGains, InvalidInput, InvalidParameter, InverseKinematicsFailed

FORCE_ERROR_MAX_N = 0.1
TANGENTIAL_ERROR_MAX_M = 2e-3
CONFIG = StudyConfig()


@pytest.fixture(scope="module")
def results():
    cases = {
        "ideal": Case("ideal", "model_based", 1.0),
        "dob_0.5": Case("dob_0.5", "dob", 0.5),
        "dob_1.5": Case("dob_1.5", "dob", 1.5),
        "model_error_0.5": Case("model_error_0.5", "model_based", 0.5),
    }
    return {key: run_case(CONFIG, case) for key, case in cases.items()}


@pytest.mark.parametrize("key", ["ideal", "dob_0.5", "dob_1.5"])
def test_cases_1_and_2_meet_the_bounds(results, key):
    metrics = results[key].metrics
    assert metrics.first_contact_time_s is not None
    assert (
        CONFIG.move_start_s
        < metrics.first_contact_time_s
        < CONFIG.move_start_s + CONFIG.move_duration_s
    )
    assert metrics.steady_force_error_n < FORCE_ERROR_MAX_N
    assert metrics.contact_losses == 0
    assert metrics.max_tangential_error_contact_m < TANGENTIAL_ERROR_MAX_M
    assert not metrics.saturated
    limits = (45.0, 15.0)
    assert all(peak < limit for peak, limit in zip(metrics.peak_torque_nm, limits, strict=True))


def test_case_3_is_visibly_worse(results):
    bad = results["model_error_0.5"].metrics
    dob = results["dob_0.5"].metrics
    # Wrong gravity compensation leaves a steady force error of several newtons ...
    assert bad.steady_force_error_n > 10 * FORCE_ERROR_MAX_N
    # ... and centimetre tracking errors, in free motion and along the surface.
    assert bad.rms_tracking_error_free_m > 10 * dob.rms_tracking_error_free_m
    assert bad.max_tangential_error_contact_m > 5 * TANGENTIAL_ERROR_MAX_M


def test_force_reaches_desired_value_in_log(results):
    log = results["dob_0.5"].log
    assert log.force_normal[-1] == pytest.approx(CONFIG.force_desired, abs=FORCE_ERROR_MAX_N)
    assert log.in_contact[-1]
    assert not log.in_contact[0]


def test_paper_cases_and_single_case():
    cases = paper_cases(0.5)
    assert [case.law for case in cases] == ["model_based", "dob", "model_based"]
    assert [case.mass_scale for case in cases] == [1.0, 0.5, 0.5]
    single = single_case("dob", 1.5)
    assert (single.law, single.mass_scale) == ("dob", 1.5)


def test_table_lists_every_case(results):
    table = format_table(list(results.values()))
    for key in results:
        assert f"| {key} |" in table


def test_bad_config_is_rejected():
    with pytest.raises(InvalidGains, match="alpha"):
        StudyConfig(alpha=0.0)
    with pytest.raises(InvalidParameter, match="control_rate_hz"):
        StudyConfig(control_rate_hz=-1.0)
    with pytest.raises(InvalidInput, match="substeps"):
        StudyConfig(substeps=0)
    with pytest.raises(InvalidInput, match="start"):
        StudyConfig(start=(0.1, 0.2, 0.3))
    with pytest.raises(InvalidInput, match="law"):
        Case("x", "pid", 1.0)


def test_unreachable_path_is_reported_before_the_run():
    config = StudyConfig(end=(0.9, 0.4))
    with pytest.raises(InverseKinematicsFailed, match="workspace"):
        run_case(config, single_case("model_based"))
