"""``--fast`` (the default) and ``--no-fast`` on ``hic paper`` and ``hic run``: the same results."""

from __future__ import annotations

import json

import pytest

from hic.apps.cli import main

PAPER = ["paper", "--law", "dob", "--mass-scale", "0.5", "--duration", "1.8"]
"""Through the impact (about 1.33 s) and into sliding."""


def _cases(path):
    return json.loads(path.read_text())["cases"]


def test_paper_fast_gives_the_readable_step_s_metrics(tmp_path):
    slow, fast = tmp_path / "slow.json", tmp_path / "fast.json"
    assert main([*PAPER, "--quiet", "--no-fast", "--json", str(slow)]) == 0
    assert main([*PAPER, "--quiet", "--json", str(fast)]) == 0
    (expected,), (actual,) = _cases(slow), _cases(fast)
    assert expected["contact_losses"] == 0 and expected["first_contact_time_s"] is not None
    for key in ("first_contact_time_s", "peak_force_n", "steady_force_error_n"):
        assert actual[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


def test_run_fast_gives_the_readable_step_s_metrics(tmp_path):
    argv = ["run", "panda_sphere_circle", "--law", "dob", "--duration", "2.2", "--quiet"]
    slow, fast = tmp_path / "slow.json", tmp_path / "fast.json"
    assert main([*argv, "--no-fast", "--json", str(slow)]) == 0
    assert main([*argv, "--fast", "--json", str(fast)]) == 0
    (expected,), (actual,) = _cases(slow), _cases(fast)
    assert expected["contact_losses"] == 0
    for key in ("peak_force_n", "steady_force_error_n", "max_tangential_error_contact_m"):
        assert actual[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


def test_no_fast_runs_the_readable_step(monkeypatch, tmp_path):
    import hic.control.controller

    seen = []
    original = hic.control.controller.HybridImpedanceController.__init__

    def spy(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        seen.append(kwargs.get("fast"))
        original(self, *args, **kwargs)

    monkeypatch.setattr(hic.control.controller.HybridImpedanceController, "__init__", spy)
    assert main([*PAPER, "--quiet", "--duration", "0.1", "--no-fast"]) == 0
    assert main([*PAPER, "--quiet", "--duration", "0.1"]) == 0
    assert seen == [False, True]
