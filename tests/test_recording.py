"""hic.logs.recording: the preallocated LogRecorder, its growth, every Nth tick, bad arguments."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from _log_checks import assert_logs_identical

from hic.control.controller import HybridImpedanceController
from hic.exceptions import InvalidInput, InvalidParameter
from hic.logs.log import ARRAY_FIELDS, SimulationLog
from hic.logs.metrics import compute_metrics
from hic.logs.recording import INITIAL_CAPACITY, LogRecorder
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
DURATION = 2.2
"""1100 ticks at 500 Hz: past the recorder's first allocation of 1024 rows."""


def _parts(planar_robot):
    q0 = solve_position_ik(planar_robot, [0.38, -0.03], [0.0, 1.5])
    controller = HybridImpedanceController(planar_robot, PLANE)
    plant = Plant(planar_robot, SpringEnvironment(PLANE), q0, substeps=2)
    trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
    return controller, plant, trajectory


@pytest.fixture(scope="module")
def recorded(planar_robot):
    """A run's log and its ticks, in and out of contact."""
    controller, plant, trajectory = _parts(planar_robot)
    ticks = []
    log = simulate(controller, plant, trajectory, DURATION, on_tick=ticks.append)
    assert len(ticks) == 1100 > INITIAL_CAPACITY
    assert log.in_contact.any() and not log.in_contact.all()
    return controller, log, ticks


def _replay(recorder: LogRecorder, ticks, *, true_force=True) -> LogRecorder:
    """Append the ticks of a run as simulate does."""
    for tick in ticks:
        state = tick.state
        extra = {}
        if true_force:
            extra = {"force_true": state.contact_force, "force_normal_true": state.force_normal}
        recorder.append(
            state.time,
            tick.reference,
            tick.output,
            tick.force,
            q=state.q,
            v=state.v,
            position=state.position,
            **extra,
        )
    return recorder


def test_simulate_logs_float64_columns_and_bool_flags(recorded):
    _, log, _ = recorded
    for name in ARRAY_FIELDS:
        value = getattr(log, name)
        kind = "b" if name in ("in_contact", "saturated", "force_held") else "f"
        assert value.dtype.kind == kind and value.dtype.itemsize == (1 if kind == "b" else 8)
    assert log.record_every == 1 and log.sample_period == log.control_period


def test_recorder_of_unknown_length_grows_by_doubling_and_equals_simulate(recorded):
    controller, log, ticks = recorded
    recorder = LogRecorder(controller)
    assert recorder.capacity == INITIAL_CAPACITY
    _replay(recorder, ticks[:INITIAL_CAPACITY])
    assert recorder.capacity == INITIAL_CAPACITY  # full, not grown yet
    _replay(recorder, ticks[INITIAL_CAPACITY:])
    assert recorder.capacity == 2 * INITIAL_CAPACITY
    assert len(recorder) == recorder.ticks == len(ticks)
    assert_logs_identical(recorder.log(), log)


def test_recorder_of_known_length_allocates_once(recorded):
    controller, log, ticks = recorded
    recorder = _replay(LogRecorder(controller, capacity=len(ticks)), ticks)
    assert recorder.capacity == len(ticks)
    grown = _replay(LogRecorder(controller, capacity=3), ticks)  # too small: it grows
    assert grown.capacity == 3 * 2**9
    assert_logs_identical(recorder.log(), log)
    assert_logs_identical(grown.log(), log)


def test_a_log_is_not_changed_by_later_steps(recorded):
    controller, _, ticks = recorded
    recorder = _replay(LogRecorder(controller), ticks[:10])
    early = recorder.log()
    copy = {name: getattr(early, name).copy() for name in ARRAY_FIELDS}
    _replay(recorder, ticks[10:])  # grows past the first arrays
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(early, name), copy[name])
    assert len(early.time) == 10


@pytest.mark.parametrize("every", [1, 2, 3, 7, 50, 1099, 5000])
def test_every_nth_tick_equals_the_full_log_sliced(recorded, every):
    controller, log, ticks = recorded
    recorder = _replay(LogRecorder(controller, every=every), ticks)
    assert recorder.ticks == len(ticks)
    assert len(recorder) == -(-len(ticks) // every)
    sliced = dataclasses.replace(
        log, record_every=every, **{name: getattr(log, name)[::every] for name in ARRAY_FIELDS}
    )
    assert_logs_identical(recorder.log(), sliced)
    assert_logs_identical(log.every(every), sliced)
    assert recorder.log().sample_period == pytest.approx(every / 500)


def test_simulate_log_every_equals_the_full_log_sliced(planar_robot, recorded):
    _, log, _ = recorded
    controller, plant, trajectory = _parts(planar_robot)
    every = simulate(controller, plant, trajectory, DURATION, log_every=4)
    assert_logs_identical(every, log.every(4))
    np.testing.assert_allclose(np.diff(every.time), every.sample_period, rtol=1e-9)


def test_metrics_of_every_nth_tick_use_its_sample_period(recorded):
    _, log, _ = recorded
    n, period = 5, log.control_period
    full, thinned = compute_metrics(log), compute_metrics(log.every(n))
    assert full.first_contact_time_s <= thinned.first_contact_time_s
    assert thinned.first_contact_time_s <= full.first_contact_time_s + (n - 1) * period + 1e-12
    # The impact speed is the mean speed along n̂ over the n periods before the row.
    row = round(thinned.first_contact_time_s / period)
    step = log.position[row, :2] - log.position[row - n, :2]
    assert thinned.impact_speed_m_s == pytest.approx(step @ log.normal[row] / (n * period))
    assert 0.0 < thinned.impact_speed_m_s < full.impact_speed_m_s  # spans the deceleration
    # The same steady window in time: its rows are the full log's, one in n.
    assert thinned.steady_force_error_n <= full.steady_force_error_n
    assert thinned.steady_force_error_n == pytest.approx(full.steady_force_error_n, abs=0.05)
    assert thinned.peak_torque_nm <= full.peak_torque_nm


def test_a_true_force_given_at_some_steps_only_is_left_out(recorded):
    controller, log, ticks = recorded
    recorder = _replay(LogRecorder(controller), ticks[:5])
    _replay(recorder, ticks[5:8], true_force=False)
    partial = recorder.log()
    assert partial.force_true is None and partial.force_normal_true is None
    never = _replay(LogRecorder(controller), ticks[:5], true_force=False)
    _replay(never, ticks[5:8])
    assert never.log().force_true is None
    np.testing.assert_array_equal(never.log().tau, log.tau[:8])


@pytest.mark.parametrize("value", [0, -1, 1.5, True, "2", None])
def test_bad_every_is_refused_naming_it(planar_robot, value):
    controller, plant, trajectory = _parts(planar_robot)
    with pytest.raises(InvalidInput, match=r"^every: expected an integer >= 1"):
        LogRecorder(controller, every=value)
    with pytest.raises(InvalidInput, match=r"^log_every: "):
        simulate(controller, plant, trajectory, 0.1, log_every=value)
    with pytest.raises(InvalidInput, match=r"^n: "):
        SimulationLog.every(simulate(controller, plant, trajectory, 0.01), value)


@pytest.mark.parametrize("value", [0, -3, 2.0, True, "10"])
def test_bad_capacity_is_refused_naming_it(planar_robot, value):
    controller, _, _ = _parts(planar_robot)
    with pytest.raises(InvalidInput, match=r"^capacity: expected an integer >= 1"):
        LogRecorder(controller, capacity=value)


def test_close_of_a_recorder_in_memory_is_an_error(recorded):
    controller, _, ticks = recorded
    recorder = _replay(LogRecorder(controller), ticks[:3])
    with pytest.raises(InvalidParameter, match=r"^LogRecorder.close: .*stream_to"):
        recorder.close()
    recorder.discard()  # nothing to discard: harmless
    assert len(recorder.log().time) == 3
