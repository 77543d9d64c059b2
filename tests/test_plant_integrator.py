"""The plant's semi-implicit Euler step, against a hand-written one.

The plant integrates ``substeps`` steps of semi-implicit (symplectic) Euler
per control period:

    v₁ = v₀ + dt · aba(q₀, v₀, τ − Jᵀ f(q₀))
    q₁ = integrate(q₀, dt · v₁)

i.e. the *new* velocity moves q. Explicit Euler (``q₁ = integrate(q₀, dt · v₀)``)
conserves energy almost as well at 100 substeps, so the energy tests of
``test_plant.py`` cannot tell the two apart; one step can, exactly.

These tests are about ``integrator="euler"`` (RK4 is the default and has its
own tests in ``test_plant_rk4.py``): :func:`semi_implicit_euler_plant` is the
one place that builds the plants here.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.model.robot import RobotModel
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import Plant

ATOL = 1e-12
"""One hand-written step against the plant's: the same arithmetic, round-off only."""

DT = 1e-3
"""A coarse step, so that explicit and semi-implicit Euler differ visibly [s]."""


def semi_implicit_euler_plant(robot: RobotModel, environment, q0, v0, substeps: int) -> Plant:
    """The plant integrating with semi-implicit Euler, ``substeps`` steps of DT."""
    return Plant(
        robot,
        environment,
        q0,
        v0,
        control_period=DT * substeps,
        substeps=substeps,
        integrator="euler",
        effort_limit=np.inf,
    )


def hand_semi_implicit_euler(robot, environment, q, v, tau, steps: int):
    """``steps`` semi-implicit Euler steps of DT, contact force at the current q."""
    model, data, frame = robot.model, robot.model.createData(), robot.frame_id
    for _ in range(steps):
        total = tau.copy()
        if environment is not None:
            pin.forwardKinematics(model, data, q)
            position = pin.updateFramePlacement(model, data, frame).translation
            force_normal, force = environment.contact_force(position)
            if force_normal > 0.0:
                jacobian = pin.computeFrameJacobian(model, data, q, frame, pin.LOCAL_WORLD_ALIGNED)
                total = tau - jacobian[:3].T @ force
        acceleration = pin.aba(model, data, q, v, total)
        v = v + DT * acceleration
        q = pin.integrate(model, q, DT * v)
    return q, v


@pytest.mark.parametrize("robot_fixture", ["planar_robot", "ur5_robot", "panda_robot"])
def test_one_substep_moves_q_with_the_new_velocity(robot_fixture, request):
    robot = request.getfixturevalue(robot_fixture)
    rng = np.random.default_rng(5)
    q0 = np.clip(
        rng.uniform(-1.0, 1.0, robot.nq),
        robot.model.lowerPositionLimit,
        robot.model.upperPositionLimit,
    )
    v0 = rng.uniform(-1.0, 1.0, robot.nv)
    tau = rng.uniform(-5.0, 5.0, robot.nv)
    plant = semi_implicit_euler_plant(robot, None, q0, v0, substeps=1)
    state = plant.step(tau)
    acceleration = pin.aba(robot.model, robot.model.createData(), q0, v0, tau)
    v1 = v0 + DT * acceleration
    q1 = pin.integrate(robot.model, q0, DT * v1)
    np.testing.assert_allclose(state.v, v1, atol=ATOL)
    np.testing.assert_allclose(state.q, q1, atol=ATOL)
    # Explicit Euler would be dt² |a| away, far outside the tolerance.
    explicit = pin.integrate(robot.model, q0, DT * v0)
    assert np.abs(explicit - q1).max() > 1e3 * ATOL
    np.testing.assert_allclose(state.time, DT, atol=ATOL)


def test_substeps_in_contact_follow_the_hand_written_loop(planar_robot, paper_plane):
    """Ten substeps while the tip presses 2 mm into the paper's plane (200 N), moving."""
    environment = SpringEnvironment(paper_plane, 1e5)
    point = np.array([0.35, 0.25, 0.0])
    normal = paper_plane.normal(point)
    # Closed-form elbow-up IK of the two-link arm (l1 = 0.35 m, l2 = 0.2 m).
    x, y = (point + 2e-3 * normal)[:2]
    q2 = np.arccos((x * x + y * y - 0.35**2 - 0.2**2) / (2 * 0.35 * 0.2))
    q1 = np.arctan2(y, x) - np.arctan2(0.2 * np.sin(q2), 0.35 + 0.2 * np.cos(q2))
    q0, v0 = np.array([q1, q2]), np.array([0.4, -0.3])
    tau = np.array([2.0, -1.0])
    plant = semi_implicit_euler_plant(planar_robot, environment, q0, v0, substeps=10)
    assert plant.state.force_normal > 150.0
    state = plant.step(tau)
    q_expected, v_expected = hand_semi_implicit_euler(planar_robot, environment, q0, v0, tau, 10)
    np.testing.assert_allclose(state.q, q_expected, atol=ATOL)
    np.testing.assert_allclose(state.v, v_expected, atol=ATOL)
    np.testing.assert_allclose(state.position, planar_robot.frame_position(q_expected), atol=ATOL)
