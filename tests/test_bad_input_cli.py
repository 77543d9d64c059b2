"""Bad input on the command line: refused before the first simulation, naming the flag.

Each kind of bad input must give exit status 2 and a message that starts
with the flag (``hic: error: --q-cutoff: expected ...``), before anything
runs: ``Plant.step`` and the MeshCat ``Viewer`` are replaced by functions
that fail the test if called, and the output directory must be left exactly
as it was (no file, no half-written or temporary file). The old hangs
(``--control-rate 1e9``, ``--substeps 1000000000``, ``--duration 1e12``)
are among them: they now fail by construction before any work.
"""

from __future__ import annotations

import collections
import dataclasses
import errno
import json
import os
import sys
from collections.abc import Callable
from pathlib import Path

import pytest

import hic.apps.cli
import hic.apps.cli.outputs
import hic.apps.cli.paper
import hic.apps.visualization
import hic.sim.plant
from hic.apps.cli import main
from hic.apps.study import CaseResult
from hic.logs.metrics import RunMetrics

SHORT = ["--law", "model_based", "--duration", "0.1", "--move-start", "0.0"]
"""A paper run of 50 ticks, for the tests that do run."""


def _snapshot(root: Path) -> set[str]:
    """Every entry under ``root``, hidden ones included."""
    return {str(path.relative_to(root)) for path in root.rglob("*")}


@pytest.fixture
def nothing_runs(monkeypatch):
    """Fail the test if a plant is stepped or a MeshCat viewer is built."""

    def step(*args, **kwargs):
        raise AssertionError("Plant.step was called: a simulation ran before the refusal")

    def viewer(*args, **kwargs):
        raise AssertionError("a MeshCat Viewer was built before the refusal")

    monkeypatch.setattr(hic.sim.plant.Plant, "step", step)
    monkeypatch.setattr(hic.apps.visualization, "Viewer", viewer)


def _no_matplotlib(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in [key for key in sys.modules if key.split(".")[0] == "matplotlib"]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "matplotlib", None)


def _no_meshcat(monkeypatch: pytest.MonkeyPatch) -> None:
    for name in [key for key in sys.modules if key.split(".")[0] == "meshcat"]:
        monkeypatch.setitem(sys.modules, name, None)
    monkeypatch.setitem(sys.modules, "meshcat", None)


def _full_disk(monkeypatch: pytest.MonkeyPatch) -> None:
    usage = collections.namedtuple("usage", "total used free")
    monkeypatch.setattr(
        hic.apps.cli.outputs.shutil, "disk_usage", lambda path: usage(10**9, 10**9, 0)
    )


# Each case: (id, argv with "{tmp}" for the output directory, the flag named,
# an optional setup(tmp_path, monkeypatch)).
Setup = Callable[[Path, pytest.MonkeyPatch], None] | None


def _mkdir(name: str) -> Setup:
    return lambda tmp, monkeypatch: (tmp / name).mkdir()


def _file(name: str) -> Setup:
    return lambda tmp, monkeypatch: (tmp / name).write_text("not a directory")


CASES: list[tuple[str, list[str], str, Setup]] = [
    # The old hangs: resource limits, refused before any work.
    ("paper-control-rate-1e9", ["paper", "--control-rate", "1e9"], "--control-rate", None),
    ("paper-substeps-1e9", ["paper", "--substeps", "1000000000"], "--substeps", None),
    (
        "run-substeps-1e9",
        ["run", "ur5_tilted_plane", "--substeps", "1000000000"],
        "--substeps",
        None,
    ),
    ("paper-duration-1e12", ["paper", "--duration", "1e12"], "--duration", None),
    ("run-duration-1e12", ["run", "ur5_tilted_plane", "--duration", "1e12"], "--duration", None),
    (
        "paper-log-memory",
        ["paper", "--duration", "1e4", "--substeps", "1"],
        "--duration",
        None,
    ),
    ("paper-duration-below-one-period", ["paper", "--duration", "0.001"], "--duration", None),
    ("surface-error-one-number", ["paper", "--surface-error", "10"], "--surface-error", None),
    ("surface-error-text", ["paper", "--surface-error", "a,b"], "--surface-error", None),
    ("surface-error-tilt-90", ["paper", "--surface-error", "90,0"], "--surface-error", None),
    (
        "run-surface-error-nan",
        ["run", "panda_tilted_plane", "--surface-error", "nan,0"],
        "--surface-error",
        None,
    ),
    # Parameter values and combinations.
    ("q-cutoff-above-nyquist", ["paper", "--q-cutoff", "300"], "--q-cutoff", None),
    ("q-cutoff-at-nyquist", ["paper", "--law", "dob", "--q-cutoff", "250"], "--q-cutoff", None),
    ("q-cutoff-zero", ["paper", "--q-cutoff", "0"], "--q-cutoff", None),
    ("force-desired-nan", ["paper", "--force-desired", "nan"], "--force-desired", None),
    ("force-desired-negative", ["paper", "--force-desired", "-5"], "--force-desired", None),
    ("force-desired-huge", ["paper", "--force-desired", "2e6"], "--force-desired", None),
    ("start-far-inside", ["paper", "--start", "10", "10"], "--start", None),
    ("start-out-of-reach", ["paper", "--start", "-10", "-10"], "--start", None),
    ("start-inside-the-wall", ["paper", "--start", "0.45", "0.0"], "--start", None),
    ("start-nan", ["paper", "--start", "nan", "0.1"], "--start", None),
    ("end-out-of-reach", ["paper", "--end", "10", "10"], "--end", None),
    ("control-rate-zero", ["paper", "--control-rate", "0"], "--control-rate", None),
    ("control-rate-nan", ["paper", "--control-rate", "nan"], "--control-rate", None),
    ("substeps-zero", ["paper", "--substeps", "0"], "--substeps", None),
    ("duration-nan", ["paper", "--duration", "nan"], "--duration", None),
    ("mass-scale-zero", ["paper", "--mass-scale", "0"], "--mass-scale", None),
    ("move-duration-zero", ["paper", "--move-duration", "0"], "--move-duration", None),
    ("move-start-negative", ["paper", "--move-start", "-1"], "--move-start", None),
    ("alpha-nan", ["paper", "--alpha", "nan"], "--alpha", None),
    (
        "damping-position-negative",
        ["paper", "--damping-position", "-1"],
        "--damping-position",
        None,
    ),
    (
        "impedance-stiffness-inf",
        ["paper", "--impedance-stiffness", "inf"],
        "--impedance-stiffness",
        None,
    ),
    (
        "environment-stiffness-zero",
        ["paper", "--environment-stiffness", "0"],
        "--environment-stiffness",
        None,
    ),
    (
        "environment-stiffness-1e12-without-allow-unstable",
        ["paper", "--stiffness", "1e12"],
        "--environment-stiffness",
        None,
    ),
    ("damping-ratio-negative", ["paper", "--damping-ratio", "-1"], "--damping-ratio", None),
    ("force-noise-negative", ["paper", "--force-noise", "-1"], "--force-noise", None),
    ("force-bias-wrong-count", ["paper", "--force-bias", "1", "2", "3"], "--force-bias", None),
    ("sensor-delay-negative", ["paper", "--sensor-delay", "-1"], "--sensor-delay", None),
    ("run-alpha-negative", ["run", "ur5_tilted_plane", "--alpha", "-1"], "--alpha", None),
    (
        "run-environment-stiffness-negative",
        ["run", "ur5_tilted_plane", "--environment-stiffness", "-5"],
        "--environment-stiffness",
        None,
    ),
    (
        "run-mass-scale-zero",
        ["run", "ur5_tilted_plane", "--law", "dob", "--mass-scale", "0"],
        "--mass-scale",
        None,
    ),
    ("run-duration-zero", ["run", "ur5_tilted_plane", "--duration", "0"], "--duration", None),
    ("run-substeps-zero", ["run", "ur5_tilted_plane", "--substeps", "0"], "--substeps", None),
    (
        "run-force-bias-wrong-count",
        ["run", "ur5_tilted_plane", "--force-bias", "1", "2"],
        "--force-bias",
        None,
    ),
    # Output paths.
    ("json-is-a-directory", ["paper", "--json", "{tmp}/out"], "--json", _mkdir("out")),
    ("json-parent-is-a-file", ["paper", "--json", "{tmp}/f/x.json"], "--json", _file("f")),
    (
        "json-ancestor-is-a-file",
        ["paper", "--json", "{tmp}/f/a/b/x.json"],
        "--json",
        _file("f"),
    ),
    ("json-unwritable", ["paper", "--json", "/proc/hic-test/x.json"], "--json", None),
    (
        "json-full-disk",
        ["paper", "--json", "{tmp}/x.json"],
        "--json",
        lambda tmp, monkeypatch: _full_disk(monkeypatch),
    ),
    ("plot-unknown-format", ["paper", "--plot", "{tmp}/fig.xyz"], "--plot", None),
    ("plot-no-extension", ["paper", "--plot", "{tmp}/fig"], "--plot", None),
    ("plot-is-the-json", ["paper", "--json", "{tmp}/a", "--plot", "{tmp}/a"], "--plot", None),
    (
        "plot-without-matplotlib",
        ["paper", "--plot", "{tmp}/fig.png"],
        "--plot",
        lambda tmp, monkeypatch: _no_matplotlib(monkeypatch),
    ),
    (
        "html-is-a-directory",
        ["paper", "--law", "dob", "--html", "{tmp}/rec.html"],
        "--html",
        _mkdir("rec.html"),
    ),
    (
        "html-case-file-is-the-json",
        ["paper", "--json", "{tmp}/rec-ideal-model-based.html", "--html", "{tmp}/rec.html"],
        "--html",
        None,
    ),
    (
        "html-without-meshcat",
        ["paper", "--html", "{tmp}/rec.html"],
        "--html",
        lambda tmp, monkeypatch: _no_meshcat(monkeypatch),
    ),
    (
        "meshcat-without-meshcat",
        ["paper", "--meshcat"],
        "--meshcat",
        lambda tmp, monkeypatch: _no_meshcat(monkeypatch),
    ),
    ("run-json-is-a-directory", ["run", "ur5_tilted_plane", "--json", "{tmp}"], "--json", None),
    # The MeshCat host.
    ("host-bad-ipv4", ["paper", "--meshcat", "--host", "999.1.1.1"], "--host", None),
    ("host-not-this-machine", ["paper", "--meshcat", "--host", "192.0.2.1"], "--host", None),
    ("host-bad-name", ["paper", "--meshcat", "--host", "bad_host!"], "--host", None),
]

if os.path.exists("/dev/full"):
    CASES.append(("json-is-a-device", ["paper", "--json", "/dev/full"], "--json", None))


@pytest.mark.parametrize(
    ("argv", "flag", "setup"), [c[1:] for c in CASES], ids=[c[0] for c in CASES]
)
def test_bad_input_is_refused_before_anything_runs(
    argv, flag, setup, nothing_runs, tmp_path, monkeypatch, capsys
):
    if setup is not None:
        setup(tmp_path, monkeypatch)
    before = _snapshot(tmp_path)
    code = main([arg.replace("{tmp}", str(tmp_path)) for arg in argv])
    captured = capsys.readouterr()
    assert code == 2, captured
    assert f"hic: error: {flag}: " in captured.err
    assert "| case |" not in captured.out  # no table: nothing was simulated
    assert _snapshot(tmp_path) == before  # no file, no temporary file


def test_at_least_thirty_kinds_of_bad_input_are_covered():
    assert len({case[0] for case in CASES}) >= 30


def test_a_value_argparse_cannot_parse_names_the_flag(nothing_runs, capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["paper", "--substeps", "1e9"])  # an int flag
    assert exit_info.value.code == 2
    assert "--substeps" in capsys.readouterr().err


def test_bad_host_fails_fast_without_starting_a_server(nothing_runs, capsys):
    # The old behaviour: a 21 s wait, then "port busy". The Viewer is never built.
    assert main(["paper", "--meshcat", "--host", "999.1.1.1"]) == 2
    err = capsys.readouterr().err
    assert "--host" in err and "IPv4" in err and "port" not in err


# -------------------------------------------------- what --no-resource-limits lifts
@pytest.fixture
def fake_runs(monkeypatch):
    """Replace the paper's runs by a stub that builds the case's plant and records it."""
    calls = []

    def fake_run_case(config, case, *, on_tick=None, backend="auto"):
        from hic.model.loading import load_robot

        # The plant run_case would build: allowed only with the limits off.
        robot = load_robot("planar_2link")
        plant = hic.sim.plant.Plant(robot, None, [0.1, 1.5], substeps=config.substeps)
        calls.append((config, case, plant))
        names = [field.name for field in dataclasses.fields(RunMetrics)]
        metrics = RunMetrics(**{**dict.fromkeys(names, 0), "peak_torque_nm": [0.0, 0.0]})
        return CaseResult(case=case, metrics=metrics, log=None)

    monkeypatch.setattr(hic.apps.cli.paper, "run_case", fake_run_case)
    return calls


def test_no_resource_limits_goes_past_the_substep_cap(fake_runs):
    argv = ["paper", "--law", "model_based", "--substeps", "200000", "--no-resource-limits"]
    assert main(argv) == 0
    [(config, _, plant)] = fake_runs
    assert config.substeps == plant.substeps == 200_000


def test_no_resource_limits_goes_past_the_total(fake_runs):
    assert main(["paper", "--law", "dob", "--duration", "1e12", "--no-resource-limits"]) == 0
    assert fake_runs[0][0].duration_s == 1e12


def test_without_the_flag_the_same_run_is_refused(fake_runs, capsys):
    assert main(["paper", "--law", "model_based", "--substeps", "200000"]) == 2
    assert "--no-resource-limits" in capsys.readouterr().err
    assert not fake_runs


# ------------------------------------------------------------ atomic writes
def test_json_replaces_a_symlink_instead_of_following_it(tmp_path):
    target = tmp_path / "precious.txt"
    target.write_text("keep me")
    link = tmp_path / "out.json"
    link.symlink_to(target)
    assert main(["paper", *SHORT, "--json", str(link)]) == 0
    assert target.read_text() == "keep me"
    assert not link.is_symlink()
    assert json.loads(link.read_text())["cases"]
    assert _snapshot(tmp_path) == {"precious.txt", "out.json"}  # no temporary file left


def test_html_replaces_a_symlink_instead_of_following_it(tmp_path):
    pytest.importorskip("meshcat")
    target = tmp_path / "precious.html"
    target.write_text("keep me")
    link = tmp_path / "rec.html"
    link.symlink_to(target)
    assert main(["paper", *SHORT, "--html", str(link)]) == 0
    assert target.read_text() == "keep me"
    assert not link.is_symlink() and "<script" in link.read_text()
    assert _snapshot(tmp_path) == {"precious.html", "rec.html"}


def test_missing_parent_directories_are_created_at_the_write(tmp_path):
    output = tmp_path / "a" / "b" / "metrics.json"
    assert main(["paper", *SHORT, "--json", str(output)]) == 0
    assert json.loads(output.read_text())["cases"]


def test_a_write_that_fails_names_the_flag_and_leaves_no_file(tmp_path, monkeypatch, capsys):
    def full(self, *args, **kwargs):
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Path, "write_text", full)
    existing = tmp_path / "metrics.json"
    os.close(os.open(existing, os.O_CREAT | os.O_WRONLY))  # an old, empty result
    assert main(["paper", *SHORT, "--json", str(existing)]) == 2
    err = capsys.readouterr().err
    assert "hic: error: --json: " in err and "No space left on device" in err
    assert _snapshot(tmp_path) == {"metrics.json"}  # the temporary file is gone
    assert existing.stat().st_size == 0  # and the old file untouched


def test_a_plant_that_diverges_blames_the_wall_and_the_substeps_not_q(capsys):
    argv = ["paper", "--law", "model_based", "--environment-stiffness", "1e12"]
    assert main([*argv, "--allow-unstable"]) == 2
    err = capsys.readouterr().err
    assert "hic: error: plant diverged" in err
    assert "k_e" in err and "substeps" in err and "--environment-stiffness" in err
    assert "q:" not in err and "expected finite values" not in err
