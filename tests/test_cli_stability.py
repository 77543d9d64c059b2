"""The ``hic stability`` command."""

from __future__ import annotations

import json

import pytest

from hic.apps.cli import build_parser, main
from hic.apps.cli.stability import PAPER_NORMAL_INERTIA


def test_paper_point_is_stable(capsys):
    assert main(["stability"]) == 0
    out = capsys.readouterr().out
    assert "hic stability (model_based, T = 2 ms)" in out
    assert f"W_nn = {PAPER_NORMAL_INERTIA:.4g} kg" in out
    for label in (
        "spectral radius",
        "damping ratio",
        "margin",
        "stable B_fd",
        "largest stable k_e",
    ):
        assert label in out
    assert "STABLE" in out


def test_unstable_gains_exit_1(capsys):
    assert main(["stability", "--damping-force", "600"]) == 1
    out = capsys.readouterr().out
    assert "UNSTABLE: damping_force = 600 N s/m" in out
    assert "stable B_fd:" in out


def test_damping_ratio_designs_the_gain(capsys):
    argv = ["stability", "--damping-ratio", "1", "--normal-inertia", "0.494"]
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "designed B_fd = 248.3 N s/m for ζ = 1 (reached" in out


def test_unreachable_ratio_warns(capsys):
    assert main(["stability", "--law", "dob", "--damping-ratio", "1"]) == 0
    captured = capsys.readouterr()
    assert captured.err.startswith("hic: warning: damping ratio ζ = 1 is not reachable")
    assert "NOT reachable" in captured.out


def test_no_stable_gain_is_an_error(capsys):
    argv = [
        "stability",
        "--alpha",
        "1.5",
        "--environment-stiffness",
        "1e8",
        "--damping-ratio",
        "0.5",
        "--normal-inertia",
        "0.494",
    ]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.startswith("hic: error: damping_force")
    assert "would be stable" in err


def test_ranges_use_the_worst_sample(tmp_path, capsys):
    output = tmp_path / "out" / "stability.json"
    argv = [
        "stability",
        "--law",
        "dob",
        "--mass-scale",
        "0.7",
        "--stiffness-range",
        "5e4",
        "2e5",
        "--inertia-range",
        "0.3",
        "0.6",
        "--delay-ticks",
        "1",
        "--json",
        str(output),
    ]
    code = main(argv)
    out = capsys.readouterr().out
    assert "worst of 35 samples" in out
    payload = json.loads(output.read_text())
    assert code == (0 if payload["stable"] else 1)
    assert payload["samples"] == 35
    assert payload["loop"]["law"] == "dob"
    assert payload["loop"]["nominal_inertia_ratio"] == 0.7
    assert payload["loop"]["delay_ticks"] == 1
    assert len(payload["eigenvalues"]) == 7  # δ, v, 4 DOB states, 1 delayed sample
    for key in ("spectral_radius", "damping_ratio", "margin", "stable_damping_interval"):
        assert key in payload


def test_json_of_the_default(tmp_path):
    output = tmp_path / "paper.json"
    assert main(["stability", "--json", str(output)]) == 0
    payload = json.loads(output.read_text())
    assert payload["stable"] is True
    assert payload["margin"] == pytest.approx(1.0 - payload["spectral_radius"])
    low, high = payload["stable_damping_interval"]
    assert low == 0.0 and high == pytest.approx(334.8, rel=1e-3)
    assert payload["max_stable_stiffness"] == pytest.approx(6.986e5, rel=1e-3)
    assert payload["design"] is None


def test_plot_is_written(tmp_path):
    pytest.importorskip("matplotlib")
    output = tmp_path / "maps.png"
    assert main(["stability", "--law", "dob", "--plot", str(output)]) == 0
    assert output.stat().st_size > 20_000


@pytest.mark.parametrize(
    ("argv", "name"),
    [
        (["--alpha", "-1"], "alpha"),
        (["--control-rate", "0"], "--control-rate"),
        (["--damping-force", "0"], "damping_force"),
        (["--normal-inertia", "nan"], "normal_inertia"),
        (["--stiffness-range", "1e5", "1e4"], "--stiffness-range"),
        (["--law", "dob", "--q-cutoff", "300"], "q_cutoff_hz"),
        (["--delay-ticks", "-2"], "delay_ticks"),
        (["--damping-ratio", "2"], "damping_ratio"),
    ],
)
def test_bad_values_are_hic_errors(argv, name, capsys):
    assert main(["stability", *argv]) == 2
    assert capsys.readouterr().err.startswith(f"hic: error: {name}")


def test_exclusive_flags_and_help(capsys):
    with pytest.raises(SystemExit):
        main(["stability", "--damping-force", "100", "--damping-ratio", "1"])
    help_text = build_parser()._subparsers._group_actions[0].choices["stability"].format_help()
    assert "Exit status: 0 stable, 1 unstable" in " ".join(help_text.split())
