"""``hic paper``: every flag reaches the study's configuration as the quantity it names.

``test_cli.py`` checks that the flags parse; here the run itself is replaced
by a stub that records the :class:`StudyConfig` and :class:`Case` it is
given, so a flag wired to the wrong field (B_pd as B_fd, K_d as k_e) shows.
"""

from __future__ import annotations

import dataclasses

import pytest

import hic.apps.cli
import hic.apps.cli.paper
from hic.apps.study import CaseResult
from hic.logs.metrics import RunMetrics

FLAGS = {
    "--alpha": ("alpha", 0.55),
    "--damping-position": ("damping_position", 31.0),
    "--damping-force": ("damping_force", 83.0),
    "--impedance-stiffness": ("impedance_stiffness", 333.0),
    "--stiffness": ("environment_stiffness", 5.0e4),
    "--force-desired": ("force_desired", 12.0),
    "--control-rate": ("control_rate_hz", 1000.0),
    "--substeps": ("substeps", 7),
    "--q-cutoff": ("q_cutoff_hz", 45.0),
    "--move-start": ("move_start_s", 0.15),
    "--move-duration": ("move_duration_s", 1.25),
    "--duration": ("duration_s", 1.75),
}


@pytest.fixture
def recorded(monkeypatch):
    calls = []

    def fake_run_case(config, case, *, on_tick=None, backend="auto"):
        calls.append((config, case))
        names = [field.name for field in dataclasses.fields(RunMetrics)]
        metrics = RunMetrics(**{**dict.fromkeys(names, 0), "peak_torque_nm": [0.0, 0.0]})
        return CaseResult(case=case, metrics=metrics, log=None)

    monkeypatch.setattr(hic.apps.cli.paper, "run_case", fake_run_case)
    return calls


def test_every_paper_flag_sets_its_config_field(recorded):
    argv = ["paper", "--law", "dob", "--mass-scale", "1.3"]
    for flag, (_, value) in FLAGS.items():
        argv += [flag, str(value)]
    argv += ["--start", "0.31", "-0.02", "--end", "0.36", "0.21"]
    assert hic.apps.cli.main(argv) == 0
    [(config, case)] = recorded
    for flag, (field, value) in FLAGS.items():
        assert getattr(config, field) == pytest.approx(value), flag
    assert config.start == pytest.approx((0.31, -0.02))
    assert config.end == pytest.approx((0.36, 0.21))
    assert (case.law, case.mass_scale) == ("dob", 1.3)


def test_without_a_law_the_three_cases_share_the_mass_scale(recorded):
    assert hic.apps.cli.main(["paper", "--mass-scale", "0.7", "--alpha", "0.6"]) == 0
    assert [case.mass_scale for _, case in recorded] == [1.0, 0.7, 0.7]
    assert all(config.alpha == 0.6 and config.mass_scale == 0.7 for config, _ in recorded)
