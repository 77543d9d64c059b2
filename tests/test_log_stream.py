"""hic.logs.stream: a log streamed to disk equals the one in memory; partial files; mmap."""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest
from _log_checks import assert_logs_identical

import hic.logs.recording
from hic.control.controller import HybridImpedanceController
from hic.exceptions import InvalidInput, InvalidParameter
from hic.logs.io import load_log, save_log
from hic.logs.log import ARRAY_FIELDS
from hic.logs.recording import LogRecorder
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import simulate
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

PLANE = Plane((5.0, 1.0, 0.0), -2.0)
CHUNK = 64
"""Rows per chunk in these tests: a 0.6 s run (300 ticks) is 4 full chunks and a rest."""


@pytest.fixture(autouse=True)
def small_chunks(monkeypatch):
    monkeypatch.setattr(hic.logs.recording, "CHUNK_ROWS", CHUNK)


def _parts(robot):
    q0 = solve_position_ik(robot, [0.38, -0.03], [0.0, 1.5])
    controller = HybridImpedanceController(robot, PLANE, law="dob")
    plant = Plant(robot, SpringEnvironment(PLANE), q0, substeps=2)
    trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
    return controller, plant, trajectory


def _run(robot, **kwargs):
    return simulate(*_parts(robot), 0.6, **kwargs)


@pytest.fixture(scope="module")
def in_memory(planar_robot):
    log = _run(planar_robot)
    assert log.in_contact.any() and len(log.time) == 300
    return log


def _files(directory):
    return sorted(path.name for path in directory.iterdir())


@pytest.mark.parametrize("every", [1, 3])
def test_a_streamed_log_equals_the_log_in_memory(planar_robot, in_memory, tmp_path, every):
    path = tmp_path / "run.npz"
    streamed = _run(planar_robot, log_to=path, log_every=every)
    assert _files(tmp_path) == ["run.npz"]  # the parts are gone
    expected = in_memory.every(every)
    assert_logs_identical(streamed, expected)  # mapped from the file
    assert not streamed.tau.flags.writeable
    assert_logs_identical(load_log(path), expected)  # read into memory
    assert_logs_identical(load_log(path, mmap=True), expected)


def test_a_streamed_file_is_the_file_save_log_writes(in_memory, planar_robot, tmp_path):
    streamed = tmp_path / "streamed.npz"
    _run(planar_robot, log_to=streamed)
    saved = save_log(in_memory, tmp_path / "saved.npz")
    with np.load(streamed) as a, np.load(saved) as b:
        assert sorted(a.files) == sorted(b.files)
        assert json.loads(str(a["__hic_log__"])) == json.loads(str(b["__hic_log__"]))
    assert_logs_identical(load_log(saved, mmap=True), in_memory)


def test_a_run_that_raises_leaves_a_readable_partial_file(planar_robot, in_memory, tmp_path):
    class Stop(Exception):
        pass

    def stop(tick):
        if tick.index == 150:
            raise Stop

    path = tmp_path / "partial.npz"
    with pytest.raises(Stop) as info:
        _run(planar_robot, log_to=path, on_tick=stop)
    assert _files(tmp_path) == ["partial.npz"]
    assert "written to" in "".join(getattr(info.value, "__notes__", [""]))
    partial = info.value.partial_log
    rows = {name: getattr(in_memory, name)[:151] for name in ARRAY_FIELDS}
    expected = dataclasses.replace(in_memory, **rows)
    assert_logs_identical(partial, expected)
    assert_logs_identical(load_log(path), expected)


def test_a_run_that_raises_before_its_first_tick_leaves_no_file(planar_robot, tmp_path):
    controller, plant, trajectory = _parts(planar_robot)

    class Broken:
        def measure(self, state):
            raise RuntimeError("sensor unplugged")

    with pytest.raises(RuntimeError) as info:
        simulate(controller, plant, trajectory, 0.1, Broken(), log_to=tmp_path / "none.npz")
    assert info.value.partial_log is None
    assert _files(tmp_path) == []


def test_a_streaming_recorder_in_a_loop_writes_its_file_on_an_error(planar_robot, tmp_path):
    controller, plant, trajectory = _parts(planar_robot)
    path = tmp_path / "loop.npz"
    times = []
    with pytest.raises(KeyboardInterrupt), LogRecorder(controller, stream_to=path) as recorder:
        for _ in range(200):
            state = plant.state
            reference = trajectory.sample(state.time)
            output = controller.compute(state.q, state.v, state.contact_force[:2], reference)
            recorder.append(state.time, reference, output, state.contact_force[:2])
            times.append(state.time)
            if len(times) == 130:
                raise KeyboardInterrupt
            plant.step(output.tau)
    log = load_log(path)
    np.testing.assert_array_equal(log.time, times)
    assert log.force_true is None  # a loop without the true force
    with pytest.raises(InvalidParameter, match=r"^LogRecorder: expected an open recorder"):
        recorder.append(0.0, reference, output, state.contact_force[:2])
    assert recorder.close() == path  # closing again: the same file


def test_an_empty_streaming_recorder_writes_nothing(planar_robot, tmp_path):
    controller, _, _ = _parts(planar_robot)
    with LogRecorder(controller, stream_to=tmp_path / "empty.npz"):
        pass
    assert _files(tmp_path) == []
    recorder = LogRecorder(controller, stream_to=tmp_path / "empty.npz")
    with pytest.raises(InvalidParameter, match=r"^LogRecorder: expected at least one"):
        recorder.log()
    assert _files(tmp_path) == []


@pytest.mark.parametrize("value", ["run.csv", "run", 3, b"run.npz"])
def test_a_stream_target_that_is_not_an_npz_is_refused(planar_robot, tmp_path, value):
    controller, plant, trajectory = _parts(planar_robot)
    target = tmp_path / value if isinstance(value, str) else value
    with pytest.raises(InvalidInput, match=r"^stream_to: "):
        LogRecorder(controller, stream_to=target)
    with pytest.raises(InvalidInput, match=r"^log_to: "):
        simulate(controller, plant, trajectory, 0.1, log_to=target)
    assert _files(tmp_path) == []


def test_a_thinned_log_round_trips_with_its_record_every(in_memory, tmp_path):
    thinned = in_memory.every(4)
    for suffix in (".npz", ".csv"):
        loaded = load_log(save_log(thinned, tmp_path / f"thin{suffix}"))
        assert loaded.record_every == 4 and loaded.sample_period == thinned.sample_period
        assert_logs_identical(loaded, thinned)
    every_tick = tmp_path / "full.csv"
    save_log(in_memory, every_tick)
    assert "record_every" not in every_tick.read_text().splitlines()[0]  # files as before


def test_mmap_is_for_an_npz_only(in_memory, tmp_path):
    path = save_log(in_memory, tmp_path / "run.csv")
    with pytest.raises(InvalidInput, match=r"^mmap: "):
        load_log(path, mmap=True)
    with pytest.raises(InvalidInput, match=r"^mmap: "):
        load_log(save_log(in_memory, tmp_path / "run.npz"), mmap=1)


def test_a_header_with_a_bad_record_every_is_not_a_log(in_memory, tmp_path):
    path = save_log(in_memory.every(2), tmp_path / "run.csv")
    lines = path.read_text().splitlines(keepends=True)
    lines[0] = lines[0].replace('"record_every":2', '"record_every":0')
    path.write_text("".join(lines))
    with pytest.raises(InvalidInput, match=r"^path: .*record_every 0"):
        load_log(path)
