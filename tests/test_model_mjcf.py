"""hic.model.mjcf_loading against MuJoCo: M(q), h(q, v), J, limits, base and joint order.

Two sources of MJCF: what MuJoCo writes (``mj_saveLastXML``) from the
shipped URDF and from example-robot-data's, with a TCP site and armature
added; and a hand-written scene (a free box, a table, an arm on a rotated
mount with actuators, ``ref`` and defaults). M is ``mj_fullM``, h is
``qfrc_bias`` and J is ``mj_jacSite`` / ``mj_jacBody``, at random (q, v).
"""

from __future__ import annotations

import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="MJCF loading needs mujoco (pip install 'hic[mujoco]')"
)

from hic.exceptions import FrameNotFound, InvalidInput, RobotDescriptionError  # noqa: E402
from hic.model.loading import load_robot, shipped_urdf_path  # noqa: E402
from hic.model.meshless_loading import load_example_robot_data  # noqa: E402
from hic.model.mjcf_loading import mujoco_joint_order  # noqa: E402
from hic.model.robot import RobotModel  # noqa: E402

DYNAMICS_ATOL = 1e-10
"""M [kg m²], h [N m], J [m/rad, 1] and positions [m] against MuJoCo (seen: 2.3e-13)."""
SAMPLES = 5

URDF_ROBOTS = {  # name: (hic's end-effector frame, task axes, joints, or None for all)
    "planar_2link": ("ee", "xy", None),
    "panda": ("panda_hand_tcp", "pose", [f"panda_joint{i}" for i in range(1, 8)]),
    "ur5": ("tool0", "pose", None),
    "kinova": ("j2s6s200_end_effector", "pose", None),
    "xarm7": ("link_eef", "pose", None),
}
ACTUATOR_ARMATURE = hasattr(mujoco.MjModel, "actuator_armature")  # MuJoCo >= 4

SCENE = """<mujoco model="scene">
  <compiler angle="degree" autolimits="true"/>
  <default>
    <joint armature="0.1" damping="0.5"/>
    <default class="arm"><geom type="capsule" size="0.04" density="2000"/></default>
  </default>
  <worldbody>
    <geom name="floor" type="plane" size="2 2 0.1"/>
    <body name="box" pos="0.5 0.3 0.8">
      <freejoint name="box_free"/>
      <geom type="box" size="0.05 0.05 0.05" mass="0.5"/>
    </body>
    <body name="table" pos="0.4 -0.2 0.35" euler="0 0 30">
      <geom type="box" size="0.5 0.4 0.02" mass="20"/>
      <body name="lamp" pos="-0.4 0.3 0.02"><geom type="sphere" size="0.05" mass="1"/></body>
      <body name="mount" pos="0.1 0.05 0.02" euler="5 0 -40">
        <body name="arm_base" pos="0.02 -0.03 0.05" euler="10 -5 20">
          <geom type="cylinder" size="0.06 0.05" mass="3"/>
          <body name="link1" pos="0 0 0.1">
            <joint name="shoulder_yaw" axis="0 0 1" range="-170 170" armature="0.7"
                   actuatorfrcrange="-60 60"/>
            <geom class="arm" fromto="0 0 0 0 0 0.3"/>
            <body name="link2" pos="0 0 0.3">
              <joint name="shoulder_pitch" axis="0 1 0" range="-100 100" ref="20" armature="0.4"/>
              <geom class="arm" fromto="0 0 0 0.35 0 0"/>
              <frame pos="0.35 0 0" euler="0 0 15">
                <body name="link3">
                  <joint name="elbow" axis="0.2 1 0.1" pos="0.01 0 0" armature="0.2" damping="1"/>
                  <geom class="arm" fromto="0 0 0 0.3 0 0"/>
                  <site name="tcp" pos="0.32 0.01 0" euler="0 90 10"/>
                </body>
              </frame>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <motor name="m1" joint="shoulder_yaw" gear="50" ctrlrange="-2 2" ARMATURE/>
    <motor name="m2" joint="shoulder_pitch" gear="100" ctrlrange="-1 1" forcerange="-0.8 0.8"/>
    <position name="p3" joint="elbow" kp="100" ctrlrange="-1 1" forcerange="-25 25"/>
  </actuator>
</mujoco>
""".replace("ARMATURE", 'armature="1e-4"' if ACTUATOR_ARMATURE else "")
SCENE_JOINTS = ("shoulder_yaw", "shoulder_pitch", "elbow")
SCENE_EFFORT = [60.0, 80.0, 25.0]  # min(50 x 2, 60); min(100 x 1, 100 x 0.8); the servo's 25
SCENE_ARMATURE = [0.7 + (50**2 * 1e-4 if ACTUATOR_ARMATURE else 0.0), 0.4, 0.2]


# ------------------------------------------------------------------ helpers
def joints_of(robot: RobotModel) -> list[str]:
    return [str(name) for name in robot.model.names[1:]]


def urdf_mjcf(name: str) -> str:
    """The MJCF MuJoCo writes from the robot's URDF, with armature and a site ``tcp``.

    The site is at hic's end-effector frame (MuJoCo fuses the URDF's fixed
    links, so that frame is no MuJoCo body).
    """
    path = shipped_urdf_path(name) if name == "planar_2link" else load_example_robot_data(name).urdf
    urdf = ET.parse(path).getroot()
    for link in urdf.iter("link"):
        for element in link.findall("visual") + link.findall("collision"):
            link.remove(element)
    compiled = mujoco.MjModel.from_xml_string(ET.tostring(urdf, encoding="unicode"))
    with tempfile.TemporaryDirectory() as directory:
        saved = Path(directory) / f"{name}.xml"
        mujoco.mj_saveLastXML(str(saved), compiled)
        root = ET.parse(saved).getroot()
    robot = load_robot(name, end_effector_frame=URDF_ROBOTS[name][0])
    frame = robot.model.frames[robot.frame_id]
    joint_name = str(robot.model.names[frame.parentJoint])
    for index, joint in enumerate(root.find("worldbody").iter("joint")):
        joint.set("armature", repr(0.05 * (index + 1)))
    body = next(b for b in root.iter("body") if b.find(f"joint[@name='{joint_name}']") is not None)
    x, y, z, w = pin.Quaternion(frame.placement.rotation).coeffs()
    ET.SubElement(
        body,
        "site",
        name="tcp",
        pos=" ".join(repr(float(c)) for c in frame.placement.translation),
        quat=" ".join(repr(float(c)) for c in (w, x, y, z)),
    )
    return ET.tostring(root, encoding="unicode")


def max_errors(robot: RobotModel, compiled, site: str | None, body: str | None = None) -> dict:
    """Largest |MuJoCo − Pinocchio| of M, h, J (translation, rotation) and the EE position."""
    data = mujoco.MjData(compiled)
    order = mujoco_joint_order(robot, compiled)
    rng = np.random.default_rng(21)
    errors = dict.fromkeys(("M", "h", "J_translation", "J_rotation", "position"), 0.0)
    cells = np.ix_(order.dof, order.dof)
    for _ in range(SAMPLES):
        q = rng.uniform(-1.5, 1.5, robot.nq)
        v = rng.standard_normal(robot.nv)
        data.qpos[:], data.qvel[:] = compiled.qpos0, 0.0
        data.qpos[order.qpos], data.qvel[order.dof] = q, v
        mujoco.mj_forward(compiled, data)
        mass = np.zeros((compiled.nv, compiled.nv))
        mujoco.mj_fullM(compiled, data, mass)
        jac_p, jac_r = np.zeros((3, compiled.nv)), np.zeros((3, compiled.nv))
        if site is not None:
            index = mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_SITE, site)
            mujoco.mj_jacSite(compiled, data, jac_p, jac_r, index)
            position = data.site_xpos[index]
        else:
            index = mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_BODY, body)
            mujoco.mj_jacBody(compiled, data, jac_p, jac_r, index)
            position = data.xpos[index]
        model, pin_data = robot.model, robot.model.createData()
        upper = pin.crba(model, pin_data, q)
        pin_mass = np.triu(upper) + np.triu(upper, 1).T
        bias = pin.nonLinearEffects(model, pin_data, q, v)
        jacobian = pin.computeFrameJacobian(
            model, pin_data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        for key, error in (
            ("M", mass[cells] - pin_mass),
            ("h", data.qfrc_bias[order.dof] - bias),
            ("J_translation", jac_p[:, order.dof] - jacobian[:3]),
            ("J_rotation", jac_r[:, order.dof] - jacobian[3:]),
            ("position", position - robot.frame_position(q)),
        ):
            errors[key] = max(errors[key], float(np.abs(error).max()))
    return errors


def assert_matches(errors: dict) -> None:
    for key, error in errors.items():
        assert error <= DYNAMICS_ATOL, f"{key}: {error:.3g}"


@pytest.fixture(scope="module")
def scene_model():
    return mujoco.MjModel.from_xml_string(SCENE)


@pytest.fixture(scope="module")
def scene_robot() -> RobotModel:
    return RobotModel.from_mjcf(SCENE, "tcp", "xyz", root_body="arm_base")


# ------------------------------------------------------------------ MJCF written by MuJoCo
@pytest.mark.parametrize("name", sorted(URDF_ROBOTS))
def test_mujoco_written_mjcf_of_the_shipped_urdfs_matches_mujoco(name, tmp_path):
    frame, task_axes, joints = URDF_ROBOTS[name]
    path = tmp_path / f"{name}.xml"
    path.write_text(urdf_mjcf(name))
    robot = RobotModel.from_mjcf(path, "tcp", task_axes, joints=joints)
    compiled = mujoco.MjModel.from_xml_path(str(path))
    assert_matches(max_errors(robot, compiled, "tcp"))
    if name != "planar_2link":  # the planar arm's last body is on its joint axis: rank 1
        joint = mujoco.mj_name2id(compiled, mujoco.mjtObj.mjOBJ_JOINT, joints_of(robot)[-1])
        body = mujoco.mj_id2name(compiled, mujoco.mjtObj.mjOBJ_BODY, compiled.jnt_bodyid[joint])
        by_body = RobotModel.from_mjcf(path, body, "pose", joints=joints)
        assert_matches(max_errors(by_body, compiled, None, body))
    # the URDF's effort limits, which MuJoCo writes as actuatorfrcrange
    urdf_robot = load_robot(name, end_effector_frame=frame)
    np.testing.assert_array_equal(robot.effort_limit, urdf_robot.effort_limit)
    np.testing.assert_allclose(robot.model.armature, 0.05 * np.arange(1, robot.nv + 1), rtol=1e-15)
    assert joints_of(robot) == joints_of(urdf_robot)


# ------------------------------------------------------------------ a hand-written scene
def test_a_hand_written_scene_matches_mujoco(scene_robot, scene_model):
    assert_matches(max_errors(scene_robot, scene_model, "tcp"))
    assert scene_robot.name == "scene"


def test_the_scene_keeps_limits_armature_damping_and_gravity(scene_robot, scene_model):
    np.testing.assert_allclose(scene_robot.effort_limit, SCENE_EFFORT, rtol=1e-15)
    np.testing.assert_allclose(scene_robot.model.armature, SCENE_ARMATURE, rtol=1e-15)
    np.testing.assert_allclose(scene_robot.model.damping, [0.5, 0.5, 1.0], rtol=1e-15)
    np.testing.assert_allclose(
        scene_robot.model.upperPositionLimit, np.radians([170.0, 100.0, np.inf]), rtol=1e-15
    )
    np.testing.assert_array_equal(scene_robot.model.gravity.linear, scene_model.opt.gravity)


def test_the_base_placement_and_ref_make_q_equal_to_qpos(scene_robot, scene_model):
    data = mujoco.MjData(scene_model)
    order = mujoco_joint_order(scene_robot, scene_model)
    rng = np.random.default_rng(3)
    for q in [scene_model.qpos0[order.qpos], *rng.uniform(-1.0, 1.0, (3, 3))]:
        data.qpos[order.qpos] = q
        mujoco.mj_kinematics(scene_model, data)
        site = mujoco.mj_name2id(scene_model, mujoco.mjtObj.mjOBJ_SITE, "tcp")
        placement = scene_robot.frame_placement(q)
        np.testing.assert_allclose(placement.translation, data.site_xpos[site], atol=DYNAMICS_ATOL)
        np.testing.assert_allclose(
            placement.rotation, data.site_xmat[site].reshape(3, 3), atol=DYNAMICS_ATOL
        )
        pin_data = scene_robot.model.createData()
        pin.framesForwardKinematics(scene_robot.model, pin_data, q)
        base = pin_data.oMf[scene_robot.model.getFrameId("arm_base")]
        body = mujoco.mj_name2id(scene_model, mujoco.mjtObj.mjOBJ_BODY, "arm_base")
        np.testing.assert_allclose(base.translation, data.xpos[body], atol=DYNAMICS_ATOL)
        np.testing.assert_allclose(base.rotation, data.xmat[body].reshape(3, 3), atol=DYNAMICS_ATOL)
    assert np.linalg.norm(base.translation) > 0.5  # a base far from the world origin


def test_the_joint_order_is_mujocos_whatever_the_selection(scene_robot, scene_model):
    order = mujoco_joint_order(scene_robot, scene_model)
    assert order.names == SCENE_JOINTS
    np.testing.assert_array_equal(order.qpos, [7, 8, 9])  # after the box's free joint
    np.testing.assert_array_equal(order.dof, [6, 7, 8])
    reversed_joints = RobotModel.from_mjcf(SCENE, "tcp", "xyz", joints=SCENE_JOINTS[::-1])
    whole_scene = RobotModel.from_mjcf(SCENE, "tcp", "xyz")
    data = scene_robot.model.createData()
    q, v = np.array([0.3, -0.4, 0.9]), np.array([0.5, 1.0, -2.0])
    reference = pin.rnea(scene_robot.model, data, q, v, v)
    for robot in (reversed_joints, whole_scene):
        assert tuple(joints_of(robot)) == SCENE_JOINTS
        other = pin.rnea(robot.model, robot.model.createData(), q, v, v)
        np.testing.assert_allclose(other, reference, atol=DYNAMICS_ATOL)
        np.testing.assert_allclose(robot.frame_position(q), scene_robot.frame_position(q))


def test_a_compiled_model_given_is_the_one_read(scene_model):
    edited = mujoco.MjModel.from_xml_string(SCENE)
    edited.dof_armature[8] = 2.5
    robot = RobotModel.from_mjcf("scene.xml", "tcp", mujoco_model=edited, name="edited")
    assert robot.model.armature[2] == 2.5 and robot.name == "edited"


def test_locked_joints_and_a_body_with_two_joints(tmp_path):
    source = """<mujoco><worldbody><body name="base" pos="0.1 0.2 0.3" euler="0.3 0.2 0.1">
      <body name="a" pos="0 0 0.2">
        <joint name="hinge" axis="1 1 0" pos="0.05 0 0" ref="0.4"/>
        <joint name="slide" type="slide" axis="0 0 1" ref="0.1"/>
        <geom type="box" size="0.1 0.05 0.2" pos="0.1 0 0" mass="2"/>
        <body name="b" pos="0.3 0 0">
          <joint name="wrist" axis="0 1 0"/>
          <geom type="sphere" size="0.05" pos="0.1 0 0" mass="1"/>
          <body name="c" pos="0.2 0 0">
            <joint name="ball" type="ball"/>
            <geom type="box" size="0.02 0.03 0.04" pos="0.05 0 0" mass="0.5"/>
            <site name="tip" pos="0.1 0 0"/>
          </body></body></body></body></worldbody></mujoco>"""
    with pytest.raises(RobotDescriptionError, match="ball"):
        RobotModel.from_mjcf(source, "tip")
    robot = RobotModel.from_mjcf(source, "tip", joints=["hinge", "slide", "wrist"])
    compiled = mujoco.MjModel.from_xml_string(source)
    assert_matches(max_errors(robot, compiled, "tip"))
    assert np.isinf(robot.effort_limit).all()  # no actuators: no effort limit


# ------------------------------------------------------------------ bad input
@pytest.mark.parametrize(
    ("arguments", "error", "match"),
    [
        (("/nonexistent/robot.xml", "tcp"), RobotDescriptionError, "source.*not found"),
        (("<mujoco><worldbody><body>", "tcp"), RobotDescriptionError, "source.*cannot compile"),
        ((42, "tcp"), InvalidInput, "source"),
        ((SCENE, "tcp", "xyz", {"root_body": "arm"}), InvalidInput, "root_body.*arm_base"),
        ((SCENE, "tcp", "xyz", {"root_body": "lamp"}), InvalidInput, "root_body.*hinge or slide"),
        ((SCENE, "tcp", "xyz", {"root_body": "box"}), RobotDescriptionError, "free joint"),
        ((SCENE, "tcp", "xyz", {"joints": ["elbow", "knee"]}), InvalidInput, "joints.*knee"),
        ((SCENE, "tcp", "xyz", {"joints": "elbow"}), InvalidInput, "joints"),
        ((SCENE, "tcp", "xyz", {"joints": ["box_free"]}), InvalidInput, "joints.*free"),
        ((SCENE, "tcp", "xyz", {"joints": ["elbow", "elbow"]}), InvalidInput, "joints.*twice"),
        (
            (SCENE, "tcp", "xyz", {"root_body": "link3", "joints": ["shoulder_yaw"]}),
            InvalidInput,
            "joints",
        ),
        ((SCENE, "tool", "xyz"), FrameNotFound, "end_effector_frame.*tool.*link3.*tcp"),
        ((SCENE, "table", "xyz", {"root_body": "arm_base"}), FrameNotFound, "table"),
        ((SCENE, "tcp", "xyz", {"mujoco_model": "scene"}), InvalidInput, "mujoco_model"),
    ],
)
def test_bad_input_names_the_argument(arguments, error, match):
    options = arguments[-1] if isinstance(arguments[-1], dict) else {}
    positional = arguments[:-1] if options else arguments
    with pytest.raises(error, match=match):
        RobotModel.from_mjcf(*positional, **options)


def test_mujoco_joint_order_refuses_a_model_without_the_joints(scene_robot):
    other = mujoco.MjModel.from_xml_string(urdf_mjcf("planar_2link"))
    with pytest.raises(InvalidInput, match=r"mujoco_model.*shoulder_yaw"):
        mujoco_joint_order(scene_robot, other)
    with pytest.raises(InvalidInput, match="mujoco_model"):
        mujoco_joint_order(scene_robot, "scene")


def test_the_example_scene_of_the_embedding_page_matches_mujoco():
    """examples/scenes/panda_table.xml (item 7): the Panda on its table with the pad's TCP."""
    path = Path(__file__).resolve().parents[1] / "examples" / "scenes" / "panda_table.xml"
    robot = RobotModel.from_mjcf(path, "pad_tcp", "pose", root_body="panda_link0")
    compiled = mujoco.MjModel.from_xml_path(str(path))
    assert robot.nv == 7
    assert_matches(max_errors(robot, compiled, "pad_tcp"))
