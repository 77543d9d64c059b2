"""The CLI's --log-every: one tick in N saved to --log, validated before any run."""

from __future__ import annotations

import numpy as np
import pytest

import hic
from hic.apps.cli import main

SHORT = ["--duration", "0.4", "--move-duration", "0.3", "--substeps", "5"]


def test_log_every_saves_one_tick_in_n(tmp_path, capsys):
    path = tmp_path / "run.npz"
    assert main(["paper", "--law", "dob", *SHORT, "--log", str(path), "--log-every", "4"]) == 0
    log = hic.load_log(path)
    assert log.record_every == 4 and len(log.time) == 50  # 200 ticks at 500 Hz, one in 4
    np.testing.assert_allclose(log.time, np.arange(50) * 0.008, atol=1e-12)
    assert "wrote" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("flags", "message"),
    [
        (["--log-every", "0"], "--log-every: expected an integer >= 1, got 0"),
        (["--log-every", "-2"], "--log-every: expected an integer >= 1"),
        (["--log-every", "3", "--no-log"], "--log-every: expected --log FILE with it"),
    ],
)
def test_a_bad_log_every_is_refused_before_the_run(tmp_path, capsys, monkeypatch, flags, message):
    monkeypatch.setattr(hic.Plant, "step", lambda *a, **k: pytest.fail("a plant step ran"))
    log = [] if "--no-log" in flags else ["--log", str(tmp_path / "run.npz")]
    flags = [flag for flag in flags if flag != "--no-log"]
    assert main(["paper", *SHORT, *log, *flags]) == 2
    assert message in capsys.readouterr().err
    assert not any(tmp_path.iterdir())


def test_log_every_takes_an_integer(tmp_path, capsys):
    with pytest.raises(SystemExit) as info:
        main(["paper", *SHORT, "--log", str(tmp_path / "run.npz"), "--log-every", "2.5"])
    assert info.value.code == 2
    assert "--log-every: invalid int value: '2.5'" in capsys.readouterr().err
