"""Tests of hic.sim.plant (and the spring of hic.sim.environment it integrates)."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic.exceptions import (
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.plant import Plant

PAPER_CONTROL_PERIOD = 1.0 / 500.0
"""The paper's sampling period, Section 4 [s]."""

PAPER_SUBSTEPS = 100
"""Integration steps per control period, Section 4."""

PAPER_STIFFNESS = 1.0e5
"""k_e = 100 N/mm of Section 4 [N/m]."""

LINK_LENGTHS = (0.35, 0.2)
"""l1, l2 of the paper's arm [m]."""

ENERGY_ATOL = 2e-3
"""Energy drift allowed over 0.2 s of semi-implicit Euler at 50 kHz [J]."""

ATOL = 1e-9
"""Tolerance of quantities that should be exact up to round-off."""

SWING_START = np.array([0.3, 0.5])
"""A configuration from which the unactuated arm swings [rad]."""


def planar_ik(position: np.ndarray) -> np.ndarray:
    """Closed-form elbow-up IK of the two-link arm, independent of the library."""
    l1, l2 = LINK_LENGTHS
    x, y = position[0], position[1]
    q2 = np.arccos((x * x + y * y - l1 * l1 - l2 * l2) / (2 * l1 * l2))
    q1 = np.arctan2(y, x) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
    return np.array([q1, q2])


def total_energy(model: pin.Model, q: np.ndarray, v: np.ndarray) -> float:
    data = model.createData()
    return pin.computeKineticEnergy(model, data, q, v) + pin.computePotentialEnergy(model, data, q)


def gravity_torque(model: pin.Model, q: np.ndarray) -> np.ndarray:
    return pin.rnea(model, model.createData(), q, np.zeros(model.nv), np.zeros(model.nv))


@pytest.fixture
def environment(paper_plane) -> SpringEnvironment:
    return SpringEnvironment(paper_plane, PAPER_STIFFNESS)


@pytest.fixture
def on_plane_point() -> np.ndarray:
    """A reachable point of 5x + y − 2 = 0 [m]."""
    return np.array([0.35, 0.25, 0.0])


def test_planar_ik_helper_reaches_its_target(planar_robot, on_plane_point):
    q = planar_ik(on_plane_point)
    np.testing.assert_allclose(planar_robot.frame_position(q), on_plane_point, atol=ATOL)


def test_free_swing_conserves_energy(planar_robot):
    plant = Plant(
        planar_robot,
        None,
        SWING_START,
        control_period=PAPER_CONTROL_PERIOD,
        substeps=PAPER_SUBSTEPS,
    )
    model = plant.robot.model
    initial = total_energy(model, SWING_START, np.zeros(2))
    for _ in range(100):  # 0.2 s
        state = plant.step(np.zeros(2))
        np.testing.assert_allclose(total_energy(model, state.q, state.v), initial, atol=ENERGY_ATOL)
    # The arm did swing: the check is not trivially satisfied at rest.
    assert np.linalg.norm(state.q - SWING_START) > 0.3
    assert pin.computeKineticEnergy(model, model.createData(), state.q, state.v) > 1.0
    np.testing.assert_allclose(state.time, 0.2, atol=ATOL)
    assert state.force_normal == 0.0
    assert not state.saturated


def test_bounce_on_the_spring_conserves_energy(planar_robot, environment, on_plane_point):
    normal = environment.surface.normal(on_plane_point)
    q0 = planar_ik(on_plane_point - 1e-3 * normal)
    jacobian = pin.computeFrameJacobian(
        planar_robot.model,
        planar_robot.model.createData(),
        q0,
        planar_robot.frame_id,
        pin.LOCAL_WORLD_ALIGNED,
    )[:2]
    v0 = np.linalg.solve(jacobian, 0.2 * normal[:2])  # 0.2 m/s towards the plane
    plant = Plant(planar_robot, environment, q0, v0)
    model = plant.robot.model

    def energy(state):
        spring = 0.5 * PAPER_STIFFNESS * state.penetration**2
        return total_energy(model, state.q, state.v) + spring

    initial = energy(plant.state)
    touched = False
    for _ in range(100):
        state = plant.step(np.zeros(2))
        touched = touched or state.force_normal > 0.0
        np.testing.assert_allclose(energy(state), initial, atol=ENERGY_ATOL)
    assert touched
    # It rebounded: the end effector now moves away from the plane.
    velocity = (
        pin.computeFrameJacobian(
            model, model.createData(), state.q, planar_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
        )[:3]
        @ state.v
    )
    assert velocity @ normal < 0.0


def test_gravity_compensation_holds_the_arm(planar_robot):
    tau = gravity_torque(planar_robot.model, SWING_START)
    plant = Plant(planar_robot, None, SWING_START)
    for _ in range(50):
        state = plant.step(tau)
    np.testing.assert_allclose(state.q, SWING_START, atol=ATOL)
    np.testing.assert_allclose(state.v, np.zeros(2), atol=ATOL)
    assert not state.saturated


def test_gravity_compensation_holds_the_ur5(ur5_robot):
    q0 = np.array([0.1, -1.0, 1.2, -0.5, 0.4, 0.3])
    plant = Plant(ur5_robot, None, q0, substeps=10)
    tau = gravity_torque(ur5_robot.model, q0)
    for _ in range(20):
        state = plant.step(tau)
    np.testing.assert_allclose(state.q, q0, atol=ATOL)
    np.testing.assert_allclose(state.v, np.zeros(6), atol=ATOL)


def test_contact_force_is_stiffness_times_penetration(planar_robot, environment, on_plane_point):
    normal = environment.surface.normal(on_plane_point)
    depth = 2e-3
    plant = Plant(planar_robot, environment, planar_ik(on_plane_point + depth * normal))
    state = plant.state
    np.testing.assert_allclose(state.position, on_plane_point + depth * normal, atol=ATOL)
    np.testing.assert_allclose(state.penetration, depth, atol=ATOL)
    np.testing.assert_allclose(state.force_normal, PAPER_STIFFNESS * depth, rtol=1e-9)
    np.testing.assert_allclose(
        state.contact_force, PAPER_STIFFNESS * depth * normal, rtol=1e-9, atol=ATOL
    )
    np.testing.assert_allclose(
        state.contact_force, np.array([5.0, 1.0, 0.0]) / np.sqrt(26.0) * 200.0, rtol=1e-9
    )


def test_no_force_out_of_contact(planar_robot, environment, on_plane_point):
    normal = environment.surface.normal(on_plane_point)
    plant = Plant(planar_robot, environment, planar_ik(on_plane_point - 2e-3 * normal))
    state = plant.state
    assert state.force_normal == 0.0
    assert state.penetration == 0.0
    np.testing.assert_array_equal(state.contact_force, np.zeros(3))


def test_contact_force_pushes_the_arm_out(planar_robot, environment, on_plane_point):
    """First step from rest: v = dt M⁻¹ (τ − g − Jᵀ f), with f on the environment.

    To first order in dt: RK4 (the default) also sees the force change within
    the 1 µs step, a relative O(dt ω²)... = 6e-8 from the formula, hence rtol 1e-6.
    """
    normal = environment.surface.normal(on_plane_point)
    q0 = planar_ik(on_plane_point + 2e-3 * normal)
    model = planar_robot.model
    period = 1e-6
    plant = Plant(planar_robot, environment, q0, control_period=period, substeps=1)
    force = plant.state.contact_force
    state = plant.step(gravity_torque(model, q0))
    data = model.createData()
    jacobian = pin.computeFrameJacobian(
        model, data, q0, planar_robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )
    mass = pin.crba(model, data, q0)
    mass = np.triu(mass) + np.triu(mass, 1).T
    expected = -period * np.linalg.solve(mass, jacobian[:3].T @ force)
    np.testing.assert_allclose(state.v, expected, rtol=1e-6, atol=1e-15)
    assert (jacobian[:3] @ state.v) @ normal < 0.0


def test_torques_above_the_limit_are_clipped(planar_robot):
    limits = np.array([45.0, 15.0])
    over = Plant(planar_robot, None, SWING_START)
    at_limit = Plant(planar_robot, None, SWING_START)
    saturated = over.step(np.array([100.0, -100.0]))
    clipped = at_limit.step(limits * np.array([1.0, -1.0]))
    assert saturated.saturated
    assert not clipped.saturated  # exactly at the limit is not saturation
    np.testing.assert_allclose(saturated.q, clipped.q, atol=0.0)
    np.testing.assert_allclose(saturated.v, clipped.v, atol=0.0)
    # One joint over its limit is enough; the flag clears on the next step.
    assert over.step(np.array([0.0, 15.5])).saturated
    assert not over.step(np.array([44.0, -14.0])).saturated


def test_custom_effort_limit(planar_robot):
    plant = Plant(planar_robot, None, SWING_START, effort_limit=1.0)
    np.testing.assert_allclose(plant.effort_limit, [1.0, 1.0], atol=0.0)
    assert plant.step(np.array([1.5, 0.0])).saturated
    over = Plant(planar_robot, None, SWING_START, effort_limit=1.0)
    at_limit = Plant(planar_robot, None, SWING_START, effort_limit=1.0)
    np.testing.assert_allclose(
        over.step(np.array([5.0, -5.0])).v, at_limit.step(np.array([1.0, -1.0])).v, atol=0.0
    )


def test_state_is_a_copy(planar_robot):
    plant = Plant(planar_robot, None, SWING_START)
    state = plant.state
    state.q[:] = 0.0
    np.testing.assert_allclose(plant.state.q, SWING_START, atol=0.0)


def test_wrong_tau_raises(planar_robot):
    plant = Plant(planar_robot, None, SWING_START)
    with pytest.raises(InvalidShape, match=r"^tau"):
        plant.step(np.zeros(3))
    with pytest.raises(NonFiniteInput, match=r"^tau"):
        plant.step(np.array([np.nan, 0.0]))


def test_invalid_plant_arguments_raise(planar_robot):
    with pytest.raises(InvalidShape, match=r"^q0"):
        Plant(planar_robot, None, np.zeros(3))
    with pytest.raises(InvalidShape, match=r"^v0"):
        Plant(planar_robot, None, np.zeros(2), np.zeros(3))
    with pytest.raises(InvalidParameter, match=r"^control_period"):
        Plant(planar_robot, None, np.zeros(2), control_period=0.0)
    for substeps in (0, 2.5):
        with pytest.raises(InvalidInput, match=r"^substeps"):
            Plant(planar_robot, None, np.zeros(2), substeps=substeps)


def test_spring_environment_rejects_bad_stiffness(paper_plane):
    with pytest.raises(InvalidParameter, match=r"^stiffness"):
        SpringEnvironment(paper_plane, 0.0)


def test_plant_effort_limit_is_validated(planar_robot):
    with pytest.raises(InvalidParameter, match=r"^effort_limit"):
        Plant(planar_robot, None, np.zeros(2), effort_limit=[1.0, -1.0])
    with pytest.raises(InvalidParameter, match=r"^effort_limit"):
        Plant(planar_robot, None, np.zeros(2), effort_limit=[1.0, 2.0, 3.0])


@pytest.mark.parametrize("substeps", ["a", 0, 2.5, True])
def test_substeps_must_be_a_whole_number(planar_robot, substeps):
    with pytest.raises(InvalidInput, match=r"^substeps"):
        Plant(planar_robot, None, np.zeros(2), substeps=substeps)


def test_environment_and_surface_types_are_checked(planar_robot, paper_plane):
    with pytest.raises(InvalidInput, match=r"^environment"):
        Plant(planar_robot, paper_plane, np.zeros(2))
    with pytest.raises(InvalidInput, match=r"^surface"):
        SpringEnvironment(None)


def test_state_does_not_alias_the_plant(planar_robot, paper_plane):
    q0 = np.array([-0.2, 1.2])  # tip at about (0.49, 0.16): inside the paper plane
    plant = Plant(planar_robot, SpringEnvironment(paper_plane), q0)
    state = plant.state
    assert state.force_normal > 0.0
    state.contact_force[:] = 0.0
    state.position[:] = 0.0
    np.testing.assert_array_equal(plant.state.contact_force != 0.0, [True, True, False])


def test_overflowing_numbers_are_parameter_errors(planar_robot):
    with pytest.raises(InvalidInput, match=r"^substeps"):
        Plant(planar_robot, None, np.zeros(2), substeps=float("inf"))
    with pytest.raises(InvalidInput, match=r"^robot"):
        Plant(None, None, np.zeros(2))
    with pytest.raises(InvalidParameter, match=r"^stiffness"):
        SpringEnvironment(Plane((1.0, 0.0, 0.0), 0.0), 10**400)


# ---------------------------------------------------------------- backend
def test_the_backend_is_chosen_and_explained(planar_robot):
    q0 = [0.1, 1.5]
    auto = Plant(planar_robot, None, q0)
    assert auto.backend == "native" and "compiled" in auto.backend_reason
    python = Plant(planar_robot, None, q0, backend="python")
    assert python.backend == "python" and "backend='python'" in python.backend_reason
    euler = Plant(planar_robot, None, q0, integrator="euler")
    assert euler.backend == "python" and "euler" in euler.backend_reason
    with pytest.raises(InvalidInput, match=r"^backend: .*RK4.*integrator 'euler'"):
        Plant(planar_robot, None, q0, integrator="euler", backend="native")
    with pytest.raises(InvalidInput, match=r"^backend: .*'auto', 'native', 'python'"):
        Plant(planar_robot, None, q0, backend="fast")


def test_the_backends_step_alike(planar_robot):
    plane = SpringEnvironment(Plane((1.0, 0.0, 0.0), -0.47))
    plants = [Plant(planar_robot, plane, [0.1, 1.5], backend=b) for b in ("native", "python")]
    for _ in range(20):
        native, python = (plant.step([2.0, 1.0]) for plant in plants)
        np.testing.assert_allclose(native.q, python.q, atol=ATOL)
        np.testing.assert_allclose(native.force_normal, python.force_normal, atol=ATOL)


def test_the_backend_follows_a_new_environment(planar_robot):
    from hic.model.surfaces import ImplicitSurface

    plant = Plant(planar_robot, None, [0.1, 1.5])
    assert plant.backend == "native"
    plant.environment = SpringEnvironment(ImplicitSurface(lambda x: x[0] - 0.5))
    assert plant.backend == "python" and "ImplicitSurface" in plant.backend_reason


@pytest.mark.parametrize(("compiled", "backend"), [(True, "native"), (False, "python")])
def test_compiled_is_deprecated_for_backend(planar_robot, compiled, backend):
    with pytest.warns(DeprecationWarning, match=f"backend='{backend}'"):
        plant = Plant(planar_robot, None, [0.1, 1.5], compiled=compiled)
    assert plant.backend == backend
    with pytest.raises(InvalidInput, match=r"^compiled"):
        Plant(planar_robot, None, [0.1, 1.5], compiled=compiled, backend="python")
