"""``hic bench``: the quick run prints the tables and writes JSON; bad flags are named."""

import json
import subprocess
import sys

import pytest

from hic.apps.bench import BenchmarkReport
from hic.apps.bench.runner import DEFAULT_CALLS, DEFAULT_PLANT_PERIODS, DEFAULT_ROUNDS, QUICK
from hic.apps.cli import main


def test_the_quick_run_prints_the_tables_and_writes_json(tmp_path, capsys):
    target = tmp_path / "out" / "bench.json"
    argv = ["bench", "--quick", "--cases", "ideal-model-based", "--json", str(target)]
    assert main(argv) == 0
    out = capsys.readouterr()
    assert "| case | robot | law | step µs (python) | step µs (native) | floor µs |" in out.out
    assert "| ideal-model-based | planar_2link xy | model_based |" in out.out
    assert "| robot | nv | step µs python / native (× smallest) |" in out.out
    assert "machine: " in out.out and "pinocchio" in out.out
    assert f"wrote {target}" in out.out
    assert "ideal-model-based: recording" in out.err  # progress goes to stderr
    report = BenchmarkReport.from_dict(json.loads(target.read_text()))
    assert [case.case for case in report.cases] == ["ideal-model-based"]
    assert report.rounds == 3 and report.clock == "cpu"
    assert "this thread's CPU time" in out.out


@pytest.mark.parametrize(
    ("argv", "flag"),
    [
        (["--rounds", "0"], "--rounds"),
        (["--calls", "-5"], "--calls"),
        (["--plant-periods", "0"], "--plant-periods"),
        (["--seed", "-1"], "--seed"),
        (["--cases", "ideal-model-based", "no_such_case"], "--cases"),
    ],
)
def test_bad_values_are_named_errors_before_any_run(argv, flag, capsys):
    assert main(["bench", "--quick", *argv]) == 2
    err = capsys.readouterr().err
    assert err.startswith(f"hic: error: {flag}: expected")
    assert "recording" not in err  # refused before any run


def test_a_json_path_that_is_a_directory_is_refused(tmp_path, capsys):
    assert main(["bench", "--quick", "--json", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "--json" in err and "recording" not in err


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--rounds", "many"], "argument --rounds: invalid int value"),
        (["--seed", "1.5"], "argument --seed: invalid int value"),
        (["--clock", "sundial"], "argument --clock: invalid choice"),
    ],
)
def test_malformed_flags_are_usage_errors_naming_the_flag(argv, message, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["bench", *argv])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err
    assert "usage: hic bench" in err and message in err


def test_the_help_states_the_library_s_defaults(capsys):
    with pytest.raises(SystemExit):
        main(["bench", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    for flag, default, quick in (
        ("--rounds", DEFAULT_ROUNDS, QUICK["rounds"]),
        ("--calls", DEFAULT_CALLS, QUICK["calls"]),
        ("--plant-periods", DEFAULT_PLANT_PERIODS, QUICK["plant_periods"]),
    ):
        assert f"(default: {default}; {quick} with --quick)" in text, flag
    assert f"{QUICK['duration_s']:g} s real-time runs" in text


def test_the_parser_does_not_import_the_benchmark():
    code = (
        "import sys; from hic.apps.cli import build_parser; build_parser(); "
        "print('hic.apps.bench' in sys.modules)"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
