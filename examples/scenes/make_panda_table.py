"""Write ``panda_table.xml``: a Panda on a table with a soft wiping pad, as a MuJoCo scene.

The scene of ``examples/mujoco_scene.py`` and docs/embedding-a-simulator.md,
written the way a simulation team writes one, and read by hic only through
its MJCF:

- the Panda's links (example-robot-data's URDF: joint origins and axes,
  ranges, link inertias; its hand and fingers removed), standing on the
  table at ``BASE``, with the joint armature and damping of a real scene
  (:data:`ARMATURE`, :data:`DAMPING`: reflected rotor inertia and viscous
  friction, which the URDF does not have);
- one torque motor per joint, a gear and a ``ctrlrange`` whose product is
  the Panda's effort limit;
- at the flange (link 7, 0.107 m), the tool body ``wiper``, yawed −45° like
  the Franka hand: a holder and a 5 × 5 cm pad, 30 g in all; the F/T site
  ``ft_sensor`` on it at the flange, and the TCP site ``pad_tcp`` at the
  pad's face;
- the pad's contact with the table, an explicit ``<pair>`` (:data:`CONTACT`):
  soft and damped, μ = 0.4, and ``solreffriction`` set. Without it MuJoCo's
  friction rows take the normal's ``solref``, and its soft contact then
  trades normal force for slip: a sliding pad is pushed off the table, and a
  force-controlled arm chatters on it (``examples/mujoco_scene.py
  --default-friction-reference``, docs/embedding-a-simulator.md);
- ``<force>`` and ``<torque>`` sensors on ``ft_sensor``;
- a keyframe ``home``: the pad 4 cm above the table, tilted by 7°.

Visual capsules stand for the links' meshes; only the pad and the table
collide. Run from the repository root (it needs hic's MuJoCo extra)::

    python examples/scenes/make_panda_table.py
"""

from __future__ import annotations

import argparse
import math
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin

import hic

TABLE_TOP = 0.40  # height of the table top [m]
BASE = ((-0.10, 0.05, TABLE_TOP), 15.0)  # the robot's base on the table: position [m], yaw [deg]
ARMATURE = 0.1  # reflected rotor inertia of every joint [kg m²]
DAMPING = 1.0  # viscous joint friction [N m s/rad]
GEAR = (100.0, 100.0, 100.0, 100.0, 50.0, 50.0, 50.0)  # motor gears; ctrlrange = effort / gear
FLANGE = 0.107  # link 7 to the flange [m]
TOOL_YAW = -45.0  # the tool on the flange, about its z axis [deg]
PAD = {"half_size": (0.025, 0.025, 0.005), "mass": 0.015}  # a box [m], [kg]
CONTACT = {  # the pad on the table: soft (about 2.6e4 N/m), damped, with friction
    "condim": "3",
    "friction": "0.4 0.4 0.005 0.0001 0.0001",
    "solref": "0.05 1",  # time constant [s], damping ratio
    "solimp": "0.5 0.5 0.002",  # a constant impedance of 0.5
    "solreffriction": "0 -1",  # the friction rows' own reference (see the docstring)
}
HOLDER = {"radius": 0.02, "half_height": 0.01, "mass": 0.015}
HOME_HEIGHT = 0.04  # the pad's face above the table at the keyframe [m]
HOME_POINT = (0.42, -0.08)  # where it is, in the base's x, y [m]
HOME_TILT = 7.0  # its tilt from pointing straight down [deg]

DROPPED = ("panda_link8", "panda_hand", "panda_hand_tcp", "panda_leftfinger", "panda_rightfinger")


def _numbers(values: object) -> str:
    return " ".join(f"{float(v):.12g}" for v in np.ravel(values))


def _quat(rotation: np.ndarray) -> str:
    x, y, z, w = pin.Quaternion(rotation).coeffs()
    return _numbers([w, x, y, z])


def _rpy(text: str | None) -> np.ndarray:
    return pin.rpy.rpyToMatrix(*[float(v) for v in (text or "0 0 0").split()])


def _arm_bodies(urdf: Path, parent: ET.Element) -> ET.Element:
    """The URDF's links as nested bodies under ``parent``; returns link 7's body."""
    root = ET.parse(urdf).getroot()
    links = {link.get("name"): link for link in root.iter("link")}
    joints = {joint.find("child").get("link"): joint for joint in root.iter("joint")}
    body, chain = parent, ["panda_link0"]
    while True:  # link0 -> link7, through the revolute joints
        child = next(
            (c for c, j in joints.items() if j.find("parent").get("link") == chain[-1]), None
        )
        if child is None or child in DROPPED:
            break
        chain.append(child)
    for index, name in enumerate(chain):
        element = ET.SubElement(body, "body", name=name)
        if name in joints:
            origin = joints[name].find("origin")
            element.set("pos", origin.get("xyz"))
            element.set("quat", _quat(_rpy(origin.get("rpy"))))
        inertial = links[name].find("inertial")
        inertia = {k: float(v) for k, v in inertial.find("inertia").attrib.items()}
        matrix = np.array(
            [
                [inertia["ixx"], inertia["ixy"], inertia["ixz"]],
                [inertia["ixy"], inertia["iyy"], inertia["iyz"]],
                [inertia["ixz"], inertia["iyz"], inertia["izz"]],
            ]
        )
        rotation = _rpy(inertial.find("origin").get("rpy"))
        matrix = rotation @ matrix @ rotation.T
        ET.SubElement(
            element,
            "inertial",
            pos=inertial.find("origin").get("xyz"),
            mass=inertial.find("mass").get("value"),
            fullinertia=_numbers(matrix[[0, 1, 2, 0, 0, 1], [0, 1, 2, 1, 2, 2]]),
        )
        if name in joints:
            joint = joints[name]
            limit = joint.find("limit")
            ET.SubElement(
                element,
                "joint",
                name=joint.get("name"),
                axis=joint.find("axis").get("xyz"),
                range=f"{limit.get('lower')} {limit.get('upper')}",
                armature=f"{ARMATURE:g}",
                damping=f"{DAMPING:g}",
            )
        if index + 1 < len(chain):  # a capsule to the next joint, for the eye
            to = joints[chain[index + 1]].find("origin").get("xyz")
            if np.linalg.norm([float(v) for v in to.split()]) > 1e-9:
                ET.SubElement(element, "geom", {"class": "link", "fromto": f"0 0 0 {to}"})
        ET.SubElement(element, "geom", {"class": "link", "type": "sphere", "size": "0.06"})
        body = element
    return body


def _tool(link7: ET.Element) -> None:
    """The wiper at the flange: the F/T site, a holder, the soft pad and the TCP site."""
    yaw = pin.rpy.rpyToMatrix(0.0, 0.0, math.radians(TOOL_YAW))
    wiper = ET.SubElement(link7, "body", name="wiper", pos=f"0 0 {FLANGE:g}", quat=_quat(yaw))
    ET.SubElement(wiper, "site", name="ft_sensor", size="0.01", rgba="1 0.5 0 1")
    holder_height = 2.0 * HOLDER["half_height"]
    ET.SubElement(
        wiper,
        "geom",
        {"class": "tool", "name": "holder", "type": "cylinder"},
        size=f"{HOLDER['radius']:g} {HOLDER['half_height']:g}",
        pos=f"0 0 {HOLDER['half_height']:g}",
        mass=f"{HOLDER['mass']:g}",
    )
    half = PAD["half_size"]
    ET.SubElement(
        wiper,
        "geom",
        {"class": "tool"},
        name="pad",
        type="box",
        size=_numbers(half),
        pos=f"0 0 {holder_height + half[2]:g}",
        mass=f"{PAD['mass']:g}",
        rgba="0.2 0.5 0.9 1",
    )
    face = holder_height + 2.0 * half[2]
    ET.SubElement(wiper, "site", name="pad_tcp", pos=f"0 0 {face:g}", size="0.005", rgba="1 0 0 1")


def scene_xml(urdf: Path) -> ET.Element:
    """The scene without its keyframe."""
    root = ET.Element("mujoco", model="panda_table")
    ET.SubElement(root, "compiler", angle="radian", autolimits="true")
    ET.SubElement(root, "option", timestep="0.0005", integrator="implicitfast", cone="elliptic")
    default = ET.SubElement(root, "default")
    link = ET.SubElement(default, "default", {"class": "link"})
    ET.SubElement(
        link,
        "geom",
        type="capsule",
        size="0.045",
        contype="0",
        conaffinity="0",
        group="1",
        density="0",
        rgba="0.92 0.92 0.95 1",
    )
    tool = ET.SubElement(default, "default", {"class": "tool"})
    ET.SubElement(tool, "geom", contype="0", conaffinity="0", rgba="0.3 0.3 0.3 1")
    world = ET.SubElement(root, "worldbody")
    ET.SubElement(world, "light", pos="0.3 -0.5 2.0", dir="0 0.3 -1", directional="true")
    ET.SubElement(world, "geom", name="floor", type="plane", size="2 2 0.05", rgba="0.6 0.6 0.6 1")
    table = ET.SubElement(world, "body", name="table", pos=f"0.30 0 {TABLE_TOP:g}")
    ET.SubElement(
        table,
        "geom",
        name="table_top",
        type="box",
        size="0.55 0.45 0.02",
        pos="0 0 -0.02",
        rgba="0.75 0.6 0.45 1",
    )
    for x in (-0.5, 0.5):
        for y in (-0.4, 0.4):
            ET.SubElement(
                table,
                "geom",
                type="box",
                size="0.025 0.025 0.19",
                pos=f"{x:g} {y:g} -0.23",
                contype="0",
                conaffinity="0",
                rgba="0.5 0.4 0.3 1",
            )
    position, yaw = BASE
    mount = pin.rpy.rpyToMatrix(0.0, 0.0, math.radians(yaw))
    link7 = _arm_bodies(urdf, world)
    base = world.find("body[@name='panda_link0']")
    base.set("pos", _numbers(position))
    base.set("quat", _quat(mount))
    _tool(link7)
    contact = ET.SubElement(root, "contact")  # the one collision: the pad on the table
    ET.SubElement(contact, "pair", geom1="pad", geom2="table_top", **CONTACT)
    actuators = ET.SubElement(root, "actuator")
    for index, (gear, effort) in enumerate(
        zip(GEAR, hic.load_robot("panda").effort_limit, strict=True), 1
    ):
        limit = effort / gear
        ET.SubElement(
            actuators,
            "motor",
            name=f"motor{index}",
            joint=f"panda_joint{index}",
            gear=f"{gear:g}",
            ctrlrange=f"{-limit:.12g} {limit:.12g}",
        )
    sensors = ET.SubElement(root, "sensor")
    ET.SubElement(sensors, "force", name="wrist_force", site="ft_sensor")
    ET.SubElement(sensors, "torque", name="wrist_torque", site="ft_sensor")
    return root


def home_configuration(xml: str) -> np.ndarray:
    """The keyframe: the pad HOME_HEIGHT above the table, tilted HOME_TILT, elbow up."""
    robot = hic.RobotModel.from_mjcf(xml, "pad_tcp", "xyz", root_body="panda_link0")
    position, yaw = BASE
    mount = pin.rpy.rpyToMatrix(0.0, 0.0, math.radians(yaw))
    target = np.asarray(position) + mount @ np.array([*HOME_POINT, HOME_HEIGHT])
    down = pin.rpy.rpyToMatrix(math.pi, 0.0, math.radians(yaw))  # pad face down, x forward
    tilted = pin.rpy.rpyToMatrix(math.radians(HOME_TILT), 0.0, 0.0) @ down
    guess = np.array([0.0, 0.3, 0.0, -2.2, 0.0, 2.5, 0.785])
    return hic.model.solve_pose_ik(robot, target, tilted, guess)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    here = Path(__file__).resolve().parent
    parser.add_argument("--out", type=Path, default=here / "panda_table.xml", help="MJCF file")
    args = parser.parse_args()
    urdf = Path(hic.load_robot("panda").urdf_path)
    root = scene_xml(urdf)
    q_home = home_configuration(ET.tostring(root, encoding="unicode"))
    keyframe = ET.SubElement(root, "keyframe")
    ET.SubElement(keyframe, "key", name="home", qpos=_numbers(np.round(q_home, 6)))
    ET.indent(root)
    comment = (
        " Written by examples/scenes/make_panda_table.py from example-robot-data's Panda URDF: "
        "see its docstring. "
    )
    text = f"<!--{comment}-->\n" + ET.tostring(root, encoding="unicode") + "\n"
    args.out.write_text(text)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
