"""hic.sim.loop.simulate: the run-size check, the log of a run that fails early, the jitter.

- The run-size check counts dynamics evaluations, and an RK4 substep is four
  of them: a run within MAX_PLANT_SUBSTEPS substeps but beyond it in
  evaluations is refused (before the first tick), the same run with Euler is not.
- A run that raises right after its first tick (or during it) still hands
  over the log of the ticks done.
- Period jitter holds each torque for T (1 + u), u uniform in [−j, j]:
  symmetric about T, not only within its bounds.
"""

from __future__ import annotations

import numpy as np
import pytest

import hic.sim.plant
from hic.control.controller import HybridImpedanceController
from hic.exceptions import ResourceLimitExceeded
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import MAX_PLANT_SUBSTEPS, SimulationLog, simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
"""The paper's surface, 5x + y − 2 = 0."""
FREE_START = (0.38, -0.03)
"""The paper's start, in free space [m]."""
PERIOD = 0.002
"""Control period [s]."""
JITTER = 0.3
"""Relative period jitter [1]."""
JITTER_TICKS = 3000
"""Ticks of the jitter run (the standard error of the mean of u is 0.3/√(3 × 3000))."""
MEAN_ATOL = 4.0 * JITTER / np.sqrt(3.0 * JITTER_TICKS)
"""Four standard errors of the mean of JITTER × u, u uniform in [−1, 1] [1]."""


class Stop(Exception):
    """Raised by a callback to end a run."""


@pytest.fixture
def no_steps(monkeypatch):
    """Fail the test if a plant is stepped."""

    def step(*args, **kwargs):
        raise AssertionError("Plant.step was called: the work started before the refusal")

    monkeypatch.setattr(hic.sim.plant.Plant, "step", step)


def _loop(robot, *, substeps=4, integrator="rk4", stiffness=1e5):
    q0 = solve_position_ik(robot, FREE_START, [0.0, 1.5])
    controller = HybridImpedanceController(robot, PLANE, backend="python")  # the loop is tested
    plant = Plant(
        robot,
        SpringEnvironment(PLANE, stiffness),
        q0,
        substeps=substeps,
        integrator=integrator,
        backend="python",
    )
    trajectory = LineTrajectory(FREE_START, (0.37, 0.23), 0.5, force_normal=20.0)
    return controller, plant, trajectory


# ------------------------------------------------------------- run size
def _duration_between(evaluations_per_tick_low: int, evaluations_per_tick_high: int) -> float:
    """A duration [s] whose ticks × low are within MAX_PLANT_SUBSTEPS and ticks × high beyond."""
    ticks = MAX_PLANT_SUBSTEPS // evaluations_per_tick_high + 1
    assert (
        ticks * evaluations_per_tick_low <= MAX_PLANT_SUBSTEPS < ticks * evaluations_per_tick_high
    )
    return ticks * PERIOD


def test_the_run_size_counts_the_four_rk4_stages(planar_robot, no_steps):
    controller, plant, trajectory = _loop(planar_robot, substeps=4, integrator="rk4")
    assert plant.evaluations_per_period == 16
    duration = _duration_between(4, 16)  # within the cap in substeps, beyond it in evaluations
    with pytest.raises(ResourceLimitExceeded, match=r"^duration: .*MAX_PLANT_SUBSTEPS") as info:
        simulate(controller, plant, trajectory, duration, log_every=1000)
    assert "16 substeps per tick" in str(info.value)


def test_the_same_run_with_euler_substeps_is_within_the_cap(planar_robot):
    controller, plant, trajectory = _loop(planar_robot, substeps=4, integrator="euler")
    assert plant.evaluations_per_period == 4

    def stop_at_once(tick):
        raise Stop

    with pytest.raises(Stop) as info:  # not refused: the run starts
        simulate(controller, plant, trajectory, _duration_between(4, 16), on_tick=stop_at_once)
    assert len(info.value.partial_log.time) == 1


def test_the_rk4_run_just_within_the_cap_starts(planar_robot):
    controller, plant, trajectory = _loop(planar_robot, substeps=4, integrator="rk4")
    ticks = MAX_PLANT_SUBSTEPS // 16

    def stop_at_once(tick):
        raise Stop

    with pytest.raises(Stop):
        simulate(
            controller, plant, trajectory, ticks * PERIOD, on_tick=stop_at_once, log_every=1000
        )


# ------------------------------------------------------------- partial log
@pytest.mark.parametrize("fail_at", [0, 1, 2])
def test_a_run_failing_after_its_first_ticks_keeps_them(planar_robot, fail_at):
    controller, plant, trajectory = _loop(planar_robot)

    def stop(tick):
        if tick.index == fail_at:
            raise Stop

    with pytest.raises(Stop) as info:
        simulate(controller, plant, trajectory, 1.0, on_tick=stop)
    log = info.value.partial_log
    assert isinstance(log, SimulationLog)
    assert len(log.time) == fail_at + 1
    np.testing.assert_allclose(log.time, PERIOD * np.arange(fail_at + 1))
    assert f"stopped after {fail_at + 1} ticks" in "\n".join(info.value.__notes__)


def test_a_plant_failing_in_its_first_step_keeps_the_first_tick(planar_robot, monkeypatch):
    controller, plant, trajectory = _loop(planar_robot)

    def fail(*args, **kwargs):
        raise Stop

    monkeypatch.setattr(plant, "step", fail)
    with pytest.raises(Stop) as info:
        simulate(controller, plant, trajectory, 1.0)
    assert len(info.value.partial_log.time) == 1
    assert info.value.partial_log.time[0] == 0.0


def test_a_run_failing_before_its_first_tick_has_no_log(planar_robot, monkeypatch):
    controller, plant, trajectory = _loop(planar_robot)

    def fail(*args, **kwargs):
        raise Stop

    monkeypatch.setattr(controller, "compute", fail)
    with pytest.raises(Stop) as info:
        simulate(controller, plant, trajectory, 1.0)
    assert info.value.partial_log is None


# ------------------------------------------------------------- jitter
def _held_durations(robot, jitter: float, seed: int, ticks: int) -> np.ndarray:
    controller, plant, trajectory = _loop(robot, substeps=1, integrator="euler")
    held, step = [], plant.step

    def recording_step(tau, duration=None):
        held.append(PERIOD if duration is None else duration)
        return step(tau, duration=duration)

    plant.step = recording_step
    simulate(controller, plant, trajectory, ticks * PERIOD, period_jitter=jitter, seed=seed)
    return np.asarray(held)


def test_period_jitter_is_symmetric_about_the_period(planar_robot):
    held = _held_durations(planar_robot, JITTER, seed=3, ticks=JITTER_TICKS)
    assert held.size == JITTER_TICKS
    u = held / PERIOD - 1.0
    assert np.all(np.abs(u) <= JITTER)
    assert abs(u.mean()) < MEAN_ATOL
    # Both halves are filled, evenly: as many ticks longer as shorter, out to both bounds.
    assert abs(np.mean(u > 0.0) - 0.5) < 0.03
    assert u.min() < -0.95 * JITTER and u.max() > 0.95 * JITTER
    np.testing.assert_allclose(
        np.quantile(u, [0.25, 0.75]), [-0.5 * JITTER, 0.5 * JITTER], atol=0.03
    )


def test_period_jitter_is_seeded_and_off_by_default(planar_robot):
    first = _held_durations(planar_robot, JITTER, seed=5, ticks=50)
    again = _held_durations(planar_robot, JITTER, seed=5, ticks=50)
    other = _held_durations(planar_robot, JITTER, seed=6, ticks=50)
    np.testing.assert_array_equal(first, again)
    assert not np.array_equal(first, other)
    np.testing.assert_array_equal(_held_durations(planar_robot, 0.0, seed=5, ticks=50), PERIOD)
