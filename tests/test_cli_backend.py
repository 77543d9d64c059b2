"""``--backend`` on ``hic paper`` and ``hic run``: the compiled and the readable step agree."""

from __future__ import annotations

import json

import pytest

from hic.apps.cli import main

PAPER = ["paper", "--law", "dob", "--mass-scale", "0.5", "--duration", "1.8"]
"""Through the impact (about 1.33 s) and into sliding."""


def _cases(path):
    return json.loads(path.read_text())["cases"]


def test_paper_native_gives_the_readable_step_s_metrics(tmp_path):
    slow, fast = tmp_path / "slow.json", tmp_path / "fast.json"
    assert main([*PAPER, "--quiet", "--backend", "python", "--json", str(slow)]) == 0
    assert main([*PAPER, "--quiet", "--json", str(fast)]) == 0
    (expected,), (actual,) = _cases(slow), _cases(fast)
    assert expected["contact_losses"] == 0 and expected["first_contact_time_s"] is not None
    for key in ("first_contact_time_s", "peak_force_n", "steady_force_error_n"):
        assert actual[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


def test_run_native_gives_the_readable_step_s_metrics(tmp_path):
    argv = ["run", "panda_sphere_circle", "--law", "dob", "--duration", "2.2", "--quiet"]
    slow, fast = tmp_path / "slow.json", tmp_path / "fast.json"
    assert main([*argv, "--backend", "python", "--json", str(slow)]) == 0
    assert main([*argv, "--backend", "native", "--json", str(fast)]) == 0
    (expected,), (actual,) = _cases(slow), _cases(fast)
    assert expected["contact_losses"] == 0
    for key in ("peak_force_n", "steady_force_error_n", "max_tangential_error_contact_m"):
        assert actual[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


@pytest.fixture
def backends_chosen(monkeypatch):
    import hic.control.controller

    seen: list[str] = []
    original = hic.control.controller.HybridImpedanceController.__init__

    def spy(self, *args, **kwargs):  # type: ignore[no-untyped-def]
        original(self, *args, **kwargs)
        seen.append(self.backend)

    monkeypatch.setattr(hic.control.controller.HybridImpedanceController, "__init__", spy)
    return seen


def test_backend_flag_picks_the_step(backends_chosen):
    short = [*PAPER, "--quiet", "--duration", "0.1"]
    assert main([*short, "--backend", "python"]) == 0
    assert main(short) == 0  # auto: the compiled step runs the paper's controller
    assert main([*short, "--backend", "native"]) == 0
    assert backends_chosen == ["python", "native", "native"]


def test_fast_flags_still_work_with_a_deprecation_note(backends_chosen, capsys):
    short = [*PAPER, "--quiet", "--duration", "0.1"]
    assert main([*short, "--no-fast"]) == 0
    assert "--no-fast is deprecated: use --backend python" in capsys.readouterr().err
    assert main([*short, "--fast"]) == 0
    assert "--fast is deprecated: use --backend native" in capsys.readouterr().err
    assert backends_chosen == ["python", "native"]


def test_a_bad_backend_names_the_flag(capsys):
    with pytest.raises(SystemExit):
        main([*PAPER, "--backend", "numba"])
    assert "--backend" in capsys.readouterr().err
