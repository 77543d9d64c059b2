"""Tests of hic.model.wrist_sensor: a wrist F/T reading turned into the force on the environment.

Two kinds:

- kinematics with synthetic wrenches on the Panda (sensor on the flange
  ``panda_link8``, TCP ``panda_hand_tcp``): readings built from the tool's
  equilibrium with Pinocchio's spatial-force algebra, a code path apart
  from the module's cross products;
- MuJoCo: a wrist on a gantry whose tool hangs off ``<force>``/``<torque>``
  sensors on a site, turned through 90° while it presses on a table (truth:
  MuJoCo's contact force) or while an external force acts on it
  (``xfrc_applied``); the tool identified from MuJoCo's static readings.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.exceptions import (
    FrameNotFound,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)
from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.model.wrist_sensor import CONVENTIONS, WristSensor, identify_tool

KINEMATICS_ATOL = 1e-9
"""Synthetic readings are exact: the recovered force [N] and torque [N m] match to rounding."""

CONTACT_FORCE_ATOL = 0.1
"""The issue's bar: the contact force over a 90° turn of the tool, MuJoCo [N]."""

CONTACT_TORQUE_ATOL = 0.01
"""The torque about the TCP over the same turn, MuJoCo [N m]."""

SENSOR_FRAME = "panda_link8"
TOOL_MASS = 0.73  # [kg], the Franka hand
TOOL_COM = np.array([0.01, -0.02, 0.06])  # [m], sensor frame
BIAS = np.array([1.3, -0.7, 2.1, 0.05, -0.03, 0.02])  # [N, N m]
OFFSET = pin.SE3(pin.rpy.rpyToMatrix(0.1, -0.2, -0.75), np.array([0.0, 0.01, 0.02]))
"""A sensor frame that is not a Pinocchio frame: yawed and shifted from the flange."""


@pytest.fixture(scope="module")
def panda() -> RobotModel:
    return load_robot("panda", "xyz")


def _random_q(robot: RobotModel, rng: np.random.Generator) -> np.ndarray:
    lower, upper = robot.model.lowerPositionLimit, robot.model.upperPositionLimit
    return rng.uniform(lower, upper)


def _sensor_and_tcp(robot: RobotModel, q: np.ndarray, placement: pin.SE3) -> tuple:
    data = robot.model.createData()
    pin.framesForwardKinematics(robot.model, data, q)
    sensor = data.oMf[robot.model.getFrameId(SENSOR_FRAME)] * placement
    return sensor, data.oMf[robot.frame_id].translation.copy()


def synthetic_reading(
    robot: RobotModel,
    q: np.ndarray,
    force_env: np.ndarray,
    torque_env: np.ndarray,
    *,
    convention: str,
    mass: float = TOOL_MASS,
    com: np.ndarray = TOOL_COM,
    bias: np.ndarray = BIAS,
    placement: pin.SE3 = OFFSET,
) -> np.ndarray:
    """The reading of a static tool on which the environment pushes back at the TCP.

    The sensor's wrench on the tool balances the tool's weight (at its COM)
    and the environment's reaction (−force_env, −torque_env at the TCP), all
    summed as world-origin spatial forces by Pinocchio.
    """
    sensor, tcp = _sensor_and_tcp(robot, q, placement)
    gravity = robot.model.gravity.linear
    weight = pin.SE3(np.eye(3), sensor.act(com)).act(pin.Force(mass * gravity, np.zeros(3)))
    reaction = pin.SE3(np.eye(3), tcp).act(pin.Force(-force_env, -torque_env))
    on_tool = sensor.actInv(-(weight + reaction))  # sensor frame, about its origin
    sign = 1.0 if convention == "force_on_environment" else -1.0
    return sign * np.concatenate([on_tool.linear, on_tool.angular]) + bias


def _sensor(robot: RobotModel, convention: str, **kwargs) -> WristSensor:
    arguments = {"tool_mass": TOOL_MASS, "tool_com": TOOL_COM, "bias": BIAS, "placement": OFFSET}
    arguments.update(kwargs)
    return WristSensor(robot, SENSOR_FRAME, convention=convention, **arguments)


# ----------------------------------------------------------------- kinematics
@pytest.mark.parametrize("convention", CONVENTIONS)
def test_world_wrench_recovers_the_contact_wrench(panda: RobotModel, convention: str) -> None:
    rng = np.random.default_rng(1)
    sensor = _sensor(panda, convention)
    for _ in range(25):
        q = _random_q(panda, rng)
        force, torque = rng.normal(0.0, 10.0, 3), rng.normal(0.0, 1.0, 3)
        reading = synthetic_reading(panda, q, force, torque, convention=convention)
        np.testing.assert_allclose(sensor.world_force(q, reading), force, atol=KINEMATICS_ATOL)
        np.testing.assert_allclose(sensor.world_force(q, reading[:3]), force, atol=KINEMATICS_ATOL)
        np.testing.assert_allclose(
            sensor.world_wrench(q, reading), np.r_[force, torque], atol=KINEMATICS_ATOL
        )


def test_world_wrench_about_another_point(panda: RobotModel) -> None:
    q = _random_q(panda, np.random.default_rng(2))
    force, torque = np.array([3.0, -4.0, 12.0]), np.array([0.2, 0.0, -0.1])
    reading = synthetic_reading(panda, q, force, torque, convention="force_on_sensor")
    sensor = _sensor(panda, "force_on_sensor")
    tcp = panda.frame_position(q)
    point = tcp + np.array([0.0, 0.05, -0.02])
    expected = torque - np.cross(point - tcp, force)  # the same wrench, moved to the point
    np.testing.assert_allclose(
        sensor.world_wrench(q, reading, point=point)[3:], expected, atol=KINEMATICS_ATOL
    )


def test_conventions_are_opposite_and_the_free_tool_reads_its_weight(panda: RobotModel) -> None:
    q = panda.neutral_configuration()
    on_sensor, on_environment = (
        _sensor(panda, convention, bias=None, placement=None) for convention in CONVENTIONS
    )
    rotation = on_sensor.sensor_placement(q).rotation
    weight_in_sensor = rotation.T @ (TOOL_MASS * panda.model.gravity.linear)
    np.testing.assert_allclose(on_sensor.free_reading(q)[:3], weight_in_sensor, atol=1e-12)
    np.testing.assert_allclose(on_environment.free_reading(q), -on_sensor.free_reading(q))
    for sensor in (on_sensor, on_environment):
        np.testing.assert_allclose(sensor.world_force(q, sensor.free_reading(q)), 0.0, atol=1e-12)


def test_planar_task_gets_x_and_y() -> None:
    robot = load_robot("planar_2link")  # gravity along −y: the weight is in the task plane
    frame = robot.end_effector_frame
    sensor = WristSensor(robot, frame, convention="force_on_environment", tool_mass=0.2)
    q = np.array([0.3, -0.8])
    reading = np.zeros(6)
    reading[:3] = sensor.sensor_placement(q).rotation.T @ np.array([2.0, 5.0, 0.0])
    force = sensor.world_force(q, reading)
    assert force.shape == (2,)
    np.testing.assert_allclose(force, [2.0, 5.0 - 0.2 * 9.81], atol=KINEMATICS_ATOL)


def test_pose_task_gets_force_only_and_the_wrench(panda: RobotModel) -> None:
    sensor = _sensor(panda.with_task_axes("pose"), "force_on_sensor")
    q = panda.neutral_configuration()
    assert sensor.world_force(q, np.zeros(6)).shape == (3,)
    assert sensor.world_wrench(q, np.zeros(6)).shape == (6,)


def test_world_tare_removes_the_weight_but_not_a_turning_bias(panda: RobotModel) -> None:
    """The module's tare note: the weight is constant in the world, the bias is not."""
    rng = np.random.default_rng(3)
    frame_only = _sensor(panda, "force_on_sensor", tool_mass=0.0, tool_com=np.zeros(3), bias=None)
    q0, q1 = _random_q(panda, rng), _random_q(panda, rng)
    zero = np.zeros(3)
    for bias, turns in ((np.zeros(6), False), (BIAS, True)):
        free = [
            synthetic_reading(panda, q, zero, zero, convention="force_on_sensor", bias=bias)
            for q in (q0, q1)
        ]
        tare = frame_only.world_force(q0, free[0])
        error = frame_only.world_force(q1, free[1]) - tare  # after a world tare at q0
        if turns:
            rotations = [frame_only.sensor_placement(q).rotation for q in (q0, q1)]
            expected = -(rotations[1] - rotations[0]) @ bias[:3]
            np.testing.assert_allclose(error, expected, atol=KINEMATICS_ATOL)
            assert np.linalg.norm(error) > 1.0
        else:
            np.testing.assert_allclose(error, 0.0, atol=KINEMATICS_ATOL)
            np.testing.assert_allclose(tare, -TOOL_MASS * panda.model.gravity.linear, atol=1e-9)


def test_with_bias_from_rezeroes_the_sensor_at_one_pose(panda: RobotModel) -> None:
    rng = np.random.default_rng(4)
    stale = _sensor(panda, "force_on_environment", bias=np.zeros(6))
    q0 = _random_q(panda, rng)
    zero = np.zeros(3)
    free = synthetic_reading(panda, q0, zero, zero, convention="force_on_environment")
    sensor = stale.with_bias_from(q0, np.tile(free, (5, 1)))
    np.testing.assert_allclose(sensor.bias, BIAS, atol=KINEMATICS_ATOL)
    q1 = _random_q(panda, rng)
    force = np.array([1.0, 2.0, -8.0])
    reading = synthetic_reading(panda, q1, force, zero, convention="force_on_environment")
    np.testing.assert_allclose(sensor.world_force(q1, reading), force, atol=KINEMATICS_ATOL)


# ------------------------------------------------------------ identification
def _free_samples(robot, rng, count, convention, noise=(0.0, 0.0)) -> list:
    zero = np.zeros(3)
    samples = []
    for _ in range(count):
        q = _random_q(robot, rng)
        reading = synthetic_reading(robot, q, zero, zero, convention=convention)
        reading += np.r_[rng.normal(0, noise[0], 3), rng.normal(0, noise[1], 3)]
        samples.append((q, reading))
    return samples


@pytest.mark.parametrize("convention", CONVENTIONS)
def test_identify_tool_exact(panda: RobotModel, convention: str) -> None:
    samples = _free_samples(panda, np.random.default_rng(5), 4, convention)
    estimate = identify_tool(panda, SENSOR_FRAME, samples, convention=convention, placement=OFFSET)
    assert estimate.mass == pytest.approx(TOOL_MASS, abs=1e-10)
    np.testing.assert_allclose(estimate.com, TOOL_COM, atol=1e-10)
    np.testing.assert_allclose(estimate.bias, BIAS, atol=1e-10)
    np.testing.assert_allclose(estimate.residual, 0.0, atol=1e-10)


def test_identify_tool_from_noisy_readings(panda: RobotModel) -> None:
    noise = (0.05, 0.003)  # [N], [N m]: a small industrial F/T sensor
    samples = _free_samples(panda, np.random.default_rng(6), 12, "force_on_sensor", noise)
    estimate = identify_tool(
        panda, SENSOR_FRAME, samples, convention="force_on_sensor", placement=OFFSET
    )
    assert estimate.mass == pytest.approx(TOOL_MASS, abs=0.01)
    np.testing.assert_allclose(estimate.com, TOOL_COM, atol=0.002)
    np.testing.assert_allclose(estimate.bias_force, BIAS[:3], atol=0.05)
    np.testing.assert_allclose(estimate.bias_torque, BIAS[3:], atol=0.003)
    np.testing.assert_array_less(estimate.residual, 1.5 * np.repeat(noise, 3))
    np.testing.assert_array_less(0.4 * np.repeat(noise, 3), estimate.residual)
    sensor = WristSensor.from_estimate(
        panda, SENSOR_FRAME, estimate, convention="force_on_sensor", placement=OFFSET
    )
    q = _random_q(panda, np.random.default_rng(7))
    force = np.array([0.0, 0.0, -10.0])
    reading = synthetic_reading(panda, q, force, np.zeros(3), convention="force_on_sensor")
    np.testing.assert_allclose(sensor.world_force(q, reading), force, atol=0.1)


def test_identify_tool_refuses_poses_that_do_not_turn_gravity(panda: RobotModel) -> None:
    rng = np.random.default_rng(8)
    two = _free_samples(panda, rng, 2, "force_on_sensor")
    with pytest.raises(InvalidInput, match="distinct directions of gravity"):
        identify_tool(panda, SENSOR_FRAME, two, convention="force_on_sensor", placement=OFFSET)
    q = _random_q(panda, rng)
    zero = np.zeros(3)
    about_vertical = []  # joint 1 turns about the world's vertical: g_s does not change
    for angle in np.linspace(-2.0, 2.0, 6):
        q_turned = q.copy()
        q_turned[0] = angle
        reading = synthetic_reading(panda, q_turned, zero, zero, convention="force_on_sensor")
        about_vertical.append((q_turned, reading))
    with pytest.raises(InvalidInput, match="1 direction"):
        identify_tool(panda, SENSOR_FRAME, about_vertical, convention="force_on_sensor")
    close = [(q + rng.normal(0.0, 1e-3, q.size), reading) for q, reading in two * 3]
    with pytest.raises(InvalidInput, match="excitation"):
        identify_tool(panda, SENSOR_FRAME, close, convention="force_on_sensor")
    with pytest.raises(InvalidInput, match="samples"):
        identify_tool(panda, SENSOR_FRAME, [], convention="force_on_sensor")


def test_identify_tool_names_a_flipped_convention(panda: RobotModel) -> None:
    samples = _free_samples(panda, np.random.default_rng(9), 5, "force_on_sensor")
    with pytest.raises(InvalidParameter, match=r"convention.*'force_on_sensor'"):
        identify_tool(
            panda, SENSOR_FRAME, samples, convention="force_on_environment", placement=OFFSET
        )


# -------------------------------------------------------------------- errors
def test_bad_arguments(panda: RobotModel) -> None:
    with pytest.raises(FrameNotFound, match="panda_hand_tcp") as caught:
        WristSensor(panda, "wrist_ft", convention="force_on_sensor")
    assert SENSOR_FRAME in caught.value.available
    with pytest.raises(InvalidInput, match="convention"):
        WristSensor(panda, SENSOR_FRAME, convention="tool_on_sensor")
    with pytest.raises(InvalidParameter, match="tool_mass"):
        WristSensor(panda, SENSOR_FRAME, convention="force_on_sensor", tool_mass=-1.0)
    with pytest.raises(InvalidShape, match="tool_com"):
        WristSensor(panda, SENSOR_FRAME, convention="force_on_sensor", tool_com=(0.0, 0.1))
    with pytest.raises(InvalidInput, match="placement"):
        WristSensor(panda, SENSOR_FRAME, convention="force_on_sensor", placement=np.eye(4))
    sensor = _sensor(panda, "force_on_sensor")
    q = panda.neutral_configuration()
    with pytest.raises(InvalidShape, match="wrench_sensor"):
        sensor.world_force(q, np.zeros(5))
    with pytest.raises(InvalidShape, match="wrench_sensor"):
        sensor.world_wrench(q, np.zeros(3))
    with pytest.raises(NonFiniteInput, match="q"):
        sensor.world_force(np.full(panda.nq, np.nan), np.zeros(6))
    with pytest.raises(InvalidShape, match="free_wrenches"):
        sensor.with_bias_from(q, np.zeros((2, 5)))


def test_the_sensor_copies_what_it_stores(panda: RobotModel) -> None:
    com = TOOL_COM.copy()
    sensor = _sensor(panda, "force_on_sensor", tool_com=com)
    com[:] = 1.0
    sensor.tool_com[:] = 2.0
    sensor.bias[:] = 3.0
    np.testing.assert_array_equal(sensor.tool_com, TOOL_COM)
    np.testing.assert_array_equal(sensor.bias, BIAS)


# -------------------------------------------------------------------- MuJoCo
GANTRY_XML = """
<mujoco model="wrist_on_gantry">
  <option timestep="0.0005" integrator="Euler" cone="elliptic"/>
  <worldbody>
    <geom name="table" type="plane" size="1 1 0.05" friction="0.3"/>
    <body name="carriage_x" pos="0 0 0.3">
      <joint name="x" type="slide" axis="1 0 0"/>
      <inertial pos="0 0 0" mass="2" diaginertia="0.01 0.01 0.01"/>
      <body name="carriage_y">
        <joint name="y" type="slide" axis="0 1 0"/>
        <inertial pos="0 0 0" mass="2" diaginertia="0.01 0.01 0.01"/>
        <body name="carriage_z">
          <joint name="z" type="slide" axis="0 0 1"/>
          <inertial pos="0 0 0" mass="1" diaginertia="0.01 0.01 0.01"/>
          <body name="wrist" pos="0 0 -0.27">
            <joint name="roll" type="hinge" axis="1 0 0"/>
            <inertial pos="0 0 0" mass="0.3" diaginertia="0.001 0.001 0.001"/>
            <body name="tool" pos="0 0 0.15" euler="0 0 30">
              <inertial pos="0.02 -0.01 -0.06" mass="0.8" diaginertia="0.002 0.003 0.001"/>
              <site name="ft" pos="0.005 0 0" euler="0 15 -20"/>
              <site name="tcp" pos="0 0 -0.15"/>
              <geom name="rod" type="capsule" fromto="0 0 0 0 0 -0.12" size="0.01"
                    contype="0" conaffinity="0"/>
              <geom name="tip" type="sphere" pos="0 0 -0.15" size="0.03" friction="0.3"/>
            </body>
          </body>
        </body>
      </body>
    </body>
  </worldbody>
  <actuator>
    <position name="x" joint="x" kp="4000" kv="200"/>
    <position name="y" joint="y" kp="4000" kv="200"/>
    {z_actuator}
    <position name="roll" joint="roll" kp="30" kv="1"/>
  </actuator>
  <sensor>
    <force name="force" site="ft"/>
    <torque name="torque" site="ft"/>
  </sensor>
</mujoco>
"""
"""A wrist (hinge about x) on an x-y-z gantry; the tool (0.8 kg, COM off its axis) hangs
off the F/T site ``ft``, 0.15 m above the centre of its spherical tip, which is on the
hinge axis: the tip stays on the table while the tool turns. The z slide is pushed down
by a motor (on the table) or held by a servo (in the air)."""

PUSH = 15.0  # [N], the z motor's push on the table
LIFT = 0.1  # [m], the z servo's height above the table in the air
BIAS_MJ = np.array([0.8, -0.5, 0.3, 0.02, -0.01, 0.03])  # [N, N m], added to MuJoCo's readings


@pytest.fixture(scope="module")
def mj():
    return pytest.importorskip("mujoco", reason="needs mujoco (pip install 'hic[mujoco]')")


def _gantry(mj, tmp_path_factory, on_table: bool) -> tuple:
    """MuJoCo's model of the gantry, hic's (Pinocchio's MJCF parser) and the tool's COM."""
    z = "motor" if on_table else 'position kp="4000" kv="200"'
    xml = GANTRY_XML.format(z_actuator=f'<{z} name="z" joint="z"/>')
    path = tmp_path_factory.mktemp("gantry") / "gantry.xml"
    path.write_text(xml)
    robot = RobotModel(pin.buildModelFromMJCF(str(path)), "tcp", "xyz")
    model = mj.MjModel.from_xml_string(xml)
    assert [model.joint(i).name for i in range(model.njnt)] == list(robot.model.names)[1:]
    site, tool, rotation = model.site("ft"), model.body("tool"), np.zeros(9)
    mj.mju_quat2Mat(rotation, site.quat)
    com_in_site = rotation.reshape(3, 3).T @ (tool.ipos - site.pos)  # [m]
    return model, robot, com_in_site


def _simulate(mj, model, roll, seconds, *, on_table, push_on_tool=None, every=4):
    """Yield (t, q, data) every ``every`` ticks, the roll servo on ``roll(t)`` [rad].

    q and the readings are of the same instant (between mj_step1 and mj_step2);
    ``push_on_tool`` is a force on the tool at the TCP, world frame [N].
    """
    data = mj.MjData(model)
    tool, tcp = model.body("tool").id, model.site("tcp").id
    for tick in range(round(seconds / model.opt.timestep)):
        t = tick * model.opt.timestep
        data.ctrl[:] = [0.0, 0.0, -PUSH if on_table else LIFT, roll(t)]
        mj.mj_step1(model, data)
        q = data.qpos.copy()
        if push_on_tool is not None:  # xfrc_applied acts at the COM
            lever = data.site_xpos[tcp] - data.xipos[tool]
            data.xfrc_applied[tool] = np.r_[push_on_tool, np.cross(lever, push_on_tool)]
        mj.mj_step2(model, data)
        if tick % every == 0:
            yield t, q, data


def _turn(t: float, start: float = 0.5, duration: float = 6.0) -> float:
    """0 to 90° (min-jerk) from ``start`` over ``duration`` [s]."""
    s = min(max((t - start) / duration, 0.0), 1.0)
    return 0.5 * np.pi * (10 * s**3 - 15 * s**4 + 6 * s**5)


@pytest.fixture(scope="module")
def identified(mj, tmp_path_factory) -> list:
    """MuJoCo's readings (plus BIAS_MJ) at 4 static poses in the air, (q, reading) pairs."""
    model = _gantry(mj, tmp_path_factory, on_table=False)[0]
    samples = []
    for angle in np.radians([-60.0, 0.0, 45.0, 90.0]):
        run = _simulate(mj, model, lambda t, a=angle: a, 1.5, on_table=False, every=20)
        samples += [(q, data.sensordata + BIAS_MJ) for t, q, data in run if t > 1.4]
    return samples


def test_identify_tool_from_mujoco_readings(mj, tmp_path_factory, identified) -> None:
    _, robot, com = _gantry(mj, tmp_path_factory, on_table=False)
    estimate = identify_tool(robot, "ft", identified, convention="force_on_environment")
    assert estimate.mass == pytest.approx(0.8, abs=1e-4)
    np.testing.assert_allclose(estimate.com, com, atol=1e-4)
    np.testing.assert_allclose(estimate.bias, BIAS_MJ, atol=1e-4)
    two_poses = identified[: len(identified) // 2]
    with pytest.raises(InvalidInput, match="excitation"):
        identify_tool(robot, "ft", two_poses, convention="force_on_environment")
    with pytest.raises(InvalidParameter, match="convention"):
        identify_tool(robot, "ft", identified, convention="force_on_sensor")


def test_contact_force_over_a_90_degree_turn_on_a_table(mj, tmp_path_factory, identified) -> None:
    model, robot, com = _gantry(mj, tmp_path_factory, on_table=True)
    tool = {"tool_mass": 0.8, "tool_com": com}
    sensors = [
        WristSensor(robot, "ft", convention="force_on_environment", **tool),
        WristSensor.from_estimate(  # readings with BIAS_MJ
            robot,
            "ft",
            identify_tool(robot, "ft", identified, convention="force_on_environment"),
            convention="force_on_environment",
        ),
        WristSensor(robot, "ft", convention="force_on_environment"),  # no tool
        WristSensor(robot, "ft", convention="force_on_sensor", **tool),  # wrong sign
    ]
    tip = model.geom("tip").id
    errors, largest, rolls = np.zeros(len(sensors)), np.zeros(3), []
    for t, q, data in _simulate(mj, model, _turn, 6.8, on_table=True):
        if t < 0.5:  # the tip settles on the table
            continue
        assert data.ncon >= 1, f"contact lost at t = {t:.3f} s"
        on_tip = np.zeros(3)
        for index in range(data.ncon):
            contact, wrench = data.contact[index], np.zeros(6)
            mj.mj_contactForce(model, data, index, wrench)  # on geom2, contact frame
            world = contact.frame.reshape(3, 3).T @ wrench[:3]
            on_tip += world if contact.geom2 == tip else -world
        readings = [data.sensordata, data.sensordata + BIAS_MJ, data.sensordata, data.sensordata]
        recovered = [sensor.world_force(q, r) for sensor, r in zip(sensors, readings, strict=True)]
        errors = np.maximum(errors, [np.abs(f + on_tip).max() for f in recovered])
        largest = np.maximum(largest, np.abs(on_tip))
        rolls.append(q[3])
    assert max(rolls) - min(rolls) >= np.radians(90.0)
    assert largest[1] > 5.0 and largest[2] > 30.0  # sliding friction and the push [N]
    assert errors[0] < CONTACT_FORCE_ATOL and errors[1] < CONTACT_FORCE_ATOL, errors
    assert errors[2] > 5.0 and errors[3] > 10.0, errors  # the test can tell


def test_external_wrench_over_a_90_degree_turn_in_the_air(mj, tmp_path_factory) -> None:
    model, robot, com = _gantry(mj, tmp_path_factory, on_table=False)
    sensor = WristSensor(
        robot, "ft", convention="force_on_environment", tool_mass=0.8, tool_com=com
    )
    push_on_tool = np.array([2.0, -3.0, 6.0])  # [N], world, at the TCP
    errors = np.zeros(2)
    run = _simulate(mj, model, _turn, 6.8, on_table=False, push_on_tool=push_on_tool)
    for t, q, data in run:
        if t > 0.5:
            wrench = sensor.world_wrench(q, data.sensordata)  # expected: (−push, 0)
            errors = np.maximum(
                errors, [np.abs(wrench[:3] + push_on_tool).max(), np.abs(wrench[3:]).max()]
            )
    assert errors[0] < CONTACT_FORCE_ATOL and errors[1] < CONTACT_TORQUE_ATOL, errors
