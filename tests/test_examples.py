"""Every example runs headless for a short simulated time."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import hic

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

CASES = {
    "scheduled_gains_case.py": ["--law", "dob", "--duration", "0.1"],
    "touch_estimate_design.py": ["--law", "model_based", "--duration", "1.4"],
    "mujoco_scene.py": ["--law", "dob", "--source", "mjcf", "--path", "line", "--duration", "0.3"],
    "paper_study.py": ["--law", "dob", "--duration", "0.2", "--move-duration", "0.1"],
    "custom_loop.py": ["--duration", "0.2", "--meshcat", "--html", "{tmp}/loop.html"],
    "tilted_plane_line.py": ["--robot", "panda", "--law", "dob", "--duration", "0.2"],
    "sphere_circle.py": ["--circle-duration", "0.2", "--substeps", "10"],
    "noisy_sensor.py": ["--duration", "0.3", "--substeps", "5"],
    "design_gains.py": ["--duration", "0.1"],
    "your_own_robot.py": ["--out", "{tmp}/own", "--duration", "0.1"],
    "rough_surface.py": ["--law", "dob"],
}


def test_every_example_is_covered():
    assert sorted(path.name for path in EXAMPLES.glob("*.py")) == sorted(CASES)


@pytest.mark.parametrize("script", sorted(CASES))
def test_example_runs(script, tmp_path):
    arguments = [argument.format(tmp=tmp_path) for argument in CASES[script]]
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / script), *arguments],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip()


def test_your_own_robot_presses_the_table_and_writes_its_plot_and_log(tmp_path):
    """The walk-through (README, "Your own robot"): the Kinova in contact at λ_d = 20 N."""
    result = subprocess.run(
        [
            sys.executable,
            str(EXAMPLES / "your_own_robot.py"),
            *("--out", str(tmp_path), "--duration", "1.8"),
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=300,
    )
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "kinova_table.png").stat().st_size > 10_000
    log = hic.load_log(tmp_path / "kinova_table.npz")
    first = int(np.argmax(log.in_contact))
    assert log.in_contact[first:].all()  # contact made (at about 1.34 s) and held
    last = log.time >= log.time[-1] - 0.1
    np.testing.assert_allclose(log.force_normal[last], 20.0, atol=0.5)  # λ_d [N]


def test_rough_surface_learns_the_table_the_prior_misses():
    """examples/rough_surface.py: estimated, the normal within 1°; as exact, 6° off and 20 N."""
    import re

    def run(*flags: str) -> str:
        result = subprocess.run(
            [sys.executable, str(EXAMPLES / "rough_surface.py"), *flags],
            capture_output=True,
            text=True,
            check=False,
            timeout=300,
        )
        assert result.returncode == 0, result.stderr
        return result.stdout

    pattern = re.compile(
        r"force error ([0-9.]+) N, contact losses (\d+), normal error at most ([0-9.]+)"
    )
    force, losses, normal = pattern.search(run()).groups()
    assert float(normal) < 1.0 and int(losses) == 0 and float(force) < 3.0
    force, _, normal = pattern.search(run("--prior-as-exact")).groups()
    assert float(normal) == 6.0 and float(force) > 10.0
