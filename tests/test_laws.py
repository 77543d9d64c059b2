"""Tests of hic.control.laws: the rotating-frame term −W_c Ṙ ẋ of both laws."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from hic.control.constraint_frame import compute_constraint_rotation
from hic.control.laws import DisturbanceObserverLaw, LawInputs, ModelBasedLaw
from hic.control.selection import compute_selection
from hic.model.robot import RobotModel

ATOL = 1e-9
"""Tolerance of the laws' forces [N]."""

CONTROL_PERIOD = 1.0 / 500.0
"""[s]"""


def law_inputs(robot: RobotModel, seed: int, in_contact: bool) -> LawInputs:
    """Random but consistent inputs of one control step of a spatial task."""
    rng = np.random.default_rng(seed)
    q = rng.uniform(-1.0, 1.0, robot.nq)
    v = rng.uniform(-0.5, 0.5, robot.nv)
    dynamics = robot.compute_task_dynamics(q, v)
    normal = rng.normal(size=3)
    normal /= np.linalg.norm(normal)
    rotation, _ = compute_constraint_rotation(normal, rng.normal(size=3))
    m = robot.task_dimension
    force_world = rng.normal(size=m)
    return LawInputs(
        dynamics=dynamics,
        rotation=rotation,
        selection=compute_selection(m, 2, in_contact),
        acceleration_desired_c=rng.normal(size=m),
        impedance_force_c=rng.normal(size=m),
        force_c=rotation @ force_world,
        force_world=force_world,
        frame_rate_velocity=np.zeros(m),
    )


@pytest.mark.parametrize("in_contact", [False, True])
def test_model_based_law_subtracts_w_c_times_the_frame_rate_velocity(ur5_robot, in_contact):
    """Eq. (14) with η_c = R η − W_c Ṙ ẋ: the term enters linearly, through W_c = R W Rᵀ."""
    inputs = law_inputs(ur5_robot, seed=1, in_contact=in_contact)
    frame_rate_velocity = np.array([0.3, -1.2, 2.5])
    law = ModelBasedLaw()
    law.setup(3, CONTROL_PERIOD)
    still = law.compute_task_force(inputs)
    rotating = law.compute_task_force(
        dataclasses.replace(inputs, frame_rate_velocity=frame_rate_velocity)
    )
    rotation = inputs.rotation
    inertia_c = rotation @ inputs.dynamics.inertia @ rotation.T
    np.testing.assert_allclose(rotating - still, -inertia_c @ frame_rate_velocity, atol=ATOL)
    # The fixed-frame force is Eq. (14) as printed.
    expected = (
        inertia_c @ (inputs.selection.position * inputs.acceleration_desired_c)
        + inputs.impedance_force_c
        + rotation @ inputs.dynamics.bias_force
        + inputs.force_c
    )
    np.testing.assert_allclose(still, expected, atol=ATOL)


def test_model_based_law_with_the_term_inverts_the_rotating_frame_dynamics(ur5_robot):
    """f = W ẍ + η in Σ^0 equals R-rotated W_c (r̈ − Ṙ ẋ) + R η with r̈ = R ẍ + Ṙ ẋ.

    The force for a command r̈ = S r̈_d + W_c⁻¹ (bracket) must produce exactly that r̈.
    """
    inputs = law_inputs(ur5_robot, seed=2, in_contact=False)
    rng = np.random.default_rng(3)
    rotation_rate = rng.normal(size=(3, 3))
    frame_rate_velocity = rotation_rate @ inputs.dynamics.velocity
    law = ModelBasedLaw()
    law.setup(3, CONTROL_PERIOD)
    task_force_c = law.compute_task_force(
        dataclasses.replace(inputs, frame_rate_velocity=frame_rate_velocity)
    )
    # The arm's response to f_c^c (world frame, contact force included): ẍ = W⁻¹ (f − η − f_ext).
    rotation, dynamics = inputs.rotation, inputs.dynamics
    acceleration_world = np.linalg.solve(
        dynamics.inertia,
        rotation.T @ task_force_c - dynamics.bias_force - inputs.force_world,
    )
    acceleration_c = rotation @ acceleration_world + frame_rate_velocity  # r̈ = R ẍ + Ṙ ẋ
    inertia_c = rotation @ dynamics.inertia @ rotation.T
    commanded = inputs.selection.position * inputs.acceleration_desired_c + np.linalg.solve(
        inertia_c, inputs.impedance_force_c
    )
    np.testing.assert_allclose(acceleration_c, commanded, atol=1e-8)


def test_dob_law_subtracts_the_nominal_w_c_times_the_frame_rate_velocity(ur5_robot):
    """Eq. (18): f_ref − Ŵ_c Ṙ ẋ, whatever the observer's estimate."""
    base = law_inputs(ur5_robot, seed=4, in_contact=True)
    frame_rate_velocity = np.array([-0.7, 0.1, 1.9])
    still_law, rotating_law = DisturbanceObserverLaw(), DisturbanceObserverLaw()
    for law in (still_law, rotating_law):
        law.setup(3, CONTROL_PERIOD)
    rng = np.random.default_rng(5)
    for _ in range(5):  # a few steps, so that the observer holds an estimate
        inputs = dataclasses.replace(base, impedance_force_c=rng.normal(size=3))
        still = still_law.compute_task_force(inputs)
        rotating = rotating_law.compute_task_force(
            dataclasses.replace(inputs, frame_rate_velocity=frame_rate_velocity)
        )
        rotation = inputs.rotation
        inertia_c = rotation @ inputs.dynamics.inertia @ rotation.T
        np.testing.assert_allclose(rotating - still, -inertia_c @ frame_rate_velocity, atol=ATOL)
        applied = rotation.T @ still  # the same applied force keeps the two observers equal
        still_law.record_applied(applied)
        rotating_law.record_applied(applied)
    assert np.abs(still_law.disturbance_estimate).max() > 0.0
    np.testing.assert_allclose(
        rotating_law.disturbance_estimate, still_law.disturbance_estimate, atol=0.0
    )
