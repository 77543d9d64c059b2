"""Actuator saturation in the controller, and the DOB while the torques saturate.

These tests hold for any saturation that keeps every joint within its own
limit (per-joint clipping, or the scaling by priority of :mod:`hic.control.saturation`
that keeps each part of the task force in its direction): they check the
invariants, not the method. The DOB tests use the paper's bare σ(λ)
(``ContactDetection.paper()``), so that the measured force enters Eq. (16)
as given.

- Each joint stays within its *own* limit; the paper's arm has 45 and 15 N m.
- ``saturated`` is set exactly when a commanded torque exceeds its limit.
- The DOB of Eqs. (15)-(19) learns from the task force that the *applied*
  torque produces, ``f_in = W J M⁻¹ τ`` (for the square planar arm
  ``J⁻ᵀ τ``), not from the commanded one: fed the commanded force under
  saturation, Eq. (16) sees the deficit as a disturbance and the estimate
  winds up (thousands of newtons within 0.1 s here).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.control.contact import ContactDetection
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ObserverParams
from hic.control.laws import DisturbanceObserverLaw
from hic.control.posture import NullSpacePosture
from hic.control.qfilter import QFilter
from hic.control.reference import TaskReference
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import Plant

PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)
"""φ = 5x + y − 2 of the paper's Section 4."""

FAR_PLANE = Plane((5.0, 1.0, 0.0), -20.0)
"""Never reached: free motion."""

PAPER_LIMITS = np.array([45.0, 15.0])
"""URDF effort limits of the paper's arm [N m]."""

Q_PLANAR = np.array([-0.6, 1.6])
"""A configuration of the paper's arm, tip at about (0.40, −0.03) m [rad]."""

CONTROL_PERIOD = 1.0 / 500.0
"""[s]"""

LIMIT_RTOL = 1e-12
"""Round-off allowed above an effort limit (relative)."""

ESTIMATE_ATOL = 1e-8
"""The DOB's estimate against an independent observer, tick by tick [N]."""


def hold(position, m: int = 2, force_normal: float = 0.0, rotation=None) -> TaskReference:
    return TaskReference(
        position=np.asarray(position, dtype=float),
        velocity=np.zeros(m),
        acceleration=np.zeros(m),
        force_normal=force_normal,
        rotation=rotation,
    )


def assert_within_own_limits(tau: np.ndarray, limit: np.ndarray) -> None:
    excess = np.abs(tau) - limit * (1.0 + LIMIT_RTOL)
    assert (excess <= 0.0).all(), f"|τ| − limit = {excess} [N m]"


# ---------------------------------------------------------------- one step
@pytest.mark.parametrize(
    ("error", "over"),
    [
        ((0.4, 0.0), [False, True]),  # only joint 2 exceeds: τ ≈ (11, −26) N m
        ((-0.4, 0.0), [False, True]),  # τ ≈ (2, 27) N m
        ((0.0, 0.4), [True, True]),  # τ ≈ (70, 18) N m: both exceed
    ],
)
def test_each_joint_stays_within_its_own_limit(planar_robot, error, over):
    controller = HybridImpedanceController(planar_robot, PAPER_PLANE)
    np.testing.assert_array_equal(controller.effort_limit, PAPER_LIMITS)  # from the URDF
    position = planar_robot.frame_position(Q_PLANAR)[:2]
    output = controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), hold(position + error))
    unlimited = HybridImpedanceController(planar_robot, PAPER_PLANE, effort_limit=np.inf)
    expected = unlimited.compute(Q_PLANAR, np.zeros(2), np.zeros(2), hold(position + error))
    np.testing.assert_allclose(output.tau_unsaturated, expected.tau, rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(np.abs(output.tau_unsaturated) > PAPER_LIMITS, over)
    assert output.saturated
    assert_within_own_limits(output.tau, PAPER_LIMITS)
    # The binding joint is at its limit: saturation uses the actuator, it does not idle it.
    np.testing.assert_allclose(np.max(np.abs(output.tau) / PAPER_LIMITS), 1.0, rtol=1e-12)


def test_a_wrist_joint_alone_over_its_limit_is_held_at_it(ur5_pose_robot):
    """UR5 limits (150, 150, 150, 28, 28, 28) N m; a 0.1 rad twist asks ≈ 38 N m of joint 5."""
    robot = ur5_pose_robot
    limit = robot.effort_limit
    q = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])
    placement = robot.frame_placement(q)
    rotation = pin.exp3(np.array([0.1, 0.0, 0.0])) @ placement.rotation
    controller = HybridImpedanceController(robot, Plane((0.0, 0.0, -1.0), -0.05))
    output = controller.compute(
        q, np.zeros(6), np.zeros(3), hold(placement.translation, m=6, rotation=rotation)
    )
    np.testing.assert_array_equal(
        np.abs(output.tau_unsaturated) > limit, [False, False, False, False, True, False]
    )
    assert output.saturated
    assert_within_own_limits(output.tau, limit)


def test_explicit_per_joint_limits_are_each_respected(planar_robot):
    limit = np.array([3.0, 1.0])
    controller = HybridImpedanceController(planar_robot, PAPER_PLANE, effort_limit=limit)
    position = planar_robot.frame_position(Q_PLANAR)[:2]
    output = controller.compute(
        Q_PLANAR, np.zeros(2), np.zeros(2), hold(position + np.array([0.0, 0.05]))
    )
    assert (np.abs(output.tau_unsaturated) > limit).all()  # ≈ (14, 2.7) N m
    assert output.saturated
    assert_within_own_limits(output.tau, limit)


def test_below_the_limits_the_torque_is_applied_unchanged(planar_robot):
    controller = HybridImpedanceController(planar_robot, PAPER_PLANE)
    position = planar_robot.frame_position(Q_PLANAR)[:2]
    output = controller.compute(
        Q_PLANAR, np.zeros(2), np.zeros(2), hold(position + np.array([0.2, 0.0]))
    )
    assert (np.abs(output.tau_unsaturated) < PAPER_LIMITS).all()  # ≈ (8.5, −12.9) N m
    assert np.abs(output.tau_unsaturated[1]) > PAPER_LIMITS[0] / 4.0  # above a quarter of 45
    assert not output.saturated
    np.testing.assert_array_equal(output.tau, output.tau_unsaturated)


def test_dob_learns_the_applied_not_the_commanded_task_force(planar_robot):
    """Eq. (16) at the step after a saturated one: f_dist = f_applied − Ŵ r̈ − f^c."""
    nominal = planar_robot.with_mass_scale(0.5)
    params = ObserverParams()
    controller = HybridImpedanceController(
        nominal,
        FAR_PLANE,
        law=DisturbanceObserverLaw(params),
        contact_detection=ContactDetection.paper(),  # the raw force enters Eq. (16)
    )
    position = planar_robot.frame_position(Q_PLANAR)[:2]
    reference = hold(position + np.array([0.4, 0.0]))
    first = controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), reference)
    assert first.saturated
    np.testing.assert_array_equal(first.disturbance_estimate, 0.0)  # no history yet
    q, v = Q_PLANAR + np.array([0.002, -0.001]), np.array([0.3, -0.4])
    force = np.array([0.5, -0.2])  # any measured force enters Eq. (16)
    second = controller.compute(q, v, force, reference)
    # Independent of the library's task_force: the arm is square, f = J⁻ᵀ τ.
    applied = np.linalg.solve(first.dynamics.jacobian.T, first.tau)
    commanded = np.linalg.solve(first.dynamics.jacobian.T, first.tau_unsaturated)
    np.testing.assert_allclose(
        applied, first.dynamics.task_force(first.tau), rtol=1e-9, atol=ESTIMATE_ATOL
    )
    acceleration = (second.dynamics.velocity - first.dynamics.velocity) / CONTROL_PERIOD
    disturbance = applied - second.dynamics.inertia @ acceleration - force
    expected = QFilter(params.cutoff_hz, CONTROL_PERIOD, 2, prewarp=params.prewarp).step(
        disturbance
    )
    np.testing.assert_allclose(second.disturbance_estimate, expected, atol=ESTIMATE_ATOL)
    # The test tells the two apart: the commanded force would give another estimate.
    assert np.abs(commanded - applied).max() > 10.0


def applied_task_force(robot: RobotModel, q: np.ndarray, tau: np.ndarray) -> np.ndarray:
    """``W J M⁻¹ τ`` of the model ``robot`` from Pinocchio directly (translational task)."""
    model, data = robot.model, robot.model.createData()
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    jacobian = pin.computeFrameJacobian(model, data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
    mass_inv_jt = np.linalg.solve(mass, jacobian.T)
    return np.linalg.solve(jacobian @ mass_inv_jt, mass_inv_jt.T @ tau)


def test_redundant_arm_with_a_posture_saturates_within_limits_and_feeds_the_dob(panda_robot):
    """Panda limits 87 and 12 N m; a 20 cm step asks ≈ 17 N m of joint 6 alone."""
    nominal = panda_robot.with_mass_scale(0.7)
    q = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
    limit = panda_robot.effort_limit
    params = ObserverParams()
    controller = HybridImpedanceController(
        nominal,
        Plane((0.0, 0.0, -1.0), -0.05),
        law=DisturbanceObserverLaw(params),
        posture=NullSpacePosture(nominal, q),
        contact_detection=ContactDetection.paper(),  # the raw force enters Eq. (16)
    )
    reference = hold(panda_robot.frame_position(q) + np.array([0.2, 0.0, 0.0]), m=3)
    first = controller.compute(q, np.zeros(7), np.zeros(3), reference)
    np.testing.assert_array_equal(
        np.abs(first.tau_unsaturated) > limit, [False] * 5 + [True, False]
    )
    assert first.saturated
    assert_within_own_limits(first.tau, limit)
    rng = np.random.default_rng(8)
    q2, v2 = q + rng.uniform(-1e-3, 1e-3, 7), rng.uniform(-0.2, 0.2, 7)
    force = np.array([0.3, -0.1, 0.4])
    second = controller.compute(q2, v2, force, reference)
    assert_within_own_limits(second.tau, limit)
    applied = applied_task_force(nominal, q, first.tau)
    np.testing.assert_allclose(
        applied, first.dynamics.task_force(first.tau), rtol=1e-9, atol=ESTIMATE_ATOL
    )
    acceleration = (second.dynamics.velocity - first.dynamics.velocity) / CONTROL_PERIOD
    disturbance = applied - second.dynamics.inertia @ acceleration - force
    expected = QFilter(params.cutoff_hz, CONTROL_PERIOD, 3, prewarp=params.prewarp).step(
        disturbance
    )
    np.testing.assert_allclose(second.disturbance_estimate, expected, atol=1e-7)


# ----------------------------------------------- closed loop: a saturating force step
FORCE_LOW, FORCE_HIGH = 20.0, 200.0
"""λ_d before and after the step [N]; 200 N asks ≈ 30 N m of the 15 N m joint 2."""

HIGH_WINDOW = (0.3, 0.6)
"""λ_d = FORCE_HIGH in this time window [s]."""

RUN_S = 1.4
"""[s]"""

CONTACT_POINT = np.array([0.35, 0.25])
"""A point of the paper's plane [m]."""

ESTIMATE_BOUND_N = 60.0
"""|Q f_dist| stays below this while saturated; the true disturbance is ≈ 20–30 N."""

RECOVERED_S = 0.8
"""No saturation from this time on, 0.2 s after λ_d returns to 20 N [s]."""

FINAL_FORCE_ATOL = 0.1
"""|λ − λ_d| at the end of the run [N]."""

FINAL_ESTIMATE_ATOL = 0.05
"""At rest the estimate is the true η of Eq. (17) [N]."""


def run_force_step(true_robot: RobotModel):
    """The DOB on a 0.5-mass model pressing the paper's plane, λ_d stepped to 200 N and back."""
    nominal = true_robot.with_mass_scale(0.5)
    controller = HybridImpedanceController(
        nominal, PAPER_PLANE, law="dob", contact_detection=ContactDetection.paper()
    )
    normal = PAPER_PLANE.normal(np.zeros(3))[:2]
    q0 = solve_position_ik(true_robot, CONTACT_POINT + 2e-4 * normal, [0.0, 1.5])
    plant = Plant(true_robot, SpringEnvironment(PAPER_PLANE), q0, substeps=20)
    ticks = []
    for _ in range(round(RUN_S / CONTROL_PERIOD)):
        state = plant.state
        high = HIGH_WINDOW[0] <= state.time < HIGH_WINDOW[1]
        reference = hold(CONTACT_POINT, force_normal=FORCE_HIGH if high else FORCE_LOW)
        force = state.contact_force[:2]
        output = controller.compute(state.q, state.v, force, reference)
        ticks.append((state, force, reference, output))
        plant.step(output.tau)
    return ticks, plant.state


@pytest.fixture(scope="module")
def force_step(planar_robot):
    return run_force_step(planar_robot)


def test_the_force_step_saturates_joint_2_within_its_limit(force_step):
    ticks, _ = force_step
    saturated = [output.saturated for _, _, _, output in ticks]
    times = np.array([state.time for state, _, _, _ in ticks])
    high = (times >= HIGH_WINDOW[0]) & (times < HIGH_WINDOW[1])
    assert np.sum(np.array(saturated) & high) > 50  # a good part of the 150 high ticks
    for _, _, _, output in ticks:
        assert_within_own_limits(output.tau, PAPER_LIMITS)
        assert output.saturated == bool((np.abs(output.tau_unsaturated) > PAPER_LIMITS).any())


def test_dob_estimate_equals_an_independent_observer_fed_the_applied_force(
    force_step, planar_robot
):
    """Tick by tick: Q(z) of Eq. (19) on f_dist = J⁻ᵀ τ_applied − Ŵ Δẋ/T − f^0 of Eq. (16).

    And the estimate is applied at the tick it is made: Eq. (18) plus R Q f_dist
    differs from Eq. (14) on the same model by R (Q f_dist − η̂).
    """
    ticks, _ = force_step
    params = ObserverParams()
    qfilter = QFilter(params.cutoff_hz, CONTROL_PERIOD, 2, prewarp=params.prewarp)
    model_based = HybridImpedanceController(  # Eq. (14) on the same nominal model
        planar_robot.with_mass_scale(0.5),
        PAPER_PLANE,
        law="model_based",
        contact_detection=ContactDetection.paper(),
    )
    previous = None
    checked_saturated = 0
    for state, force, reference, output in ticks:
        dynamics = output.dynamics
        eq14 = model_based.compute(state.q, state.v, force, reference)
        np.testing.assert_allclose(eq14.dynamics.inertia, dynamics.inertia, rtol=1e-12)
        np.testing.assert_allclose(
            output.task_force_c - eq14.task_force_c,
            output.rotation @ (output.disturbance_estimate - dynamics.bias_force),
            atol=ESTIMATE_ATOL,
        )
        if previous is None:
            expected = np.zeros(2)
        else:
            previous_output = previous
            applied = np.linalg.solve(previous_output.dynamics.jacobian.T, previous_output.tau)
            acceleration = (dynamics.velocity - previous_output.dynamics.velocity) / CONTROL_PERIOD
            expected = qfilter.step(applied - dynamics.inertia @ acceleration - force)
            checked_saturated += previous_output.saturated
        np.testing.assert_allclose(output.disturbance_estimate, expected, atol=ESTIMATE_ATOL)
        previous = output
    assert checked_saturated > 50


def test_dob_does_not_wind_up_and_recovers_after_the_step(force_step, planar_robot):
    ticks, final_state = force_step
    estimates = np.array([output.disturbance_estimate for _, _, _, output in ticks])
    assert np.abs(estimates).max() < ESTIMATE_BOUND_N
    late = [output.saturated for state, _, _, output in ticks if state.time >= RECOVERED_S]
    assert not any(late)
    np.testing.assert_allclose(final_state.force_normal, FORCE_LOW, atol=FINAL_FORCE_ATOL)
    # Back at rest the estimate is the true arm's η (gravity in task space), Eq. (17).
    true_eta = planar_robot.compute_task_dynamics(ticks[-1][0].q, ticks[-1][0].v).bias_force
    np.testing.assert_allclose(
        ticks[-1][3].disturbance_estimate, true_eta, atol=FINAL_ESTIMATE_ATOL
    )
