"""Coulomb friction on the surface, joint viscous friction, and contact under friction.

Plant checks against hand computations on the point-mass robot of
``robots/point_mass_xy`` (a sliding block: W = diag(1.5, 1) kg on the plane
y = 0), then closed-loop bounds with a stiff Coulomb law (slope 2000 N s/m):
no contact loss after first contact and a steady force error under 0.5 N for
μ up to 0.5, both laws, on the paper's arm and the Panda scenarios, in hic's
plant and in MuJoCo's; and the tangential error of the DOB when the
tangential rows feed back the normal force only. 20 substeps keep the file
short; docs/friction_notes.md has the 100-substep numbers.
"""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np
import pytest

import hic
import hic.logs
from hic.apps.scenarios import get_scenario, prepare_scenario, run_scenario, scenario_cases
from hic.apps.study import StudyConfig, paper_cases, run_case
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment, compute_friction_force
from hic.sim.plant import Plant

POINT_MASS_URDF = Path(__file__).parent.parent / "robots" / "point_mass_xy" / "point_mass_xy.urdf"
STIFF_SLOPE = 2000.0  # [N s/m]
SUBSTEPS = 20
ATOL_FORCE = 1e-9  # [N]
MAX_STEADY_ERROR_N = 0.5
MAX_TANGENTIAL_PLANAR_M = 2e-3
MAX_TANGENTIAL_SPATIAL_M = 5e-3


@pytest.fixture(scope="module")
def block() -> RobotModel:
    """The point mass: x carries 1.5 kg, y 1 kg; no gravity in the plane of motion."""
    return RobotModel.from_urdf(POINT_MASS_URDF, "ee", "xy", gravity=(0.0, 0.0, -9.81))


PRESS_N = 10.0  # λ [N]


def _block_plant(block: RobotModel, v0: tuple[float, float], mu: float) -> Plant:
    """The block on the plane y = 0 (normal +y), at the static δ of λ = 10 N."""
    stiffness = 1.0e5
    environment = SpringEnvironment(
        Plane((0.0, 1.0, 0.0), 0.0), stiffness, friction=mu, friction_slope=STIFF_SLOPE
    )
    q0 = np.array([0.0, PRESS_N / stiffness])  # δ = λ / k_e: no normal oscillation
    return Plant(block, environment, q0, v0, substeps=SUBSTEPS)


def test_friction_law_is_the_regularised_coulomb_law():
    normal = np.array([0.0, 0.0, 1.0])
    fast = compute_friction_force(10.0, normal, np.array([1.0, 0.0, 5.0]), 0.3, STIFF_SLOPE)
    np.testing.assert_allclose(fast, [-3.0, 0.0, 0.0], atol=ATOL_FORCE)  # μλ, v_n ignored
    slow = compute_friction_force(10.0, normal, np.array([0.0, 1e-3, 0.0]), 0.3, STIFF_SLOPE)
    np.testing.assert_allclose(slow, [0.0, -2.0, 0.0], atol=ATOL_FORCE)  # c v_t below μλ
    np.testing.assert_allclose(
        compute_friction_force(10.0, normal, np.zeros(3), 0.3, STIFF_SLOPE), 0.0
    )


def test_environment_is_frictionless_by_default_and_validates():
    environment = SpringEnvironment(Plane((0.0, 1.0, 0.0), 0.0))
    assert environment.friction == 0.0
    force = environment.contact_force(np.array([0.0, 1e-4, 0.0]), np.array([1.0, 0.0, 0.0]))
    np.testing.assert_allclose(force.vector, [0.0, 10.0, 0.0], atol=ATOL_FORCE)
    with pytest.raises(InvalidParameter, match="friction"):
        SpringEnvironment(Plane((0.0, 1.0, 0.0), 0.0), friction=-0.1)
    with pytest.raises(InvalidParameter, match="friction_slope"):
        SpringEnvironment(Plane((0.0, 1.0, 0.0), 0.0), friction=0.1, friction_slope=0.0)


def test_sliding_block_decelerates_at_mu_lambda(block):
    """Sliding at 1 m/s with λ = 10 N, μ = 0.3: 3 N against the motion, a = −3/1.5 m/s²."""
    plant = _block_plant(block, (1.0, 0.0), 0.3)
    state = plant.state
    # The force on the environment: λ n̂ plus the friction along the motion.
    np.testing.assert_allclose(state.contact_force, [3.0, 10.0, 0.0], atol=1e-6)
    for _ in range(50):  # 0.1 s
        state = plant.step([0.0, PRESS_N])
    np.testing.assert_allclose(state.v[0], 1.0 - 0.1 * 3.0 / 1.5, atol=1e-9)
    np.testing.assert_allclose(state.contact_force[0], 3.0, atol=1e-6)


def test_block_pushed_below_mu_lambda_sticks(block):
    """A 2 N push under μλ = 3 N: the regularised law creeps at 2 N / c and holds 2 N."""
    plant = _block_plant(block, (0.0, 0.0), 0.3)
    for _ in range(25):  # 50 ms ≫ the time constant m / c = 0.75 ms
        state = plant.step([2.0, PRESS_N])
    np.testing.assert_allclose(state.v[0], 2.0 / STIFF_SLOPE, rtol=1e-6)
    np.testing.assert_allclose(state.contact_force[0], 2.0, rtol=1e-6)


def test_block_pushed_above_mu_lambda_slides(block):
    plant = _block_plant(block, (0.0, 0.0), 0.3)
    for _ in range(50):
        state = plant.step([5.0, PRESS_N])
    # 2 N net on 1.5 kg once sliding (the start-up at slope c lasts 2 ms).
    assert abs(state.v[0] - 0.1 * 2.0 / 1.5) < 2e-3
    np.testing.assert_allclose(state.contact_force[0], 3.0, atol=1e-6)


@pytest.mark.parametrize("integrator", ["euler", "rk4"])
def test_joint_viscous_friction_decays_the_velocity(block, integrator):
    """τ_f = −D q̇ with D = 3 N s/m on 1.5 kg: v(t) = exp(−2 t), each step's factor exact."""
    plant = Plant(
        block,
        None,
        np.zeros(2),
        (1.0, 0.0),
        substeps=SUBSTEPS,
        integrator=integrator,
        joint_damping=[3.0, 0],
    )
    for _ in range(50):
        state = plant.step(np.zeros(2))
    z = -3.0 * plant.dt / 1.5
    # Semi-implicit Euler: 1 + z per step; RK4: its stability polynomial.
    factor = 1.0 + z if integrator == "euler" else 1.0 + z + z**2 / 2 + z**3 / 6 + z**4 / 24
    np.testing.assert_allclose(state.v[0], factor ** (50 * SUBSTEPS), rtol=1e-12)
    accuracy = 1e-3 if integrator == "euler" else 1e-12
    np.testing.assert_allclose(state.v[0], np.exp(-2.0 * 0.1), rtol=accuracy)


def test_joint_damping_from_the_urdf(panda_robot):
    q0 = np.array([0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398])  # within the limits
    plant = Plant(panda_robot, None, q0, joint_damping="urdf")
    np.testing.assert_allclose(plant.joint_damping, np.array(panda_robot.model.damping))
    assert Plant(panda_robot, None, q0).joint_damping is None
    with pytest.raises(InvalidInput, match="joint_damping"):
        Plant(panda_robot, None, q0, joint_damping="mujoco")


def test_controller_refuses_an_unknown_force_feedback(planar_robot, paper_plane):
    with pytest.raises(InvalidInput, match="tangential_force_feedback"):
        hic.HybridImpedanceController(
            planar_robot, paper_plane, tangential_force_feedback="tangential"
        )


def _check_contact(metrics: hic.logs.RunMetrics, what: str) -> None:
    assert metrics.first_contact_time_s is not None, what
    assert metrics.contact_losses == 0, what
    assert metrics.steady_force_error_n is not None
    assert metrics.steady_force_error_n < MAX_STEADY_ERROR_N, what


def _mujoco_or_skip(plant: str) -> None:
    if plant == "mujoco":
        pytest.importorskip("mujoco", reason="the MuJoCo cross-check needs the mujoco extra")


# hic's plant over the range of μ; MuJoCo at the largest μ only (time).
PLANT_FRICTION = [("hic", 0.1), ("hic", 0.3), ("hic", 0.5), ("mujoco", 0.5)]


@pytest.mark.parametrize(("plant", "mu"), PLANT_FRICTION)
def test_paper_arm_holds_contact_with_stiff_friction(plant, mu):
    _mujoco_or_skip(plant)
    config = StudyConfig(
        friction=mu, friction_slope=STIFF_SLOPE, substeps=SUBSTEPS, plant=plant, duration_s=2.7
    )
    for case in paper_cases()[:2]:
        _check_contact(run_case(config, case).metrics, f"{plant} {case.name} μ = {mu}")


@pytest.fixture(scope="module")
def prepared():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return {
            name: prepare_scenario(get_scenario(name))
            for name in ("panda_tilted_plane", "panda_sphere_circle", "panda_cylinder_arc")
        }


@pytest.mark.parametrize(("plant", "mu"), PLANT_FRICTION)
@pytest.mark.parametrize("name", ["panda_tilted_plane", "panda_sphere_circle"])
def test_panda_holds_contact_with_stiff_friction(prepared, name, mu, plant):
    _mujoco_or_skip(plant)
    scenario = prepared[name]
    duration = scenario.steady_interval_s[0] + 0.6  # 0.6 s of sliding under friction
    for case in scenario_cases(scenario.scenario):
        result = run_scenario(
            scenario,
            case,
            substeps=SUBSTEPS,
            duration_s=duration,
            plant=plant,
            friction=mu,
            friction_slope=STIFF_SLOPE,
        )
        _check_contact(result.metrics, f"{plant} {case.name} μ = {mu}")


CYLINDER_BREAKAWAY_S = 1.5
"""Time the cylinder tests cover after the sliding window starts [s]: the arm
breaks away from sticking within about 1.1 s of the start of its 5.5 s arc
(μ = 0.3–0.5), and the transient of λ there (−W_nt ë_t / α,
docs/friction_notes.md) is the largest error of the slide."""


@pytest.mark.parametrize("mode", ["measured", "normal_only"])
@pytest.mark.parametrize(
    ("plant", "mu"), [("hic", 0.3), ("hic", 0.5), ("mujoco", 0.3), ("mujoco", 0.5)]
)
def test_panda_cylinder_arc_holds_contact_through_breakaway(prepared, plant, mu, mode):
    """Stiff friction on the cylinder: the breakaway stays under the 0.5 N bound."""
    _mujoco_or_skip(plant)
    scenario = prepared["panda_cylinder_arc"]
    start, _ = scenario.steady_interval_s
    for case in scenario_cases(scenario.scenario):
        result = run_scenario(
            scenario,
            case,
            substeps=SUBSTEPS,
            duration_s=start + CYLINDER_BREAKAWAY_S,
            plant=plant,
            friction=mu,
            friction_slope=STIFF_SLOPE,
            tangential_force_feedback=mode,
        )
        what = f"{plant} {case.name} {mode} μ = {mu}"
        _check_contact(result.metrics, what)
        log = result.log
        window = log.time >= start
        # The breakaway is inside the window: the arm slides at its end.
        speed = np.linalg.norm(np.diff(log.position[window], axis=0), axis=1)
        assert speed[-50:].mean() / log.control_period > 0.02, what  # [m/s]


@pytest.mark.parametrize("plant", ["hic", "mujoco"])
def test_dob_rejects_friction_when_fed_the_normal_force(plant, prepared):
    """μ = 0.3: the DOB holds the path to 2 mm (planar) / 5 mm (spatial)."""
    _mujoco_or_skip(plant)
    config = StudyConfig(
        friction=0.3,
        substeps=SUBSTEPS,
        plant=plant,
        duration_s=2.7,
        tangential_force_feedback="normal_only",
    )
    dob = paper_cases()[1]
    metrics = run_case(config, dob).metrics
    _check_contact(metrics, f"{plant} paper DOB normal_only")
    assert metrics.max_tangential_error_contact_m < MAX_TANGENTIAL_PLANAR_M
    for name, scenario in prepared.items():
        case = scenario_cases(scenario.scenario)[1]
        result = run_scenario(
            scenario,
            case,
            substeps=SUBSTEPS,
            duration_s=scenario.steady_interval_s[0] + 0.6,
            plant=plant,
            friction=0.3,
            tangential_force_feedback="normal_only",
        )
        _check_contact(result.metrics, f"{plant} {name} DOB normal_only")
        assert result.metrics.max_tangential_error_contact_m < MAX_TANGENTIAL_SPATIAL_M, name
