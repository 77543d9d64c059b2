"""The CLI's --log, hic plot, the progress bar, --elbow and --plant."""

from __future__ import annotations

import io
import sys

import numpy as np
import pytest

import hic
from hic.apps.cli import main
from hic.exceptions import InvalidInput

SHORT = ["--duration", "0.4", "--move-duration", "0.3", "--substeps", "5"]


def test_log_round_trips_and_hic_plot_draws_it(tmp_path, capsys):
    log_path = tmp_path / "run.npz"
    assert main(["paper", "--law", "dob", *SHORT, "--log", str(log_path)]) == 0
    log = hic.load_log(log_path)
    assert log.time.shape[0] == 200  # 0.4 s at 500 Hz
    assert log.force_normal_true is not None
    figure = tmp_path / "run.png"
    assert main(["plot", str(log_path), "-o", str(figure), "--robot", "planar_2link"]) == 0
    assert figure.stat().st_size > 10_000
    assert f"wrote {figure}" in capsys.readouterr().out


def test_several_runs_write_one_log_each(tmp_path):
    assert main(["paper", *SHORT, "--log", str(tmp_path / "run.csv")]) == 0
    names = sorted(path.name for path in tmp_path.iterdir())
    assert names == [
        "run-dob-model-error.csv",
        "run-ideal-model-based.csv",
        "run-model-based-model-error.csv",
    ]


def test_a_log_with_an_unknown_suffix_is_refused_before_the_run(tmp_path, capsys, monkeypatch):
    monkeypatch.setattr(hic.Plant, "step", lambda *a, **k: pytest.fail("a plant step ran"))
    assert main(["paper", *SHORT, "--log", str(tmp_path / "run.txt")]) == 2
    assert "--log" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_hic_plot_names_a_bad_log_and_a_robot_of_the_wrong_size(tmp_path, capsys):
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a log")
    assert main(["plot", str(bad)]) == 2
    assert "LOG" in capsys.readouterr().err
    good = tmp_path / "run.npz"
    assert main(["paper", "--law", "model_based", *SHORT, "--log", str(good)]) == 0
    capsys.readouterr()
    assert main(["plot", str(good), "--robot", "panda"]) == 2
    assert "--robot" in capsys.readouterr().err


class _Terminal(io.StringIO):
    def isatty(self) -> bool:
        return True


def test_progress_bar_on_a_terminal_only(monkeypatch):
    terminal = _Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    assert main(["paper", "--law", "model_based", *SHORT]) == 0
    assert "model_based-mass-1" in terminal.getvalue() and "%" in terminal.getvalue()
    quiet = _Terminal()
    monkeypatch.setattr(sys, "stderr", quiet)
    assert main(["paper", "--law", "model_based", *SHORT, "--quiet"]) == 0
    assert "%" not in quiet.getvalue()
    pipe = io.StringIO()  # not a terminal: silent
    monkeypatch.setattr(sys, "stderr", pipe)
    assert main(["paper", "--law", "model_based", *SHORT]) == 0
    assert "%" not in pipe.getvalue()


def test_elbow_up_starts_on_the_other_branch(tmp_path):
    paths = {}
    for elbow in ("down", "up"):
        path = tmp_path / f"{elbow}.npz"
        assert (
            main(["paper", "--law", "model_based", *SHORT, "--elbow", elbow, "--log", str(path)])
            == 0
        )
        paths[elbow] = hic.load_log(path)
    down, up = paths["down"].q[0], paths["up"].q[0]
    assert down[1] > 0.0 > up[1]  # the elbow joint bends the other way
    np.testing.assert_allclose(paths["down"].position[0], paths["up"].position[0], atol=1e-6)


def test_mujoco_plant_from_the_command_line(capsys):
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs pip install 'hic[mujoco]'")
    assert main(["paper", "--law", "model_based", *SHORT, "--plant", "mujoco"]) == 0
    assert "model_based-mass-1" in capsys.readouterr().out


def test_make_plant_refuses_an_unknown_plant():
    from hic.sim.factory import make_plant

    robot = hic.load_robot("planar_2link")
    with pytest.raises(InvalidInput, match=r"^plant"):
        make_plant("bullet", robot, None, np.zeros(2), control_period=0.002, substeps=1)


def test_friction_flags_reach_the_plant_and_the_controller(tmp_path, capsys):
    log_path = tmp_path / "friction.npz"
    flags = ["--friction", "0.3", "--tangential-feedback", "normal_only"]
    assert main(["paper", "--law", "dob", *SHORT, *flags, "--log", str(log_path)]) == 0
    log = hic.load_log(log_path)
    assert log.force_true is not None
    normal = np.array([5.0, 1.0]) / np.sqrt(26.0)
    tangential = log.force_true - np.outer(log.force_true @ normal, normal)
    assert np.abs(tangential).max() > 0.1  # the sensor sees the friction force
    capsys.readouterr()
    assert main(["paper", *SHORT, "--friction", "-0.1"]) == 2
    assert "--friction" in capsys.readouterr().err
