"""examples/mujoco_scene.py, short: hic embedded in a MuJoCo scene, through MuJoCo's API.

Each run goes through the touchdown and the first 0.6 s of the line (the
breakaway from sticking included, about 2 cm of path). Both laws, both
robot sources: the scene's MJCF, and example-robot-data's URDF with the
scene's base, tool and armature and 0.8× the masses. The model-based law
cannot hold 10 N on that model (it has no integral action: the gravity error
presses on the table); its offset is checked against the prediction
J̄ᵀ Δg / α, and the same law on the URDF with the true masses against 10 N.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import hic

mujoco = pytest.importorskip(
    "mujoco", reason="the example needs mujoco (pip install 'hic[mujoco]')"
)

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "mujoco_scene.py"
DURATION = 2.6  # [s]: contact at about 1.6 s, the path from 2.0 s
FORCE_ATOL = 0.5  # λ on the path against λ_d = 10 N [N]
DYNAMICS_ATOL = 1e-10  # M, h, J of from_mjcf against MuJoCo's


def _load_example():
    spec = importlib.util.spec_from_file_location("mujoco_scene", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    sys.modules["mujoco_scene"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


scene_example = _load_example()


@pytest.fixture(scope="module")
def setups():
    """Both robot sources, with their identified tools (once: 2.4 s of simulation each)."""
    return {s: scene_example.make_setup(s, scene_example.Scene()) for s in ("mjcf", "urdf")}


def _full_mass(model, data) -> np.ndarray:
    mass = np.zeros((model.nv, model.nv))
    if hasattr(data, "qM"):  # MuJoCo 3
        mujoco.mj_fullM(model, mass, data.qM)
    else:  # MuJoCo 4
        mujoco.mj_fullM(model, data, mass)
    return mass


def test_the_robot_from_the_scene_matches_mujoco():
    scene = scene_example.Scene()
    robot = hic.RobotModel.from_mjcf(
        scene_example.SCENE, "pad_tcp", "pose", root_body="panda_link0", mujoco_model=scene.model
    )
    order = scene_example.mujoco_joint_order(robot, scene.model)
    model, data = scene.model, scene.data
    rng = np.random.default_rng(7)
    for _ in range(4):
        q = rng.uniform(robot.model.lowerPositionLimit, robot.model.upperPositionLimit)
        v = rng.standard_normal(robot.nv)
        data.qpos[order.qpos], data.qvel[order.dof] = q, v
        mujoco.mj_forward(model, data)
        mass = _full_mass(model, data)
        jac_p, jac_r = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        mujoco.mj_jacSite(model, data, jac_p, jac_r, scene.tcp)
        pin_data = robot.model.createData()
        upper = pin.crba(robot.model, pin_data, q)
        jacobian = pin.computeFrameJacobian(
            robot.model, pin_data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
        )
        cells = np.ix_(order.dof, order.dof)
        np.testing.assert_allclose(
            np.triu(upper) + np.triu(upper, 1).T, mass[cells], atol=DYNAMICS_ATOL
        )
        np.testing.assert_allclose(
            pin.nonLinearEffects(robot.model, pin_data, q, v),
            data.qfrc_bias[order.dof],
            atol=DYNAMICS_ATOL,
        )
        np.testing.assert_allclose(jacobian[:3], jac_p[:, order.dof], atol=DYNAMICS_ATOL)
        np.testing.assert_allclose(jacobian[3:], jac_r[:, order.dof], atol=DYNAMICS_ATOL)
    np.testing.assert_allclose(robot.effort_limit, [87.0] * 4 + [12.0] * 3, rtol=1e-12)
    np.testing.assert_allclose(robot.model.armature, model.dof_armature[order.dof], rtol=1e-15)


@pytest.mark.parametrize("source", ["mjcf", "urdf"])
def test_the_tool_and_the_bias_are_identified(setups, source):
    tool = setups[source].tool
    assert tool.mass == pytest.approx(0.030, abs=0.001)  # the pad and its holder [kg]
    np.testing.assert_allclose(tool.bias, scene_example.SENSOR_BIAS, atol=0.01)


@pytest.mark.parametrize("source", ["mjcf", "urdf"])
def test_the_robot_is_where_the_scene_has_it(setups, source):
    scene = scene_example.Scene()
    setup = setups[source]
    q = scene.data.qpos[setup.order.qpos]
    placement = setup.robot.frame_placement(q)
    np.testing.assert_allclose(placement.translation, scene.data.site_xpos[scene.tcp], atol=1e-12)
    np.testing.assert_allclose(
        placement.rotation, scene.data.site_xmat[scene.tcp].reshape(3, 3), atol=1e-12
    )


@pytest.mark.parametrize("path", ["line", "circle"])
def test_the_path_starts_where_the_arm_is(setups, path):
    scene = scene_example.Scene()
    setup = setups["mjcf"]
    q = scene.data.qpos[setup.order.qpos].copy()
    trajectory, _ = scene_example.make_trajectory(path, setup.robot, q)
    start, here = trajectory.sample(0.0), setup.robot.frame_placement(q)
    np.testing.assert_allclose(start.position, here.translation, atol=1e-12)
    np.testing.assert_allclose(start.rotation, here.rotation, atol=1e-12)
    np.testing.assert_allclose(start.velocity, 0.0, atol=1e-12)


def _check_on_path(result):
    assert result.first_contact_s is not None and result.first_contact_s < 2.0
    assert result.contact_losses == 0
    assert result.watchdog_events == 0
    assert not result.saturated


@pytest.mark.parametrize(
    ("law", "source"), [("dob", "mjcf"), ("model_based", "mjcf"), ("dob", "urdf")]
)
def test_both_laws_hold_10_newtons_on_the_path(setups, law, source):
    result, _ = scene_example.run(law, source, "line", DURATION, setups)
    _check_on_path(result)
    assert abs(result.force_mean_n - scene_example.FORCE) <= FORCE_ATOL
    assert result.force_max_error_n <= FORCE_ATOL
    assert abs(result.sensed_mean_n - result.force_mean_n) <= 0.05  # the sensor, compensated


def test_the_model_based_law_on_the_erroneous_urdf_presses_its_gravity_error(setups):
    """Eq. (14) has no integral action: λ − λ_d = (J̄ᵀ Δg)_n / α on the 0.8× model."""
    result, log = scene_example.run("model_based", "urdf", "line", DURATION, setups)
    _check_on_path(result)
    nominal = setups["urdf"].robot
    true = nominal.with_mass_scale(1.0 / scene_example.MASS_SCALE)
    on_path = log.time >= scene_example.PATH_START
    q = log.q[on_path][-1]
    model, data = nominal.model, nominal.model.createData()
    gravity_error = pin.computeGeneralizedGravity(
        true.model, true.model.createData(), q
    ) - pin.computeGeneralizedGravity(model, data, q)
    mass = pin.crba(model, data, q)
    mass = np.triu(mass) + np.triu(mass, 1).T
    jacobian = pin.computeFrameJacobian(model, data, q, nominal.frame_id, pin.LOCAL_WORLD_ALIGNED)
    inverse = np.linalg.solve(mass, jacobian.T)
    task_error = np.linalg.solve(jacobian @ inverse, inverse.T @ gravity_error)
    predicted = scene_example.FORCE + task_error[2] / 0.8  # the residual weight presses, α = 0.8
    assert result.force_mean_n == pytest.approx(predicted, abs=0.5)
    assert result.force_mean_n > 25.0


def test_the_model_based_law_on_the_urdf_with_the_true_masses_holds_10_newtons():
    setup = scene_example.make_setup("urdf", scene_example.Scene(), mass_scale=1.0)
    result, _ = scene_example.run("model_based", "urdf", "line", DURATION, {"urdf": setup})
    _check_on_path(result)
    assert result.force_max_error_n <= FORCE_ATOL


def test_the_command_line_writes_the_table_figure_and_json(tmp_path):
    pytest.importorskip("matplotlib")
    command = [
        sys.executable,
        str(EXAMPLE),
        *("--law", "dob", "--source", "mjcf", "--path", "circle", "--duration", "2.3"),
        *("--plot", str(tmp_path / "scene.png"), "--json", str(tmp_path / "scene.json")),
    ]
    result = subprocess.run(command, capture_output=True, text=True, check=False, timeout=300)
    assert result.returncode == 0, result.stderr
    assert "| dob | mjcf | circle |" in result.stdout
    assert (tmp_path / "scene.png").stat().st_size > 10_000
    assert '"contact_losses": 0' in (tmp_path / "scene.json").read_text()
