"""The URDFs hic loads without yourdfpy are validated here, once, with yourdfpy.

``hic.load_robot`` skips yourdfpy for the files hic ships and those of
example-robot-data (yourdfpy imports trimesh and scipy: some 0.7 s on every
start of ``hic paper``). These tests run the same validation on those files,
so a broken description still fails CI; ``RobotModel.from_urdf`` still
validates every URDF a user brings.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

import hic
import hic.exceptions
from hic.model.loading import EXAMPLE_ROBOT_DATA_FRAMES, SHIPPED_ROBOTS, shipped_urdf_path
from hic.model.urdf_checks import validate_urdf


@pytest.mark.parametrize("name", sorted(SHIPPED_ROBOTS))
def test_shipped_urdf_is_valid(name):
    validate_urdf(shipped_urdf_path(name))  # raises RobotDescriptionError if not


@pytest.mark.parametrize("name", [*sorted(EXAMPLE_ROBOT_DATA_FRAMES), "kinova"])
def test_example_robot_data_urdf_is_valid(name):
    example_robot_data = pytest.importorskip("example_robot_data")
    urdf = example_robot_data.load(name).urdf
    validate_urdf(urdf)


def test_user_urdf_is_still_validated(tmp_path):
    broken = tmp_path / "broken.urdf"
    broken.write_text(
        '<robot name="r"><link name="a"/><joint name="j" type="revolute">'
        '<parent link="a"/><child link="missing"/></joint></robot>'
    )
    with pytest.raises(hic.exceptions.RobotDescriptionError):
        hic.RobotModel.from_urdf(broken, "a")


def test_check_urdf_must_be_a_bool():
    with pytest.raises(hic.exceptions.InvalidInput, match="check_urdf"):
        hic.RobotModel.from_urdf(shipped_urdf_path("planar_2link"), "ee", "xy", check_urdf="no")


def test_loading_the_paper_arm_does_not_import_yourdfpy():
    code = (
        "import sys, hic; hic.load_robot('planar_2link'); "
        "print(sorted(m for m in ('yourdfpy', 'trimesh', 'scipy') if m in sys.modules))"
    )
    result = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True
    )
    assert result.stdout.strip() == "[]"
