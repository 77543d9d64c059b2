"""The MuJoCo plant against hic's own plant, Pinocchio and the paper's bounds.

Cross-checks of an independent engine: MuJoCo's mass matrix and bias forces
against Pinocchio's, free fall against :class:`hic.Plant`, the static contact
λ = k_e δ on each surface, and closed-loop runs of the paper's study and of a
Panda scenario with :func:`hic.simulate` unchanged.
"""

from __future__ import annotations

import functools

import numpy as np
import pinocchio as pin
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="the MuJoCo plant needs mujoco (pip install 'hic[mujoco]')"
)

from hic.apps.scenarios import get_scenario, prepare_scenario, scenario_cases  # noqa: E402
from hic.apps.study import PAPER_SURFACE, Case, StudyConfig, paper_cases  # noqa: E402
from hic.control.controller import HybridImpedanceController  # noqa: E402
from hic.control.gains import ObserverParams  # noqa: E402
from hic.control.laws import make_law  # noqa: E402
from hic.control.posture import NullSpacePosture  # noqa: E402
from hic.exceptions import InvalidInput, InvalidParameter  # noqa: E402
from hic.logs.metrics import RunMetrics, compute_metrics  # noqa: E402
from hic.model.inverse_kinematics import solve_position_ik  # noqa: E402
from hic.model.loading import load_robot  # noqa: E402
from hic.model.robot import RobotModel  # noqa: E402
from hic.model.surfaces import Cylinder, ImplicitSurface, Plane, Sphere  # noqa: E402
from hic.sim.environment import SpringEnvironment  # noqa: E402
from hic.sim.loop import simulate  # noqa: E402
from hic.sim.mujoco_plant import MujocoPlant  # noqa: E402
from hic.sim.plant import Plant  # noqa: E402

DYNAMICS_ATOL = 1e-12
"""MuJoCo's M and bias forces vs Pinocchio's [kg m², N m] (seen: 4e-15, 3e-14)."""
FREE_FALL_ATOL = 1e-10
"""Joint angles of both plants after 0.5 s of free fall [rad] (seen: 1e-14)."""
STIFFNESS_RTOL = 1e-6
"""λ / δ against k_e at rest (seen: 1e-12)."""
PENETRATION_ATOL = 1e-12
"""MuJoCo's δ against hic's signed distance of the frame origin [m]."""
BOUNCE_FORCE_ATOL = 0.2
"""λ of both plants while the Panda bounces on a plane, peaks ~100 N [N] (seen: 0.06)."""
PEAK_FORCE_ATOL = 0.02
"""Peak λ of the paper's case 1, hic vs MuJoCo [N] (seen: 0.0015)."""
STEADY_ERROR_ATOL = 1e-3
"""Steady force error of the paper's case 1, hic vs MuJoCo [N] (seen: < 1e-7)."""
FRICTION_RATIO_RTOL = 0.02
"""Tangential over normal force while sliding against μ (seen: 1e-3)."""

PAPER_FORCE_ERROR_MAX_N = 0.1
PAPER_TANGENTIAL_ERROR_MAX_M = 2e-3
SCENARIO_FORCE_ERROR_MAX_N = 0.5
SCENARIO_TANGENTIAL_ERROR_MAX_M = 5e-3
CLOSED_LOOP_SUBSTEPS = 10
"""Plant substeps of the closed-loop runs: case 1's peak λ moves by 0.06 N from 100."""


def full_mass_matrix(plant: MujocoPlant) -> np.ndarray:
    model, data = plant.mj_model, plant.mj_data
    matrix = np.zeros((model.nv, model.nv))
    try:
        mujoco.mj_fullM(model, data, matrix)  # MuJoCo 4
    except TypeError:
        mujoco.mj_fullM(model, matrix, data.qM)  # MuJoCo 3
    return matrix


def pinocchio_mass_matrix(robot: RobotModel, q: np.ndarray) -> np.ndarray:
    data = robot.model.createData()
    upper = pin.crba(robot.model, data, q)
    return np.triu(upper) + np.triu(upper, 1).T


def hold_pressed(plant, robot: RobotModel, normal, force: float, ticks: int):
    """Compensate the dynamics, push ``force`` along n̂, damp the motion; the final state."""
    model, data = robot.model, robot.model.createData()
    state = plant.state
    for _ in range(ticks):
        pin.computeJointJacobians(model, data, state.q)
        jacobian = pin.getFrameJacobian(model, data, robot.frame_id, pin.LOCAL_WORLD_ALIGNED)[:3]
        nle = pin.nonLinearEffects(model, data, state.q, state.v)
        push = force * normal(state.position) - 20.0 * (jacobian @ state.v)
        state = plant.step(nle + jacobian.T @ push - 2.0 * state.v)
    return state


@pytest.fixture(scope="module")
def plane_contact_q(planar_robot):
    """A planar-arm configuration 2 mm in front of the paper's plane."""
    point = np.array([0.38, 0.1, 0.0])
    point -= PAPER_SURFACE.signed_distance(point) * PAPER_SURFACE.normal(point)
    target = point - 0.002 * PAPER_SURFACE.normal(point)
    return solve_position_ik(planar_robot, target[:2], [0.0, 1.5])


# ----------------------------------------------------------------- the model


@pytest.mark.parametrize("robot_name", ["planar_robot", "ur5_robot", "panda_robot"])
def test_mass_matrix_and_bias_forces_match_pinocchio(request, robot_name):
    robot = request.getfixturevalue(robot_name)
    rng = np.random.default_rng(7)
    plant = MujocoPlant(robot, None, np.zeros(robot.nq))
    model, data = plant.mj_model, plant.mj_data
    for _ in range(3):
        q, v = rng.uniform(-1.5, 1.5, robot.nq), rng.standard_normal(robot.nv)
        data.qpos[:], data.qvel[:] = q, v
        mujoco.mj_forward(model, data)
        np.testing.assert_allclose(
            full_mass_matrix(plant), pinocchio_mass_matrix(robot, q), atol=DYNAMICS_ATOL
        )
        pin_data = robot.model.createData()
        nle = pin.nonLinearEffects(robot.model, pin_data, q, v)
        np.testing.assert_allclose(data.qfrc_bias, nle, atol=DYNAMICS_ATOL * 100)
        np.testing.assert_allclose(
            data.geom_xpos[plant._tool_geom], robot.frame_position(q), atol=DYNAMICS_ATOL
        )


def test_the_panda_keeps_the_urdf_joint_damping(panda_robot):
    plant = MujocoPlant(panda_robot, None, np.zeros(7), np.ones(7))
    np.testing.assert_allclose(plant.mj_data.qfrc_passive, -0.003 * np.ones(7), atol=1e-15)
    assert plant.mj_model.nq == 7  # the fingers are welded, as in the Pinocchio model


def test_a_mass_scaled_true_robot_gets_pinocchio_inertias(planar_robot):
    heavy = planar_robot.with_mass_scale(1.7)
    q = np.array([0.3, 0.9])
    plant = MujocoPlant(heavy, None, q)
    assert plant.inertias_from_pinocchio
    assert not MujocoPlant(planar_robot, None, q).inertias_from_pinocchio
    np.testing.assert_allclose(
        full_mass_matrix(plant), pinocchio_mass_matrix(heavy, q), atol=DYNAMICS_ATOL
    )


def test_gravity_is_the_robot_models(planar_robot):
    plant = MujocoPlant(planar_robot, None, np.zeros(2))
    np.testing.assert_allclose(plant.mj_model.opt.gravity, [0.0, -9.81, 0.0])


@pytest.mark.parametrize("robot_name", ["planar_robot", "ur5_robot"])
def test_free_fall_matches_the_hic_plant(request, robot_name):
    robot = request.getfixturevalue(robot_name)
    q0 = np.full(robot.nq, 0.4)
    # MuJoCo's integrator is semi-implicit Euler: compare with hic's (not its default RK4).
    plants = [
        Plant(robot, None, q0, substeps=20, integrator="euler"),
        MujocoPlant(robot, None, q0, substeps=20),
    ]
    for _ in range(250):  # 0.5 s
        reference, mujoco_state = (plant.step(np.zeros(robot.nv)) for plant in plants)
        np.testing.assert_allclose(mujoco_state.q, reference.q, atol=FREE_FALL_ATOL)
    assert np.abs(reference.q - q0).max() > 1.0  # it really fell
    np.testing.assert_allclose(mujoco_state.v, reference.v, atol=100 * FREE_FALL_ATOL)
    np.testing.assert_allclose(mujoco_state.position, reference.position, atol=FREE_FALL_ATOL)


# --------------------------------------------------------------- the contact

STATIC_SURFACES = {
    "plane": (PAPER_SURFACE, (0.38, 0.1)),
    "sphere": (Sphere((0.5, 0.2, 0.0), 0.1), (0.5, 0.1)),
    "cylinder": (Cylinder((0.5, -0.2, 0.0), (0.0, 0.0, 1.0), 0.1), (0.5, -0.1)),
}


@pytest.mark.parametrize("name", sorted(STATIC_SURFACES))
def test_static_contact_force_is_stiffness_times_penetration(planar_robot, name):
    surface, near = STATIC_SURFACES[name]
    point = np.array([*near, 0.0])
    point -= surface.signed_distance(point) * surface.normal(point)
    q0 = solve_position_ik(planar_robot, (point - 0.002 * surface.normal(point))[:2], [0.0, 1.5])
    environment = SpringEnvironment(surface, 1.0e5)
    plant = MujocoPlant(planar_robot, environment, q0, substeps=10)
    assert plant.state.force_normal == 0.0  # 2 mm away
    state = hold_pressed(plant, planar_robot, surface.normal, 20.0, ticks=1500)
    assert state.penetration > 0.0
    assert state.force_normal / state.penetration == pytest.approx(1.0e5, rel=STIFFNESS_RTOL)
    assert state.force_normal == pytest.approx(20.0, rel=STIFFNESS_RTOL)
    assert state.penetration == pytest.approx(
        surface.signed_distance(state.position), abs=PENETRATION_ATOL
    )
    np.testing.assert_allclose(
        state.contact_force, state.force_normal * surface.normal(state.position), atol=1e-6
    )


def test_contact_mapping_is_exact_at_rest_whatever_the_tool_radius(planar_robot, plane_contact_q):
    environment = SpringEnvironment(PAPER_SURFACE, 3.0e4)
    for radius in (0.001, 0.05):
        plant = MujocoPlant(planar_robot, environment, plane_contact_q, tool_radius=radius)
        state = hold_pressed(plant, planar_robot, PAPER_SURFACE.normal, 15.0, ticks=1500)
        assert state.force_normal / state.penetration == pytest.approx(3.0e4, rel=STIFFNESS_RTOL)
        contact = plant.contact_model
        assert contact.solref[0] == pytest.approx(
            -3.0e4 * (1.0 - contact.impedance) * contact.inverse_weight
        )
        assert contact.virtual_mass < 1e-3  # kg


def test_a_bouncing_panda_feels_the_same_force_as_in_the_hic_plant(panda_robot):
    # Without the URDF's joint damping, which hic's plant ignores.
    model = pin.Model(panda_robot.model)
    model.damping[:] = 0.0
    robot = RobotModel(model, panda_robot.end_effector_frame, urdf_path=panda_robot.urdf_path)
    q0 = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])
    height = robot.frame_position(q0)[2]
    environment = SpringEnvironment(Plane((0.0, 0.0, -1.0), height - 2e-4), 1.0e5)
    plants = [cls(robot, environment, q0, substeps=100) for cls in (Plant, MujocoPlant)]
    forces = np.array(
        [[plant.step(np.zeros(7)).force_normal for plant in plants] for _ in range(100)]
    )
    assert forces[:, 0].max() > 50.0  # it bounces on the plane under gravity
    np.testing.assert_allclose(forces[:, 1], forces[:, 0], atol=BOUNCE_FORCE_ATOL)


def test_friction_limits_the_sliding_force(planar_robot, plane_contact_q):
    friction = 0.3
    plant = MujocoPlant(
        planar_robot,
        SpringEnvironment(PAPER_SURFACE),
        plane_contact_q,
        substeps=10,
        friction=friction,
    )
    assert plant.mj_model.pair_dim[0] == 3
    assert plant.mj_model.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC
    normal = PAPER_SURFACE.normal(np.zeros(3))
    tangent = np.array([-normal[1], normal[0], 0.0])
    state = hold_pressed(plant, planar_robot, PAPER_SURFACE.normal, 20.0, ticks=100)
    sliding = hold_pressed(  # pushes 10 N along the plane, more than μ λ = 6 N
        plant, planar_robot, lambda x: normal + 0.5 * tangent, 20.0, ticks=50
    )
    assert abs(sliding.position @ tangent - state.position @ tangent) > 0.005  # it slides
    ratio = abs(sliding.contact_force @ tangent) / sliding.force_normal
    assert ratio == pytest.approx(friction, rel=FRICTION_RATIO_RTOL)


def test_zero_friction_is_a_frictionless_point_contact(planar_robot, plane_contact_q):
    plant = MujocoPlant(planar_robot, SpringEnvironment(PAPER_SURFACE), plane_contact_q)
    assert plant.mj_model.pair_dim[0] == 1


def test_no_contact_force_in_free_space(planar_robot, plane_contact_q):
    plant = MujocoPlant(planar_robot, SpringEnvironment(PAPER_SURFACE), plane_contact_q)
    state = plant.step(np.zeros(2))
    assert (state.force_normal, state.penetration) == (0.0, 0.0)
    np.testing.assert_array_equal(state.contact_force, np.zeros(3))


# ---------------------------------------------------------- the interface


def test_torques_above_the_limit_are_clipped_and_reported(planar_robot):
    plant = MujocoPlant(planar_robot, None, np.zeros(2), substeps=5)
    state = plant.step([100.0, -1.0])
    assert state.saturated
    np.testing.assert_allclose(plant.mj_data.actuator_force, [45.0, -1.0])
    assert not plant.step([1.0, 1.0]).saturated
    limited = MujocoPlant(planar_robot, None, np.zeros(2), effort_limit=2.0)
    assert limited.step([3.0, 0.0]).saturated
    np.testing.assert_allclose(limited.mj_model.actuator_ctrlrange, [[-2.0, 2.0], [-2.0, 2.0]])


def test_state_is_a_copy_and_time_advances(planar_robot):
    plant = MujocoPlant(planar_robot, None, np.array([0.1, 0.2]), control_period=0.004)
    state = plant.state
    state.q[:] = 9.0
    assert plant.state.q[0] == pytest.approx(0.1)
    assert plant.step(np.zeros(2)).time == pytest.approx(0.004)
    assert plant.dt == pytest.approx(0.004 / 100)


def test_an_implicit_surface_is_rejected(planar_robot):
    surface = ImplicitSurface(lambda x: x[0] - 0.4)
    with pytest.raises(InvalidInput, match=r"environment.*Plane, Sphere or Cylinder"):
        MujocoPlant(planar_robot, SpringEnvironment(surface), np.zeros(2))


def test_invalid_arguments_raise(planar_robot):
    environment = SpringEnvironment(Sphere((0.5, 0.0, 0.0), 0.004))
    with pytest.raises(InvalidParameter, match="tool_radius"):
        MujocoPlant(planar_robot, environment, np.zeros(2))
    with pytest.raises(InvalidParameter, match="friction"):
        MujocoPlant(planar_robot, None, np.zeros(2), friction=-0.1)
    with pytest.raises(InvalidInput, match="integrator"):
        MujocoPlant(planar_robot, None, np.zeros(2), integrator="verlet")
    with pytest.raises(InvalidParameter, match="contact_impedance"):
        MujocoPlant(planar_robot, None, np.zeros(2), contact_impedance=1.0)
    with pytest.raises(InvalidInput, match="robot"):
        MujocoPlant(RobotModel(planar_robot.model, "ee", "xy"), None, np.zeros(2))
    with pytest.raises(InvalidInput, match="substeps"):
        MujocoPlant(planar_robot, None, np.zeros(2), substeps=0)


# -------------------------------------------------------------- closed loop


def run_paper_case(config: StudyConfig, case: Case, plant_class) -> RunMetrics:
    """hic.apps.study.run_case with the plant class as a parameter."""
    robot = load_robot("planar_2link")
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    q0 = solve_position_ik(robot, config.start, config.elbow_guess)
    law = make_law(case.law, ObserverParams(cutoff_hz=config.q_cutoff_hz))
    controller = HybridImpedanceController(
        nominal, PAPER_SURFACE, config.gains(), law, control_period=config.control_period
    )
    plant = plant_class(
        robot,
        SpringEnvironment(PAPER_SURFACE, config.environment_stiffness),
        q0,
        control_period=config.control_period,
        substeps=config.substeps,
    )
    return compute_metrics(simulate(controller, plant, config.trajectory(), config.duration_s))


PAPER_CONFIG = StudyConfig(substeps=CLOSED_LOOP_SUBSTEPS)


@pytest.fixture(scope="module")
def paper_metrics():
    cases = paper_cases(PAPER_CONFIG.mass_scale)[:2]
    metrics = {case.name: run_paper_case(PAPER_CONFIG, case, MujocoPlant) for case in cases}
    # The same integrator as MuJoCo's (semi-implicit Euler), not hic's default RK4.
    metrics["hic"] = run_paper_case(
        PAPER_CONFIG, cases[0], functools.partial(Plant, integrator="euler")
    )
    return metrics


@pytest.mark.parametrize("name", ["ideal-model-based", "dob-model-error"])
def test_paper_cases_1_and_2_meet_the_bounds_on_mujoco(paper_metrics, name):
    metrics = paper_metrics[name]
    assert metrics.first_contact_time_s is not None
    assert metrics.steady_force_error_n < PAPER_FORCE_ERROR_MAX_N
    assert metrics.contact_losses == 0
    assert metrics.max_tangential_error_contact_m < PAPER_TANGENTIAL_ERROR_MAX_M
    assert not metrics.saturated


def test_paper_case_1_agrees_with_the_hic_plant(paper_metrics):
    hic, mujoco_run = paper_metrics["hic"], paper_metrics["ideal-model-based"]
    assert mujoco_run.first_contact_time_s == pytest.approx(
        hic.first_contact_time_s, abs=PAPER_CONFIG.control_period / 2
    )
    assert mujoco_run.peak_force_n == pytest.approx(hic.peak_force_n, abs=PEAK_FORCE_ATOL)
    assert mujoco_run.steady_force_error_n == pytest.approx(
        hic.steady_force_error_n, abs=STEADY_ERROR_ATOL
    )


@pytest.mark.parametrize("law_index", [0, 1], ids=["model-based", "dob"])
def test_slow_panda_tilted_plane_meets_the_bounds_on_mujoco(law_index):
    prepared = prepare_scenario(get_scenario("panda_tilted_plane"))
    scenario, robot = prepared.scenario, prepared.robot
    case = scenario_cases(scenario)[law_index]
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    controller = HybridImpedanceController(
        nominal,
        scenario.surface,
        prepared.gains,
        make_law(case.law, ObserverParams(cutoff_hz=scenario.q_cutoff_hz)),
        posture=NullSpacePosture(nominal, prepared.q_start, scenario.posture),
    )
    plant = MujocoPlant(
        robot,
        SpringEnvironment(scenario.surface, scenario.environment_stiffness),
        prepared.q_start,
        control_period=controller.control_period,
        substeps=CLOSED_LOOP_SUBSTEPS,
    )
    log = simulate(controller, plant, prepared.trajectory, prepared.duration_s)
    metrics = compute_metrics(log, steady_interval_s=prepared.steady_interval_s)
    assert metrics.steady_force_error_n < SCENARIO_FORCE_ERROR_MAX_N
    assert metrics.contact_losses == 0
    assert metrics.max_tangential_error_contact_m < SCENARIO_TANGENTIAL_ERROR_MAX_M
    assert not metrics.saturated
