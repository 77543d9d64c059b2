"""hic.apps.bench: recorded contact inputs, their replay, the report (no timed assertions)."""

import dataclasses
import json
import warnings

import numpy as np
import pytest

import hic
import hic.apps.bench
import hic.exceptions
from hic.apps.bench import (
    BenchmarkReport,
    Spread,
    build_cases,
    record_inputs,
    replay,
    run_benchmark,
    select_cases,
)
from hic.apps.bench.growth import growth_rows
from hic.apps.bench.recording import SETTLE_TICKS, SLIDING_SPEED_M_S
from hic.apps.bench.timing import Block, interleave, interleave_groups

FORCE_TOLERANCE_N = 1.0
"""|λ − λ_d| allowed in a recorded window (after the impact, sliding at 20 N)."""

REPLAY_TOLERANCE_NM = 1e-9
"""A controller built as the run's must reproduce the run's torques to rounding."""

CALLS = 20


@pytest.fixture(scope="module")
def recorded():
    """Short windows of the paper's first case and the Panda on the sphere (the Ṙ branch)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        cases = build_cases(["ideal-model-based", "panda_sphere_circle/dob"])
        return {case.name: (case, record_inputs(case, CALLS)) for case in cases}


@pytest.fixture(scope="module")
def report():
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return run_benchmark(["ideal-model-based"], quick=True, mujoco=False)


@pytest.mark.parametrize("name", ["ideal-model-based", "panda_sphere_circle/dob"])
def test_the_recorded_window_is_in_contact_and_sliding_at_the_desired_force(recorded, name):
    _, inputs = recorded[name]
    window = inputs.window
    assert len(window) == CALLS
    assert inputs.window_start > SETTLE_TICKS
    assert all(tick.in_contact for tick in window)  # σ = 1
    assert all(tick.sliding_speed > SLIDING_SPEED_M_S for tick in window)
    for tick in window:
        assert abs(tick.force_normal - tick.reference.force_normal) < FORCE_TOLERANCE_N
        assert tick.reference.force_normal == pytest.approx(20.0)
    # The ticks before the window start in free space: the replay begins where the run did.
    assert not inputs.ticks[0].in_contact


def test_the_sphere_window_runs_the_rotating_frame_branch(recorded):
    _, inputs = recorded["panda_sphere_circle/dob"]
    assert all(tick.rotation_rate > 0.0 for tick in inputs.window)  # Ṙ ≠ 0
    _, plane = recorded["ideal-model-based"]
    assert all(tick.rotation_rate == 0.0 for tick in plane.window)  # planar: Ṙ skipped


@pytest.mark.parametrize("name", ["ideal-model-based", "panda_sphere_circle/dob"])
@pytest.mark.parametrize("backend", ["python", "native"])
def test_a_fresh_controller_replays_the_run_s_torques(recorded, name, backend):
    case, inputs = recorded[name]
    controller = case.make_controller(backend)
    assert replay(controller, inputs) < REPLAY_TOLERANCE_NM


def test_cases_select_by_name_and_group():
    assert select_cases(["paper"]) == [
        "ideal-model-based",
        "dob-model-error",
        "model-based-model-error",
    ]
    assert select_cases(["ur5_tilted_plane", "ideal-model-based"]) == [
        "ideal-model-based",
        "ur5_tilted_plane/model-based",
        "ur5_tilted_plane/dob",
    ]
    assert "baxter_plane/model-based" in select_cases(None)
    with pytest.raises(hic.exceptions.InvalidInput, match="cases"):
        select_cases(["no_such_case"])
    with pytest.raises(hic.exceptions.InvalidInput, match="'p'"):  # a string is not a list of names
        select_cases("paper")  # type: ignore[arg-type]


def test_the_report_has_one_case_and_its_growth_row(report):
    assert report.rounds == 3 and report.seed == 0 and report.clock == "cpu"
    (case,) = report.cases
    assert case.case == "ideal-model-based" and case.nv == 2 and case.law == "model_based"
    assert case.inputs == report.calls
    assert case.plant_in_contact
    assert case.replay_error < REPLAY_TOLERANCE_NM
    for spread in (case.step_reference, case.floor, case.substep, case.aba):
        assert 0.0 < spread.p25 <= spread.median <= spread.p75
    assert case.ratio_reference > 0.0 and case.ratio_substep > 0.0
    assert case.realtime_hic > 0.0 and case.realtime_mujoco is None  # mujoco=False
    assert case.simulated_s == pytest.approx(0.4)
    (row,) = report.growth
    assert row.nv == 2 and row.growth_reference == 1.0 and row.growth_floor == 1.0
    assert report.machine.cores >= 1 and report.machine.python


def test_the_report_round_trips_through_json(report):
    data = json.loads(json.dumps(report.to_dict()))
    assert BenchmarkReport.from_dict(data) == report


def test_the_markdown_names_the_columns_and_the_machine(report):
    text = report.format_markdown()
    assert "| case | robot | law | step µs (python) |" in text
    assert "| ideal-model-based | planar_2link xy | model_based |" in text
    assert "| robot | nv |" in text
    assert f"machine: {report.machine.cpu}" in text


def test_growth_is_relative_to_the_smallest_robot(report):
    (small,) = report.cases
    large = dataclasses.replace(
        small,
        case="big",
        robot="big xyz",
        nv=7,
        step_reference=Spread(300.0, 290.0, 310.0),
        floor=Spread(4 * small.floor.median, 0.0, 0.0),
    )
    rows = growth_rows([large, small], ["big", small.case])
    assert [row.nv for row in rows] == [2, 7]
    assert rows[1].growth_reference == pytest.approx(300.0 / small.step_reference.median)
    assert rows[1].growth_floor == pytest.approx(4.0)


def test_interleave_rotates_the_order_every_round():
    calls: list[str] = []
    blocks = {name: Block(lambda name=name: calls.append(name), 1) for name in "abc"}
    samples = interleave(blocks, rounds=3, seed=1)
    assert all(len(values) == 3 for values in samples.values())
    rounds = [calls[i : i + 3] for i in range(0, 9, 3)]
    assert all(sorted(r) == ["a", "b", "c"] for r in rounds)
    assert len({r[0] for r in rounds}) == 3  # each candidate goes first once


def test_interleave_groups_visits_every_case_each_round_keeping_its_blocks_together():
    calls: list[str] = []

    def block(label):
        return Block(lambda: calls.append(label), 2)

    groups = {case: {name: block(f"{case}.{name}") for name in "xy"} for case in "ABC"}
    samples = interleave_groups(groups, rounds=3, seed=0)
    assert all(len(samples[case][name]) == 3 for case in "ABC" for name in "xy")
    rounds = [calls[i : i + 6] for i in range(0, 18, 6)]
    for visited in rounds:
        cases = [label[0] for label in visited]
        assert sorted(cases) == sorted("AABBCC")
        assert all(cases[i] == cases[i + 1] for i in range(0, 6, 2))  # a case's blocks adjacent
    assert len({r[0][0] for r in rounds}) == 3  # each case goes first once


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"rounds": 0}, "rounds"),
        ({"calls": 1.5}, "calls"),
        ({"plant_periods": -1}, "plant_periods"),
        ({"seed": -1}, "seed"),
        ({"quick": "yes"}, "quick"),
        ({"clock": "sundial"}, "clock"),
        ({"cases": ["nope"]}, "cases"),
    ],
)
def test_bad_arguments_raise_naming_them(kwargs, name):
    with pytest.raises(hic.exceptions.InvalidInput, match=name):
        run_benchmark(**kwargs)


def test_import_hic_does_not_import_the_benchmark():
    import subprocess
    import sys

    code = (
        "import sys, hic; print('hic.apps.bench' in sys.modules); "
        "import hic.apps.bench; print(callable(hic.apps.bench.run_benchmark))"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "True"]


def test_spread_is_the_median_and_quartiles():
    spread = Spread.of([1.0, 2.0, 3.0, 4.0, 5.0])
    assert (spread.p25, spread.median, spread.p75) == (2.0, 3.0, 4.0)
    assert spread.format() == "3.0 [2.0–4.0]"
    assert np.isfinite(spread.median)


def test_rebuild_controller_copies_the_arguments_and_replaces_the_changes():
    from hic.apps.bench.case import rebuild_controller

    robot = hic.load_robot("planar_2link")
    plane = hic.Plane((5.0, 1.0, 0.0), -2.0)
    base = hic.HybridImpedanceController(
        robot,
        plane,
        hic.ImpedanceGains(damping_force=120.0),
        "dob",
        control_period=0.001,
        effort_limit=30.0,
        tangential_force_feedback="normal_only",
        backend="python",
    )
    same = rebuild_controller(base)
    assert same is not base and same.backend == "python"
    for name in ("gains", "control_period", "tangential_force_feedback", "surface"):
        assert getattr(same, name) == getattr(base, name)
    np.testing.assert_array_equal(same.effort_limit, base.effort_limit)
    other = hic.EstimatedSurface(plane, 5.0, 0.01)
    changed = rebuild_controller(base, surface=other, backend="native")
    assert changed.surface is other and changed.backend == "native"
    assert changed.gains == base.gains
