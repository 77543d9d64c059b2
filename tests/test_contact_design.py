"""Helper-designed contact gains settle, or the run is refused before it starts.

For k_e from 1e3 to 1e6 N/m and α from 0.2 to 1.0, on the paper's arm and
the Panda sphere, both laws: with B_fd from the discrete-time helper, every
case either holds contact (no loss after first contact) and settles, or is
refused before any plant step, saying which limit it breaks.
"""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from hic.apps.cli import main
from hic.apps.scenarios import get_scenario, prepare_scenario, run_scenario, scenario_cases
from hic.apps.study import StudyConfig, check_case_contact, paper_cases, run_case
from hic.exceptions import ContactStabilityWarning
from hic.sim.plant import Plant

CELLS = [(1e3, 0.2), (1e3, 1.0), (1e4, 1.0), (1e5, 0.2), (1e5, 0.6), (1e6, 0.2), (1e6, 1.0)]


@pytest.mark.parametrize(("stiffness", "alpha"), CELLS)
@pytest.mark.parametrize("case", paper_cases()[:2], ids=["model-based", "dob"])
def test_paper_arm_with_designed_gains_settles_or_is_refused(stiffness, alpha, case):
    config = StudyConfig(
        environment_stiffness=stiffness, alpha=alpha, damping_ratio=1.0, substeps=40
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)  # ζ = 1 out of reach
        refusal = check_case_contact(config, case)
        if refusal is not None:
            assert stiffness == 1e6  # π√(W_nn/k_e) = 1.9 ms < 2 periods
            assert "first impact" in refusal and "Hz" in refusal
            return
        metrics = run_case(config, case).metrics
    assert metrics.contact_losses == 0
    assert metrics.steady_force_error_n < 0.1


@pytest.mark.parametrize(("stiffness", "alpha"), [(1e3, 0.2), (1e4, 1.0), (1e5, 0.2), (1e6, 1.0)])
def test_panda_sphere_with_designed_gains_settles_or_is_refused(stiffness, alpha):
    scenario = dataclasses.replace(
        get_scenario("panda_sphere_circle"), environment_stiffness=stiffness, alpha=alpha
    )
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        prepared = prepare_scenario(scenario)
    if prepared.contact_limit is not None:
        assert stiffness == 1e6
        assert "first impact" in prepared.contact_limit
        return
    for case in scenario_cases(scenario):
        log = run_scenario(prepared, case, substeps=20).log
        true = log.force_normal_true
        first = int(np.argmax(true > 0.0))
        assert (true[first:] > 0.0).all(), case.name  # no contact loss
        assert abs(true[-1] - log.force_desired[-1]) < 1.0, case.name  # settled in the hold


def _no_simulation(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("a plant step ran before the refusal")

    monkeypatch.setattr(Plant, "step", refuse)


def test_cli_refuses_fixed_gains_that_cannot_hold_contact(monkeypatch, capsys):
    _no_simulation(monkeypatch)
    assert main(["paper", "--alpha", "1.5", "--environment-stiffness", "2e5"]) == 2
    error = capsys.readouterr().err
    assert "--damping-force" in error and "unstable" in error
    assert "--allow-unstable" in error


def test_cli_refuses_a_wall_whose_impact_is_faster_than_the_loop(monkeypatch, capsys):
    _no_simulation(monkeypatch)
    assert main(["paper", "--environment-stiffness", "1e6"]) == 2
    error = capsys.readouterr().err
    assert "--environment-stiffness" in error and "1048 Hz" in error
    assert main(["run", "panda_sphere_circle", "--environment-stiffness", "1e6"]) == 2
    assert "--environment-stiffness" in capsys.readouterr().err


def test_cli_refuses_a_damping_ratio_no_gain_reaches(monkeypatch, capsys):
    _no_simulation(monkeypatch)
    assert (
        main(["paper", "--alpha", "3", "--environment-stiffness", "2e5", "--damping-ratio", "1"])
        == 2
    )
    assert "--damping-ratio" in capsys.readouterr().err


def test_cli_runs_anyway_when_asked(capsys):
    code = main(
        [
            "paper",
            "--law",
            "model_based",
            "--environment-stiffness",
            "1e6",
            "--allow-unstable",
            "--duration",
            "0.05",
            "--substeps",
            "5",
        ]
    )
    assert code == 0
    assert "running anyway" not in capsys.readouterr().err  # the impact is only a warning


def test_deprecated_stiffness_flag_still_works(capsys):
    code = main(["paper", "--law", "model_based", "--stiffness", "1e5", "--duration", "0.05"])
    assert code == 0
    assert "deprecated" in capsys.readouterr().err
