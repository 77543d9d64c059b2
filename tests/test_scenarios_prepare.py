"""The numbers :func:`prepare_scenario` derives: the start, W_nn at contact, the windows.

The closed-loop bounds of ``test_scenarios.py`` would still hold with W_nn
(which sets B_fd) taken at the wrong pose or a steady window shifted by a
fraction of a second; these checks pin the derivation itself.
"""

from __future__ import annotations

import numpy as np
import pytest

from hic.apps.scenarios import get_scenario, prepare_scenario
from hic.model.inverse_kinematics import solve_position_ik

ATOL = 1e-9
"""Positions [m] and times [s] derived in closed form."""

IK_ATOL = 1e-6
"""Positions reached by the IK (tolerance 1e-7 m) [m]."""


def normal_inertias(robot, q: np.ndarray, normal: np.ndarray) -> np.ndarray:
    """n̂ᵀ W n̂ and 1 / (n̂ᵀ W⁻¹ n̂) at q [kg], W of Eq. (9) (n̂ on its translational rows)."""
    inertia = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
    block = inertia[:3, :3]
    padded = np.zeros(len(inertia))
    padded[:3] = normal
    effective = 1.0 / float(padded @ np.linalg.solve(inertia, padded))
    return np.array([float(normal @ block @ normal), effective])


@pytest.mark.parametrize("name", ["panda_sphere_circle", "ur5_tilted_plane"])
def test_prepared_scenario_derives_its_numbers_from_the_first_contact_point(name):
    scenario = get_scenario(name)
    prepared = prepare_scenario(scenario)
    robot, path = prepared.robot, prepared.path
    contact_point = path.sample(path.start_time).position
    normal = scenario.surface.normal(contact_point)
    approach_from = contact_point - scenario.approach_distance_m * normal
    # The run starts in free space, approach_distance_m back along n̂.
    np.testing.assert_allclose(robot.frame_position(prepared.q_start), approach_from, atol=IK_ATOL)
    np.testing.assert_allclose(prepared.trajectory.sample(0.0).position, approach_from, atol=ATOL)
    np.testing.assert_allclose(
        prepared.trajectory.sample(path.start_time).position, contact_point, atol=ATOL
    )
    # W_nn, which sets B_fd, is taken at the first contact point, not at the start. It is
    # n̂ᵀ W n̂ or the contact mode's effective 1 / (n̂ᵀ W⁻¹ n̂); either way, at q_contact.
    q_contact = solve_position_ik(robot, contact_point, prepared.q_start, tolerance=1e-10)
    at_contact = normal_inertias(robot, q_contact, normal)
    at_start = normal_inertias(robot, prepared.q_start, normal)
    assert np.abs(at_start - at_contact).min() > 1e-3 * at_contact.min()  # the pose matters
    assert np.isclose(prepared.normal_inertia, at_contact, rtol=1e-5).any(), (
        prepared.normal_inertia,
        at_contact,
    )
    assert prepared.gains.alpha == scenario.alpha
    assert prepared.gains.stiffness == scenario.stiffness
    assert prepared.gains.damping_position == scenario.damping_position
    # The steady window is the sliding phase after settle_s; the run holds hold_s after it.
    start, end = prepared.steady_interval_s
    np.testing.assert_allclose(start, path.start_time + scenario.settle_s, atol=ATOL)
    np.testing.assert_allclose(end, path.end_time, atol=ATOL)
    np.testing.assert_allclose(prepared.duration_s, path.end_time + scenario.hold_s, atol=ATOL)
