"""Tests of hic.control.posture: the inertia-weighted null-space posture PD and its projector."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hic.control.posture import NullSpacePosture, PostureGains, compute_null_space_torque
from hic.exceptions import InvalidGains, InvalidInput, InvalidShape, NonFiniteInput
from hic.model.robot import RobotModel

NULL_RTOL = 1e-9
"""‖J M⁻¹ Nᵀ τ‖ relative to ‖J M⁻¹ τ‖: the projected torque has no task acceleration."""

ATOL = 1e-12

Q_READY = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
"""The Panda's ready pose [rad]."""


def uncapped(robot: RobotModel) -> RobotModel:
    """The robot with the exact W = (J M⁻¹ Jᵀ)⁻¹ (no singularity cap)."""
    return RobotModel(
        robot.model, robot.end_effector_frame, robot.task_axes, max_task_inertia=np.inf
    )


def random_states(robot: RobotModel, seed: int, count: int = 20):
    rng = np.random.default_rng(seed)
    lower = np.maximum(robot.model.lowerPositionLimit, -np.pi)
    upper = np.minimum(robot.model.upperPositionLimit, np.pi)
    for _ in range(count):
        yield rng.uniform(lower, upper), rng.uniform(-1.0, 1.0, robot.nv)


@pytest.fixture(params=["panda_xyz", "panda_pose", "ur5_xyz"])
def redundant_robot(request, panda_robot, ur5_robot) -> RobotModel:
    """The arms with m < nv: Panda m = 3 and 6, UR5 m = 3."""
    robot = {
        "panda_xyz": panda_robot,
        "panda_pose": panda_robot.with_task_axes("pose"),
        "ur5_xyz": ur5_robot,
    }[request.param]
    assert robot.task_dimension < robot.nv
    return uncapped(robot)


# ------------------------------------------------------------------ gains
def test_default_gains_are_omega_12_critically_damped():
    gains = PostureGains()
    assert (gains.stiffness, gains.damping) == (144.0, 24.0)
    assert PostureGains.from_frequency(12.0) == gains
    stiffness, damping = gains.diagonals(7)
    np.testing.assert_array_equal(stiffness, np.full(7, 144.0))
    np.testing.assert_array_equal(damping, np.full(7, 24.0))


def test_from_frequency_gives_omega_squared_and_two_zeta_omega():
    gains = PostureGains.from_frequency(5.0, 0.3)
    assert gains.stiffness == pytest.approx(25.0)
    assert gains.damping == pytest.approx(3.0)
    assert PostureGains.from_frequency(5.0, 0.0).damping == 0.0


def test_per_joint_gains_are_kept_in_order():
    gains = PostureGains(stiffness=(1.0, 2.0, 3.0), damping=(0.0, 0.5, 1.0))
    stiffness, damping = gains.diagonals(3)
    np.testing.assert_array_equal(stiffness, [1.0, 2.0, 3.0])
    np.testing.assert_array_equal(damping, [0.0, 0.5, 1.0])
    with pytest.raises(InvalidGains, match=r"^stiffness"):
        gains.diagonals(7)


@pytest.mark.parametrize("value", [0.0, -1.0, np.nan, np.inf, (1.0, -1.0), [[1.0]], (), "stiff"])
def test_bad_stiffness_raises(value):
    with pytest.raises(InvalidGains, match=r"^stiffness"):
        PostureGains(stiffness=value)


@pytest.mark.parametrize("value", [-1.0, np.nan, np.inf, (1.0, -0.1), [[1.0]]])
def test_bad_damping_raises(value):
    with pytest.raises(InvalidGains, match=r"^damping"):
        PostureGains(damping=value)


def test_zero_damping_is_allowed():
    assert PostureGains(damping=0.0).diagonals(2)[1].tolist() == [0.0, 0.0]


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.0,), "natural_frequency"),
        ((-3.0,), "natural_frequency"),
        ((np.nan,), "natural_frequency"),
        ((3.0, -0.5), "damping_ratio"),
        ((3.0, np.inf), "damping_ratio"),
    ],
)
def test_bad_frequency_or_ratio_raises(args, name):
    with pytest.raises(InvalidGains, match=rf"^{name}"):
        PostureGains.from_frequency(*args)


def test_gains_are_frozen_and_replace_revalidates():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PostureGains().stiffness = 1.0  # type: ignore[misc]
    with pytest.raises(InvalidGains, match=r"^damping"):
        dataclasses.replace(PostureGains(), damping=-1.0)


# ---------------------------------------------------------------- posture
def test_posture_validates_its_arguments(panda_robot):
    with pytest.raises(InvalidShape, match=r"^configuration"):
        NullSpacePosture(panda_robot, np.zeros(6))
    with pytest.raises(NonFiniteInput, match=r"^configuration"):
        NullSpacePosture(panda_robot, np.full(7, np.nan))
    with pytest.raises(InvalidInput, match=r"^robot"):
        NullSpacePosture(panda_robot.model, Q_READY)  # type: ignore[arg-type]
    with pytest.raises(InvalidInput, match=r"^gains"):
        NullSpacePosture(panda_robot, Q_READY, gains=(144.0, 24.0))  # type: ignore[arg-type]
    with pytest.raises(InvalidGains, match=r"^stiffness"):
        NullSpacePosture(panda_robot, Q_READY, PostureGains(stiffness=(1.0, 2.0, 3.0)))
    with pytest.raises(InvalidGains, match=r"^damping"):
        NullSpacePosture(panda_robot, Q_READY, PostureGains(damping=(1.0, 2.0)))


def test_posture_copies_its_configuration_and_gives_the_error(panda_robot):
    configuration = Q_READY.copy()
    posture = NullSpacePosture(panda_robot, configuration)
    configuration[:] = 0.0
    np.testing.assert_array_equal(posture.configuration, Q_READY)
    assert (posture.nq, posture.nv) == (7, 7)
    q = Q_READY + np.linspace(-0.3, 0.3, 7)
    np.testing.assert_allclose(posture.posture_error(q), Q_READY - q, atol=ATOL)
    np.testing.assert_array_equal(posture.posture_error(Q_READY), np.zeros(7))
    assert "NullSpacePosture(" in repr(posture)


def test_projected_torque_has_no_task_acceleration(redundant_robot):
    """J M⁻¹ Nᵀ τ_0 = 0 with Nᵀ = I − Jᵀ W J M⁻¹, for any τ_0 and the posture's torque."""
    robot = redundant_robot
    rng = np.random.default_rng(1)
    posture = NullSpacePosture(robot, robot.neutral_configuration())
    for q, v in random_states(robot, seed=2):
        dynamics = robot.compute_task_dynamics(q, v)
        mass_inv = np.linalg.inv(dynamics.mass_matrix)
        task_map = dynamics.jacobian @ mass_inv  # J M⁻¹: joint torque to task acceleration
        torque = rng.normal(size=robot.nv) * 10.0
        pd_torque = dynamics.mass_matrix @ (144.0 * posture.posture_error(q) - 24.0 * v)
        for raw_torque, projected in (
            (torque, compute_null_space_torque(dynamics, torque)),
            (pd_torque, posture.compute_torque(dynamics)),
        ):
            raw = np.linalg.norm(task_map @ raw_torque)
            assert raw > 1e-3
            assert np.linalg.norm(task_map @ projected) <= NULL_RTOL * raw
            assert np.linalg.norm(projected) > 1e-3 * np.linalg.norm(raw_torque)  # not just zero
        # A projector: applying it twice changes nothing.
        torque = rng.normal(size=robot.nv)
        once = compute_null_space_torque(dynamics, torque)
        np.testing.assert_allclose(
            compute_null_space_torque(dynamics, once), once, atol=1e-9 * np.abs(torque).max()
        )


def test_posture_torque_is_the_projected_inertia_weighted_pd(redundant_robot):
    """τ_null = (I − Jᵀ W J M⁻¹) (M [K_q (q_0 − q) − D_q q̇] + h), with matrices built here."""
    robot = redundant_robot
    gains = PostureGains(stiffness=tuple(np.linspace(50, 150, robot.nv)), damping=7.0)
    configuration = robot.neutral_configuration() + 0.1
    posture = NullSpacePosture(robot, configuration, gains)
    for q, v in random_states(robot, seed=3, count=5):
        dynamics = robot.compute_task_dynamics(q, v)
        jacobian, inertia = dynamics.jacobian, dynamics.inertia
        mass = dynamics.mass_matrix
        projector_t = np.eye(robot.nv) - jacobian.T @ inertia @ jacobian @ np.linalg.inv(mass)
        acceleration = np.linspace(50, 150, robot.nv) * (configuration - q) - 7.0 * v
        expected = projector_t @ (mass @ acceleration + dynamics.nonlinear_effects)
        np.testing.assert_allclose(
            posture.compute_torque(dynamics), expected, atol=1e-9 * np.abs(expected).max()
        )


def test_square_task_leaves_no_null_space(ur5_pose_robot):
    """m = nv (UR5 pose): N = 0, the posture torque vanishes."""
    robot = uncapped(ur5_pose_robot)
    posture = NullSpacePosture(robot, robot.neutral_configuration())
    for q, v in random_states(robot, seed=4, count=10):
        dynamics = robot.compute_task_dynamics(q, v)
        pd_torque = dynamics.mass_matrix @ (144.0 * posture.posture_error(q) - 24.0 * v)
        pd_torque = pd_torque + dynamics.nonlinear_effects
        torque = posture.compute_torque(dynamics)
        assert np.abs(torque).max() <= 1e-8 * np.abs(pd_torque).max()
