"""The light-distal-link 3-link arm of ``robots/planar_3link`` (issue 20).

What the arm is for: on issue 20's path (3 cm above a floor at y = −0.20 m,
then 10 cm along +x pressing the floor) the inertia the floor meets,
W_nn = 1 / (n̂ᵀ W⁻¹ n̂), falls about 2.6× as the light third link tilts.
The path of the joints is the quasi-static one of the null-space posture
(:func:`_settle`), which ``examples/scheduled_gains_case.py`` follows in
closed loop to within 0.03 kg of W_nn.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import hic
from hic.control.stability import effective_normal_inertia
from hic.model.robot import RobotModel

ATOL = 1e-9
"""Exact kinematics and statics [m, N m]."""
GRAVITY = 9.81  # [m/s²]
LENGTHS = (0.40, 0.35, 0.20)  # [m]
MASSES = (3.0, 2.0, 0.4)  # [kg]
FLOOR_NORMAL = np.array([0.0, -1.0])  # n̂ of the floor y = −0.20 m, into it
START_POSE_TIP = np.array([0.60, -0.17])  # 3 cm above the floor [m]
START_GUESS = (0.60, -1.20, -1.06)  # [rad]
LINE = (np.array([0.60, -0.203]), np.array([0.70, -0.203]))  # 3 mm into the floor [m]


@pytest.fixture(scope="module")
def arm() -> RobotModel:
    return hic.load_robot("planar_3link")


def _normal_inertia(robot: RobotModel, q: np.ndarray) -> float:
    inertia = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
    return effective_normal_inertia(inertia, FLOOR_NORMAL)


def _settle(
    robot: RobotModel, target: np.ndarray, q: np.ndarray, posture: np.ndarray
) -> np.ndarray:
    """The configuration where the tip is at ``target`` and the posture PD is at rest.

    :class:`hic.NullSpacePosture` is at rest when ``Nᵀ M (q_0 − q) = 0``,
    i.e. ``q_0 − q`` in the range of ``M⁻¹ Jᵀ``; the iteration
    ``q += J⁺ (x − x(q)) + (I − J⁺ J)(q_0 − q)`` with the dynamically
    consistent ``J⁺ = M⁻¹ Jᵀ W`` converges to that point.
    """
    for _ in range(50):
        dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
        inverse = dynamics.mass_matrix_inv_jacobian_t @ dynamics.inertia
        error = target - dynamics.position[:2]
        q = q + inverse @ error + (np.eye(robot.nv) - inverse @ dynamics.jacobian) @ (posture - q)
    np.testing.assert_allclose(robot.frame_position(q)[:2], target, atol=ATOL)
    return q


def test_it_loads_by_name_as_a_three_joint_planar_arm(arm):
    assert "planar_3link" in hic.available_robots()
    assert (arm.nq, arm.nv, arm.task_dimension) == (3, 3, 2)
    assert arm.end_effector_frame == "ee"
    assert [arm.model.names[i] for i in range(1, 4)] == ["joint1", "joint2", "joint3"]
    np.testing.assert_allclose(arm.model.lowerPositionLimit, -3.14159, atol=ATOL)
    np.testing.assert_allclose(arm.model.upperPositionLimit, 3.14159, atol=ATOL)
    np.testing.assert_allclose(arm.model.damping, 0.0, atol=ATOL)


def test_effort_limits_are_60_30_10(arm):
    np.testing.assert_allclose(arm.effort_limit, [60.0, 30.0, 10.0], atol=ATOL)


def test_the_third_link_is_light(arm):
    masses = [arm.model.inertias[i].mass for i in range(1, 4)]
    np.testing.assert_allclose(masses, MASSES, atol=ATOL)
    assert masses[2] < masses[1] / 4


def test_the_tip_is_at_the_end_of_link_3(arm):
    np.testing.assert_allclose(arm.frame_position(np.zeros(3)), [sum(LENGTHS), 0, 0], atol=ATOL)
    q = np.array([math.pi / 2, -math.pi / 2, -math.pi / 2])  # up, right, down
    np.testing.assert_allclose(arm.frame_position(q), [0.35, 0.20, 0.0], atol=ATOL)


def test_gravity_pulls_along_minus_y(arm):
    np.testing.assert_allclose(arm.model.gravity.linear, [0.0, -GRAVITY, 0.0], atol=ATOL)
    l1, l2, l3 = LENGTHS
    m1, m2, m3 = MASSES
    # Stretched out along +x: holding it up takes a positive (counter-clockwise) τ1.
    holding = GRAVITY * (m1 * l1 / 2 + m2 * (l1 + l2 / 2) + m3 * (l1 + l2 + l3 / 2))
    gravity = arm.compute_task_dynamics(np.zeros(3), np.zeros(3)).nonlinear_effects
    np.testing.assert_allclose(gravity[0], holding, atol=ATOL)
    assert gravity[0] == pytest.approx(20.503, abs=1e-3)
    assert 0.0 < gravity[2] < gravity[1] < gravity[0]
    # Stretched out along −x it is the opposite sign; straight up it is none.
    left = arm.compute_task_dynamics(np.array([math.pi, 0.0, 0.0]), np.zeros(3))
    np.testing.assert_allclose(left.nonlinear_effects, -gravity, atol=1e-6)
    up = arm.compute_task_dynamics(np.array([math.pi / 2, 0.0, 0.0]), np.zeros(3))
    np.testing.assert_allclose(up.nonlinear_effects, 0.0, atol=1e-6)


def test_the_normal_inertia_falls_along_the_issue_path(arm):
    q_start = hic.solve_position_ik(arm, START_POSE_TIP, START_GUESS)
    assert math.degrees(q_start.sum()) == pytest.approx(-95.3, abs=0.1)  # link 3 about vertical
    start_pose = _normal_inertia(arm, q_start)
    q = q_start
    inertias = []
    for s in np.linspace(0.0, 1.0, 21):
        q = _settle(arm, (1.0 - s) * LINE[0] + s * LINE[1], q, q_start)
        inertias.append(_normal_inertia(arm, q))
    line_start, line_end = inertias[0], inertias[-1]
    assert 1.0 < start_pose < 1.5  # 1.14 kg
    assert 1.0 < line_start < 1.5  # 1.45 kg
    assert max(inertias) < 1.6  # 1.55 kg, with link 3 vertical
    assert 0.45 < line_end < 0.6  # 0.55 kg
    assert line_start / line_end > 2.5
    assert np.all(np.diff(inertias[4:]) < 0.0)  # falling once link 3 is past vertical
    # Hence B_fd designed at the start pose meets B_fd T / W_nn ≈ 0.6 ... 1.6.
    damping_force = hic.force_damping_for_ratio(1.0, 0.8, 1.0e5, start_pose)
    ratios = damping_force / 500.0 / np.array([line_start, line_end])
    np.testing.assert_allclose(ratios, [0.62, 1.62], atol=0.02)
