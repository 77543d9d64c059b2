"""Shared fixtures: robots from ``robots/`` and example-robot-data, the paper's plane.

Robots are loaded once per session (loading the UR5 and the Panda parses
their URDFs); tests must treat them as read-only. Nothing touches the network.
"""

from __future__ import annotations

import pytest

from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane


@pytest.fixture(scope="session")
def planar_robot() -> RobotModel:
    """The paper's two-link arm shipped in ``robots/planar_2link`` (m = 2)."""
    return load_robot("planar_2link")


@pytest.fixture(scope="session")
def ur5_robot() -> RobotModel:
    """UR5 of example-robot-data, translational task (m = 3)."""
    return load_robot("ur5", "xyz")


@pytest.fixture(scope="session")
def ur5_pose_robot() -> RobotModel:
    """UR5 of example-robot-data, pose task (m = 6)."""
    return load_robot("ur5", "pose")


@pytest.fixture(scope="session")
def panda_robot() -> RobotModel:
    """Panda of example-robot-data (7 joints, fingers locked), translational task."""
    return load_robot("panda", "xyz")


@pytest.fixture(params=["planar_robot", "ur5_robot", "ur5_pose_robot", "panda_robot"])
def any_robot(request: pytest.FixtureRequest) -> RobotModel:
    """Each of the four robot/task combinations in turn."""
    return request.getfixturevalue(request.param)


@pytest.fixture
def paper_plane() -> Plane:
    """The environment φ(x) = 5x + y − 2 of Section 4."""
    return Plane((5.0, 1.0, 0.0), -2.0)


@pytest.fixture(scope="session")
def contact_log():
    """A short run of the paper's study that reaches the plane (contact from ~0.28 s)."""
    from hic.apps.study import StudyConfig, run_case, single_case

    config = StudyConfig(duration_s=0.6, move_start_s=0.0, move_duration_s=0.5)
    log = run_case(config, single_case("model_based")).log
    assert not log.in_contact[0] and log.in_contact[-1]
    return log
