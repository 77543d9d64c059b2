"""Closed-loop checks: the target impedance of Eq. (10) is really achieved."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.control.impedance import compute_damping, compute_impedance_residual
from hic.control.reference import TaskReference
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import Plant
from hic.sim.sensing import IdealSensor
from hic.trajectory import LineTrajectory

RESIDUAL_ATOL = 1e-6  # [N] Eq. (10) residual with a perfect model
STEP_ATOL = 2e-5  # [m] step response against the analytic 2nd-order response (1 mm step)
PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)
FAR_PLANE = Plane((5.0, 1.0, 0.0), -20.0)  # never reached: pure free motion


def _true_task_acceleration(robot, q, v, tau, force_world):
    """Instantaneous task acceleration of the true arm under tau and the contact force."""
    model = robot.model
    data = model.createData()
    jacobian = pin.computeFrameJacobian(model, data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)
    ddq = pin.aba(model, data, q, v, tau - jacobian[:3].T @ force_world)
    pin.forwardKinematics(model, data, q, v, ddq)
    acceleration = pin.getFrameClassicalAcceleration(
        model, data, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    return acceleration.linear[:2]


def _run_residuals(steps: int = 1500, law: str = "model_based", mass_scale: float = 1.0):
    """Eq. (10) residual at every tick, with M_d = W_c of the controller's model."""
    robot = load_robot("planar_2link")
    gains = ImpedanceGains()
    nominal = robot.with_mass_scale(mass_scale)
    controller = HybridImpedanceController(nominal, PAPER_PLANE, gains, law)
    start, end = np.array([0.38, -0.03]), np.array([0.37, 0.23])
    q0 = solve_position_ik(robot, start, [0.0, 1.5])
    plant = Plant(robot, SpringEnvironment(PAPER_PLANE, 1e5), q0)
    trajectory = LineTrajectory(start, end, 2.0, start_time=0.2, force_normal=20.0)
    sensor = IdealSensor(force_dimension=2)
    b_pd, b_fd, stiffness = gains.diagonals(2)
    rows = []
    for _ in range(steps):
        state = plant.state
        measurement = sensor.measure(state)
        reference = trajectory.sample(state.time)
        output = controller.compute(measurement.q, measurement.v, measurement.force, reference)
        acceleration = _true_task_acceleration(
            robot, state.q, state.v, output.tau, state.contact_force
        )
        rotation = output.rotation
        inertia_c = rotation @ output.dynamics.inertia @ rotation.T
        force_c = rotation @ measurement.force
        force_desired_c = np.array([0.0, reference.force_normal])
        residual = compute_impedance_residual(
            inertia_c,
            compute_damping(b_pd, b_fd, output.selection),
            stiffness,
            gains.alpha,
            output.selection,
            rotation @ acceleration,
            rotation @ reference.acceleration,
            rotation @ output.dynamics.velocity,
            rotation @ reference.velocity,
            rotation @ output.error_world,
            force_desired_c,
            force_c,
        )
        normal_row = (
            (
                inertia_c
                @ (
                    rotation @ acceleration
                    - output.selection.position * (rotation @ reference.acceleration)
                )
            )[1]
            + b_fd[1] * (rotation @ output.dynamics.velocity)[1]
            - gains.alpha * (reference.force_normal - output.force_normal)
        )
        rows.append((output.in_contact, residual, normal_row, state.time))
        plant.step(output.tau)
    return rows


@pytest.fixture(scope="module")
def residual_rows():
    return _run_residuals()


def test_target_impedance_holds_in_free_motion(residual_rows):
    free = [residual for contact, residual, _, _ in residual_rows if not contact]
    assert len(free) > 100
    np.testing.assert_allclose(np.array(free), 0.0, atol=RESIDUAL_ATOL)


def test_target_impedance_holds_in_contact(residual_rows):
    contact = [residual for in_contact, residual, _, _ in residual_rows if in_contact]
    assert len(contact) > 100
    np.testing.assert_allclose(np.array(contact), 0.0, atol=RESIDUAL_ATOL)


def test_normal_row_of_eq10_in_contact(residual_rows):
    """W_c (r̈ − S r̈_d) + B_fd ṙ = α (λ_d − λ) along n̂ once in contact."""
    normal = [row for in_contact, _, row, _ in residual_rows if in_contact]
    np.testing.assert_allclose(np.array(normal), 0.0, atol=RESIDUAL_ATOL)


DOB_RESIDUAL_RMS_MAX_N = 0.1  # [N] Eq. (10) with the nominal inertia, under model error
STARTUP_S = 0.1  # the observer starts from a zero estimate
IMPACT_S = 0.1  # the first contact transient


@pytest.mark.parametrize("mass_scale", [0.5, 1.5])
def test_dob_achieves_the_target_impedance_of_the_nominal_model(mass_scale):
    """Eq. (15): with Q ≈ I at low frequency the loop obeys Eq. (10) with M_d = Ŵ_c."""
    rows = _run_residuals(law="dob", mass_scale=mass_scale)
    first_contact = next(time for contact, _, _, time in rows if contact)
    free = np.array([r for contact, r, _, t in rows if not contact and t > STARTUP_S])
    sliding = np.array([r for contact, r, _, t in rows if contact and t > first_contact + IMPACT_S])
    assert len(free) > 100 and len(sliding) > 50
    assert np.sqrt(np.mean(free**2)) < DOB_RESIDUAL_RMS_MAX_N
    assert np.sqrt(np.mean(sliding**2)) < DOB_RESIDUAL_RMS_MAX_N
    # Without the observer the same model error leaves newtons of residual.
    model_based = np.array(
        [r for _, r, _, t in _run_residuals(mass_scale=mass_scale) if t > STARTUP_S]
    )
    assert np.sqrt(np.mean(model_based**2)) > 10 * DOB_RESIDUAL_RMS_MAX_N


def _second_order_response(
    omega: float, zeta: float, error0: float, times: np.ndarray
) -> np.ndarray:
    """e(t) of ë + 2ζω ė + ω² e = 0, e(0) = e0, ė(0) = 0, closed form."""
    if zeta < 1.0:
        omega_d = omega * np.sqrt(1.0 - zeta**2)
        return (
            error0
            * np.exp(-zeta * omega * times)
            * (np.cos(omega_d * times) + zeta * omega / omega_d * np.sin(omega_d * times))
        )
    root = np.sqrt(zeta**2 - 1.0)
    s1, s2 = -omega * (zeta - root), -omega * (zeta + root)
    return error0 * (s2 * np.exp(s1 * times) - s1 * np.exp(s2 * times)) / (s2 - s1)


@pytest.mark.parametrize("mode", [0, 1])
def test_free_motion_step_response_matches_target_impedance(mode):
    """A 1 mm step along an eigenvector of W: ω = √(K/w), ζ = B/(2√(K w))."""
    robot = load_robot("planar_2link")
    gains = ImpedanceGains()
    controller = HybridImpedanceController(robot, FAR_PLANE, gains, "model_based")
    q0 = solve_position_ik(robot, [0.30, 0.10], [0.0, 1.5])
    dynamics = robot.compute_task_dynamics(q0, np.zeros(2))
    eigenvalues, eigenvectors = np.linalg.eigh(dynamics.inertia)
    inertia_mode, direction = eigenvalues[mode], eigenvectors[:, mode]
    step = 1e-3
    reference = TaskReference(
        position=dynamics.position[:2] + step * direction,
        velocity=np.zeros(2),
        acceleration=np.zeros(2),
    )
    plant = Plant(robot, None, q0)
    times, errors, sideways = [], [], []
    for _ in range(250):
        state = plant.state
        output = controller.compute(state.q, state.v, np.zeros(2), reference)
        times.append(state.time)
        errors.append(output.error_world @ direction)
        sideways.append(output.error_world @ np.array([-direction[1], direction[0]]))
        plant.step(output.tau)
    stiffness, damping = 400.0, 40.0
    omega = np.sqrt(stiffness / inertia_mode)
    zeta = damping / (2.0 * np.sqrt(stiffness * inertia_mode))
    expected = _second_order_response(omega, zeta, step, np.array(times))
    np.testing.assert_allclose(np.array(errors), expected, atol=STEP_ATOL)
    np.testing.assert_allclose(np.array(sideways), 0.0, atol=STEP_ATOL)
