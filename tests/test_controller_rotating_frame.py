"""The controller's rotating-frame terms: r̈_d = R ẍ_d + Ṙ ẋ_d and −W_c Ṙ ẋ in the laws."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains, force_damping_for_ratio
from hic.control.laws import LawInputs, ModelBasedLaw
from hic.control.posture import NullSpacePosture
from hic.control.reference import TaskReference
from hic.control.stability import effective_normal_inertia
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import SimulationLog, simulate
from hic.sim.plant import Plant
from hic.sim.sensing import IdealSensor
from hic.trajectory import CircleTrajectory, LineTrajectory, approach_then

ATOL = 1e-12
"""Tolerance of quantities that must be equal up to rounding."""

FD_STEP = 1e-6
"""Time step of the central differences of R along the motion [s]."""

FD_ATOL = 1e-6
"""Tolerance of Ṙ against the central difference of the controller's R [1/s]."""

PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)


class RecordingLaw(ModelBasedLaw):
    """The model-based law, keeping the inputs of the last step."""

    def compute_task_force(self, inputs: LawInputs) -> np.ndarray:
        self.inputs = inputs
        return super().compute_task_force(inputs)


def quiet_controller(robot: RobotModel, surface: Surface, **kwargs) -> HybridImpedanceController:
    """A controller without the RedundancyWarning of an arm with m < nv."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return HybridImpedanceController(robot, surface, **kwargs)


# ----------------------------------------------------------- a plane: Ṙ = 0
@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_on_the_papers_plane_the_terms_change_nothing(planar_robot, law):
    """A straight path on a plane: Ṙ = 0 at every tick and τ equals the paper's equations'."""
    rotating = HybridImpedanceController(planar_robot, PAPER_PLANE, law=law)
    printed = HybridImpedanceController(
        planar_robot, PAPER_PLANE, law=law, rotating_frame_terms=False
    )
    start, end = np.array([0.38, -0.03]), np.array([0.37, 0.23])
    q0 = solve_position_ik(planar_robot, start, [0.0, 1.5])
    plant = Plant(planar_robot, SpringEnvironment(PAPER_PLANE, 1e5), q0, substeps=20)
    trajectory = LineTrajectory(start, end, 1.0, start_time=0.2, force_normal=20.0)
    sensor = IdealSensor(force_dimension=2)
    contact_ticks = 0
    for _ in range(600):
        state = plant.state
        measurement = sensor.measure(state)
        reference = trajectory.sample(state.time)
        output = rotating.compute(measurement.q, measurement.v, measurement.force, reference)
        expected = printed.compute(measurement.q, measurement.v, measurement.force, reference)
        np.testing.assert_array_equal(output.rotation_rate, np.zeros((2, 2)))
        np.testing.assert_array_equal(expected.rotation_rate, np.zeros((2, 2)))
        np.testing.assert_allclose(output.tau, expected.tau, rtol=ATOL, atol=ATOL)
        contact_ticks += output.in_contact
        plant.step(output.tau)
    assert contact_ticks > 150  # the comparison covers the contact phase too


# ------------------------------------------- Ṙ is dR/dt along the measured motion
def controller_rotation(
    controller: HybridImpedanceController,
    q: np.ndarray,
    v: np.ndarray,
    reference: TaskReference,
    time: float,
) -> np.ndarray:
    """The controller's R at q + t v with ẋ_d + t ẍ_d (a fresh frame, no held tangent)."""
    shifted = TaskReference(
        position=reference.position,
        velocity=reference.velocity + time * reference.acceleration,
        acceleration=reference.acceleration,
        force_normal=reference.force_normal,
        rotation=reference.rotation,
    )
    controller.reset()
    k = controller.translation_dimension
    return controller.compute(q + time * v, v, np.zeros(k), shifted).rotation


def rate_case(robot: RobotModel, seed: int) -> tuple[np.ndarray, np.ndarray, TaskReference]:
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, robot.nq)
    v = rng.uniform(-1.0, 1.0, robot.nv)
    m, k = robot.task_dimension, robot.task_axes.translation_dimension
    placement = robot.frame_placement(q)
    reference = TaskReference(
        position=placement.translation[:k] + 0.01,
        velocity=rng.uniform(-0.5, 0.5, m),
        acceleration=rng.uniform(-2.0, 2.0, m),
        force_normal=0.0,
        rotation=placement.rotation if m == 6 else None,
    )
    return q, v, reference


def assert_rotation_rate_is_the_derivative(robot: RobotModel, surface: Surface) -> None:
    law = RecordingLaw()
    controller = quiet_controller(robot, surface, law=law, effort_limit=np.inf)
    for seed in range(5):
        q, v, reference = rate_case(robot, seed)
        controller.reset()
        output = controller.compute(q, v, np.zeros(controller.translation_dimension), reference)
        rate = output.rotation_rate
        assert rate.shape == (robot.task_dimension,) * 2
        # What the law was given: r̈_d = R ẍ_d + Ṙ ẋ_d and Ṙ ẋ at the measured ẋ = J q̇.
        np.testing.assert_allclose(
            law.inputs.acceleration_desired_c,
            output.rotation @ reference.acceleration + rate @ reference.velocity,
            atol=ATOL,
        )
        np.testing.assert_allclose(
            law.inputs.frame_rate_velocity, rate @ output.dynamics.velocity, atol=ATOL
        )
        expected = (
            controller_rotation(controller, q, v, reference, FD_STEP)
            - controller_rotation(controller, q, v, reference, -FD_STEP)
        ) / (2.0 * FD_STEP)
        assert np.abs(expected).max() > 0.01  # the frame really rotates here
        np.testing.assert_allclose(rate, expected, atol=FD_ATOL)


@pytest.mark.parametrize("robot_fixture", ["ur5_robot", "ur5_pose_robot"])
def test_rotation_rate_is_the_time_derivative_of_the_controllers_rotation(robot_fixture, request):
    robot = request.getfixturevalue(robot_fixture)
    assert_rotation_rate_is_the_derivative(robot, Sphere((0.3, 0.2, 0.4), 0.2))


def test_planar_rotation_rate_is_the_time_derivative_of_the_controllers_rotation(planar_robot):
    assert_rotation_rate_is_the_derivative(
        planar_robot, Cylinder((0.5, 0.3, 0.0), (0.0, 0.0, 1.0), 0.15)
    )


def test_without_the_terms_the_rotation_rate_is_zero_on_a_sphere(ur5_robot):
    law = RecordingLaw()
    controller = quiet_controller(
        ur5_robot, Sphere((0.3, 0.2, 0.4), 0.2), law=law, rotating_frame_terms=False
    )
    q, v, reference = rate_case(ur5_robot, seed=7)
    output = controller.compute(q, v, np.zeros(3), reference)
    np.testing.assert_array_equal(output.rotation_rate, np.zeros((3, 3)))
    np.testing.assert_array_equal(law.inputs.frame_rate_velocity, np.zeros(3))
    np.testing.assert_allclose(
        law.inputs.acceleration_desired_c, output.rotation @ reference.acceleration, atol=0.0
    )
    with pytest.raises(ValueError, match=r"^rotating_frame_terms"):
        HybridImpedanceController(ur5_robot, PAPER_PLANE, rotating_frame_terms=1)


def test_outputs_do_not_alias_the_controllers_zero_rate(planar_robot):
    controller = HybridImpedanceController(planar_robot, PAPER_PLANE, rotating_frame_terms=False)
    q, v = np.array([0.1, 1.4]), np.array([0.3, -0.2])
    reference = TaskReference(
        position=planar_robot.frame_position(q)[:2], velocity=np.zeros(2), acceleration=np.zeros(2)
    )
    first = controller.compute(q, v, np.zeros(2), reference)
    first.rotation_rate[:] = 5.0
    second = controller.compute(q, v, np.zeros(2), reference)
    np.testing.assert_array_equal(second.rotation_rate, np.zeros((2, 2)))
    np.testing.assert_allclose(second.tau, first.tau, atol=ATOL)


def test_outputs_do_not_alias_the_controllers_selection(planar_robot):
    controller = HybridImpedanceController(planar_robot, PAPER_PLANE)
    q, v = np.array([0.1, 1.4]), np.array([0.3, -0.2])
    reference = TaskReference(
        position=planar_robot.frame_position(q)[:2] + 0.01,
        velocity=np.zeros(2),
        acceleration=np.zeros(2),
    )
    first = controller.compute(q, v, np.zeros(2), reference)
    tau = first.tau.copy()
    first.selection.position[:] = 0.0
    second = controller.compute(q, v, np.zeros(2), reference)
    np.testing.assert_allclose(second.tau, tau, atol=ATOL)


# ------------------------------------- closed loop: a circle of latitude on a sphere
SPHERE = Sphere((0.45, 0.0, 0.20), 0.15)
FORCE_DESIRED = 20.0  # [N]
ENVIRONMENT_STIFFNESS = 1e5  # [N/m]
ALPHA = 0.8
Q_READY = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
SLIDING_FORCE_ATOL = 0.5  # [N] |λ − λ_d| while sliding, with the terms
SETTLE_S = 0.3  # [s] after the circle starts, before the sliding window


def run_circle(panda: RobotModel, rotating_frame_terms: bool) -> tuple[SimulationLog, dict]:
    """The Panda tracing half a circle of latitude (β = 40°) in 2 s at λ_d = 20 N."""
    circle = CircleTrajectory.on_sphere(
        SPHERE.center,
        SPHERE.radius,
        np.deg2rad(40.0),
        2.0,
        depth=0.003,
        turns=0.5,
        start_time=1.7,
        force_normal=FORCE_DESIRED,
        start_angle=np.pi,
    )
    start = circle.sample(circle.start_time).position
    approach_from = start - 0.04 * SPHERE.normal(start)
    q0 = solve_position_ik(panda, approach_from, Q_READY)
    trajectory = approach_then(circle, approach_from, 1.5, start_time=0.2)
    normal_inertia = effective_normal_inertia(
        panda.compute_task_dynamics(q0, np.zeros(panda.nv)).inertia, SPHERE.normal(start)
    )
    gains = ImpedanceGains(
        alpha=ALPHA,
        damping_position=80.0,
        damping_force=force_damping_for_ratio(1.0, ALPHA, ENVIRONMENT_STIFFNESS, normal_inertia),
        stiffness=1600.0,
    )
    controller = HybridImpedanceController(
        panda,
        SPHERE,
        gains,
        "model_based",
        posture=NullSpacePosture(panda, q0),
        rotating_frame_terms=rotating_frame_terms,
    )
    plant = Plant(panda, SpringEnvironment(SPHERE, ENVIRONMENT_STIFFNESS), q0, substeps=20)
    normal_inertias = []
    log = simulate(
        controller,
        plant,
        trajectory,
        circle.end_time,
        on_tick=lambda tick: normal_inertias.append(
            tick.output.dynamics.inertia_along(tick.output.rotation[2])
        ),
    )
    window = (log.time > circle.start_time + SETTLE_S) & (log.time < circle.end_time)
    return log, {"window": window, "normal_inertia": np.array(normal_inertias)}


@pytest.fixture(scope="module")
def circle_runs(panda_robot):
    return {terms: run_circle(panda_robot, terms) for terms in (True, False)}


def sliding_force_error(run) -> np.ndarray:
    log, extra = run
    window = extra["window"]
    assert window.sum() > 500
    assert log.in_contact[window].all()
    return log.force_normal[window] - FORCE_DESIRED


def test_with_the_terms_the_sliding_force_is_the_desired_one(circle_runs):
    log, extra = circle_runs[True]
    error = sliding_force_error(circle_runs[True])
    assert np.abs(error).max() < SLIDING_FORCE_ATOL
    # The arm does slide along the curved surface: the normal turns by tens of degrees.
    normals = log.normal[extra["window"]]
    assert np.degrees(np.arccos(np.clip(normals[0] @ normals[-1], -1, 1))) > 30.0


def test_without_the_terms_the_force_drops_by_the_centripetal_deficit(circle_runs):
    """Without Ṙ the normal acceleration v²/ρ is paid by a force deficit ≈ W_nn v²/(α ρ)."""
    with_terms = sliding_force_error(circle_runs[True])
    without_terms = sliding_force_error(circle_runs[False])
    assert np.abs(without_terms).max() > 3.0 * np.abs(with_terms).max()
    assert np.abs(without_terms).mean() > 3.0 * np.abs(with_terms).mean()
    assert without_terms.mean() < -0.3  # the force drops: the arm is lifted off the sphere
    log, extra = circle_runs[False]
    window = extra["window"]
    speed = np.linalg.norm(np.gradient(log.position, log.control_period, axis=0), axis=1)
    deficit = extra["normal_inertia"][window] * speed[window] ** 2 / (ALPHA * SPHERE.radius)
    assert 0.75 < -without_terms.mean() / deficit.mean() < 1.25
