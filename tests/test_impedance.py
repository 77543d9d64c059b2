"""Tests of hic.control.impedance (Eqs. (10), (12), (13)) and the laws' force formulas.

Eq. (14) is ``hic.control.laws.model_based.compute_model_based_force``; Eqs. (16) and
(18) are in ``hic.control.laws.disturbance_observer``.
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from hic.control.impedance import (
    compute_command_acceleration,
    compute_damping,
    compute_impedance_force,
    compute_impedance_residual,
    compute_position_error,
    compute_task_error,
)
from hic.control.laws.disturbance_observer import compute_disturbance, compute_dob_reference_force
from hic.control.laws.model_based import compute_model_based_force
from hic.control.selection import compute_selection
from hic.exceptions import InvalidInput
from hic.model.task_space import TaskAxes

ATOL = 1e-12
"""Tolerance of hand-computed values."""

RESIDUAL_ATOL = 1e-9
"""Tolerance of identities that solve with a random inertia."""

SETTINGS = settings(max_examples=100, deadline=None, derandomize=True, database=None)

ROOT26 = np.sqrt(26.0)

# A small planar case (m = 2, in contact, normal row 1) and its bracket of Eq. (12):
#   B_d (S ṙ_d − ṙ) = (40 * 0.1, 100 * 0.05) = (4, 5)
#   K_d S (r_d − r)  = (400 * 0.01, 0)        = (4, 0)
#   α (S̃ f_d − f)    = (0, 0.8 * (20 − 25))    = (0, −4)
PLANAR = {
    "damping": np.array([40.0, 100.0]),
    "stiffness": np.array([400.0, 400.0]),
    "alpha": 0.8,
    "selection": compute_selection(2, 1, in_contact=True),
    "velocity_desired": np.array([0.2, 0.1]),
    "velocity": np.array([0.1, -0.05]),
    "position_error": np.array([0.01, 0.5]),
    "force_desired": np.array([0.0, 20.0]),
    "force": np.array([0.0, 25.0]),
}
PLANAR_BRACKET = np.array([8.0, 1.0])
PLANAR_INERTIA = np.array([[2.0, 0.5], [0.5, 1.0]])
PLANAR_ACCELERATION_DESIRED = np.array([1.0, 3.0])

# A spatial case (m = 3, in contact, normal row 2), with a small tangential
# measured force on row 0:
#   B_d (S ṙ_d − ṙ) = (40 * 0.05, 40 * 0.1, 100 * (0 − 0.4)) = (2, 4, −40)
#   K_d S (r_d − r)  = (4, −8, 0)
#   α (S̃ f_d − f)    = 0.8 * (−0.5, 0, 5)                    = (−0.4, 0, 4)
SPATIAL = {
    "damping": np.array([40.0, 40.0, 100.0]),
    "stiffness": np.array([400.0, 400.0, 400.0]),
    "alpha": 0.8,
    "selection": compute_selection(3, 2, in_contact=True),
    "velocity_desired": np.array([0.1, 0.2, 0.3]),
    "velocity": np.array([0.05, 0.1, 0.4]),
    "position_error": np.array([0.01, -0.02, 0.03]),
    "force_desired": np.array([0.0, 0.0, 20.0]),
    "force": np.array([0.5, 0.0, 15.0]),
}
SPATIAL_BRACKET = np.array([5.6, -4.0, -36.0])


# ----------------------------------------------------------------- Eq. (10)
def test_damping_uses_position_gain_on_s_and_force_gain_on_s_tilde():
    damping_position = np.array([1.0, 2.0, 3.0])
    damping_force = np.array([10.0, 20.0, 30.0])
    contact = compute_selection(3, 2, in_contact=True)
    free = compute_selection(3, 2, in_contact=False)
    np.testing.assert_allclose(
        compute_damping(damping_position, damping_force, contact), [1.0, 2.0, 30.0], atol=ATOL
    )
    np.testing.assert_allclose(
        compute_damping(damping_position, damping_force, free), [1.0, 2.0, 3.0], atol=ATOL
    )
    planar = compute_selection(2, 1, in_contact=True)
    np.testing.assert_allclose(
        compute_damping(np.full(2, 40.0), np.full(2, 100.0), planar), [40.0, 100.0], atol=ATOL
    )


# ----------------------------------------------------------------- Eq. (12)
def test_impedance_force_planar_hand_computation():
    np.testing.assert_allclose(compute_impedance_force(**PLANAR), PLANAR_BRACKET, atol=ATOL)


def test_impedance_force_spatial_hand_computation():
    np.testing.assert_allclose(compute_impedance_force(**SPATIAL), SPATIAL_BRACKET, atol=ATOL)


def test_impedance_force_in_free_motion_ignores_desired_force():
    case = dict(SPATIAL, selection=compute_selection(3, 2, in_contact=False))
    case["damping"] = np.full(3, 40.0)
    # S = I: B (ṙ_d − ṙ) = (2, 4, −4), K e = (4, −8, 12), α (0 − f) = (−0.4, 0, −12).
    np.testing.assert_allclose(compute_impedance_force(**case), [5.6, -4.0, -4.0], atol=ATOL)


def test_command_acceleration_planar_hand_computation():
    acceleration = compute_command_acceleration(
        PLANAR_INERTIA, PLANAR["selection"], PLANAR_ACCELERATION_DESIRED, PLANAR_BRACKET
    )
    # S r̈_d = (1, 0); M_d⁻¹ (8, 1) = [[1, −0.5], [−0.5, 2]] / 1.75 @ (8, 1) = (30, −8) / 7.
    np.testing.assert_allclose(acceleration, [1.0 + 30.0 / 7.0, -8.0 / 7.0], atol=ATOL)


def test_command_acceleration_spatial_hand_computation():
    acceleration = compute_command_acceleration(
        np.diag([2.0, 4.0, 8.0]), SPATIAL["selection"], np.array([1.0, 2.0, 3.0]), SPATIAL_BRACKET
    )
    # S r̈_d = (1, 2, 0); M_d⁻¹ bracket = (2.8, −1, −4.5).
    np.testing.assert_allclose(acceleration, [3.8, 1.0, -4.5], atol=ATOL)


def random_case(rng: np.random.Generator, dimension: int, in_contact: bool) -> dict:
    normal_row = min(2, dimension - 1)
    return {
        "damping": rng.uniform(1.0, 100.0, dimension),
        "stiffness": rng.uniform(1.0, 500.0, dimension),
        "alpha": float(rng.uniform(0.1, 1.0)),
        "selection": compute_selection(dimension, normal_row, in_contact),
        "velocity_desired": rng.normal(size=dimension),
        "velocity": rng.normal(size=dimension),
        "position_error": rng.normal(size=dimension),
        "force_desired": rng.normal(size=dimension),
        "force": rng.normal(size=dimension),
    }


def random_inertia(rng: np.random.Generator, dimension: int) -> np.ndarray:
    factor = rng.normal(size=(dimension, dimension))
    return factor @ factor.T + dimension * np.eye(dimension)


@pytest.mark.parametrize("dimension", [2, 3, 6])
@pytest.mark.parametrize("in_contact", [False, True])
def test_residual_vanishes_at_the_command_acceleration(dimension, in_contact):
    rng = np.random.default_rng(dimension + 10 * in_contact)
    for _ in range(5):
        case = random_case(rng, dimension, in_contact)
        inertia = random_inertia(rng, dimension)
        acceleration_desired = rng.normal(size=dimension)
        bracket = compute_impedance_force(**case)
        acceleration = compute_command_acceleration(
            inertia, case["selection"], acceleration_desired, bracket
        )
        residual_args = {
            "desired_inertia": inertia,
            "acceleration_desired": acceleration_desired,
            **case,
        }
        residual = compute_impedance_residual(acceleration=acceleration, **residual_args)
        np.testing.assert_allclose(residual, np.zeros(dimension), atol=RESIDUAL_ATOL)
        # Any other acceleration leaves the residual M_d δ.
        delta = rng.normal(size=dimension)
        np.testing.assert_allclose(
            compute_impedance_residual(acceleration=acceleration + delta, **residual_args),
            inertia @ delta,
            atol=RESIDUAL_ATOL,
        )


# ----------------------------------------------------------------- Eq. (13)
def test_position_error_is_rotated_into_constraint_frame():
    rotation = np.array([[-1.0, 5.0], [5.0, 1.0]]) / ROOT26
    np.testing.assert_allclose(
        compute_position_error(rotation, np.array([0.01, 0.02])),
        np.array([0.09, 0.07]) / ROOT26,
        atol=ATOL,
    )
    rotation3 = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [1.0, 0.0, 0.0]])
    np.testing.assert_allclose(
        compute_position_error(rotation3, np.array([1.0, 2.0, 3.0])), [2.0, 3.0, 1.0], atol=ATOL
    )


def test_task_error_translation():
    position = np.array([0.5, 0.2, 0.1])
    np.testing.assert_allclose(
        compute_task_error(TaskAxes.XY, position, np.eye(3), np.array([0.4, 0.3]), None),
        [-0.1, 0.1],
        atol=ATOL,
    )
    np.testing.assert_allclose(
        compute_task_error(TaskAxes.XYZ, position, np.eye(3), np.array([0.5, 0.0, 0.3]), None),
        [0.0, -0.2, 0.2],
        atol=ATOL,
    )


def test_task_error_pose_hand_computation():
    error = compute_task_error(
        TaskAxes.POSE,
        np.zeros(3),
        pin.exp3(np.array([0.0, 0.0, 0.1])),
        np.array([0.1, 0.2, 0.3]),
        pin.exp3(np.array([0.0, 0.0, 0.4])),
    )
    np.testing.assert_allclose(error, [0.1, 0.2, 0.3, 0.0, 0.0, 0.3], atol=ATOL)


def test_task_error_pose_is_world_frame_rotation_vector():
    rng = np.random.default_rng(5)
    for _ in range(10):
        rotation = pin.exp3(rng.normal(size=3))
        rotation_vector = rng.uniform(-1.0, 1.0, 3)
        # R_d = exp3(ω) R: ω in world coordinates takes R to R_d.
        rotation_desired = pin.exp3(rotation_vector) @ rotation
        error = compute_task_error(
            TaskAxes.POSE, np.zeros(3), rotation, np.zeros(3), rotation_desired
        )
        np.testing.assert_allclose(error[3:], rotation_vector, atol=1e-9)
        np.testing.assert_allclose(error[:3], 0.0, atol=ATOL)


def test_task_error_pose_needs_a_rotation():
    with pytest.raises(InvalidInput, match=r"rotation"):
        compute_task_error(TaskAxes.POSE, np.zeros(3), np.eye(3), np.zeros(3), None)


# ------------------------------------------------------------ Eqs. (14), (18)
def test_model_based_force_hand_computation():
    force = compute_model_based_force(
        PLANAR_INERTIA,
        PLANAR["selection"].position,
        PLANAR_ACCELERATION_DESIRED,
        PLANAR_BRACKET,
        np.array([0.3, -9.0]),
        PLANAR["force"],
    )
    # W_c S r̈_d = (2, 0.5); + (8, 1) + (0.3, −9) + (0, 25).
    np.testing.assert_allclose(force, [10.3, 17.5], atol=ATOL)


@pytest.mark.parametrize("dimension", [2, 3, 6])
def test_model_based_force_is_eq_9_at_the_command_acceleration(dimension):
    """Eq. (14) = W_c r̈_c + η_c + f^c with r̈_c of Eq. (12) and M_d = W_c."""
    rng = np.random.default_rng(20 + dimension)
    case = random_case(rng, dimension, in_contact=True)
    inertia = random_inertia(rng, dimension)
    acceleration_desired = rng.normal(size=dimension)
    bias = rng.normal(size=dimension)
    bracket = compute_impedance_force(**case)
    command = compute_command_acceleration(
        inertia, case["selection"], acceleration_desired, bracket
    )
    np.testing.assert_allclose(
        compute_model_based_force(
            inertia, case["selection"].position, acceleration_desired, bracket, bias, case["force"]
        ),
        inertia @ command + bias + case["force"],
        atol=RESIDUAL_ATOL,
    )


def test_dob_reference_force_hand_computation():
    reference = compute_dob_reference_force(
        PLANAR_INERTIA,
        PLANAR["selection"].position,
        PLANAR_ACCELERATION_DESIRED,
        PLANAR_BRACKET,
        PLANAR["force"],
    )
    # Ŵ_c S r̈_d + bracket + f^c = (2, 0.5) + (8, 1) + (0, 25); no η.
    np.testing.assert_allclose(reference, [10.0, 26.5], atol=ATOL)


def test_dob_reference_differs_from_eq_14_by_the_bias_force():
    rng = np.random.default_rng(30)
    case = random_case(rng, 3, in_contact=True)
    inertia = random_inertia(rng, 3)
    acceleration_desired = rng.normal(size=3)
    bias = rng.normal(size=3)
    bracket = compute_impedance_force(**case)
    selection = case["selection"].position
    np.testing.assert_allclose(
        compute_model_based_force(
            inertia, selection, acceleration_desired, bracket, bias, case["force"]
        )
        - compute_dob_reference_force(
            inertia, selection, acceleration_desired, bracket, case["force"]
        ),
        bias,
        atol=RESIDUAL_ATOL,
    )


def test_disturbance_hand_computation():
    disturbance = compute_disturbance(
        np.array([10.0, 20.0]), PLANAR_INERTIA, np.array([1.0, -2.0]), np.array([0.0, 5.0])
    )
    # f_in − Ŵ r̈ − f = (10, 20) − (1, −1.5) − (0, 5).
    np.testing.assert_allclose(disturbance, [9.0, 16.5], atol=ATOL)


@pytest.mark.parametrize("dimension", [2, 3, 6])
def test_disturbance_is_model_error_plus_bias_eq_17(dimension):
    """With f_in = W r̈ + η + f^c (Eq. (9)), Eq. (16) equals (W − Ŵ) r̈ + η, Eq. (17)."""
    rng = np.random.default_rng(40 + dimension)
    inertia = random_inertia(rng, dimension)
    inertia_nominal = 0.5 * inertia
    acceleration = rng.normal(size=dimension)
    bias = rng.normal(size=dimension)
    force = rng.normal(size=dimension)
    applied = inertia @ acceleration + bias + force
    np.testing.assert_allclose(
        compute_disturbance(applied, inertia_nominal, acceleration, force),
        (inertia - inertia_nominal) @ acceleration + bias,
        atol=RESIDUAL_ATOL,
    )


# ---------------------------------------------------------------- property
positive_gain = st.floats(min_value=1e-3, max_value=1e4)
bounded = st.floats(min_value=-100.0, max_value=100.0)


@SETTINGS
@given(
    dimension=st.sampled_from([2, 3, 6]),
    in_contact=st.booleans(),
    data=st.data(),
)
def test_zero_error_and_matched_force_give_zero_impedance_force(dimension, in_contact, data):
    vector = st.lists(bounded, min_size=dimension, max_size=dimension).map(np.array)
    gains = st.lists(positive_gain, min_size=dimension, max_size=dimension).map(np.array)
    normal_row = min(2, dimension - 1)
    selection = compute_selection(dimension, normal_row, in_contact)
    velocity_desired = data.draw(vector)
    force_desired = data.draw(vector)
    # Zero error on the position-controlled axes; whatever on the force axis.
    position_error = selection.force * data.draw(vector)
    bracket = compute_impedance_force(
        damping=data.draw(gains),
        stiffness=data.draw(gains),
        alpha=data.draw(st.floats(min_value=1e-3, max_value=10.0)),
        selection=selection,
        velocity_desired=velocity_desired,
        velocity=selection.position * velocity_desired,
        position_error=position_error,
        force_desired=force_desired,
        force=selection.force * force_desired,
    )
    np.testing.assert_allclose(bracket, np.zeros(dimension), atol=ATOL)


def test_all_zero_inputs_give_zero_command():
    zero = np.zeros(3)
    selection = compute_selection(3, 2, in_contact=True)
    bracket = compute_impedance_force(
        np.full(3, 40.0), np.full(3, 400.0), 0.8, selection, zero, zero, zero, zero, zero
    )
    np.testing.assert_allclose(bracket, zero, atol=0.0)
    np.testing.assert_allclose(
        compute_command_acceleration(np.eye(3), selection, zero, bracket), zero, atol=0.0
    )
