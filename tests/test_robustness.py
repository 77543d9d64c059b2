"""Contact that holds outside the ideal: noisy and biased sensors, faults, saturation.

Closed loop, seeded. Bounds of the contact-robustness issue: with force noise
σ = 0.5 N and 2 N, no false contact, no contact loss, first contact within
20 ms of the noiseless run and an RMS error of the true contact force at
most σ; with a ±3 N bias, no false contact and a steady error under 0.1 N.
The plant runs 20 substeps (the figures move by < 0.03 N from 100).
"""

from __future__ import annotations

import dataclasses
import warnings
from functools import cache

import numpy as np
import pytest

import hic
import hic.exceptions
import hic.trajectory
from hic.apps.scenarios import get_scenario, prepare_scenario, run_scenario, scenario_cases
from hic.apps.study import PAPER_SURFACE, StudyConfig, paper_cases, run_case
from hic.control.contact import ContactDetection
from hic.exceptions import SensorFault
from hic.logs.metrics import tangential_error
from hic.sim.environment import SpringEnvironment
from hic.sim.sensing import FaultySensor, SensorFaults, bias_along
from hic.trajectory import Trajectory

SUBSTEPS = 20
PAPER_NORMAL = PAPER_SURFACE.normal(np.zeros(3))
PAPER_CASES = paper_cases()[:2]  # ideal model-based, DOB with mass x0.5
FIRST_CONTACT_TOLERANCE_S = 0.020
INERTIA = 0.369  # W_nn = 1/(n̂ᵀ W⁻¹ n̂) of the paper's arm at first contact [kg]


@cache
def _paper(case_index: int, noise: float = 0.0, bias: float = 0.0, paper_test: bool = False):
    faults = SensorFaults(force_noise=noise, force_bias=bias_along(PAPER_NORMAL, bias, 2), seed=1)
    config = StudyConfig(
        substeps=SUBSTEPS,
        sensor_faults=faults,
        contact_detection=ContactDetection.paper() if paper_test else None,
    )
    return run_case(config, PAPER_CASES[case_index]).metrics


@cache
def _sphere_prepared():
    return prepare_scenario(get_scenario("panda_sphere_circle"))


@cache
def _sphere(case_index: int, noise: float = 0.0, bias: float = 0.0):
    prepared = _sphere_prepared()
    normal = prepared.scenario.surface.normal(
        prepared.path.sample(prepared.steady_interval_s[0]).position
    )
    faults = SensorFaults(force_noise=noise, force_bias=bias_along(normal, bias, 3), seed=1)
    case = scenario_cases(prepared.scenario)[case_index]
    return run_scenario(prepared, case, substeps=SUBSTEPS, sensor_faults=faults).metrics


def test_the_paper_sign_test_is_fooled_by_noise():
    # What the issue reported: σ = 0.5 N gives false contact far from the surface.
    metrics = _paper(0, noise=0.5, paper_test=True)
    assert metrics.false_contact_ticks > 50
    assert metrics.first_contact_time_s < 1.0  # the arm leaves its path and hits early


@pytest.mark.parametrize("case_index", [0, 1], ids=["model-based", "dob"])
@pytest.mark.parametrize("noise", [0.5, 2.0])
def test_paper_arm_holds_contact_with_a_noisy_sensor(case_index, noise):
    clean = _paper(case_index)
    noisy = _paper(case_index, noise=noise)
    assert noisy.false_contact_ticks == 0
    assert noisy.contact_losses == 0
    assert abs(noisy.first_contact_time_s - clean.first_contact_time_s) <= FIRST_CONTACT_TOLERANCE_S
    assert noisy.steady_force_rms_error_n <= noise


@pytest.mark.parametrize("case_index", [0, 1], ids=["model-based", "dob"])
@pytest.mark.parametrize("bias", [3.0, -3.0])
def test_paper_arm_tares_a_biased_sensor(case_index, bias):
    metrics = _paper(case_index, bias=bias)
    assert metrics.false_contact_ticks == 0
    assert metrics.contact_losses == 0
    assert metrics.steady_force_error_n < 0.1


def test_noiseless_paper_figures_are_unchanged_by_the_detector():
    for index in (0, 1):
        default = _paper(index)
        config = StudyConfig(substeps=SUBSTEPS, contact_detection=ContactDetection.paper())
        paper = run_case(config, PAPER_CASES[index]).metrics
        assert default.first_contact_time_s == paper.first_contact_time_s
        assert default.peak_force_n == pytest.approx(paper.peak_force_n, abs=0.01)
        assert default.steady_force_error_n == pytest.approx(paper.steady_force_error_n, abs=0.01)


@pytest.mark.parametrize("case_index", [0, 1], ids=["model-based", "dob"])
@pytest.mark.parametrize(("noise", "bias"), [(0.5, 0.0), (2.0, 0.0), (0.0, 3.0), (0.0, -3.0)])
def test_panda_sphere_holds_contact_with_a_faulty_sensor(case_index, noise, bias):
    clean = _sphere(case_index)
    metrics = _sphere(case_index, noise=noise, bias=bias)
    assert metrics.false_contact_ticks == 0
    assert metrics.contact_losses == 0
    assert (
        abs(metrics.first_contact_time_s - clean.first_contact_time_s) <= FIRST_CONTACT_TOLERANCE_S
    )
    if noise:
        assert metrics.steady_force_rms_error_n <= noise
    else:
        assert abs(metrics.steady_force_error_n - clean.steady_force_error_n) < 0.1


# ----------------------------------------------------------------- faults in the loop


def _paper_loop(case, *, faults=None, on_tick=None, duration=3.0, jitter=0.0, detection=None):
    config = StudyConfig(substeps=SUBSTEPS)
    robot = hic.load_robot("planar_2link")
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    law = hic.control.laws.make_law(case.law, hic.ObserverParams(cutoff_hz=config.q_cutoff_hz))
    controller = hic.HybridImpedanceController(
        nominal, PAPER_SURFACE, config.gains(), law, contact_detection=detection
    )
    plant = hic.Plant(
        robot, SpringEnvironment(PAPER_SURFACE, config.environment_stiffness), q0, substeps=SUBSTEPS
    )
    sensor = FaultySensor(faults or SensorFaults(), 2)

    def swap(tick):
        if on_tick is not None:
            on_tick(plant, tick)

    log = hic.simulate(
        controller, plant, config.trajectory(), duration, sensor, on_tick=swap, period_jitter=jitter
    )
    return log, hic.compute_metrics(log)


@pytest.mark.parametrize("case", PAPER_CASES, ids=["model-based", "dob"])
def test_nan_dropouts_are_bridged_and_logged(case):
    windows = tuple((1.6 + 0.1 * i, 0.006) for i in range(5))  # 3 ticks each, in contact
    faults = SensorFaults(dropout_windows_s=windows, dropout_nan=True)
    with pytest.warns(hic.exceptions.SensorFaultWarning):
        _, metrics = _paper_loop(case, faults=faults)
    assert metrics.force_held_ticks == 15
    assert metrics.contact_losses == 0
    assert metrics.steady_force_error_n < 0.1


def test_a_long_outage_raises_and_keeps_the_log():
    faults = SensorFaults(dropout_windows_s=((1.6, 0.5),), dropout_nan=True)
    with (
        pytest.raises(SensorFault, match=r"^force") as raised,
        pytest.warns(hic.exceptions.SensorFaultWarning),
    ):
        _paper_loop(PAPER_CASES[0], faults=faults)
    log = raised.value.partial_log
    assert log is not None
    assert log.time[-1] == pytest.approx(1.608, abs=1e-9)  # 5 held ticks (10 ms), then raise
    assert log.force_held.sum() == 5


@pytest.mark.parametrize("case", PAPER_CASES, ids=["model-based", "dob"])
def test_the_surface_moving_away_leaves_the_arm_on_its_path(case):
    moved = hic.Plane((5.0, 1.0, 0.0), -2.0 - 0.05 * np.sqrt(26.0))  # 5 cm further

    def move(plant, tick):
        if tick.index == 1000:  # t = 2 s, in contact
            plant.environment = SpringEnvironment(moved, 1e5)

    log, _ = _paper_loop(case, on_tick=move)
    late = log.time > 2.5
    assert not log.in_contact[late].any()
    assert (log.force_normal_true[late] == 0.0).all()
    np.testing.assert_array_less(np.linalg.norm(log.error_world[late], axis=1), 1e-3)


@pytest.mark.parametrize("case", PAPER_CASES, ids=["model-based", "dob"])
@pytest.mark.parametrize("jitter", [0.2])
def test_control_period_jitter(case, jitter):
    _, metrics = _paper_loop(case, jitter=jitter)
    assert metrics.contact_losses == 0
    assert metrics.steady_force_error_n < 0.1


@pytest.mark.parametrize("case", PAPER_CASES, ids=["model-based", "dob"])
@pytest.mark.parametrize("delay", [1, 2])
def test_sensor_delay_of_one_and_two_ticks(case, delay):
    _, metrics = _paper_loop(case, faults=SensorFaults(force_delay_ticks=delay))
    assert metrics.contact_losses == 0
    assert metrics.steady_force_error_n < 0.1


# ----------------------------------------------------------------- saturation


@pytest.mark.parametrize("case_index", [0, 1], ids=["model-based", "dob"])
def test_panda_keeps_its_path_when_the_force_demand_saturates(case_index):
    prepared = prepare_scenario(get_scenario("panda_tilted_plane"))
    start = 2.6
    stepped = dataclasses.replace(
        prepared,
        trajectory=hic.trajectory.ForceProfile(
            prepared.trajectory, [(start, 600.0), (start + 0.3, 600.0), (start + 0.3, 20.0)]
        ),
    )
    case = scenario_cases(prepared.scenario)[case_index]
    log = run_scenario(stepped, case, substeps=SUBSTEPS).log
    assert log.saturated.sum() > 50  # the actuators cannot follow 600 N
    error = np.linalg.norm(tangential_error(log), axis=1)
    window = (log.time >= start) & (log.time < start + 0.6)
    assert error[window].max() < 5e-3
    after = (log.time >= start + 0.3) & (error > 1e-3)
    recovery = log.time[np.flatnonzero(after)[-1]] - (start + 0.3) if after.any() else 0.0
    assert recovery < 0.1
    assert (np.abs(log.tau) <= prepared.robot.effort_limit + 1e-9).all()


@pytest.mark.parametrize("case_index", [0, 1], ids=["model-based", "dob"])
def test_paper_arm_keeps_contact_when_the_force_demand_saturates(case_index):
    class Config(StudyConfig):
        def trajectory(self):
            # A step to 120 N for 0.3 s, then a 0.2-s ramp back to 20 N.
            return hic.trajectory.ForceProfile(
                super().trajectory(), [(2.0, 120.0), (2.3, 120.0), (2.5, 20.0)]
            )

    result = run_case(Config(substeps=SUBSTEPS), PAPER_CASES[case_index])
    assert result.log.saturated.sum() > 50
    assert result.metrics.contact_losses == 0
    window = (result.log.time >= 2.0) & (result.log.time < 2.6)
    assert np.linalg.norm(tangential_error(result.log), axis=1)[window].max() < 2e-3


# ----------------------------------------------------------------- soak


def _back_and_forth(duration: float) -> Trajectory:
    """The paper's line into contact, then 2-s strokes along the surface until ``duration``."""
    config = StudyConfig()
    segments = [config.trajectory()]
    far, near = np.array(config.end), np.array([0.376, 0.12])  # both on or behind φ = 0
    start, points = config.move_start_s + config.move_duration_s, [far, near]
    while start + 2.0 <= duration:
        segments.append(
            hic.LineTrajectory(points[0], points[1], 2.0, start_time=start, force_normal=20.0)
        )
        points.reverse()
        start += 2.0
    return hic.trajectory.SequenceTrajectory(segments)


@pytest.mark.parametrize("case", PAPER_CASES, ids=["model-based", "dob"])
def test_sixty_second_soak_with_a_noisy_biased_sensor(case):
    duration, noise = 60.0, 0.5
    robot = hic.load_robot("planar_2link")
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    config = StudyConfig()
    controller = hic.HybridImpedanceController(nominal, PAPER_SURFACE, config.gains(), case.law)
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    plant = hic.Plant(robot, SpringEnvironment(PAPER_SURFACE, 1e5), q0, substeps=10)
    faults = SensorFaults(force_noise=noise, force_bias=bias_along(PAPER_NORMAL, 3.0, 2), seed=5)
    estimates = []

    def record(tick):
        estimates.append(tick.output.disturbance_estimate)

    log = hic.simulate(
        controller, plant, _back_and_forth(duration), duration, FaultySensor(faults, 2), record
    )
    metrics = hic.compute_metrics(log, steady_interval_s=(50.0, 60.0))
    assert metrics.contact_losses == 0
    assert metrics.false_contact_ticks == 0
    assert metrics.contact_switches == 1
    assert metrics.steady_force_rms_error_n <= noise
    assert metrics.max_tangential_error_contact_m < 2e-3
    np.testing.assert_allclose(controller.force_bias, bias_along(PAPER_NORMAL, 3.0, 2), atol=0.05)
    if case.law == "dob":
        estimate = np.array(estimates)
        early = np.abs(estimate[(log.time > 5.0) & (log.time < 15.0)]).max()
        late = np.abs(estimate[log.time > 50.0]).max()
        assert late < 1.5 * early  # no drift or wind-up of the observer


@pytest.mark.parametrize("case", PAPER_CASES, ids=["model-based", "dob"])
def test_wall_stiffness_step_with_gains_designed_for_the_range(case):
    # At 500 Hz the range holds the wall k_e = W_nn (π/T)² = 9.1e5 N/m of the
    # 0.37 kg arm, where the sampled contact rings at the Nyquist rate and no
    # B_fd is stable, for either law: the helper refuses, naming a period that
    # would be stable.
    with pytest.raises(hic.exceptions.UnstableContact, match="would be stable"):
        hic.force_damping_for_ratio(
            1.0, 0.8, (1e5, 1e6), INERTIA, law=case.law, nominal_inertia_ratio=case.mass_scale
        )
    period = 1.0 / 2000.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", hic.exceptions.ContactStabilityWarning)  # the DOB: ζ = 0.73
        damping = hic.force_damping_for_ratio(
            1.0,
            0.8,
            (1e5, 1e6),
            INERTIA,
            control_period=period,
            law=case.law,
            nominal_inertia_ratio=case.mass_scale,
        )
    config = StudyConfig(control_rate_hz=2000.0, damping_force=damping)
    robot = hic.load_robot("planar_2link")
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    controller = hic.HybridImpedanceController(
        nominal, PAPER_SURFACE, config.gains(), case.law, control_period=period
    )
    plant = hic.Plant(
        robot, SpringEnvironment(PAPER_SURFACE, 1e5), q0, control_period=period, substeps=10
    )

    def stiffen(tick):
        if abs(tick.state.time - 2.0) < 0.5 * period:
            plant.environment = SpringEnvironment(PAPER_SURFACE, 1e6)

    log = hic.simulate(controller, plant, config.trajectory(), 3.0, on_tick=stiffen)
    metrics = hic.compute_metrics(log)
    assert metrics.contact_losses <= 1  # the 180 N force step at constant depth: one bounce
    assert metrics.steady_force_error_n < 0.1  # settled over the last 0.5 s
