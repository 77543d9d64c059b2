"""Bad robot descriptions and robot-loading arguments are refused at load (issue 8).

Each case asserts the error class, that the message names the offending
argument, link or joint, and that nothing was built: the loader raised
before returning a robot, or the control step raised before returning a
torque and left the controller as it was.
"""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import hic.model.loading
from hic.control.controller import HybridImpedanceController
from hic.control.reference import TaskReference
from hic.exceptions import (
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    MissingMeshWarning,
    RobotDescriptionError,
    RobotNotFound,
)
from hic.model.loading import EXAMPLE_ROBOT_DATA_REFUSED, available_robots, load_robot
from hic.model.physical_checks import INERTIA_RTOL, inertia_problem
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane

ATOL = 1e-12
PLANE = Plane((5.0, 1.0, 0.0), -2.0)
Q = np.array([-0.6, 1.6])

ROD_INERTIA = 'ixx="1e-6" ixy="0" ixz="0" iyy="0.0033" iyz="0" izz="0.0033"'
LIMIT = '<limit lower="-3" upper="3" effort="15" velocity="10"/>'


def arm_urdf(
    *,
    mass: str = "1.0",
    inertia: str = ROD_INERTIA,
    inertial: str | None = None,
    joint2_type: str = "revolute",
    axis: str = "0 0 1",
    origin: str = "0.35 0 0",
    limit: str = LIMIT,
    visual: str = "",
    extra: str = "",
) -> str:
    """The two-link planar arm as URDF text, with link2 / joint2 changed as asked."""
    if inertial is None:
        inertial = (
            f'<inertial><origin xyz="0.1 0 0"/><mass value="{mass}"/>'
            f"<inertia {inertia}/></inertial>"
        )
    return f"""<?xml version="1.0"?>
<robot name="arm">
  <link name="base_link"/>
  <joint name="joint1" type="revolute">
    <parent link="base_link"/><child link="link1"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="45" velocity="10"/>
  </joint>
  <link name="link1">
    <inertial><origin xyz="0.175 0 0"/><mass value="2.0"/>
      <inertia ixx="1e-6" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.02"/></inertial>
  </link>
  <joint name="joint2" type="{joint2_type}">
    <parent link="link1"/><child link="link2"/><origin xyz="{origin}"/>
    <axis xyz="{axis}"/>{limit}
  </joint>
  <link name="link2">{inertial}{visual}</link>
  <joint name="ee_joint" type="fixed">
    <parent link="link2"/><child link="ee"/><origin xyz="0.2 0 0"/>
  </joint>
  <link name="ee"/>{extra}
</robot>
"""


def write(tmp_path: Path, text: str, name: str = "arm.urdf") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def refused(error: type[Exception], match: str, build):
    """Assert that ``build()`` raises ``error`` matching ``match`` and built nothing."""
    built = None
    with pytest.raises(error, match=match) as info:
        built = build()
    assert built is None
    return info.value


# ----------------------------------------------------- links: mass and inertia
@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"mass": "0"}, r"link 'link2'.*mass 0 kg with principal moments"),
        ({"mass": "-1"}, r"link 'link2'.*mass -1 kg.*>= 0"),
        ({"mass": "nan"}, r"link 'link2'.*mass nan kg"),
        ({"mass": "inf"}, r"link 'link2'.*mass inf kg"),
        (
            {"inertia": 'ixx="1" ixy="0" ixz="0" iyy="-1" iyz="0" izz="-1"'},
            r"link 'link2'.*positive semi-definite",
        ),
        (
            {"inertia": 'ixx="1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"'},
            r"link 'link2'.*triangle inequality",
        ),
        (
            {"inertia": 'ixx="nan" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"'},
            r"link 'link2'.*finite \(3, 3\) rotational inertia",
        ),
    ],
    ids=[
        "zero-mass",
        "negative-mass",
        "nan-mass",
        "inf-mass",
        "not-psd",
        "triangle",
        "nan-inertia",
    ],
)
def test_unphysical_links_are_refused_naming_the_link(tmp_path, changes, match):
    path = write(tmp_path, arm_urdf(**changes))
    error = refused(RobotDescriptionError, match, lambda: RobotModel.from_urdf(path, "ee", "xy"))
    assert error.path == str(path)


def test_a_joint_that_moves_no_mass_is_named(tmp_path):
    # link2 without <inertial>: joint2 turns nothing, M is singular.
    path = write(tmp_path, arm_urdf(inertial=""))
    refused(
        RobotDescriptionError,
        r"joint 'joint2'.*moves no mass.*M is singular",
        lambda: RobotModel.from_urdf(path, "ee", "xy"),
    )


def test_a_point_mass_on_the_joint_axis_moves_no_inertia(tmp_path):
    # A point mass (zero inertia, PSD: allowed) on joint2's axis gives M no joint2 entry.
    inertial = (
        '<inertial><origin xyz="0 0 0"/><mass value="1.0"/>'
        '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial>'
    )
    path = write(tmp_path, arm_urdf(inertial=inertial))
    refused(
        RobotDescriptionError,
        r"joint 'joint2'.*moves no mass",
        lambda: RobotModel.from_urdf(path, "ee", "xy"),
    )


def test_massless_frames_point_masses_and_rods_are_accepted(tmp_path):
    """The PSD policy: zero inertia with zero mass, a point mass off-axis, a slender rod."""
    rod = 'ixx="0" ixy="0" ixz="0" iyy="0.0033333333" iyz="0" izz="0.0033333334"'
    path = write(tmp_path, arm_urdf(inertia=rod))
    assert RobotModel.from_urdf(path, "ee", "xy").nv == 2
    point = 'ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"'
    path = write(tmp_path, arm_urdf(inertia=point), "point.urdf")
    assert RobotModel.from_urdf(path, "ee", "xy").nv == 2
    tool = (
        '<joint name="tool_joint" type="fixed"><parent link="ee"/><child link="tool0"/></joint>'
        '<link name="tool0"><inertial><mass value="0"/>'
        '<inertia ixx="0" ixy="0" ixz="0" iyy="0" iyz="0" izz="0"/></inertial></link>'
    )
    path = write(tmp_path, arm_urdf(extra=tool), "tool.urdf")
    assert RobotModel.from_urdf(path, "tool0", "xy").nv == 2


def test_inertia_tolerance_is_relative_to_the_largest_moment():
    rod = np.diag([0.0, 1.0, 1.0 + 0.5 * INERTIA_RTOL])
    assert inertia_problem(1.0, rod) is None
    assert inertia_problem(1.0, np.diag([0.0, 1.0, 1.0 + 2.0 * INERTIA_RTOL])) is not None
    assert inertia_problem(1.0, np.diag([-0.5 * INERTIA_RTOL, 1.0, 1.0])) is None
    assert inertia_problem(1.0, np.diag([-2.0 * INERTIA_RTOL, 1.0, 1.0])) is not None


# ----------------------------------------------------------------- joints
@pytest.mark.parametrize(
    ("changes", "match"),
    [
        ({"joint2_type": "floating", "limit": ""}, r"joint 'joint2'.*type 'floating'"),
        ({"joint2_type": "planar", "limit": ""}, r"joint 'joint2'.*type 'planar'"),
        (
            {"limit": '<limit lower="-3" upper="3" effort="0" velocity="10"/>'},
            r"joint 'joint2'.*effort 0.*effort limit > 0",
        ),
        (
            {"limit": '<limit lower="-3" upper="3" effort="-5" velocity="10"/>'},
            r"joint 'joint2'.*effort -5",
        ),
        (
            {"limit": '<limit lower="-3" upper="3" effort="nan" velocity="10"/>'},
            r"joint 'joint2'.*effort nan",
        ),
        ({"axis": "0 0 0"}, r"joint 'joint2'.*non-zero <axis>"),
        ({"origin": "nan 0 0"}, r"joint 'joint2'.*finite <origin>"),
        (
            {"limit": '<limit lower="2" upper="-2" effort="15" velocity="10"/>'},
            r"joint 'joint2'.*lower <= upper",
        ),
    ],
    ids=[
        "floating",
        "planar",
        "zero-effort",
        "negative-effort",
        "nan-effort",
        "zero-axis",
        "nan-origin",
        "inverted-limits",
    ],
)
def test_unsupported_or_broken_joints_are_refused_naming_the_joint(tmp_path, changes, match):
    path = write(tmp_path, arm_urdf(**changes))
    refused(RobotDescriptionError, match, lambda: RobotModel.from_urdf(path, "ee", "xy"))


def test_a_continuous_joint_without_limit_has_no_effort_limit(tmp_path):
    path = write(tmp_path, arm_urdf(joint2_type="continuous", limit=""))
    robot = RobotModel.from_urdf(path, "ee", "xy")
    assert robot.nq == 3 and robot.nv == 2
    assert robot.effort_limit[1] == math.inf


# ----------------------------------------------------------------- meshes
def test_a_missing_mesh_warns_naming_the_file_and_keeps_the_rest(tmp_path):
    visual = (
        '<visual><geometry><mesh filename="package://arm/meshes/link2.stl"/></geometry></visual>'
        '<visual><geometry><sphere radius="0.02"/></geometry></visual>'
    )
    path = write(tmp_path, arm_urdf(visual=visual))
    with pytest.warns(MissingMeshWarning, match=r"package://arm/meshes/link2\.stl"):
        robot = RobotModel.from_urdf(path, "ee", "xy")
    assert robot.visual_model is not None
    assert robot.visual_model.ngeoms == 1  # the sphere


def test_meshes_that_exist_raise_no_warning(tmp_path):
    (tmp_path / "meshes").mkdir()
    mesh = tmp_path / "meshes" / "box.stl"
    mesh.write_text(
        "solid box\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n"
        "vertex 0 1 0\nendloop\nendfacet\nendsolid box\n"
    )
    visual = '<visual><geometry><mesh filename="meshes/box.stl"/></geometry></visual>'
    path = write(tmp_path, arm_urdf(visual=visual))
    with warnings.catch_warnings():
        warnings.simplefilter("error", MissingMeshWarning)
        robot = RobotModel.from_urdf(path, "ee", "xy")
    assert robot.visual_model is not None and robot.visual_model.ngeoms == 1


# ------------------------------------------------- the task against the robot
@pytest.mark.parametrize("axes", ["xyz", "pose"])
def test_a_task_with_more_coordinates_than_joints_is_refused(axes):
    refused(
        InvalidInput,
        rf"^task_axes: expected at most nv = 2 task coordinates.*'{axes}'",
        lambda: load_robot("planar_2link", axes),
    )


def test_a_task_direction_the_joints_cannot_move_is_refused(tmp_path):
    # Three joints about z: nv = 3 = m, but the arm cannot leave the x-y plane.
    third = (
        '<joint name="joint3" type="revolute"><parent link="ee"/><child link="link3"/>'
        f'<axis xyz="0 0 1"/>{LIMIT}</joint>'
        '<link name="link3"><inertial><origin xyz="0.05 0 0"/><mass value="0.5"/>'
        f"<inertia {ROD_INERTIA}/></inertial></link>"
    )
    path = write(tmp_path, arm_urdf(extra=third))
    refused(
        InvalidInput,
        r"^task_axes:.*rank 2: the joints cannot move it along z",
        lambda: RobotModel.from_urdf(path, "link3", "xyz"),
    )
    assert RobotModel.from_urdf(path, "link3", "xy").task_dimension == 2


def test_an_end_effector_on_the_base_cannot_carry_a_task(planar_robot):
    refused(
        InvalidInput,
        r"^task_axes:.*rank 0: the joints cannot move it along x, y",
        lambda: RobotModel(planar_robot.model, "base_link", "xy"),
    )
    refused(
        InvalidInput,
        r"^task_axes:.*rank 0",
        lambda: RobotModel(planar_robot.model, "universe", "xy"),
    )


# --------------------------------------------------- load_robot's arguments
@pytest.mark.parametrize("name", [["panda"], None, 42, b"panda"])
def test_a_robot_name_that_is_not_a_string_is_refused(name):
    refused(InvalidInput, r"^name: expected a robot name", lambda: load_robot(name))


@pytest.mark.parametrize("axes", [0, "", True, ["xy"]])
def test_task_axes_that_name_nothing_are_refused(axes):
    refused(InvalidInput, r"^task_axes", lambda: load_robot("planar_2link", axes))


@pytest.mark.parametrize("gravity", [[0.0, True, 0.0], ["0", "-9.81", "0"], [0.0, 10**400, 0.0]])
def test_gravity_must_be_numbers(gravity):
    refused(InvalidInput, r"^gravity", lambda: load_robot("planar_2link", gravity=gravity))


@pytest.fixture
def nothing_parsed(monkeypatch):
    """Every URDF parser hic could call fails the test: what follows reads metadata only."""

    def parse(*args, **kwargs):  # type: ignore[no-untyped-def]
        raise AssertionError("a URDF was parsed")

    monkeypatch.setattr(pin, "buildModelFromUrdf", parse)
    monkeypatch.setattr(pin, "buildModelsFromUrdf", parse)
    monkeypatch.setattr(hic.model.loading, "_load_example_robot_data", parse)


def test_floating_base_robots_are_refused_before_loading(nothing_parsed):
    refused(
        RobotDescriptionError, r"floating-base.*JointModelFreeFlyer", lambda: load_robot("solo12")
    )


def test_a_refused_example_robot_data_robot_names_its_joint():
    refused(
        RobotDescriptionError,
        r"double_pendulum\.urdf.*joint 'joint1'.*effort limit \[0\.0\]",
        lambda: load_robot("double_pendulum", end_effector_frame="link3"),
    )


def test_available_robots_lists_only_what_load_robot_accepts(nothing_parsed):
    names = available_robots()  # from the metadata: no URDF parsed
    for accepted in ("planar_2link", "ur5", "panda", "kinova", "z1", "xarm7"):
        assert accepted in names
    for floating in ("anymal", "solo12", "talos", "go2", "cassie"):
        assert floating not in names
    assert not set(EXAMPLE_ROBOT_DATA_REFUSED) & set(names)
    assert len(names) < 30  # not the ~70 of example-robot-data
    with pytest.raises(RobotNotFound) as info:
        load_robot("no_such_robot")
    assert list(info.value.available) == names


# ------------------------------------------- RobotModel from a pinocchio.Model
def _edited(planar_robot, edit) -> pin.Model:
    model = pin.Model(planar_robot.model)
    edit(model)
    return model


def _negative_mass(model: pin.Model) -> None:
    inertia = model.inertias[2]
    model.inertias[2] = pin.Inertia(-1.0, inertia.lever, inertia.inertia)


def _not_psd(model: pin.Model) -> None:
    inertia = pin.Inertia(model.inertias[2])
    inertia.inertia = np.diag([1.0, -1.0, -1.0])  # the constructor would refuse it
    model.inertias[2] = inertia


def _zero_effort(model: pin.Model) -> None:
    effort = np.array(model.effortLimit)
    effort[1] = 0.0
    model.effortLimit = effort


def _nan_placement(model: pin.Model) -> None:
    placement = pin.SE3(model.jointPlacements[2])
    placement.translation = np.array([np.nan, 0.0, 0.0])
    model.jointPlacements[2] = placement


@pytest.mark.parametrize(
    ("edit", "match"),
    [
        (_negative_mass, r"^model: expected a finite mass >= 0 kg.*mass -1 kg \(joint 'joint2'\)"),
        (_not_psd, r"^model: expected a positive semi-definite inertia.*joint 'joint2'"),
        (_zero_effort, r"^model: expected an effort limit > 0.*joint 'joint2'"),
        (_nan_placement, r"^model: expected a finite placement.*joint 'joint2'"),
    ],
    ids=["negative-mass", "not-psd", "zero-effort", "nan-placement"],
)
def test_a_bad_pinocchio_model_is_refused_naming_the_joint(planar_robot, edit, match):
    model = _edited(planar_robot, edit)
    refused(InvalidParameter, match, lambda: RobotModel(model, "ee", "xy"))


def test_a_pinocchio_model_with_a_free_flyer_is_refused(planar_robot):
    model = pin.buildModelFromUrdf(str(planar_robot.urdf_path), pin.JointModelFreeFlyer())
    refused(
        InvalidParameter,
        r"^model:.*floating joint \(JointModelFreeFlyer\) \(joint 'root_joint'\)",
        lambda: RobotModel(model, "ee", "xy"),
    )


# -------------------------------------------- joint states in the control step
def _reference(robot: RobotModel) -> TaskReference:
    return TaskReference(robot.frame_position(Q)[:2], np.zeros(2), np.zeros(2))


@pytest.mark.parametrize(
    ("q", "error", "match"),
    [
        ([10**400, 0.0], InvalidInput, r"^q:.*beyond the float range"),
        ([True, 0.0], InvalidShape, r"^q:.*booleans or strings"),
        ([0.5, "1.0"], InvalidShape, r"^q:"),
        (np.array([10**400, 0], dtype=object), InvalidInput, r"^q:.*beyond the float range"),
    ],
    ids=["overflow", "bool-among-floats", "string-among-floats", "object-array-overflow"],
)
def test_bad_joint_states_give_no_torque_and_leave_the_controller_as_it_was(
    planar_robot, q, error, match
):
    controller = HybridImpedanceController(planar_robot, PLANE)
    fresh = HybridImpedanceController(planar_robot, PLANE)
    reference = _reference(planar_robot)
    output = None
    with pytest.raises(error, match=match):
        output = controller.compute(q, np.zeros(2), np.zeros(2), reference)
    assert output is None
    np.testing.assert_allclose(
        controller.compute(Q, np.zeros(2), np.zeros(2), reference).tau,
        fresh.compute(Q, np.zeros(2), np.zeros(2), reference).tau,
        atol=ATOL,
    )
