"""The watchdog inside the controller: its three reactions, in both backends."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

import hic
import hic.apps.study as study
from hic.control.laws import make_law
from hic.exceptions import ContactStabilityWarning, InstabilityDetected, InvalidInput

UNSTABLE_DAMPING = 400.0
"""B_fd above the paper arm's stable limit of 335 N s/m at k_e = 1e5 N/m, 500 Hz."""


def _run(reaction: str, backend: str, duration: float = 3.0):
    """The paper's path with B_fd past the boundary, the watchdog reacting as asked."""
    robot = hic.load_robot("planar_2link")
    config = study.StudyConfig(damping_force=UNSTABLE_DAMPING, substeps=10)
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        controller = hic.HybridImpedanceController(
            robot,
            study.PAPER_SURFACE,
            config.gains(),
            "model_based",
            environment_stiffness=1e5,
            watchdog=hic.WatchdogSettings(reaction=reaction),
            backend=backend,
        )
    plant = hic.Plant(robot, config.environment(), q0, substeps=10)
    return controller, plant, config.trajectory(), duration


@pytest.mark.parametrize("backend", ["python", "native"])
def test_warn_reports_the_growing_oscillation_soon_after_contact(backend):
    controller, plant, trajectory, duration = _run("warn", backend)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = hic.simulate(controller, plant, trajectory, duration)
    events = [w.message for w in caught if isinstance(w.message, InstabilityDetected)]
    assert events and events[0] is controller.instability_events[0]
    first_contact = int(np.flatnonzero(log.in_contact)[0])
    # from the first contact, the impact's swings and three growing half-cycles of
    # the period-2 mode (tests/test_watchdog.py measures 2-5 ticks from when the
    # injected oscillation leaves its stable twin)
    assert first_contact <= events[0].tick <= first_contact + 12
    assert events[0].growth_per_tick > 0.0
    # the linear check warned first: B_fd is outside its interval from the first contact
    checks = [w for w in caught if "stable interval" in str(w.message)]
    assert checks


def test_raise_stops_the_run_with_the_event_and_the_log_so_far():
    controller, plant, trajectory, duration = _run("raise", "native")
    with pytest.raises(InstabilityDetected) as raised, warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        hic.simulate(controller, plant, trajectory, duration)
    assert isinstance(raised.value, hic.HicError)
    assert raised.value.partial_log is not None
    assert len(raised.value.partial_log.time) == raised.value.tick  # no torque for that tick


@pytest.mark.parametrize("backend", ["python", "native"])
def test_safe_mode_switches_to_scheduled_gains_and_holds_the_contact(backend):
    controller, plant, trajectory, duration = _run("safe", backend)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = hic.simulate(controller, plant, trajectory, duration)
    events = [w.message for w in caught if isinstance(w.message, InstabilityDetected)]
    assert len(events) == 1 and "safe mode" in str(events[0])
    assert controller.state.safe_mode
    metrics = hic.compute_metrics(log)
    end = log.time > duration - 0.5
    assert np.abs(log.force_normal[end] - log.force_desired[end]).max() < 1.0
    assert metrics.contact_losses <= 1  # at most the bounce before the switch


def test_safe_mode_needs_a_stiffness_estimate_and_a_built_in_law():
    robot = hic.load_robot("planar_2link")
    with pytest.raises(InvalidInput, match="environment_stiffness"):
        hic.HybridImpedanceController(
            robot, study.PAPER_SURFACE, watchdog=hic.WatchdogSettings(reaction="safe")
        )
    with pytest.raises(InvalidInput, match="watchdog"):
        hic.HybridImpedanceController(robot, study.PAPER_SURFACE, watchdog="warn")
    plain = hic.HybridImpedanceController(robot, study.PAPER_SURFACE)
    with pytest.raises(hic.exceptions.NotSetUp, match="safe mode"):
        plain._step.enter_safe_mode()


def test_the_paper_study_gives_no_event():
    """No false alarm on the paper's runs (impact included), for both laws."""
    config = study.StudyConfig(substeps=10)
    for case in study.paper_cases():
        robot = hic.load_robot("planar_2link")
        q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
        controller = hic.HybridImpedanceController(
            robot.with_mass_scale(case.mass_scale) if case.mass_scale != 1.0 else robot,
            study.PAPER_SURFACE,
            config.gains(),
            make_law(case.law, hic.ObserverParams(cutoff_hz=config.q_cutoff_hz)),
            watchdog=hic.WatchdogSettings(reaction="raise"),
        )
        plant = hic.Plant(robot, config.environment(), q0, substeps=10)
        hic.simulate(controller, plant, config.trajectory(), config.duration_s)
        assert controller.instability_events == []
