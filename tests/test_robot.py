"""Tests of hic.model.robot and hic.model.loading: task kinematics and dynamics of Eq. (9)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
import yourdfpy

from hic.exceptions import (
    FrameNotFound,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
    RobotDescriptionError,
    RobotNotFound,
)
from hic.model.loading import available_robots, load_robot, shipped_urdf_path
from hic.model.robot import RobotModel
from hic.model.task_space import TaskAxes

FD_STEP = 1e-6
"""Central finite-difference step [rad]."""

FD_ATOL = 1e-7
"""Tolerance of a central difference: O(step²) truncation plus O(eps/step) roundoff."""

ATOL = 1e-9
"""Tolerance of exact identities computed in floating point."""

RTOL = 1e-8
"""Relative tolerance of identities that involve inverting W or M."""

FK_ATOL = 1e-12
"""Tolerance of two forward-kinematics implementations on the same URDF [m]."""

N_CONFIGURATIONS = 3
"""Random configurations per robot in the randomised checks."""


def random_configuration(robot: RobotModel, rng: np.random.Generator) -> np.ndarray:
    """A configuration well inside the joint limits, clipped to [−π, π]."""
    model = robot.model
    lower = np.maximum(model.lowerPositionLimit, -np.pi)
    upper = np.minimum(model.upperPositionLimit, np.pi)
    middle = 0.5 * (lower + upper)
    return middle + 0.9 * (rng.uniform(lower, upper) - middle)


def random_states(robot: RobotModel, seed: int):
    """Seeded (q, v) pairs for ``robot``."""
    rng = np.random.default_rng(seed)
    for _ in range(N_CONFIGURATIONS):
        yield random_configuration(robot, rng), rng.normal(size=robot.nv)


def task_coordinates_difference(
    robot: RobotModel, q_plus: np.ndarray, q_minus: np.ndarray
) -> np.ndarray:
    """Task-space difference x(q_plus) ⊖ x(q_minus), using log3 on orientation."""
    placement_plus = robot.frame_placement(q_plus)
    placement_minus = robot.frame_placement(q_minus)
    translation = placement_plus.translation - placement_minus.translation
    if robot.task_axes is TaskAxes.XY:
        return translation[:2]
    if robot.task_axes is TaskAxes.XYZ:
        return translation
    # World-frame angular displacement: R+ = exp3(ω) R−.
    rotation = pin.log3(placement_plus.rotation @ placement_minus.rotation.T)
    return np.concatenate([translation, rotation])


def jacobian_at(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    return robot.compute_task_dynamics(q, np.zeros(robot.nv)).jacobian


# ---------------------------------------------------------------- kinematics
def test_task_jacobian_matches_finite_differences(any_robot):
    robot = any_robot
    for q, v in random_states(robot, seed=1):
        dynamics = robot.compute_task_dynamics(q, v)
        assert dynamics.jacobian.shape == (robot.task_dimension, robot.nv)
        numeric = np.empty_like(dynamics.jacobian)
        for i in range(robot.nv):
            step = np.zeros(robot.nv)
            step[i] = FD_STEP
            q_plus = pin.integrate(robot.model, q, step)
            q_minus = pin.integrate(robot.model, q, -step)
            numeric[:, i] = task_coordinates_difference(robot, q_plus, q_minus) / (2 * FD_STEP)
        np.testing.assert_allclose(dynamics.jacobian, numeric, atol=FD_ATOL)


def test_jacobian_dot_v_matches_finite_differences(any_robot):
    robot = any_robot
    for q, v in random_states(robot, seed=2):
        dynamics = robot.compute_task_dynamics(q, v)
        # d/dt (J(q) q̇) at q̈ = 0: differentiate J along q̇.
        q_plus = pin.integrate(robot.model, q, FD_STEP * v)
        q_minus = pin.integrate(robot.model, q, -FD_STEP * v)
        numeric = (jacobian_at(robot, q_plus) - jacobian_at(robot, q_minus)) / (2 * FD_STEP) @ v
        np.testing.assert_allclose(dynamics.jacobian_dot_v, numeric, atol=FD_ATOL)
        # The drift is not trivially zero for a moving arm.
        assert np.linalg.norm(dynamics.jacobian_dot_v) > 1e-3


def test_task_state_matches_forward_kinematics(any_robot):
    robot = any_robot
    for q, v in random_states(robot, seed=3):
        dynamics = robot.compute_task_dynamics(q, v)
        placement = robot.frame_placement(q)
        np.testing.assert_allclose(dynamics.position, robot.frame_position(q), atol=ATOL)
        np.testing.assert_allclose(dynamics.position, placement.translation, atol=ATOL)
        np.testing.assert_allclose(dynamics.rotation, placement.rotation, atol=ATOL)
        np.testing.assert_allclose(dynamics.velocity, dynamics.jacobian @ v, atol=ATOL)


# ------------------------------------------------------------------ dynamics
def test_joint_space_terms_match_pinocchio(any_robot):
    robot = any_robot
    data = robot.model.createData()
    for q, v in random_states(robot, seed=4):
        dynamics = robot.compute_task_dynamics(q, v)
        mass = pin.crba(robot.model, data, q)
        mass = np.triu(mass) + np.triu(mass, 1).T
        np.testing.assert_allclose(dynamics.mass_matrix, mass, atol=ATOL)
        np.testing.assert_allclose(dynamics.mass_matrix, dynamics.mass_matrix.T, atol=0.0)
        nle = pin.rnea(robot.model, data, q, v, np.zeros(robot.nv))
        np.testing.assert_allclose(dynamics.nonlinear_effects, nle, atol=ATOL)
        np.testing.assert_allclose(
            dynamics.mass_matrix_inv_jacobian_t,
            np.linalg.solve(mass, dynamics.jacobian.T),
            rtol=RTOL,
            atol=ATOL,
        )


def uncapped(robot: RobotModel) -> RobotModel:
    """The same robot without the singularity cap: W is the exact (J M⁻¹ Jᵀ)⁻¹."""
    return RobotModel(
        robot.model, robot.end_effector_frame, robot.task_axes, max_task_inertia=np.inf
    )


def test_task_inertia_is_symmetric_positive_definite_inverse(any_robot):
    robot = uncapped(any_robot)
    for q, v in random_states(robot, seed=5):
        dynamics = robot.compute_task_dynamics(q, v)
        inertia = dynamics.inertia
        np.testing.assert_allclose(inertia, inertia.T, atol=0.0)
        assert np.all(np.linalg.eigvalsh(inertia) > 0.0)
        jacobian = dynamics.jacobian
        expected = np.linalg.inv(jacobian @ np.linalg.solve(dynamics.mass_matrix, jacobian.T))
        np.testing.assert_allclose(inertia, expected, rtol=RTOL, atol=ATOL)


def test_task_force_produces_the_task_acceleration_it_was_built_from(any_robot):
    """Dynamically consistent Eq. (9): τ = Jᵀ (W ẍ + η) makes the arm accelerate at ẍ."""
    robot = any_robot
    rng = np.random.default_rng(6)
    for q, v in random_states(robot, seed=6):
        dynamics = robot.compute_task_dynamics(q, v)
        acceleration_joint = rng.normal(size=robot.nv)
        acceleration_task = dynamics.jacobian @ acceleration_joint + dynamics.jacobian_dot_v
        force = dynamics.inertia @ acceleration_task + dynamics.bias_force
        tau = dynamics.jacobian.T @ force
        # Forward dynamics of the torque, independently of the wrapper.
        acceleration_result = pin.aba(robot.model, robot.model.createData(), q, v, tau)
        np.testing.assert_allclose(
            dynamics.jacobian @ acceleration_result + dynamics.jacobian_dot_v,
            acceleration_task,
            rtol=RTOL,
            atol=1e-7,
        )
        np.testing.assert_allclose(dynamics.task_force(tau), force, rtol=RTOL, atol=1e-7)


@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_pose_robot"])
def test_square_jacobian_satisfies_joint_space_equation(robot_fixture, request):
    """For m = nv: Jᵀ f = M q̈ + h with f = W ẍ + η and ẍ = J q̈ + J̇ q̇."""
    robot = uncapped(request.getfixturevalue(robot_fixture))
    assert robot.task_dimension == robot.nv
    rng = np.random.default_rng(7)
    for q, v in random_states(robot, seed=7):
        dynamics = robot.compute_task_dynamics(q, v)
        acceleration_joint = rng.normal(size=robot.nv)
        acceleration_task = dynamics.jacobian @ acceleration_joint + dynamics.jacobian_dot_v
        force = dynamics.inertia @ acceleration_task + dynamics.bias_force
        expected = dynamics.mass_matrix @ acceleration_joint + dynamics.nonlinear_effects
        np.testing.assert_allclose(dynamics.jacobian.T @ force, expected, rtol=RTOL, atol=1e-7)
        tau = rng.normal(size=robot.nv)
        np.testing.assert_allclose(
            dynamics.task_force(tau),
            np.linalg.solve(dynamics.jacobian.T, tau),
            rtol=RTOL,
            atol=1e-7,
        )


# ----------------------------------------------------------------- variants
@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_robot", "panda_robot"])
def test_with_mass_scale_halves_dynamics_not_kinematics(robot_fixture, request):
    robot = request.getfixturevalue(robot_fixture)
    masses_before = [inertia.mass for inertia in robot.model.inertias]
    gravity_before = robot.model.gravity.linear.copy()
    rng = np.random.default_rng(8)
    q = random_configuration(robot, rng)
    original_before = robot.compute_task_dynamics(q, np.zeros(robot.nv))

    scaled = robot.with_mass_scale(0.5)

    assert scaled.model is not robot.model
    zero = np.zeros(robot.nv)
    original = robot.compute_task_dynamics(q, zero)
    halved = scaled.compute_task_dynamics(q, zero)
    np.testing.assert_allclose(halved.mass_matrix, 0.5 * original.mass_matrix, atol=ATOL)
    gravity_torque = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    gravity_torque_scaled = pin.computeGeneralizedGravity(
        scaled.model, scaled.model.createData(), q
    )
    assert np.linalg.norm(gravity_torque) > 0.1
    np.testing.assert_allclose(gravity_torque_scaled, 0.5 * gravity_torque, atol=ATOL)
    np.testing.assert_allclose(
        halved.nonlinear_effects, 0.5 * original.nonlinear_effects, atol=ATOL
    )
    np.testing.assert_allclose(halved.inertia, 0.5 * original.inertia, rtol=RTOL, atol=ATOL)
    # Kinematics and gravity direction are unchanged.
    np.testing.assert_allclose(halved.position, original.position, atol=0.0)
    np.testing.assert_allclose(halved.jacobian, original.jacobian, atol=0.0)
    np.testing.assert_allclose(scaled.model.gravity.linear, gravity_before, atol=0.0)
    assert scaled.end_effector_frame == robot.end_effector_frame
    assert scaled.task_axes is robot.task_axes
    # The original is untouched.
    assert [inertia.mass for inertia in robot.model.inertias] == masses_before
    np.testing.assert_allclose(original.mass_matrix, original_before.mass_matrix, atol=0.0)
    np.testing.assert_allclose(robot.model.gravity.linear, gravity_before, atol=0.0)


@pytest.mark.parametrize("scale", [0.0, -1.0, float("nan")])
def test_with_mass_scale_rejects_non_positive(planar_robot, scale):
    with pytest.raises(InvalidParameter, match=r"mass_scale"):
        planar_robot.with_mass_scale(scale)


def test_with_task_axes_changes_dimension_only(ur5_robot):
    pose = ur5_robot.with_task_axes("pose")
    assert pose.task_axes is TaskAxes.POSE
    assert pose.task_dimension == 6
    q = random_configuration(ur5_robot, np.random.default_rng(9))
    v = np.zeros(ur5_robot.nv)
    np.testing.assert_allclose(
        pose.compute_task_dynamics(q, v).jacobian[:3],
        ur5_robot.compute_task_dynamics(q, v).jacobian,
        atol=0.0,
    )


# --------------------------------------------------------- the planar arm
def test_planar_arm_matches_the_paper(planar_robot):
    assert planar_robot.nq == planar_robot.nv == 2
    assert planar_robot.task_axes is TaskAxes.XY
    np.testing.assert_allclose(planar_robot.effort_limit, [45.0, 15.0], atol=0.0)
    masses = [inertia.mass for inertia in planar_robot.model.inertias]
    np.testing.assert_allclose(masses, [0.0, 2.0, 1.0], atol=0.0)
    np.testing.assert_allclose(planar_robot.model.gravity.linear, [0.0, -9.81, 0.0], atol=0.0)
    # Link lengths l1 = 0.35 m, l2 = 0.2 m.
    np.testing.assert_allclose(planar_robot.frame_position([0.0, 0.0]), [0.55, 0.0, 0.0], atol=ATOL)
    np.testing.assert_allclose(
        planar_robot.frame_position([0.0, np.pi / 2]), [0.35, 0.2, 0.0], atol=ATOL
    )
    np.testing.assert_allclose(
        planar_robot.frame_position([np.pi / 2, -np.pi / 2]), [0.2, 0.35, 0.0], atol=ATOL
    )


def test_planar_forward_kinematics_matches_yourdfpy(planar_robot):
    urdf = yourdfpy.URDF.load(
        str(shipped_urdf_path("planar_2link")),
        load_meshes=False,
        build_collision_scene_graph=False,
    )
    assert urdf.actuated_joint_names == ["joint1", "joint2"]
    rng = np.random.default_rng(10)
    for _ in range(8):
        q = rng.uniform(-np.pi, np.pi, size=2)
        urdf.update_cfg(q)
        transform = urdf.get_transform(frame_to="ee")
        placement = planar_robot.frame_placement(q)
        np.testing.assert_allclose(placement.translation, transform[:3, 3], atol=FK_ATOL)
        np.testing.assert_allclose(placement.rotation, transform[:3, :3], atol=FK_ATOL)


# ------------------------------------------------------------------- errors
def test_unknown_frame_lists_available_frames(planar_robot):
    with pytest.raises(FrameNotFound, match=r"tip") as info:
        load_robot("planar_2link", end_effector_frame="tip")
    message = str(info.value)
    assert "ee" in info.value.available
    for frame in ("base_link", "link1", "link2", "ee"):
        assert frame in message
    with pytest.raises(FrameNotFound, match=r"available frames: .*link2"):
        RobotModel(planar_robot.model, "no_such_frame")


def test_missing_urdf_raises(tmp_path):
    path = tmp_path / "missing.urdf"
    with pytest.raises(RobotDescriptionError, match=r"file not found") as info:
        RobotModel.from_urdf(path, "ee")
    assert info.value.path == str(path)


@pytest.mark.parametrize(
    "text",
    [
        "",
        "this is not XML",
        "<robot name='broken'><link name='a'>",
        "<robot name='broken'><link name='a'/><link name='b'/>"
        "<joint name='j' type='wobbly'><parent link='a'/><child link='b'/></joint></robot>",
        "<robot name='broken'><link name='a'/>"
        "<joint name='j' type='fixed'><parent link='a'/><child link='ghost'/></joint></robot>",
    ],
    ids=["empty", "not-xml", "truncated", "bad-joint-type", "missing-child-link"],
)
def test_malformed_urdf_raises(tmp_path, text):
    path = tmp_path / "broken.urdf"
    path.write_text(text)
    with pytest.raises(RobotDescriptionError, match=r"broken\.urdf"):
        RobotModel.from_urdf(path, "a")


def test_unknown_task_axes_raise(planar_robot):
    with pytest.raises(InvalidInput, match=r"^task_axes"):
        load_robot("planar_2link", "xz")
    with pytest.raises(InvalidInput, match=r"^task_axes"):
        planar_robot.with_task_axes("rpy")


def test_unknown_robot_lists_names():
    with pytest.raises(RobotNotFound, match=r"no_such_robot") as info:
        load_robot("no_such_robot")
    message = str(info.value)
    for name in ("planar_2link", "ur5", "panda"):
        assert name in message
    assert list(info.value.available) == available_robots()
    with pytest.raises(RobotNotFound, match=r"planar_2link"):
        shipped_urdf_path("ur5")


def test_wrong_q_shape_raises(planar_robot):
    with pytest.raises(InvalidShape, match=r"^q: "):
        planar_robot.frame_position(np.zeros(3))
    with pytest.raises(InvalidShape, match=r"^q: "):
        planar_robot.frame_placement(np.zeros((2, 1)))
    with pytest.raises(InvalidShape, match=r"^q: "):
        planar_robot.validate_state(np.zeros(3), np.zeros(2))
    with pytest.raises(InvalidShape, match=r"^v: "):
        planar_robot.validate_state(np.zeros(2), np.zeros(1))


def test_non_finite_v_raises(planar_robot):
    with pytest.raises(NonFiniteInput, match=r"^v: ") as info:
        planar_robot.validate_state(np.zeros(2), [0.0, np.nan])
    assert info.value.indices == (1,)
    with pytest.raises(NonFiniteInput, match=r"^q: "):
        planar_robot.validate_state([np.inf, 0.0], np.zeros(2))


def test_validate_state_returns_float_arrays(planar_robot):
    q, v = planar_robot.validate_state([1, 2], (3, 4))
    assert q.dtype == float and v.dtype == float
    np.testing.assert_allclose(q, [1.0, 2.0], atol=0.0)
    np.testing.assert_allclose(v, [3.0, 4.0], atol=0.0)


@pytest.mark.parametrize(("name", "frame"), [("ur5", "tool0"), ("panda", "panda_hand_tcp")])
def test_spatial_forward_kinematics_matches_yourdfpy(name, frame):
    robot = load_robot(name, end_effector_frame=frame)
    urdf = yourdfpy.URDF.load(
        str(robot.urdf_path), load_meshes=False, build_collision_scene_graph=False
    )
    joint_names = [robot.model.names[i] for i in range(1, robot.model.njoints)]
    rng = np.random.default_rng(11)
    for _ in range(5):
        q = rng.uniform(robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
        # yourdfpy orders its configuration by actuated joints; map by name.
        # Joints locked by load_robot (the Panda's fingers) do not move the frame.
        by_name = dict(zip(joint_names, q, strict=True))
        urdf.update_cfg(np.array([by_name.get(joint, 0.0) for joint in urdf.actuated_joint_names]))
        transform = urdf.get_transform(frame_to=frame)
        placement = robot.frame_placement(q)
        np.testing.assert_allclose(placement.translation, transform[:3, 3], atol=FK_ATOL)
        np.testing.assert_allclose(placement.rotation, transform[:3, :3], atol=FK_ATOL)


def test_panda_loads_as_the_seven_joint_arm_with_its_visuals(panda_robot):
    assert panda_robot.nv == 7 and panda_robot.nq == 7
    assert "panda_finger_joint1" not in list(panda_robot.model.names)
    assert panda_robot.visual_model is not None and panda_robot.visual_model.ngeoms > 0
    assert panda_robot.urdf_path is not None and panda_robot.urdf_path.is_file()


def test_shipped_robot_carries_its_urdf_visuals(planar_robot):
    assert planar_robot.visual_model is not None
    assert planar_robot.visual_model.ngeoms == 4  # base, two links, tip


@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_robot", "ur5_pose_robot"])
def test_singularity_cap_bounds_w_and_is_exact_below_it(robot_fixture, request):
    """Clamped inverse: eigenvalues of W ≤ the cap; W exact wherever the cap is not reached."""
    robot = request.getfixturevalue(robot_fixture)
    exact = uncapped(robot)
    for q, v in random_states(robot, seed=21):
        dynamics = robot.compute_task_dynamics(q, v)
        eigenvalues = np.linalg.eigvalsh(dynamics.inertia)
        assert eigenvalues.max() <= robot.max_task_inertia * (1 + 1e-9)
        assert eigenvalues.min() > 0.0
        reference = exact.compute_task_dynamics(q, v).inertia
        if np.linalg.eigvalsh(reference).max() <= robot.max_task_inertia:
            assert not dynamics.inertia_regularized
            np.testing.assert_allclose(dynamics.inertia, reference, rtol=1e-9, atol=1e-9)
        else:
            assert dynamics.inertia_regularized
    # Approaching a singularity: W along the lost direction saturates at the cap.
    stretched = np.zeros(robot.nq)
    if robot.task_axes.value == "xy":
        for offset in (1e-2, 1e-4, 1e-8, 0.0):
            dynamics = robot.compute_task_dynamics([0.0, offset], [0.0, 0.0])
            assert np.linalg.eigvalsh(dynamics.inertia).max() <= robot.max_task_inertia * (1 + 1e-9)
            assert np.isfinite(dynamics.bias_force).all()
    else:
        dynamics = robot.compute_task_dynamics(stretched, np.zeros(robot.nv))
        assert np.isfinite(dynamics.inertia).all() and np.isfinite(dynamics.bias_force).all()


def test_max_task_inertia_is_validated(planar_robot):
    for bad in (0.0, -1.0, np.nan, "big", True):
        with pytest.raises(InvalidParameter, match=r"^max_task_inertia"):
            RobotModel(planar_robot.model, "ee", "xy", max_task_inertia=bad)


def test_floating_base_robots_are_refused_with_the_arms_named():
    with pytest.raises(RobotDescriptionError, match=r"floating-base.*panda"):
        load_robot("anymal")


def test_robot_without_a_default_end_effector_needs_one_and_lists_its_frames():
    with pytest.raises(InvalidInput, match=r"^end_effector_frame.*link06"):
        load_robot("z1")
    robot = load_robot("z1", end_effector_frame="link06")
    assert robot.nv >= 6
    # the Kinova and the xArm7 have defaults now (the frames 'Your own robot' uses)
    assert load_robot("kinova").end_effector_frame == "j2s6s200_end_effector"
    assert load_robot("xarm7").end_effector_frame == "link_eef"
