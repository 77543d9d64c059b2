"""``--fast`` on ``hic paper`` and ``hic run``: the compiled step, the same results."""

from __future__ import annotations

import importlib.util
import json

import pytest

from hic.cli import main

pytest.importorskip("numba")

PAPER = ["paper", "--law", "dob", "--mass-scale", "0.5", "--duration", "1.8"]
"""Through the impact (about 1.33 s) and into sliding."""


def _cases(path):
    return json.loads(path.read_text())["cases"]


def test_paper_fast_gives_the_readable_step_s_metrics(tmp_path):
    slow, fast = tmp_path / "slow.json", tmp_path / "fast.json"
    assert main([*PAPER, "--quiet", "--json", str(slow)]) == 0
    assert main([*PAPER, "--quiet", "--fast", "--json", str(fast)]) == 0
    (expected,), (actual,) = _cases(slow), _cases(fast)
    assert expected["contact_losses"] == 0 and expected["first_contact_time_s"] is not None
    for key in ("first_contact_time_s", "peak_force_n", "steady_force_error_n"):
        assert actual[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


def test_run_fast_gives_the_readable_step_s_metrics(tmp_path):
    argv = ["run", "panda_sphere_circle", "--law", "dob", "--duration", "2.2", "--quiet"]
    slow, fast = tmp_path / "slow.json", tmp_path / "fast.json"
    assert main([*argv, "--json", str(slow)]) == 0
    assert main([*argv, "--fast", "--json", str(fast)]) == 0
    (expected,), (actual,) = _cases(slow), _cases(fast)
    assert expected["contact_losses"] == 0
    for key in ("peak_force_n", "steady_force_error_n", "max_tangential_error_contact_m"):
        assert actual[key] == pytest.approx(expected[key], rel=1e-9, abs=1e-9), key


def test_fast_without_numba_names_the_flag_and_the_extra(monkeypatch, tmp_path, capsys):
    original = importlib.util.find_spec
    monkeypatch.setattr(
        importlib.util,
        "find_spec",
        lambda name, *a, **k: None if name == "numba" else original(name, *a, **k),
    )
    output = tmp_path / "out.json"
    assert main([*PAPER, "--fast", "--json", str(output)]) == 2
    error = capsys.readouterr().err
    assert "--fast" in error and "hic[fast]" in error
    assert not output.exists()  # refused before any run
