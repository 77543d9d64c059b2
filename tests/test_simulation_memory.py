"""Memory of a run's log: preallocated columns, at most 0.5 kB per tick.

Measured with ``tracemalloc`` (NumPy reports its buffers to it) as the growth
of the memory a finished run keeps, from a shorter run to a longer one, so
that what any run keeps whatever its length (the controller, caches) cancels.
Memory is deterministic: this is not a timed test.
"""

from __future__ import annotations

import dataclasses
import gc
import tracemalloc
import warnings

import pytest

import hic.logs.recording
from hic.apps.scenarios import get_scenario, prepare_scenario, run_scenario, scenario_cases
from hic.apps.study import StudyConfig, paper_cases, run_case
from hic.control.controller import HybridImpedanceController
from hic.logs.log import ARRAY_FIELDS
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import log_bytes_per_tick, simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)

BUDGET_BYTES_PER_TICK = 500
"""The target of issue 9: ≤ 0.5 kB per logged tick."""


def _planar(duration):
    config = dataclasses.replace(StudyConfig(), duration_s=duration, substeps=2)
    return run_case(config, paper_cases()[0]).log


@pytest.fixture(scope="module")
def panda_pose():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        prepared = prepare_scenario(get_scenario("panda_tilted_plane"))
    assert prepared.robot.task_dimension == 6 and prepared.robot.nv == 7
    case = scenario_cases(prepared.scenario)[0]

    def run(duration):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return run_scenario(prepared, case, substeps=2, duration_s=duration).log

    return run


def _kept_bytes(run, duration):
    """Bytes a finished run keeps (its log alive), and its tick count."""
    gc.collect()
    tracemalloc.start()
    try:
        before = tracemalloc.get_traced_memory()[0]
        log = run(duration)
        gc.collect()
        kept = tracemalloc.get_traced_memory()[0] - before
    finally:
        tracemalloc.stop()
    return kept, len(log.time) * log.record_every, log


def _bytes_per_tick(run, durations=(0.4, 1.0)):
    """Memory a run keeps per control tick (logged or not) [bytes]."""
    run(0.02)  # imports, caches
    short, short_ticks, _ = _kept_bytes(run, durations[0])
    long, long_ticks, log = _kept_bytes(run, durations[1])
    return (long - short) / (long_ticks - short_ticks), log


def _array_bytes_per_row(log):
    arrays = [getattr(log, name) for name in ARRAY_FIELDS if name != "normal"]
    return sum(a.nbytes for a in arrays if a is not None) / len(log.time)


def test_planar_arm_log_is_at_most_half_a_kilobyte_per_tick():
    per_tick, log = _bytes_per_tick(_planar)
    assert per_tick <= BUDGET_BYTES_PER_TICK
    # The limits' estimate covers it (tracemalloc also sees a few incidental
    # allocations of the run: 10 % margin; the rows themselves are exact below).
    assert per_tick <= 1.1 * log_bytes_per_tick(2, 2, 2, 2)
    # 27 floats and 3 bools per row; normal is a view of R's row, not a copy.
    assert _array_bytes_per_row(log) == 27 * 8 + 3
    assert log.normal.base is not None


def test_panda_pose_log_is_at_most_half_a_kilobyte_per_tick(panda_pose):
    per_tick, log = _bytes_per_tick(panda_pose)
    assert per_tick <= BUDGET_BYTES_PER_TICK
    assert per_tick <= 1.1 * log_bytes_per_tick(7, 7, 3, 6)
    assert _array_bytes_per_row(log) == 59 * 8 + 3


def _simulate(**kwargs):
    def run(duration):
        robot = load_robot("planar_2link")
        q0 = solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])
        controller = HybridImpedanceController(robot, PLANE)
        plant = Plant(robot, SpringEnvironment(PLANE), q0, substeps=2)
        trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
        return simulate(controller, plant, trajectory, duration, **kwargs)

    return run


def test_a_log_of_every_tenth_tick_keeps_a_tenth_of_the_memory():
    # A few kB vary between runs of any length: long runs make them small per tick.
    full, _ = _bytes_per_tick(_simulate(), (0.4, 2.0))
    tenth, log = _bytes_per_tick(_simulate(log_every=10), (0.4, 2.0))
    assert log.record_every == 10
    assert full <= BUDGET_BYTES_PER_TICK
    assert tenth <= full / 10 + 8  # a row per 10 ticks; nothing kept per tick


def test_a_log_streamed_to_disk_keeps_a_chunk_in_memory(tmp_path, monkeypatch):
    monkeypatch.setattr(hic.logs.recording, "CHUNK_ROWS", 64)
    paths = iter(range(10))
    streamed, log = _bytes_per_tick(
        lambda d: _simulate(log_to=tmp_path / f"{next(paths)}.npz")(d), (0.4, 2.0)
    )
    assert len(log.time) == 1000
    assert abs(streamed) <= 8  # bounded: the chunk, whatever the run's length
