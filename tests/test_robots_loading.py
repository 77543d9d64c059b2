"""``load_robot`` builds example-robot-data arms without their meshes, and the same model.

:mod:`hic.model.meshless_loading` replaces ``example_robot_data.load`` (which loads every mesh)
by the kinematic model now and the visual geometry on first use; these
tests hold it to the model example-robot-data itself builds.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

import hic
import hic.exceptions
from hic.model.loading import EXAMPLE_ROBOT_DATA_LOCKED_JOINTS
from hic.model.meshless_loading import load_example_robot_data

example_robot_data = pytest.importorskip("example_robot_data")

ROBOTS = ["ur5", "panda", "kinova", "xarm7", "z1"]


def _same_model(a: pin.Model, b: pin.Model) -> None:
    assert (a.nq, a.nv, a.njoints, a.nframes) == (b.nq, b.nv, b.njoints, b.nframes)
    assert list(a.names) == list(b.names)
    for name in ("lowerPositionLimit", "upperPositionLimit", "effortLimit", "armature", "damping"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name), err_msg=name)
    for ia, ib in zip(a.inertias, b.inertias, strict=True):
        np.testing.assert_array_equal(ia.toDynamicParameters(), ib.toDynamicParameters())
    for pa, pb in zip(a.jointPlacements, b.jointPlacements, strict=True):
        np.testing.assert_array_equal(pa.homogeneous, pb.homogeneous)


@pytest.mark.parametrize("name", ROBOTS)
def test_the_model_is_example_robot_data_s(name):
    wrapper = example_robot_data.load(name)
    loaded = load_example_robot_data(name)
    _same_model(loaded.model, wrapper.model)
    np.testing.assert_array_equal(loaded.q0, wrapper.q0)
    assert loaded.urdf == wrapper.urdf
    visual = loaded.visual_model()
    assert visual.ngeoms == wrapper.visual_model.ngeoms
    assert [g.name for g in visual.geometryObjects] == [
        g.name for g in wrapper.visual_model.geometryObjects
    ]


def test_the_pandas_locked_fingers_match_example_robot_data_s_reduction():
    locked = EXAMPLE_ROBOT_DATA_LOCKED_JOINTS["panda"]
    wrapper = example_robot_data.load("panda")
    reduced = wrapper.buildReducedRobot([wrapper.model.getJointId(j) for j in locked], wrapper.q0)
    loaded = load_example_robot_data("panda").reduced(locked)
    _same_model(loaded.model, reduced.model)
    assert loaded.visual_model().ngeoms == reduced.visual_model.ngeoms


def test_meshes_load_on_first_use_only():
    calls = []
    robot = hic.load_robot("panda")
    assert callable(robot._visual_model)  # nothing built yet
    scaled = robot.with_mass_scale(0.5)
    assert callable(scaled._visual_model)  # still deferred through a copy
    original = robot._visual_model

    def counting():
        calls.append(1)
        return original()

    robot._visual_model = counting
    first = robot.visual_model
    second = robot.visual_model
    assert first is second and isinstance(first, pin.GeometryModel) and calls == [1]


def test_a_visual_model_that_is_not_a_geometry_is_refused():
    planar = hic.load_robot("planar_2link")
    with pytest.raises(hic.exceptions.InvalidInput, match="visual_model"):
        hic.RobotModel(planar.model, "ee", "xy", visual_model=42)
    robot = hic.RobotModel(planar.model, "ee", "xy", visual_model=lambda: "meshes")
    with pytest.raises(hic.exceptions.InvalidInput, match="visual_model"):
        robot.visual_model  # noqa: B018
