"""The ``hic`` command line."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

from hic.apps.cli import build_parser, main

SHORT = ["--duration", "0.3", "--move-duration", "0.2", "--move-start", "0.0"]


def test_single_law_writes_json_with_the_metrics(tmp_path, capsys):
    output = tmp_path / "out" / "metrics.json"
    assert (
        main(["paper", "--law", "dob", "--mass-scale", "0.7", *SHORT, "--json", str(output)]) == 0
    )
    payload = json.loads(output.read_text())
    assert len(payload["cases"]) == 1
    case = payload["cases"][0]
    assert case["law"] == "dob"
    assert case["mass_scale"] == 0.7
    for key in (
        "name",
        "first_contact_time_s",
        "peak_force_n",
        "steady_force_error_n",
        "contact_losses",
        "max_tangential_error_contact_m",
        "rms_tracking_error_free_m",
        "peak_torque_nm",
        "saturated",
    ):
        assert key in case
    assert len(case["peak_torque_nm"]) == 2
    assert "| dob-mass-0.7 | dob |" in capsys.readouterr().out


def test_without_law_runs_the_three_cases(tmp_path):
    output = tmp_path / "metrics.json"
    assert main(["paper", *SHORT, "--json", str(output)]) == 0
    cases = json.loads(output.read_text())["cases"]
    assert [(c["law"], c["mass_scale"]) for c in cases] == [
        ("model_based", 1.0),
        ("dob", 0.5),
        ("model_based", 0.5),
    ]


def test_plot_is_written(tmp_path):
    pytest.importorskip("matplotlib")
    output = tmp_path / "fig.png"
    assert main(["paper", "--law", "model_based", *SHORT, "--plot", str(output)]) == 0
    assert output.stat().st_size > 10_000


def test_every_parameter_is_a_flag():
    args = build_parser().parse_args(
        [
            "paper",
            "--law",
            "dob",
            "--alpha",
            "0.5",
            "--mass-scale",
            "1.5",
            "--stiffness",
            "5e4",
            "--force-desired",
            "10",
            "--control-rate",
            "1000",
            "--substeps",
            "20",
            "--q-cutoff",
            "40",
            "--start",
            "0.3",
            "0.0",
            "--end",
            "0.3",
            "0.2",
            "--move-start",
            "0.1",
            "--move-duration",
            "1.0",
            "--duration",
            "1.5",
            "--damping-position",
            "30",
            "--damping-force",
            "80",
            "--impedance-stiffness",
            "300",
        ]
    )
    assert (args.alpha, args.mass_scale, args.stiffness, args.q_cutoff) == (0.5, 1.5, 5e4, 40.0)
    assert args.start == [0.3, 0.0] and args.end == [0.3, 0.2]


def test_bad_value_is_a_clear_error(capsys):
    assert main(["paper", "--alpha", "-1", *SHORT]) == 2
    assert "alpha" in capsys.readouterr().err


def test_console_entry_point_runs():
    result = subprocess.run(
        [sys.executable, "-m", "hic", "paper", "--law", "model_based", *SHORT],
        capture_output=True,
        text=True,
        check=False,
    )
    assert result.returncode == 0, result.stderr
    assert "model_based" in result.stdout


def test_unwritable_output_is_a_clear_error(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("not a directory")
    assert main(["paper", "--law", "model_based", *SHORT, "--json", str(target / "x.json")]) == 2
    assert "hic: error:" in capsys.readouterr().err


def test_plot_without_matplotlib_names_the_extra(monkeypatch, tmp_path):
    import hic.apps.plotting
    from hic.exceptions import MissingDependency

    monkeypatch.setitem(sys.modules, "matplotlib", None)  # import matplotlib now fails
    with pytest.raises(MissingDependency, match=r"hic\[plot\]"):
        hic.apps.plotting.plot_study([], tmp_path / "x.png")


def test_list_names_every_scenario(capsys):
    from hic.apps.scenarios import SCENARIOS

    assert main(["list"]) == 0
    out = capsys.readouterr().out
    for name, scenario in SCENARIOS.items():
        assert name in out and scenario.description in out


def test_run_one_law_of_a_scenario_writes_json(tmp_path, capsys):
    output = tmp_path / "run.json"
    argv = ["run", "ur5_tilted_plane", "--law", "dob", "--duration", "1.6", "--substeps", "10"]
    assert main([*argv, "--json", str(output)]) == 0
    payload = json.loads(output.read_text())
    cases = payload["cases"]
    assert [(c["law"], c["mass_scale"]) for c in cases] == [("dob", 0.7)]
    assert payload["settings"]["scenario"] == "ur5_tilted_plane"
    assert payload["settings"]["rotating_frame_terms"] is True
    assert payload["settings"]["substeps"] == 10
    assert cases[0]["first_contact_time_s"] is not None  # the approach reaches the plane
    assert len(cases[0]["peak_torque_nm"]) == 6
    out = capsys.readouterr().out
    assert "| ur5_tilted_plane/dob-mass-0.7 | dob |" in out


def test_run_without_rotating_frame_terms_says_so(capsys):
    argv = ["run", "panda_sphere_circle", "--law", "model_based", "--duration", "0.1"]
    assert main([*argv, "--no-rotating-frame-terms"]) == 0
    assert "rotating-frame (Ṙ) terms off" in capsys.readouterr().out


def test_run_unknown_scenario_lists_the_scenarios(capsys):
    assert main(["run", "nope"]) == 2
    err = capsys.readouterr().err
    assert "scenario 'nope' is unknown" in err and "panda_sphere_circle" in err


def test_html_records_one_file_per_run(tmp_path, capsys):
    pytest.importorskip("meshcat")
    target = tmp_path / "rec.html"
    assert main(["paper", "--duration", "0.1", "--html", str(target)]) == 0
    written = sorted(path.name for path in tmp_path.glob("*.html"))
    assert written == [
        "rec-dob-model-error.html",
        "rec-ideal-model-based.html",
        "rec-model-based-model-error.html",
    ]
    assert "wrote" in capsys.readouterr().out


def test_html_of_a_single_run_is_the_file_named(tmp_path):
    pytest.importorskip("meshcat")
    target = tmp_path / "one.html"
    argv = ["run", "panda_sphere_circle", "--law", "dob", "--duration", "0.1"]
    assert main([*argv, "--html", str(target)]) == 0
    text = target.read_text()
    assert "<script" in text and len(text) > 100_000  # the viewer and the Panda's meshes


def test_meshcat_live_prints_the_local_url_and_stops_the_server(capsys):
    pytest.importorskip("meshcat")
    assert main(["paper", "--law", "model_based", "--duration", "0.1", "--meshcat"]) == 0
    out = capsys.readouterr().out
    assert "MeshCat live view: open http://127.0.0.1:" in out
    assert not _meshcat_processes()  # no server left behind


def _meshcat_processes() -> list[str]:
    """Command lines of running processes that mention meshcat (Linux /proc)."""
    found = []
    for cmdline in Path("/proc").glob("[0-9]*/cmdline"):
        try:
            text = cmdline.read_bytes().replace(b"\0", b" ").decode(errors="replace")
        except OSError:  # the process ended meanwhile
            continue
        if "meshcat" in text and "pytest" not in text:
            found.append(text)
    return found


def test_html_without_meshcat_fails_before_any_run(monkeypatch, tmp_path, capsys):
    monkeypatch.setitem(sys.modules, "meshcat", None)  # import meshcat now fails
    argv = ["run", "panda_sphere_circle", "--law", "dob", "--html", str(tmp_path / "x.html")]
    assert main(argv) == 2
    captured = capsys.readouterr()
    assert "hic[viz]" in captured.err
    assert "| case |" not in captured.out  # nothing was simulated
