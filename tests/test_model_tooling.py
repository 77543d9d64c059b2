"""Tests of hic.model.tooling: a robot on a base, and a tool replacing the Panda's hand.

The expected values are computed independently of the module: the base by
composing world placements, the tool's mass properties from the
``<inertial>`` elements of example-robot-data's Panda URDF.
"""

from __future__ import annotations

import xml.etree.ElementTree as ET

import numpy as np
import pinocchio as pin
import pytest

import hic
from hic.exceptions import (
    FrameNotFound,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)
from hic.model.robot import RobotModel
from hic.model.tooling import as_placement, with_base, with_tool

ATOL = 1e-12
"""Kinematics and dynamics that must agree to round-off [m, N m, kg]."""
BACKEND_ATOL = 1e-12
"""Torques of the compiled and the readable step [N m]."""
URDF_ATOL = 1e-9
"""Mass properties against the URDF's printed values [kg, m, kg m²]."""

READY = np.array([0.0, -0.3, 0.0, -2.2, 0.0, 2.0, 0.8])
"""A Panda configuration within its joint limits, the hand pointing down [rad]."""
HAND = ("panda_hand", "panda_leftfinger", "panda_rightfinger")
BASE = pin.SE3(pin.rpy.rpyToMatrix(0.3, -0.4, 1.1), np.array([0.5, -0.2, 0.8]))
PAD_PLACEMENT = (np.array([0.0, 0.0, 0.1365 - 0.107]), pin.rpy.rpyToMatrix(0.0, 0.0, -0.75 * np.pi))
PAD = {"mass": 0.03, "com": (0.0, 0.0, -0.005), "inertia": np.diag([2e-6, 2e-6, 3.5e-6])}


def configurations(robot: RobotModel, count: int, seed: int = 0) -> list[np.ndarray]:
    rng = np.random.default_rng(seed)
    low, high = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    return [rng.uniform(low, high) for _ in range(count)]


def urdf_inertial(robot: RobotModel, link: str) -> tuple[float, np.ndarray, np.ndarray]:
    """Mass [kg], centre of mass in the link frame [m] and inertia about it [kg m²], as printed."""
    root = ET.parse(robot.urdf_path).getroot()
    inertial = root.find(f"link[@name='{link}']/inertial")
    assert inertial is not None, link
    origin = inertial.find("origin")
    xyz = np.array([float(x) for x in origin.get("xyz").split()])
    rotation = pin.rpy.rpyToMatrix(*[float(x) for x in origin.get("rpy", "0 0 0").split()])
    i = {key: float(value) for key, value in inertial.find("inertia").attrib.items()}
    matrix = np.array(
        [
            [i["ixx"], i["ixy"], i["ixz"]],
            [i["ixy"], i["iyy"], i["iyz"]],
            [i["ixz"], i["iyz"], i["izz"]],
        ]
    )
    return float(inertial.find("mass").get("value")), xyz, rotation @ matrix @ rotation.T


def world_com(robot: RobotModel, q: np.ndarray) -> tuple[float, np.ndarray]:
    data = robot.model.createData()
    com = pin.centerOfMass(robot.model, data, q)
    return float(data.mass[0]), np.array(com)


def frame_placements(robot: RobotModel, q: np.ndarray) -> list[pin.SE3]:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    return [pin.SE3(placement) for placement in data.oMf]


@pytest.fixture(scope="module")
def panda_pose() -> RobotModel:
    return hic.load_robot("panda", "pose")


@pytest.fixture(scope="module")
def padded(panda_robot: RobotModel) -> RobotModel:
    """The Panda with a 30 g pad for its hand, 0.1365 m from link 7 and yawed -135 degrees."""
    return with_tool(
        panda_robot, "pad", PAD_PLACEMENT, **PAD, replacing=HAND, parent_frame="panda_link8"
    )


# ------------------------------------------------------------------ the base
def test_with_base_moves_every_frame_and_keeps_everything_else(panda_robot):
    mounted = with_base(panda_robot, BASE)
    assert mounted.end_effector_frame == panda_robot.end_effector_frame
    assert mounted.task_axes is panda_robot.task_axes
    assert mounted.frame_names == panda_robot.frame_names
    np.testing.assert_array_equal(mounted.effort_limit, panda_robot.effort_limit)
    np.testing.assert_array_equal(mounted.model.armature, panda_robot.model.armature)
    np.testing.assert_array_equal(mounted.model.gravity.linear, panda_robot.model.gravity.linear)
    for q in configurations(panda_robot, 4):
        np.testing.assert_allclose(
            mounted.frame_placement(q).homogeneous,
            (BASE * panda_robot.frame_placement(q)).homogeneous,
            atol=ATOL,
        )
        moved, original = frame_placements(mounted, q), frame_placements(panda_robot, q)
        for index in range(1, len(moved)):  # frame 0 is the world itself
            np.testing.assert_allclose(
                moved[index].homogeneous, (BASE * original[index]).homogeneous, atol=ATOL
            )


def test_with_base_does_not_modify_the_robot(panda_robot):
    before = [pin.SE3(p) for p in panda_robot.model.jointPlacements]
    frames = frame_placements(panda_robot, np.zeros(7))
    with_base(panda_robot, BASE)
    for placement, kept in zip(panda_robot.model.jointPlacements, before, strict=True):
        np.testing.assert_array_equal(placement.homogeneous, kept.homogeneous)
    for placement, kept in zip(frame_placements(panda_robot, np.zeros(7)), frames, strict=True):
        np.testing.assert_array_equal(placement.homogeneous, kept.homogeneous)


def test_with_base_rotates_the_jacobian_and_keeps_the_inertia(panda_pose):
    mounted = with_base(panda_pose, BASE)
    rotation = np.kron(np.eye(2), BASE.rotation)
    rng = np.random.default_rng(3)
    for q in configurations(panda_pose, 4, seed=1):
        v = rng.standard_normal(7)
        moved = mounted.compute_task_dynamics(q, v)
        original = panda_pose.compute_task_dynamics(q, v)
        np.testing.assert_allclose(moved.jacobian, rotation @ original.jacobian, atol=ATOL)
        np.testing.assert_allclose(moved.mass_matrix, original.mass_matrix, atol=ATOL)
        np.testing.assert_allclose(moved.velocity, rotation @ original.velocity, atol=ATOL)
        # J M⁻¹ Jᵀ rotates, so W does: W' = R W Rᵀ
        np.testing.assert_allclose(
            moved.inertia, rotation @ original.inertia @ rotation.T, rtol=1e-9, atol=1e-9
        )


def test_a_rotated_base_sees_gravity_rotated_into_it(panda_robot):
    """Gravity g on the rotated arm is gravity Rᵀ g on the arm at the origin."""
    mounted = with_base(panda_robot, BASE)
    gravity = np.array(panda_robot.model.gravity.linear)
    turned = RobotModel(
        panda_robot.model, panda_robot.end_effector_frame, gravity=BASE.rotation.T @ gravity
    )
    zero = np.zeros(7)
    for q in configurations(panda_robot, 4, seed=2):
        on_base = pin.rnea(mounted.model, mounted.model.createData(), q, zero, zero)
        expected = pin.rnea(turned.model, turned.model.createData(), q, zero, zero)
        upright = pin.rnea(panda_robot.model, panda_robot.model.createData(), q, zero, zero)
        np.testing.assert_allclose(on_base, expected, atol=1e-10)
        assert np.abs(on_base - upright).max() > 1.0  # [N m]: a rotated base changes them


def test_a_translated_base_changes_no_torque(panda_robot):
    shifted = with_base(panda_robot, (np.array([1.0, 2.0, 3.0]), np.eye(3)))
    q, v = configurations(panda_robot, 1, seed=4)[0], np.full(7, 0.3)
    np.testing.assert_allclose(
        pin.rnea(shifted.model, shifted.model.createData(), q, v, v),
        pin.rnea(panda_robot.model, panda_robot.model.createData(), q, v, v),
        atol=ATOL,
    )


def test_placement_forms_agree_and_bases_compose(panda_robot):
    q = configurations(panda_robot, 1, seed=5)[0]
    expected = (BASE * panda_robot.frame_placement(q)).homogeneous
    for form in (BASE, BASE.homogeneous, (BASE.translation, BASE.rotation)):
        np.testing.assert_allclose(
            with_base(panda_robot, form).frame_placement(q).homogeneous, expected, atol=ATOL
        )
    first = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.2, 0.0), np.array([0.0, 0.1, 0.0]))
    twice = with_base(with_base(panda_robot, first), BASE)
    np.testing.assert_allclose(
        twice.frame_placement(q).homogeneous,
        (BASE * first * panda_robot.frame_placement(q)).homogeneous,
        atol=ATOL,
    )


def test_the_visual_geometry_moves_with_the_base(panda_robot):
    mounted = with_base(panda_robot, BASE)
    q = configurations(panda_robot, 1, seed=6)[0]
    placements = []
    for robot in (panda_robot, mounted):
        data, visual = robot.model.createData(), robot.visual_model
        visual_data = visual.createData()
        pin.forwardKinematics(robot.model, data, q)
        pin.updateGeometryPlacements(robot.model, data, visual, visual_data)
        placements.append([pin.SE3(p) for p in visual_data.oMg])
    assert len(placements[0]) == len(placements[1]) == 11
    assert mounted.visual_model.geometryObjects[0].parentJoint == 0  # the base link
    for original, moved in zip(*placements, strict=True):
        np.testing.assert_allclose(moved.homogeneous, (BASE * original).homogeneous, atol=ATOL)


@pytest.mark.parametrize(
    ("placement", "error", "match"),
    [
        (np.eye(3), InvalidShape, r"^placement: .*shape \(3, 3\)"),
        (np.diag([1.0, 1.0, 1.0, 2.0]), InvalidInput, r"^placement: .*last row"),
        (np.diag([2.0, 1.0, 1.0, 1.0]), InvalidInput, r"^placement rotation: .*rotation"),
        (np.diag([-1.0, 1.0, 1.0, 1.0]), InvalidInput, r"^placement rotation: .*det"),
        (np.full((4, 4), np.nan), NonFiniteInput, r"^placement"),
        (((0.0, 0.0), np.eye(3)), InvalidShape, r"^placement position"),
        (((0.0, 0.0, 0.0), np.ones((3, 3))), InvalidInput, r"^placement rotation"),
        ("up", InvalidShape, r"^placement"),
    ],
)
def test_with_base_refuses_what_is_not_a_rigid_placement(panda_robot, placement, error, match):
    with pytest.raises(error, match=match):
        with_base(panda_robot, placement)


def test_with_base_refuses_what_is_not_a_robot(panda_robot):
    with pytest.raises(InvalidInput, match=r"^robot"):
        with_base(panda_robot.model, BASE)


def test_a_nearly_orthonormal_rotation_is_made_exact():
    rotation = pin.rpy.rpyToMatrix(0.1, 0.2, 0.3) + 3e-7
    placement = as_placement("placement", (np.zeros(3), rotation))
    np.testing.assert_allclose(placement.rotation.T @ placement.rotation, np.eye(3), atol=1e-15)
    np.testing.assert_allclose(placement.rotation, rotation, atol=1e-6)


# ------------------------------------------------------------------ the tool
def test_the_tcp_is_the_new_end_effector(panda_robot, padded):
    assert padded.end_effector_frame == "pad"
    assert padded.task_axes is panda_robot.task_axes
    assert "pad" not in panda_robot.frame_names  # the original is untouched
    joint_t_pad = pin.SE3(PAD_PLACEMENT[1], PAD_PLACEMENT[0])
    for q in configurations(panda_robot, 3, seed=7):
        flange = frame_placements(panda_robot, q)[panda_robot.model.getFrameId("panda_link8")]
        np.testing.assert_allclose(
            padded.frame_placement(q).homogeneous, (flange * joint_t_pad).homogeneous, atol=ATOL
        )
    link7 = frame_placements(panda_robot, np.zeros(7))[panda_robot.model.getFrameId("panda_link7")]
    pad = padded.frame_placement(np.zeros(7))
    np.testing.assert_allclose(link7.actInv(pad).translation, [0.0, 0.0, 0.1365], atol=ATOL)


def test_the_tool_replaces_the_hand_in_the_mass_properties(panda_robot, padded):
    removed = [urdf_inertial(panda_robot, link) for link in HAND]
    np.testing.assert_allclose(sum(mass for mass, _, _ in removed), 0.76, atol=URDF_ATOL)
    np.testing.assert_allclose(
        pin.computeTotalMass(padded.model),
        pin.computeTotalMass(panda_robot.model) - 0.76 + PAD["mass"],
        atol=URDF_ATOL,
    )
    for q in configurations(panda_robot, 3, seed=8):
        mass, com = world_com(panda_robot, q)
        moment = mass * com
        placements = frame_placements(panda_robot, q)
        for link, (link_mass, link_com, _) in zip(HAND, removed, strict=True):
            moment -= link_mass * placements[panda_robot.model.getFrameId(link)].act(link_com)
        moment += PAD["mass"] * padded.frame_placement(q).act(np.array(PAD["com"]))
        new_mass, new_com = world_com(padded, q)
        np.testing.assert_allclose(new_com, moment / new_mass, atol=URDF_ATOL)


def test_link7_is_left_with_its_own_inertia_and_the_pad(panda_robot, padded):
    """Joint 7's body: link 7 of the URDF plus the pad, nothing of the hand."""
    mass, com, inertia = urdf_inertial(panda_robot, "panda_link7")
    joint_t_pad = pin.SE3(PAD_PLACEMENT[1], PAD_PLACEMENT[0] + np.array([0.0, 0.0, 0.107]))
    pad = pin.Inertia(PAD["mass"], np.array(PAD["com"]), PAD["inertia"])
    expected = pin.Inertia(mass, com, inertia) + joint_t_pad.act(pad)
    np.testing.assert_allclose(padded.model.inertias[7].matrix(), expected.matrix(), atol=URDF_ATOL)
    for joint in range(1, 7):
        np.testing.assert_array_equal(
            padded.model.inertias[joint].matrix(), panda_robot.model.inertias[joint].matrix()
        )


def test_the_hand_disappears_from_the_visual_model(padded):
    names = [item.name for item in padded.visual_model.geometryObjects]
    assert names == [f"panda_link{i}_0" for i in range(8)]


def test_a_massless_tcp_changes_no_inertia(panda_robot):
    tcp = with_tool(panda_robot, "tip", (np.array([0.0, 0.0, 0.02]), np.eye(3)))
    assert tcp.end_effector_frame == "tip"
    for joint in range(tcp.model.njoints):
        np.testing.assert_array_equal(
            tcp.model.inertias[joint].matrix(), panda_robot.model.inertias[joint].matrix()
        )
    tip = panda_robot.frame_placement(np.zeros(7)).act(np.array([0.0, 0.0, 0.02]))
    np.testing.assert_allclose(tcp.frame_position(np.zeros(7)), tip, atol=ATOL)


def test_a_tool_can_be_swapped_for_another(panda_robot, padded):
    swapped = with_tool(
        padded, "probe", (np.zeros(3), np.eye(3)), mass=0.2, com=(0, 0, 0.01), replacing="pad"
    )
    assert swapped.end_effector_frame == "probe"
    np.testing.assert_allclose(
        pin.computeTotalMass(swapped.model),
        pin.computeTotalMass(panda_robot.model) - 0.76 + 0.2,
        atol=URDF_ATOL,
    )


def test_replacing_the_link_a_joint_carries(panda_robot):
    mass, _, _ = urdf_inertial(panda_robot, "panda_link7")
    lighter = with_tool(panda_robot, "tip", pin.SE3.Identity(), replacing="panda_link7")
    np.testing.assert_allclose(
        lighter.model.inertias[7].mass, panda_robot.model.inertias[7].mass - mass, atol=URDF_ATOL
    )
    np.testing.assert_allclose(lighter.model.inertias[7].mass, 0.76, atol=URDF_ATOL)


def test_a_joint_left_with_no_mass_is_refused(panda_robot):
    with pytest.raises(InvalidParameter, match="panda_joint7"):
        with_tool(panda_robot, "tip", pin.SE3.Identity(), replacing=(*HAND, "panda_link7"))


def test_base_and_tool_compose(panda_robot, padded):
    both = with_tool(
        with_base(panda_robot, BASE),
        "pad",
        PAD_PLACEMENT,
        **PAD,
        replacing=HAND,
        parent_frame="panda_link8",
    )
    q = configurations(panda_robot, 1, seed=9)[0]
    np.testing.assert_allclose(
        both.frame_placement(q).homogeneous,
        (BASE * padded.frame_placement(q)).homogeneous,
        atol=ATOL,
    )


@pytest.mark.parametrize(
    ("arguments", "error", "match"),
    [
        ({"mass": -0.1}, InvalidParameter, "^mass"),
        ({"mass": "1"}, InvalidParameter, "^mass"),
        ({"inertia": np.eye(3)}, InvalidInput, "^mass: .*inertia"),
        ({"com": (0.0, 0.0, 0.1)}, InvalidInput, "^mass: .*com"),
        ({"mass": 0.1, "com": (0.0, 0.1)}, InvalidShape, "^com"),
        ({"mass": 0.1, "inertia": np.eye(2)}, InvalidShape, "^inertia"),
        (
            {"mass": 0.1, "inertia": [[1, 0.1, 0], [0, 1, 0], [0, 0, 1]]},
            InvalidParameter,
            "^inertia",
        ),
        ({"mass": 0.1, "inertia": np.diag([1.0, -1.0, 1.0])}, InvalidParameter, "^inertia"),
        (
            {"mass": 0.1, "inertia": np.diag([1.0, 1.0, 3.0])},
            InvalidParameter,
            "^inertia: .*triangle",
        ),
        ({"mass": 0.0, "inertia": np.eye(3)}, InvalidParameter, "^inertia"),
        ({"mass": 0.1, "inertia": np.diag([1.0, np.nan, 1.0])}, NonFiniteInput, "^inertia"),
        ({"replacing": "panda_hnd"}, FrameNotFound, "^replacing: .*panda_hnd.*panda_hand"),
        ({"parent_frame": "flange"}, FrameNotFound, "^parent_frame: .*flange.*panda_link8"),
        ({"replacing": "panda_hand_joint"}, InvalidInput, "^replacing: .*FIXED_JOINT"),
        ({"replacing": "panda_link0"}, InvalidInput, "^replacing: .*base"),
        ({"replacing": ["panda_hand", "panda_hand"]}, InvalidInput, "^replacing: .*once"),
        ({"replacing": [1]}, InvalidInput, "^replacing"),
        ({"parent_frame": "panda_link0"}, InvalidInput, "^parent_frame: .*base"),
    ],
)
def test_with_tool_refuses_bad_input_naming_the_argument(panda_robot, arguments, error, match):
    with pytest.raises(error, match=match):
        with_tool(panda_robot, "tool", pin.SE3.Identity(), **arguments)


def test_with_tool_refuses_a_bad_name_or_placement(panda_robot):
    with pytest.raises(InvalidInput, match=r"^name: .*panda_hand"):
        with_tool(panda_robot, "panda_hand", pin.SE3.Identity())
    with pytest.raises(InvalidInput, match=r"^name"):
        with_tool(panda_robot, "", pin.SE3.Identity())
    with pytest.raises(InvalidInput, match=r"^placement rotation"):
        with_tool(panda_robot, "tool", np.diag([1.0, 2.0, 1.0, 1.0]))
    with pytest.raises(FrameNotFound, match="replacing") as error:
        with_tool(panda_robot, "tool", pin.SE3.Identity(), replacing="nothing")
    assert isinstance(error.value, KeyError)
    assert "panda_rightfinger" in error.value.available


# ---------------------------------------------- the controller and the plants
@pytest.fixture(scope="module")
def padded_on_base(panda_pose: RobotModel) -> RobotModel:
    return with_tool(
        with_base(panda_pose, BASE),
        "pad",
        PAD_PLACEMENT,
        **PAD,
        replacing=HAND,
        parent_frame="panda_link8",
    )


@pytest.mark.filterwarnings("ignore::hic.exceptions.ContactStabilityWarning")
@pytest.mark.filterwarnings("ignore::hic.exceptions.RedundancyWarning")
@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_both_backends_agree_on_the_tooled_robot(padded_on_base, law):
    robot = padded_on_base
    rng = np.random.default_rng(10)
    q0 = READY
    start = robot.frame_placement(q0)
    plane = hic.Plane.from_point_normal(
        start.translation - np.array([0.0, 0.0, 0.002]), (0.0, 0.0, 1.0)
    )
    controllers = {
        backend: hic.HybridImpedanceController(robot, plane, law=law, backend=backend)
        for backend in ("python", "native")
    }
    assert controllers["native"].backend == "native"
    for tick in range(6):
        q, v = q0 + 0.05 * rng.standard_normal(7), 0.2 * rng.standard_normal(7)
        force = np.array([0.0, 0.0, -5.0 * (tick % 2)]) + rng.standard_normal(3)
        reference = hic.TaskReference(
            start.translation + 0.01 * rng.standard_normal(3),
            0.01 * rng.standard_normal(6),
            np.zeros(6),
            10.0,
            rotation=start.rotation,
        )
        readable, compiled = (c.compute(q, v, force, reference) for c in controllers.values())
        np.testing.assert_allclose(compiled.tau, readable.tau, rtol=0, atol=BACKEND_ATOL)
        assert compiled.in_contact == readable.in_contact


def test_the_plant_presses_at_the_tcp_in_both_backends(padded_on_base):
    robot = padded_on_base
    q0 = READY
    tcp = robot.frame_position(q0)
    plane = hic.Plane.from_point_normal(tcp + np.array([0.0, 0.0, 0.001]), (0.0, 0.0, 1.0))
    environment = hic.SpringEnvironment(plane, stiffness=1e4)
    zero = np.zeros(7)
    jacobian = robot.compute_task_dynamics(q0, zero).jacobian[:3]
    push = np.array([0.0, 0.0, -10.0])  # [N] on the plane, what its spring gives back at 1 mm
    tau = pin.rnea(robot.model, robot.model.createData(), q0, zero, zero) + jacobian.T @ push
    states = {}
    for backend in ("python", "native"):
        plant = hic.Plant(robot, environment, q0, backend=backend)
        assert plant.backend == backend
        np.testing.assert_allclose(plant.state.position, tcp, atol=ATOL)
        np.testing.assert_allclose(plant.state.force_normal, 10.0, rtol=1e-9)  # 1 mm at 1e4 N/m
        for _ in range(10):
            states[backend] = plant.step(tau)
    np.testing.assert_allclose(states["native"].q, states["python"].q, atol=1e-12)
    assert states["python"].force_normal > 0.0


def test_the_mujoco_plant_has_the_tool(padded):
    mujoco = pytest.importorskip("mujoco")
    from hic.sim.mujoco_plant import MujocoPlant

    q = configurations(padded, 1, seed=11)[0]
    plant = MujocoPlant(padded, None, q)
    assert plant.inertias_from_pinocchio
    model, data = plant.mj_model, plant.mj_data
    mujoco.mj_forward(model, data)
    matrix = np.zeros((model.nv, model.nv))
    mujoco.mj_fullM(model, data, matrix)
    upper = pin.crba(padded.model, padded.model.createData(), q)
    expected = np.triu(upper) + np.triu(upper, 1).T
    np.testing.assert_allclose(matrix, expected, atol=1e-10)
    bias = pin.nonLinearEffects(padded.model, padded.model.createData(), q, np.zeros(7))
    np.testing.assert_allclose(data.qfrc_bias, bias, atol=1e-9)
    np.testing.assert_allclose(
        data.geom_xpos[plant._tool_geom], padded.frame_position(q), atol=1e-10
    )


def test_the_mujoco_plant_stands_on_the_base(panda_robot):
    pytest.importorskip("mujoco")
    from hic.sim.mujoco_plant import MujocoPlant

    mounted = with_base(panda_robot, BASE)
    q = configurations(panda_robot, 1, seed=12)[0]
    plant = MujocoPlant(mounted, None, q)
    np.testing.assert_allclose(plant.state.position, mounted.frame_position(q), atol=1e-10)


def test_the_viewer_shows_the_robot_on_its_base(planar_robot):
    pytest.importorskip("meshcat")
    from hic.apps.visualization._scene_objects import SceneObjects

    base = pin.SE3(pin.rpy.rpyToMatrix(0.0, 0.0, 0.7), np.array([0.3, -0.1, 0.2]))
    q = np.array([0.4, 1.1])
    drawn = []
    for robot in (planar_robot, with_base(planar_robot, base)):
        scene = SceneObjects(robot, None, None, None, force_scale=0.005, frame_length=0.1)
        scene.geometry_paths = [  # what SceneObjects.build records, without a MeshCat server
            (index, f"robot/visuals/{item.name}", np.ones(3))
            for index, item in enumerate(scene.visual.geometryObjects)
        ]
        drawn.append(scene.compute_frame(q, None, None, False, None).transforms)
    assert any(path.startswith("robot/visuals/") for path in drawn[0])
    for path, matrix in drawn[0].items():
        if path.startswith("robot/visuals/"):
            np.testing.assert_allclose(drawn[1][path], base.homogeneous @ matrix, atol=ATOL)
    end_effector = [frame["robot/end_effector"][:3, 3] for frame in drawn]
    np.testing.assert_allclose(end_effector[1], base.act(end_effector[0]), atol=ATOL)


@pytest.mark.filterwarnings("ignore::hic.exceptions.ContactStabilityWarning")
@pytest.mark.filterwarnings("ignore::hic.exceptions.RedundancyWarning")
def test_every_robot_with_a_base_and_a_tool_runs_the_same_in_both_backends(any_robot):
    """A yaw and a lift keep the planar arm in its plane; the tool sits 3 cm along z."""
    robot = with_tool(
        with_base(any_robot, (np.array([0.2, -0.1, 0.3]), pin.rpy.rpyToMatrix(0.0, 0.0, 0.4))),
        "tip",
        (np.array([0.0, 0.0, 0.03]), np.eye(3)),
        mass=0.2,
        com=(0.0, 0.0, 0.01),
    )
    np.testing.assert_allclose(
        pin.computeTotalMass(robot.model), pin.computeTotalMass(any_robot.model) + 0.2, atol=ATOL
    )
    rng = np.random.default_rng(13)
    q = configurations(robot, 1, seed=14)[0]
    k, m = robot.task_axes.translation_dimension, robot.task_dimension
    start = robot.frame_placement(q)
    normal = np.zeros(3)
    normal[k - 1] = 1.0
    plane = hic.Plane(normal, -float(start.translation[k - 1]) - 0.001)
    controllers = [
        hic.HybridImpedanceController(robot, plane, law="dob", backend=backend)
        for backend in ("python", "native")
    ]
    for _ in range(3):
        q_tick, v = q + 0.02 * rng.standard_normal(robot.nq), 0.1 * rng.standard_normal(robot.nv)
        reference = hic.TaskReference(
            start.translation[:k] + 0.005 * rng.standard_normal(k),
            0.01 * rng.standard_normal(m),
            np.zeros(m),
            5.0,
            rotation=start.rotation if m == 6 else None,
        )
        force = rng.standard_normal(k)
        readable, compiled = (c.compute(q_tick, v, force, reference) for c in controllers)
        np.testing.assert_allclose(compiled.tau, readable.tau, rtol=0, atol=BACKEND_ATOL)
