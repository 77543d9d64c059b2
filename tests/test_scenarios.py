"""Spatial-arm scenarios: closed-loop bounds for the UR5 and the Panda, and bad tasks.

The bounds are those the scenarios promise (README, ``hic run``): in steady
sliding contact the force stays within 0.5 N of λ_d, contact is never lost
after it is made, the tangential tracking error stays under 5 mm, the
impact speed along n̂ is under 0.08 m/s, for the model-based law on a
perfect model and for the DOB on a model whose masses are scaled by 0.7.
The plant runs 20 substeps per control period (the CLI's default is 50) to
keep the suite quick; the bounds hold with either.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from hic.apps.scenarios import (
    SCENARIOS,
    get_scenario,
    prepare_scenario,
    run_scenario,
    scenario_cases,
)
from hic.exceptions import ScenarioNotFound, WorkspaceError
from hic.model.surfaces import Plane, Sphere
from hic.trajectory import CircleTrajectory

SUBSTEPS = 20
FORCE_BOUND_N = 0.5
TANGENTIAL_BOUND_M = 5e-3
IMPACT_SPEED_BOUND_M_S = 0.08


@pytest.fixture(scope="module")
def results():
    """Every case of every scenario, run once for the module."""
    runs = {}
    for scenario in SCENARIOS.values():
        prepared = prepare_scenario(scenario)
        for case in scenario_cases(scenario):
            runs[case.name] = (prepared, run_scenario(prepared, case, substeps=SUBSTEPS))
    return runs


def test_both_robots_and_both_task_sizes_are_covered():
    kinds = {(s.robot, s.task_axes) for s in SCENARIOS.values()}
    assert {"ur5", "panda"} <= {robot for robot, _ in kinds}
    assert ("panda", "xyz") in kinds and ("panda", "pose") in kinds and ("ur5", "pose") in kinds
    curved = [s for s in SCENARIOS.values() if not isinstance(s.surface, Plane)]
    assert any(s.robot == "panda" for s in curved)


def test_the_dob_case_uses_a_model_with_masses_scaled_by_0_7():
    for scenario in SCENARIOS.values():
        model_based, dob = scenario_cases(scenario)
        assert (model_based.law, model_based.mass_scale) == ("model_based", 1.0)
        assert (dob.law, dob.mass_scale) == ("dob", 0.7)


@pytest.mark.parametrize(
    "case_name", [case.name for s in SCENARIOS.values() for case in scenario_cases(s)]
)
def test_scenario_meets_its_bounds(results, case_name):
    prepared, result = results[case_name]
    metrics = result.metrics
    assert metrics.first_contact_time_s is not None
    assert metrics.steady_force_error_n < FORCE_BOUND_N
    assert metrics.contact_losses == 0
    assert metrics.max_tangential_error_contact_m < TANGENTIAL_BOUND_M
    assert 0.0 < metrics.impact_speed_m_s < IMPACT_SPEED_BOUND_M_S
    assert not metrics.saturated
    log = result.log
    first = int(np.argmax(log.in_contact))
    assert log.in_contact[first:].all()  # no contact loss, tick by tick
    model = prepared.robot.model
    assert (log.q >= model.lowerPositionLimit).all()
    assert (log.q <= model.upperPositionLimit).all()
    # The steady window is the sliding phase: the path moves there.
    start, end = prepared.steady_interval_s
    window = (log.time >= start) & (log.time <= end)
    speed = np.linalg.norm(np.diff(log.position_desired[window], axis=0), axis=1)
    assert speed.max() / log.control_period > 0.05  # [m/s]


def test_without_the_rotating_frame_terms_the_sphere_force_drops():
    """Ṙ matters on curved surfaces: without it λ sags by about W v² / (α ρ)."""
    scenario = get_scenario("panda_sphere_circle")
    prepared = prepare_scenario(scenario)
    case = scenario_cases(scenario)[0]
    with_terms = run_scenario(prepared, case, substeps=SUBSTEPS)
    without = run_scenario(prepared, case, substeps=SUBSTEPS, rotating_frame_terms=False)
    assert without.metrics.steady_force_error_n > 5.0 * with_terms.metrics.steady_force_error_n
    assert without.metrics.steady_force_error_n > 1.0
    start, end = prepared.steady_interval_s
    log = without.log
    window = (log.time >= start) & (log.time <= end)
    assert log.force_normal[window].min() < 20.0 - 1.0  # it is a drop, not an overshoot


def test_unknown_scenario_lists_the_scenarios():
    with pytest.raises(ScenarioNotFound) as raised:
        get_scenario("ur5_on_the_moon")
    for name in SCENARIOS:
        assert name in str(raised.value)


def test_surface_out_of_reach_is_reported_before_the_run():
    far = Sphere((3.0, 0.0, 0.2), 0.15)

    def circle(rotation):
        return CircleTrajectory.on_sphere(
            far.center, far.radius, math.radians(40), 4.0, start_time=1.7, rotation=rotation
        )

    scenario = dataclasses.replace(
        get_scenario("panda_sphere_circle"), surface=far, make_path=circle
    )
    with pytest.raises(WorkspaceError, match="out of the panda's reach"):
        prepare_scenario(scenario)


def test_path_that_misses_the_surface_is_reported_before_the_run():
    scenario = get_scenario("panda_sphere_circle")
    lowered = Sphere(scenario.surface.center - np.array([0.0, 0.0, 0.1]), 0.15)
    with pytest.raises(WorkspaceError, match="does not follow the surface"):
        prepare_scenario(dataclasses.replace(scenario, surface=lowered))


def test_path_beyond_the_joint_limits_is_reported_before_the_run():
    # One and a half turns around the base: reachable in position, but the
    # joints would have to turn further than their limits (one turn the
    # limit-aware IK follows by combining joints 1, 3 and 5).
    sphere = Sphere((0.0, 0.0, -0.05), 0.55)

    def around(rotation):
        return CircleTrajectory.on_sphere(
            sphere.center,
            sphere.radius,
            math.radians(60),
            6.0,
            depth=0.003,
            turns=1.5,
            start_time=1.7,
            rotation=rotation,
        )

    scenario = dataclasses.replace(
        get_scenario("panda_sphere_circle"), surface=sphere, make_path=around
    )
    with pytest.raises(WorkspaceError, match="joint limits"):
        prepare_scenario(scenario)


@pytest.mark.parametrize("law_index", [0, 1])
def test_ur5_with_a_translational_task_and_a_posture_meets_the_bounds(law_index):
    """The UR5 with m = 3 (3 redundant joints held by the null-space posture)."""
    scenario = dataclasses.replace(
        get_scenario("ur5_tilted_plane"), task_axes="xyz", damping_position=80.0, stiffness=1600.0
    )
    prepared = prepare_scenario(scenario)
    assert prepared.robot.task_dimension == 3 < prepared.robot.nv
    result = run_scenario(prepared, scenario_cases(scenario)[law_index], substeps=SUBSTEPS)
    metrics = result.metrics
    assert metrics.steady_force_error_n < FORCE_BOUND_N
    assert metrics.contact_losses == 0
    assert metrics.max_tangential_error_contact_m < TANGENTIAL_BOUND_M
    assert not metrics.saturated
    drift = np.abs(result.log.q - prepared.q_start).max()
    assert drift < 0.6  # [rad] without the posture the wrist turns by 11 rad


def test_pose_path_whose_orientation_cannot_be_held_is_reported_before_the_run():
    """Reachable in position, but not with the start orientation held (a pose task)."""
    from hic.apps.scenarios.catalog import _UR5_PLANE, _line_on_plane

    far_line = _line_on_plane(
        _UR5_PLANE, (0.40, 0.05, 0.25), (0.80, 0.35, 0.25), 0.003, 2.5, 1.7, 20.0
    )
    scenario = dataclasses.replace(get_scenario("ur5_tilted_plane"), make_path=far_line)
    with pytest.raises(WorkspaceError, match="with the desired orientation"):
        prepare_scenario(scenario)
    # The same line with a position task is reachable: it is the orientation that fails.
    prepare_scenario(dataclasses.replace(scenario, task_axes="xyz"))


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("approach_distance_m", -0.04),
        ("dob_mass_scale", -1.0),
        ("force_damping_ratio", 0.0),
        ("hold_s", float("nan")),
        ("substeps", 0),
        ("task_axes", "xy"),
        ("q_guess", (0.0, float("inf"))),
    ],
)
def test_scenario_fields_are_validated_by_name(field, value):
    from hic.exceptions import InvalidInput

    with pytest.raises(InvalidInput, match=rf"^{field}"):
        dataclasses.replace(get_scenario("panda_sphere_circle"), **{field: value})
