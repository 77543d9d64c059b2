"""The plant's RK4 integrator (the default), against a hand-written one.

Classical RK4 on (q, v) with the torque held, the contact force (spring and
regularised Coulomb friction) and the joint damping evaluated at every
stage; ``test_plant_accuracy.py`` judges it against a converged reference.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.exceptions import InvalidInput, PlantDiverged
from hic.model.robot import RobotModel
from hic.model.surfaces import Sphere
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import AUTOMATIC_SUBSTEPS_MAX, is_vector_space
from hic.sim.plant import (
    DEFAULT_SUBSTEPS,
    STABLE_DECAY_DT,
    STABLE_OMEGA_DT,
    Plant,
    default_substeps,
)

ATOL = 1e-12
"""Hand-written RK4 against the plant's: the same arithmetic up to round-off."""

DT = 1e-3
"""One RK4 step [s]."""


def hand_rk4(robot: RobotModel, environment, q, v, tau, damping, steps: int, dt: float = DT):
    """``steps`` classical RK4 steps of ``dt``, written from the textbook."""
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id

    def acceleration(q, v):
        total = tau.copy()
        if environment is not None:
            position = robot.frame_position(q)
            jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
            _, force = environment.contact_force(position, jacobian[:3] @ v)
            total = total - jacobian[:3].T @ force
        if damping is not None:
            total = total - damping * v
        return pin.aba(model, data, q, v, total)

    for _ in range(steps):
        k1q, k1v = v, acceleration(q, v)
        k2q, k2v = v + dt / 2 * k1v, acceleration(q + dt / 2 * k1q, v + dt / 2 * k1v)
        k3q, k3v = v + dt / 2 * k2v, acceleration(q + dt / 2 * k2q, v + dt / 2 * k2v)
        k4q, k4v = v + dt * k3v, acceleration(q + dt * k3q, v + dt * k3v)
        q = q + dt / 6 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
    return q, v


def _pressed_start(robot: RobotModel, sphere: Sphere, depth: float) -> np.ndarray:
    """The planar arm's tip ``depth`` inside the sphere, on the side facing the arm."""
    from hic.model.inverse_kinematics import solve_position_ik

    point = sphere.center - (sphere.radius - depth) * np.array([1.0, 0.0, 0.0])
    return solve_position_ik(robot, point[:2], np.array([0.0, 1.5]))


@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_robot", "panda_robot"])
def test_rk4_steps_in_free_space_follow_the_textbook(robot_fixture, request):
    robot = request.getfixturevalue(robot_fixture)
    rng = np.random.default_rng(3)
    q0 = np.clip(
        rng.uniform(-1.0, 1.0, robot.nq),
        robot.model.lowerPositionLimit,
        robot.model.upperPositionLimit,
    )
    v0, tau = rng.uniform(-1.0, 1.0, robot.nv), rng.uniform(-5.0, 5.0, robot.nv)
    plant = Plant(robot, None, q0, v0, control_period=3 * DT, substeps=3, effort_limit=np.inf)
    state = plant.step(tau)
    q, v = hand_rk4(robot, None, q0, v0, tau, None, 3)
    np.testing.assert_allclose(state.q, q, atol=ATOL)
    np.testing.assert_allclose(state.v, v, atol=ATOL)


def test_rk4_evaluates_contact_friction_and_damping_at_every_stage(planar_robot):
    """Pressed 2 mm into a sphere (200 N), sliding, with friction and joint damping."""
    sphere = Sphere((0.6, 0.1, 0.0), 0.2)
    environment = SpringEnvironment(sphere, 1e5, friction=0.3, friction_slope=300.0)
    q0 = _pressed_start(planar_robot, sphere, 2e-3)
    v0, tau = np.array([0.3, -0.5]), np.array([2.0, -1.0])
    damping = np.array([0.5, 0.2])
    plant = Plant(
        planar_robot,
        environment,
        q0,
        v0,
        control_period=4 * DT / 10,
        substeps=4,
        effort_limit=np.inf,
        joint_damping=damping,
    )
    assert plant.state.force_normal > 150.0
    state = plant.step(tau)
    q, v = hand_rk4(planar_robot, environment, q0, v0, tau, damping, 4, dt=DT / 10)
    np.testing.assert_allclose(state.q, q, atol=ATOL)
    np.testing.assert_allclose(state.v, v, atol=ATOL)
    # The friction did act: without it the step ends elsewhere.
    frictionless = Plant(
        planar_robot,
        SpringEnvironment(sphere, 1e5),
        q0,
        v0,
        control_period=4 * DT / 10,
        substeps=4,
        effort_limit=np.inf,
        joint_damping=damping,
    ).step(tau)
    assert np.abs(frictionless.v - state.v).max() > 1e3 * ATOL
    # The reported contact is the end state's.
    np.testing.assert_allclose(state.position, planar_robot.frame_position(q), atol=ATOL)
    np.testing.assert_allclose(
        state.force_normal, 1e5 * sphere.signed_distance(state.position), rtol=1e-12
    )


def test_the_default_is_rk4_with_four_steps_on_the_paper_wall(planar_robot, paper_plane):
    q0 = np.array([-0.63, 1.69])
    plant = Plant(planar_robot, SpringEnvironment(paper_plane, 1e5), q0)
    assert plant.integrator == "rk4"
    assert plant.substeps == DEFAULT_SUBSTEPS["rk4"] == 4
    assert Plant(planar_robot, None, q0, integrator="euler").substeps == 100


def test_stiff_walls_friction_and_damping_get_more_rk4_steps(planar_robot, paper_plane):
    q0 = np.array([-0.63, 1.69])
    stiff = default_substeps(planar_robot, SpringEnvironment(paper_plane, 1e6), q0)
    assert stiff >= 11  # ω dt <= 0.3 with ω = √(1e6 / 0.333) = 1733 rad/s over 2 ms
    friction = SpringEnvironment(paper_plane, 1e5, friction=0.3, friction_slope=2000.0)
    assert default_substeps(planar_robot, friction, q0) >= 12  # c dt / W <= 1 on 0.333 kg
    assert default_substeps(planar_robot, None, q0, joint_damping=[50.0, 50.0]) > 4
    assert default_substeps(planar_robot, friction, q0, integrator="euler") == 100
    absurd = default_substeps(planar_robot, SpringEnvironment(paper_plane, 1e12), q0)
    assert absurd == AUTOMATIC_SUBSTEPS_MAX  # capped: such a wall asks for substeps explicitly
    built = Plant(planar_robot, SpringEnvironment(paper_plane, 1e6), q0)
    assert built.substeps == stiff
    with pytest.raises(InvalidInput, match=r"^integrator"):
        Plant(planar_robot, None, q0, integrator="rk45")


def test_a_wall_too_stiff_for_rk4_names_its_limit(planar_robot):
    sphere = Sphere((0.6, 0.0, 0.0), 0.2)
    start = _pressed_start(planar_robot, sphere, -1e-3)  # 1 mm off the sphere
    plant = Plant(planar_robot, SpringEnvironment(sphere, 1e11), start, substeps=2)
    with pytest.raises(PlantDiverged, match=r"RK4 needs ω dt < 2\.83") as info:
        for _ in range(500):
            plant.step([8.0, 0.0])
    assert "use at least" in str(info.value)


def test_the_stability_limits_are_rk4s_and_eulers():
    # |R(z)| = 1 on the boundary of RK4's region: z = i 2√2 and z ≈ −2.785.
    def rk4(z: complex) -> complex:
        return 1 + z + z**2 / 2 + z**3 / 6 + z**4 / 24

    assert abs(rk4(1j * STABLE_OMEGA_DT["rk4"])) == pytest.approx(1.0, abs=1e-12)
    assert abs(rk4(1j * 0.99 * STABLE_OMEGA_DT["rk4"])) < 1.0
    assert abs(rk4(-STABLE_DECAY_DT["rk4"])) == pytest.approx(1.0, abs=1e-3)
    assert abs(rk4(-1.01 * STABLE_DECAY_DT["rk4"])) > 1.0
    assert STABLE_OMEGA_DT["euler"] == STABLE_DECAY_DT["euler"] == 2.0


def test_vector_space_joints_are_recognised(planar_robot, panda_robot):
    assert is_vector_space(planar_robot.model) and is_vector_space(panda_robot.model)
    model = pin.Model()
    model.addJoint(0, pin.JointModelRUBZ(), pin.SE3.Identity(), "continuous")
    assert not is_vector_space(model)
    flyer = pin.Model()
    flyer.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "base")
    assert not is_vector_space(flyer)
