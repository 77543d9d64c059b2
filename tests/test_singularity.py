"""Singularity regularisation: the eigenvalue-clamped W and a run through a singular pose."""

from __future__ import annotations

import numpy as np
import pytest

from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.exceptions import HicError
from hic.model._linalg import inverse_symmetric_clamped
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import DEFAULT_MAX_TASK_INERTIA, RobotModel
from hic.model.surfaces import Plane
from hic.sim.loop import Tick, simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory, approach_then

RTOL = 1e-10
"""Relative tolerance of an inverse against NumPy's."""

CAP = 100.0
"""The cap on the eigenvalues of the inverse used in the unit tests."""


def symmetric_with_eigenvalues(eigenvalues, seed: int) -> tuple[np.ndarray, np.ndarray]:
    """A = V diag(μ) Vᵀ with a random orthonormal V; returns A and V."""
    size = len(eigenvalues)
    basis, _ = np.linalg.qr(np.random.default_rng(seed).normal(size=(size, size)))
    return (basis * np.asarray(eigenvalues, dtype=float)) @ basis.T, basis


def clamped_reference(eigenvalues, basis: np.ndarray, cap: float) -> np.ndarray:
    """V diag(1 / max(μ, 1/cap)) Vᵀ: the documented result."""
    return (basis / np.maximum(np.asarray(eigenvalues, dtype=float), 1.0 / cap)) @ basis.T


# ------------------------------------------------------- inverse_symmetric_clamped
@pytest.mark.parametrize("size", [2, 3, 6])
def test_exact_inverse_when_no_eigenvalue_needs_the_cap(size):
    for seed in range(10):
        eigenvalues = np.random.default_rng(seed).uniform(0.05, 5.0, size)
        matrix, _ = symmetric_with_eigenvalues(eigenvalues, seed)
        inverse, clamped = inverse_symmetric_clamped(matrix, CAP)
        assert not clamped
        np.testing.assert_allclose(inverse, np.linalg.inv(matrix), rtol=RTOL, atol=0.0)
        np.testing.assert_array_equal(inverse, inverse.T)


@pytest.mark.parametrize("size", [2, 3, 6])
def test_trace_above_the_cap_but_no_eigenvalue_above_it_is_still_exact(size):
    """The cheap path is skipped (trace of A⁻¹ > cap) yet nothing is clamped."""
    eigenvalues = 1.0 / (CAP * np.linspace(0.9, 0.6, size))  # A⁻¹: 0.6–0.9 cap, trace > cap
    matrix, _ = symmetric_with_eigenvalues(eigenvalues, seed=1)
    inverse, clamped = inverse_symmetric_clamped(matrix, CAP)
    assert not clamped
    np.testing.assert_allclose(inverse, np.linalg.inv(matrix), rtol=0.0, atol=1e-10 * CAP)


@pytest.mark.parametrize("size", [2, 3, 6])
def test_small_eigenvalues_are_capped(size):
    eigenvalues = np.linspace(0.5, 2.0, size)
    eigenvalues[0] = 1e-4  # A⁻¹ would have 1e4 > cap along this direction
    matrix, basis = symmetric_with_eigenvalues(eigenvalues, seed=2)
    inverse, clamped = inverse_symmetric_clamped(matrix, CAP)
    assert clamped
    np.testing.assert_allclose(
        inverse, clamped_reference(eigenvalues, basis, CAP), rtol=1e-9, atol=1e-9
    )
    capped = np.linalg.eigvalsh(inverse)
    np.testing.assert_allclose(capped.max(), CAP, rtol=1e-9)
    # The other directions keep their exact inverse eigenvalues.
    np.testing.assert_allclose(np.sort(capped)[:-1], np.sort(1.0 / eigenvalues[1:]), rtol=1e-9)


@pytest.mark.parametrize("size", [2, 3, 6])
def test_singular_input_gives_a_finite_capped_inverse(size):
    eigenvalues = np.linspace(0.5, 2.0, size)
    eigenvalues[-1] = 0.0
    matrix, basis = symmetric_with_eigenvalues(eigenvalues, seed=3)
    inverse, clamped = inverse_symmetric_clamped(matrix, CAP)
    assert clamped
    assert np.isfinite(inverse).all()
    np.testing.assert_allclose(
        inverse, clamped_reference(eigenvalues, basis, CAP), rtol=1e-9, atol=1e-9
    )
    zero, _ = inverse_symmetric_clamped(np.zeros((size, size)), CAP)
    np.testing.assert_allclose(zero, CAP * np.eye(size), atol=0.0)


@pytest.mark.parametrize("size", [2, 3])
def test_slightly_indefinite_small_input_is_treated_as_singular(size):
    """Rounding can make J M⁻¹ Jᵀ slightly indefinite at a singular pose."""
    eigenvalues = np.linspace(0.5, 2.0, size)
    eigenvalues[0] = -1e-12
    matrix, basis = symmetric_with_eigenvalues(eigenvalues, seed=4)
    inverse, clamped = inverse_symmetric_clamped(matrix, CAP)
    assert clamped
    np.testing.assert_allclose(
        inverse, clamped_reference(eigenvalues, basis, CAP), rtol=1e-9, atol=1e-9
    )
    assert np.linalg.eigvalsh(inverse).min() > 0.0


@pytest.mark.parametrize("smallest", [-1e-12, -1e-3])
def test_slightly_indefinite_pose_sized_input_is_treated_as_singular(smallest):
    eigenvalues = np.array([smallest, 0.5, 0.8, 1.0, 1.5, 2.0])
    matrix, basis = symmetric_with_eigenvalues(eigenvalues, seed=5)
    inverse, clamped = inverse_symmetric_clamped(matrix, CAP)
    assert clamped
    np.testing.assert_allclose(
        inverse, clamped_reference(eigenvalues, basis, CAP), rtol=1e-9, atol=1e-9
    )


def test_pose_task_w_stays_positive_at_exactly_singular_poses(ur5_pose_robot):
    """UR5 pose task with the elbow straight (q3 = 0) or the wrist aligned (q5 = 0)."""
    robot = ur5_pose_robot
    rng = np.random.default_rng(1)
    for index in range(20):
        q = rng.uniform(-3.0, 3.0, robot.nq)
        q[2 if index % 2 == 0 else 4] = 0.0
        dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
        eigenvalues = np.linalg.eigvalsh(dynamics.inertia)
        assert dynamics.inertia_regularized
        assert 0.0 < eigenvalues.min()
        assert eigenvalues.max() <= robot.max_task_inertia * (1.0 + 1e-9)


# ------------------------------------------------------------ RobotModel settings
def test_default_cap_and_variants_keep_it(planar_robot):
    assert DEFAULT_MAX_TASK_INERTIA == 100.0
    assert planar_robot.max_task_inertia == DEFAULT_MAX_TASK_INERTIA
    robot = RobotModel(planar_robot.model, "ee", "xy", max_task_inertia=7.0)
    assert robot.with_mass_scale(0.5).max_task_inertia == 7.0
    assert robot.with_task_axes("xy").max_task_inertia == 7.0
    # A tighter cap acts where the default does not.
    q = np.array([0.2, 0.3])
    assert not planar_robot.compute_task_dynamics(q, np.zeros(2)).inertia_regularized
    tight = robot.compute_task_dynamics(q, np.zeros(2))
    assert tight.inertia_regularized
    assert np.linalg.eigvalsh(tight.inertia).max() == pytest.approx(7.0, rel=1e-9)


# ---------------------------------------------- closed loop past the stretched arm
FAR_PLANE = Plane((1.0, 0.0, 0.0), -5.0)
"""x = 5 m: never touched."""

LINE_X = 0.549
"""The line x = 0.549 m passes 1 mm inside the 0.55 m reach of the fully stretched arm."""


def run_past_the_stretched_pose(planar_robot: RobotModel, cap: float):
    """Approach, then a line 1 mm inside the reach; the commanded torque is not saturated."""
    robot = RobotModel(
        planar_robot.model, planar_robot.end_effector_frame, "xy", max_task_inertia=cap
    )
    line = LineTrajectory((LINE_X, -0.03), (LINE_X, 0.03), 1.0, start_time=1.0)
    trajectory = approach_then(line, (0.40, -0.03), 0.8, start_time=0.1)
    q0 = solve_position_ik(robot, (0.40, -0.03), [0.0, 1.5])
    controller = HybridImpedanceController(robot, FAR_PLANE, ImpedanceGains(), effort_limit=np.inf)
    # Semi-implicit Euler at 20 substeps, as written: the uncapped run's blow-up
    # below depends on the plant's integration error. With RK4 (hic's default)
    # or Euler at 200 substeps the uncapped run finishes, peak 8.03 N m against
    # 9.00 N m capped (CHANGELOG, Known limitations).
    plant = Plant(robot, None, q0, substeps=20, integrator="euler", effort_limit=np.inf)
    ticks: list[tuple[bool, float, float]] = []

    def record(tick: Tick) -> None:
        output = tick.output
        ticks.append(
            (
                output.dynamics.inertia_regularized,
                float(np.abs(output.tau_unsaturated).max()),
                float(np.linalg.norm(output.error_world)),
            )
        )

    error = None
    try:
        simulate(controller, plant, trajectory, line.end_time + 0.3, on_tick=record)
    except HicError as err:  # a singular W, a non-finite torque, a diverged plant
        error = err
    return np.array(ticks), error


def test_capped_w_passes_the_stretched_pose_with_bounded_torque(planar_robot):
    ticks, error = run_past_the_stretched_pose(planar_robot, DEFAULT_MAX_TASK_INERTIA)
    assert error is None
    regularized, torque, position_error = ticks.T
    assert regularized.sum() > 10  # the cap acted near the stretched pose...
    assert not regularized[:400].any()  # ...and only there
    assert np.isfinite(torque).all()
    assert torque.max() < planar_robot.effort_limit.min()  # 15 N m: well within the actuators
    assert position_error.max() < 0.01  # [m]: it keeps tracking the line


def test_uncapped_w_fails_or_demands_far_more_torque(planar_robot):
    capped, _ = run_past_the_stretched_pose(planar_robot, DEFAULT_MAX_TASK_INERTIA)
    uncapped, error = run_past_the_stretched_pose(planar_robot, np.inf)
    assert not uncapped[:, 0].any()  # no cap, no regularisation
    peak = uncapped[:, 1].max()
    assert error is not None or peak > 100.0 * capped[:, 1].max()
    assert not np.isfinite(peak) or peak > 10.0 * capped[:, 1].max()
