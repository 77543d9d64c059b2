"""Fixed gains warned before they oscillate, scheduled gains holding the force (issue 20).

Closed loop on two arms whose contact inertia W_nn falls along the path:

- issue 20's 3-link arm (``examples/scheduled_gains_case.py``): with the
  B_fd a new user designs at the start pose both laws start a period-2
  oscillation near the end of the line (tick 1702 at 50 substeps), and the
  run-time check warns about 100 ticks before; ``hic.ScheduledGains(1e5)``
  holds 15 N;
- the xArm7 branch of docs/your-own-robot.md's story (a table line at
  z = 0.10 m whose IK poses meet W_nn = 2.4–2.5 kg; the wrist drifts and
  W_nn falls to 0.82 kg): the DOB's B_fd designed at the IK poses at its
  best ζ is warned (tick 1598) before the contact chatters (period 2 from
  tick 1983); the scheduled DOB holds 20 N.

docs/make_schedule_figures.py runs the same cases (and the Kinova) and
draws them.
"""

from __future__ import annotations

import importlib.util
import re
import sys
import warnings
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType

import numpy as np
import pytest

import hic
import hic.control.stability as stability
from hic.exceptions import ContactStabilityWarning, InstabilityDetected

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "scheduled_gains_case.py"
PERIOD = 1.0 / 500.0  # T [s]
STIFFNESS = 1.0e5  # k_e [N/m]
FORCE_TOLERANCE = 0.5  # the target |λ − λ_d| [N]
DOB_FORCE_RATIO = 0.4  # ζ_f of the scheduled DOB: reachable over the arms' W_nn at 500 Hz
STORY_GUESS = (-3.4, -2.0, -1.9, 3.1, 1.2, 2.8, -2.8)  # the xArm7 branch of the story [rad]
STORY_MASS_SCALE = 0.8  # the DOB's model / the true xArm7 (examples/your_own_robot.py)
LAWS = ("model_based", "dob")


@pytest.fixture(scope="module")
def example() -> ModuleType:
    spec = importlib.util.spec_from_file_location("scheduled_gains_case", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["scheduled_gains_case"] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def _scheduled(law: str, stiffness: float = 400.0) -> hic.ScheduledGains:
    ratio = 1.0 if law == "model_based" else DOB_FORCE_RATIO
    return hic.ScheduledGains(STIFFNESS, stiffness=stiffness, force_damping_ratio=ratio)


def _table_warnings(build):
    """``build()``: a scheduled table warns at construction only where no B_fd is stable."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        built = build()
    messages = [str(w.message) for w in caught if issubclass(w.category, ContactStabilityWarning)]
    assert all(message.startswith("ScheduledGains:") for message in messages), messages
    return built


def _run(controller, plant, trajectory, duration):
    """The log and the run-time warnings (tick, message) of one run."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = hic.simulate(controller, plant, trajectory, duration)
    runtime = []
    for warning in caught:
        found = re.match(r"tick (\d+)", str(warning.message))
        category = warning.category
        if found and issubclass(category, ContactStabilityWarning):
            assert not issubclass(category, InstabilityDetected)  # "instability at tick ..."
            runtime.append((int(found.group(1)), str(warning.message)))
    return log, runtime


def _assert_holds(log: hic.SimulationLog, line: hic.LineTrajectory, onset, controller) -> None:
    """Within FORCE_TOLERANCE over the second half of the line and after it; no period 2."""
    late = log.time >= line.start_time + 0.5 * line.duration
    error = np.abs(log.force_normal_true[late] - line.force_normal)
    assert error.max() <= FORCE_TOLERANCE, f"max |λ − λ_d| = {error.max():.3f} N"
    assert onset is None, onset
    assert hic.compute_metrics(log).contact_losses == 0
    assert controller.instability_events == []


# --- issue 20's 3-link arm ------------------------------------------------------------


@pytest.mark.parametrize("law", LAWS)
def test_planar_fixed_gains_are_warned_before_the_period_two_onset(example, law):
    case = example.build_case(law)
    controller = hic.HybridImpedanceController(
        case.robot,
        case.surface,
        case.fixed_gains,
        environment_stiffness=STIFFNESS,
        **case.controller_options,
    )
    log, runtime = _run(controller, case.plant, case.trajectory, example.DURATION)
    onset = example.period_two_onset(log.time, log.v)
    assert onset is not None  # the case still oscillates with fixed gains
    assert case.line.start_time < onset.time <= case.line.end_time
    assert runtime, "no run-time ContactStabilityWarning"
    tick, message = runtime[0]
    assert re.search(r"λ_max|stable interval", message), message
    assert tick < onset.tick
    assert log.time[tick] >= case.line.start_time  # on the line, where W_nn falls


@pytest.mark.parametrize("law", LAWS)
def test_planar_scheduled_gains_hold_the_force_without_oscillating(example, law):
    case = example.build_case(law)
    controller = _table_warnings(
        lambda: hic.HybridImpedanceController(
            case.robot,
            case.surface,
            _scheduled(law),
            watchdog=hic.WatchdogSettings(),
            **case.controller_options,
        )
    )
    log, runtime = _run(controller, case.plant, case.trajectory, example.DURATION)
    assert runtime == []
    _assert_holds(log, case.line, example.period_two_onset(log.time, log.v), controller)


# --- the xArm7 of docs/your-own-robot.md's story ----------------------------------------


@dataclass(frozen=True)
class Story:
    robot: hic.RobotModel
    table: hic.Surface
    line: hic.LineTrajectory
    trajectory: object
    q_start: np.ndarray
    design_inertia: tuple[float, float]  # W_nn of the IK poses [kg]


@pytest.fixture(scope="module")
def story() -> Story:
    robot = hic.load_robot("xarm7", "xyz", end_effector_frame="link_eef")
    table = hic.Plane.table(0.10)
    ends = (np.array([0.55, -0.10, 0.10]), np.array([0.55, 0.10, 0.10]))  # [m]
    normal = np.asarray(table.normal(ends[0]), dtype=float)
    start, end = (point + 0.003 * normal for point in ends)
    line = hic.LineTrajectory(start, end, 2.0, start_time=1.7, force_normal=20.0)
    above = ends[0] - 0.03 * normal
    q_start = hic.solve_position_ik(robot, above, np.array(STORY_GUESS))
    inertias, q = [], q_start
    for s in np.linspace(0.0, 1.0, 5):
        q = hic.solve_position_ik(robot, (1.0 - s) * ends[0] + s * ends[1], q)
        task = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
        inertias.append(stability.effective_normal_inertia(task, normal))
    trajectory = hic.approach_then(line, above, 1.5, start_time=0.2)
    return Story(robot, table, line, trajectory, q_start, (min(inertias), max(inertias)))


def _story_controller(story: Story, gains, *, stiffness_estimate: bool):
    model = story.robot.with_mass_scale(STORY_MASS_SCALE)
    return hic.HybridImpedanceController(
        model,
        story.table,
        gains,
        "dob",
        control_period=PERIOD,
        posture=hic.NullSpacePosture(model, story.q_start),
        environment_stiffness=STIFFNESS if stiffness_estimate else None,
        watchdog=hic.WatchdogSettings(),  # reaction "warn": changes no torque
    )


def _story_run(story: Story, controller, duration: float = 4.5):
    plant = hic.Plant(
        story.robot,
        hic.SpringEnvironment(story.table, STIFFNESS),
        story.q_start,
        control_period=PERIOD,
        substeps=20,
    )
    return _run(controller, plant, story.trajectory, duration)


def test_the_story_branch_is_the_story(story):
    """IK poses at 2.4–2.5 kg, as docs/your-own-robot.md says."""
    low, high = story.design_inertia
    assert 2.3 < low <= high < 2.6


def test_story_dob_fixed_gains_are_warned_before_the_contact_chatters(example, story):
    with pytest.warns(ContactStabilityWarning, match="not reachable"):  # asks ζ 1: its best
        design = stability.design_force_damping(
            1.0,
            0.8,
            STIFFNESS,
            story.design_inertia,
            PERIOD,
            law="dob",
            nominal_inertia_ratio=STORY_MASS_SCALE,
        )
    assert 0.45 < design.damping_ratio < 0.6
    gains = hic.ImpedanceGains(
        alpha=0.8, damping_position=80.0, damping_force=design.damping_force, stiffness=1600.0
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error", ContactStabilityWarning)  # stable at the IK poses
        controller = _story_controller(story, gains, stiffness_estimate=True)
    log, runtime = _story_run(story, controller)
    onset = example.period_two_onset(log.time, log.v)
    assert onset is not None
    assert runtime, "no run-time ContactStabilityWarning"
    tick, message = runtime[0]
    assert re.search(r"λ_max|stable interval", message), message
    assert tick < onset.tick
    after = log.time > story.line.end_time
    swing = np.ptp(log.force_normal_true[after])
    assert swing > 2.0 * FORCE_TOLERANCE  # it does chatter: the warning was not a false alarm


def test_story_dob_scheduled_gains_hold_the_force(example, story):
    gains = _scheduled("dob", stiffness=1600.0)
    controller = _table_warnings(lambda: _story_controller(story, gains, stiffness_estimate=False))
    log, runtime = _story_run(story, controller)
    assert runtime == []
    _assert_holds(log, story.line, example.period_two_onset(log.time, log.v), controller)
