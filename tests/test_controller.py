"""The controller's single step: shapes, laws, saturation and bad input."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.control.contact import ContactDetection
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains
from hic.control.laws import DisturbanceObserverLaw
from hic.control.reference import TaskReference
from hic.exceptions import (
    DegenerateSurface,
    InvalidGains,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
    NonFiniteResult,
    RedundancyWarning,
    SingularConfiguration,
)
from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane, Sphere
from hic.sim.plant import Plant

ATOL = 1e-9
PAPER_PLANE = Plane((5.0, 1.0, 0.0), -2.0)
Q_PLANAR = np.array([-0.6, 1.6])


def _hold(position, m=2, force_normal=0.0, rotation=None):
    return TaskReference(
        position=np.asarray(position, dtype=float),
        velocity=np.zeros(m),
        acceleration=np.zeros(m),
        force_normal=force_normal,
        rotation=rotation,
    )


@pytest.fixture
def planar():
    return load_robot("planar_2link")


@pytest.fixture
def controller(planar):
    return HybridImpedanceController(planar, PAPER_PLANE)


def test_zero_error_at_rest_gives_gravity_torque(planar, controller):
    position = planar.frame_position(Q_PLANAR)[:2]
    output = controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), _hold(position))
    gravity = pin.computeGeneralizedGravity(planar.model, planar.model.createData(), Q_PLANAR)
    np.testing.assert_allclose(output.tau, gravity, atol=ATOL)
    assert not output.in_contact
    np.testing.assert_allclose(output.selection.position, [1.0, 1.0])


@pytest.fixture
def paper_controller(planar):
    """The paper's bare sign test σ(λ > 0): these tests check Eq. (14), not detection."""
    return HybridImpedanceController(
        planar, PAPER_PLANE, contact_detection=ContactDetection.paper()
    )


def test_contact_switches_normal_row_to_force_control(planar, paper_controller):
    controller = paper_controller
    position = planar.frame_position(Q_PLANAR)[:2]
    normal = np.array([5.0, 1.0]) / np.sqrt(26.0)
    force = 20.0 * normal
    output = controller.compute(Q_PLANAR, np.zeros(2), force, _hold(position, force_normal=20.0))
    assert output.in_contact
    assert output.force_normal == pytest.approx(20.0)
    np.testing.assert_allclose(output.selection.position, [1.0, 0.0])
    np.testing.assert_allclose(output.selection.force, [0.0, 1.0])
    # λ = λ_d, no error: Eq. (14) is η_c + f^c, i.e. gravity plus the contact force.
    dynamics = output.dynamics
    expected = dynamics.jacobian.T @ (dynamics.bias_force + force)
    np.testing.assert_allclose(output.tau, expected, atol=ATOL)


def test_force_error_pushes_along_the_normal(planar, paper_controller):
    controller = paper_controller
    position = planar.frame_position(Q_PLANAR)[:2]
    normal = np.array([5.0, 1.0]) / np.sqrt(26.0)
    force = 10.0 * normal
    output = controller.compute(Q_PLANAR, np.zeros(2), force, _hold(position, force_normal=20.0))
    extra = output.task_force_c - output.rotation @ (output.dynamics.bias_force + force)
    # α (λ_d − λ) = 0.8 × 10 N on the normal row, nothing tangential.
    np.testing.assert_allclose(extra, [0.0, 8.0], atol=1e-9)


def test_saturation_clips_and_reports(planar):
    controller = HybridImpedanceController(planar, PAPER_PLANE, effort_limit=1.0)
    position = planar.frame_position(Q_PLANAR)[:2]
    output = controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), _hold(position))
    assert output.saturated
    assert np.all(np.abs(output.tau) <= 1.0)
    assert np.max(np.abs(output.tau_unsaturated)) > 1.0


def test_ur5_translational_task_cancels_task_acceleration():
    robot = load_robot("ur5", "xyz")
    q = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])
    surface = Plane((0.0, 0.0, -1.0), -0.05)  # a table at z = 0.05 m below the arm
    with pytest.warns(RedundancyWarning, match="null-space"):
        controller = HybridImpedanceController(robot, surface)
    position = robot.frame_position(q)
    output = controller.compute(q, np.zeros(6), np.zeros(3), _hold(position, m=3))
    assert output.tau.shape == (6,)
    data = robot.model.createData()
    ddq = pin.aba(robot.model, data, q, np.zeros(6), output.tau)
    np.testing.assert_allclose(output.dynamics.jacobian @ ddq, 0.0, atol=1e-8)
    assert abs(np.linalg.det(output.rotation) - 1.0) < 1e-12


def test_ur5_pose_task_holds_with_gravity_torque():
    robot = load_robot("ur5", "pose")
    q = np.array([0.3, -1.2, 1.5, -1.8, -1.5, 0.2])
    controller = HybridImpedanceController(robot, Plane((0.0, 0.0, -1.0), -0.05))
    placement = robot.frame_placement(q)
    reference = _hold(placement.translation, m=6, rotation=placement.rotation)
    output = controller.compute(q, np.zeros(6), np.zeros(3), reference)
    gravity = pin.computeGeneralizedGravity(robot.model, robot.model.createData(), q)
    np.testing.assert_allclose(output.tau, gravity, atol=1e-8)
    assert output.rotation.shape == (6, 6)


def test_dob_estimate_converges_to_the_true_disturbance(planar):
    """At rest, Eq. (17) gives f_dist = η: the estimate converges to the true η."""
    nominal = planar.with_mass_scale(0.5)
    controller = HybridImpedanceController(nominal, PAPER_PLANE, law=DisturbanceObserverLaw())
    plant = Plant(planar, None, Q_PLANAR)
    position = planar.frame_position(Q_PLANAR)[:2]
    for _ in range(500):
        state = plant.state
        output = controller.compute(state.q, state.v, np.zeros(2), _hold(position))
        plant.step(output.tau)
    true_eta = planar.compute_task_dynamics(plant.state.q, plant.state.v).bias_force
    np.testing.assert_allclose(output.disturbance_estimate, true_eta, atol=1e-4)
    np.testing.assert_allclose(output.error_world, 0.0, atol=1e-6)


@pytest.mark.parametrize("backend", ["native", "python"])
def test_reset_clears_dob_state(planar, backend):
    controller = HybridImpedanceController(planar, PAPER_PLANE, law="dob", backend=backend)
    position = planar.frame_position(Q_PLANAR)[:2]
    for scale in (0.0, 1.0):
        controller.compute(Q_PLANAR, scale * np.ones(2), np.zeros(2), _hold(position))
    assert np.any(controller.state.disturbance_estimate != 0.0)
    assert controller.state.tangent is not None
    controller.reset()
    np.testing.assert_array_equal(controller.state.disturbance_estimate, 0.0)
    assert controller.state.tangent is None


@pytest.mark.parametrize(
    ("q", "v", "force", "error", "argument"),
    [
        (np.zeros(3), np.zeros(2), np.zeros(2), InvalidShape, "q"),
        (Q_PLANAR, np.zeros((2, 1)), np.zeros(2), InvalidShape, "v"),
        (Q_PLANAR, np.zeros(2), np.zeros(3), InvalidShape, "force"),
        (np.array([np.nan, 0.0]), np.zeros(2), np.zeros(2), NonFiniteInput, "q"),
        (Q_PLANAR, np.array([0.0, np.inf]), np.zeros(2), NonFiniteInput, "v"),
        (Q_PLANAR, np.zeros(2), np.array([np.nan, 0.0]), NonFiniteInput, "force"),
        (Q_PLANAR, np.zeros(2), "heavy", InvalidShape, "force"),
    ],
)
def test_bad_measurements_raise_named_errors(controller, q, v, force, error, argument):
    with pytest.raises(error, match=rf"^{argument}:"):
        controller.compute(q, v, force, _hold([0.3, 0.1]))


@pytest.mark.parametrize(
    ("reference", "argument"),
    [
        (_hold([0.3, 0.1, 0.0]), "reference.position"),
        (TaskReference(np.zeros(2), np.zeros(3), np.zeros(2)), "reference.velocity"),
        (TaskReference(np.zeros(2), np.zeros(2), np.full(2, np.nan)), "reference.acceleration"),
        (_hold([0.3, 0.1], force_normal=float("nan")), "reference.force_normal"),
    ],
)
def test_bad_reference_raises_named_errors(controller, reference, argument):
    with pytest.raises(InvalidInput, match=argument):
        controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), reference)


def test_pose_task_needs_a_desired_rotation():
    robot = load_robot("ur5", "pose")
    controller = HybridImpedanceController(robot, Plane((0.0, 0.0, -1.0), -0.05))
    with pytest.raises(InvalidInput, match=r"reference\.rotation"):
        controller.compute(np.zeros(6), np.zeros(6), np.zeros(3), _hold(np.zeros(3), m=6))


def test_bad_construction_arguments(planar):
    with pytest.raises(InvalidParameter, match="effort_limit"):
        HybridImpedanceController(planar, PAPER_PLANE, effort_limit=[45.0, 0.0])
    with pytest.raises(InvalidParameter, match="effort_limit"):
        HybridImpedanceController(planar, PAPER_PLANE, effort_limit=[1.0, 2.0, 3.0])
    with pytest.raises(InvalidInput, match="law"):
        HybridImpedanceController(planar, PAPER_PLANE, law="pid")
    with pytest.raises(InvalidParameter, match="control_period"):
        HybridImpedanceController(planar, PAPER_PLANE, control_period=0.0)
    with pytest.raises(InvalidGains, match="stiffness"):
        HybridImpedanceController(planar, PAPER_PLANE, ImpedanceGains(stiffness=(1.0, 2.0, 3.0)))
    with pytest.raises(InvalidGains, match="cutoff_hz"):
        HybridImpedanceController(planar, PAPER_PLANE, law="dob", control_period=1e-2)


@pytest.mark.parametrize("backend", ["native", "python"])
def test_zero_surface_gradient_raises_before_torque(planar, backend):
    position = planar.frame_position(Q_PLANAR)
    controller = HybridImpedanceController(
        planar, Sphere(position, 0.1), law="dob", backend=backend
    )
    with pytest.raises(DegenerateSurface, match="gradient"):
        controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), _hold(position[:2]))
    # The failed call left the observer untouched.
    np.testing.assert_array_equal(controller.state.disturbance_estimate, 0.0)


def test_non_finite_desired_rotation_is_named():
    robot = load_robot("ur5", "pose")
    controller = HybridImpedanceController(robot, Plane((0.0, 0.0, -1.0), -0.05))
    rotation = np.eye(3)
    rotation[1, 1] = np.nan
    with pytest.raises(NonFiniteInput, match=r"^reference\.rotation"):
        controller.compute(
            np.zeros(6), np.zeros(6), np.zeros(3), _hold(np.zeros(3), m=6, rotation=rotation)
        )


def test_step_does_not_keep_references_to_caller_arrays(planar, controller):
    q = Q_PLANAR.copy()
    output = controller.compute(q, np.zeros(2), np.zeros(2), _hold([0.3, 0.1]))
    q[0] = 100.0
    np.testing.assert_array_equal(output.dynamics.q, Q_PLANAR)


def test_exactly_singular_pose_raises_when_the_cap_is_off(planar):
    """Stretched arm: J is singular; without the cap W of Eq. (9) does not exist."""
    robot = RobotModel(
        planar.model, "ee", "xy", max_task_inertia=np.inf, urdf_path=planar.urdf_path
    )
    controller = HybridImpedanceController(robot, Plane((5.0, 1.0, 0.0), -2.0))
    with pytest.raises(SingularConfiguration, match="singular"):
        controller.compute(np.zeros(2), np.zeros(2), np.zeros(2), _hold([0.5, 0.0]))


def test_exactly_singular_pose_gives_a_finite_torque_with_the_cap(planar, controller):
    output = controller.compute(np.zeros(2), np.zeros(2), np.zeros(2), _hold([0.5, 0.0]))
    assert output.dynamics.inertia_regularized
    assert np.isfinite(output.tau).all()
    assert np.linalg.eigvalsh(output.dynamics.inertia).max() <= planar.max_task_inertia * (
        1 + 1e-12
    )


def test_non_rotation_desired_orientation_is_rejected():
    robot = load_robot("ur5", "pose")
    controller = HybridImpedanceController(robot, Plane((0.0, 0.0, -1.0), -0.05))
    for matrix in (np.zeros((3, 3)), -np.eye(3), 2.0 * np.eye(3)):
        reference = _hold(np.zeros(3), m=6, rotation=matrix)
        with pytest.raises(InvalidInput, match=r"^reference\.rotation"):
            controller.compute(np.zeros(6), np.zeros(6), np.zeros(3), reference)


@pytest.mark.filterwarnings("ignore:overflow encountered:RuntimeWarning")
@pytest.mark.parametrize("backend", ["native", "python"])
@pytest.mark.parametrize("law", ["model_based", "dob"])
def test_overflow_raises_and_leaves_the_law_state_untouched(planar, law, backend):
    controller = HybridImpedanceController(planar, PAPER_PLANE, law=law, backend=backend)
    position = planar.frame_position(Q_PLANAR)[:2]
    for _ in range(3):
        controller.compute(Q_PLANAR, np.full(2, 0.1), np.zeros(2), _hold(position))
    before = controller.state
    moving = TaskReference(position, np.array([-0.1, 0.5]), np.zeros(2))  # would flip t̂
    with pytest.raises(NonFiniteResult, match="not finite"):
        controller.compute(Q_PLANAR, np.full(2, 1e306), np.zeros(2), moving)
    after = controller.state
    np.testing.assert_array_equal(after.tangent, before.tangent)
    if before.disturbance_estimate is None:
        assert after.disturbance_estimate is None
    else:
        np.testing.assert_array_equal(after.disturbance_estimate, before.disturbance_estimate)


@pytest.mark.parametrize(
    ("kwargs", "argument"),
    [
        ({"robot": None}, "robot"),
        ({"surface": "plane"}, "surface"),
        ({"gains": {"alpha": 0.8}}, "gains"),
    ],
)
def test_wrong_argument_types_are_named(planar, kwargs, argument):
    arguments = {"robot": planar, "surface": PAPER_PLANE, **kwargs}
    with pytest.raises(InvalidInput, match=rf"^{argument}:"):
        HybridImpedanceController(**arguments)


def test_reference_of_the_wrong_type_is_named(controller):
    with pytest.raises(InvalidInput, match=r"^reference:"):
        controller.compute(Q_PLANAR, np.zeros(2), np.zeros(2), {"position": [0.3, 0.1]})


def test_complex_joint_state_is_rejected(controller):
    with pytest.raises(InvalidInput, match=r"^q:.*real"):
        controller.compute(Q_PLANAR + 1j, np.zeros(2), np.zeros(2), _hold([0.3, 0.1]))


@pytest.mark.parametrize(
    ("rotation", "error"),
    [("abc", InvalidShape), ([[1.0, 0.0], [0.0]], InvalidShape), (np.eye(3) + 0j, InvalidInput)],
)
def test_unusable_desired_rotations_raise_hic_errors(rotation, error):
    robot = load_robot("ur5", "pose")
    controller = HybridImpedanceController(robot, Plane((0.0, 0.0, -1.0), -0.05))
    reference = TaskReference(np.zeros(3), np.zeros(6), np.zeros(6), rotation=rotation)
    with pytest.raises(error, match=r"^reference\.rotation"):
        controller.compute(np.zeros(6), np.zeros(6), np.zeros(3), reference)


@pytest.mark.parametrize("q", [["1", "2"], [True, False]])
def test_strings_and_bools_are_not_joint_angles(controller, q):
    with pytest.raises(InvalidShape, match=r"^q:"):
        controller.compute(q, np.zeros(2), np.zeros(2), _hold([0.3, 0.1]))
