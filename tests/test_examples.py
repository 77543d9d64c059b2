"""Every example runs headless for a short simulated time."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"

CASES = {
    "paper_study.py": ["--law", "dob", "--duration", "0.2", "--move-duration", "0.1"],
    "custom_loop.py": ["--duration", "0.2", "--meshcat", "--html", "{tmp}/loop.html"],
    "tilted_plane_line.py": ["--robot", "panda", "--law", "dob", "--duration", "0.2"],
    "sphere_circle.py": ["--circle-duration", "0.2", "--substeps", "10"],
    "noisy_sensor.py": ["--duration", "0.3", "--substeps", "5"],
    "design_gains.py": ["--duration", "0.1"],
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
