"""hic sweep planar3: random 3-link arms, their task, and a short sweep end to end (issue 20)."""

from __future__ import annotations

import csv
import math

import numpy as np
import pinocchio as pin
import pytest

from hic.apps.sweep.grid import parse_axis
from hic.apps.sweep.planar3 import Planar3Base, run_planar3
from hic.apps.sweep.planar3_setup import (
    PATHS,
    build_task,
    planned_inertia,
    posture_pose,
    table_feasible,
)
from hic.apps.sweep.random_arms import (
    EFFORT_FACTOR,
    GRAVITY,
    LENGTH_RANGE,
    MASS_RANGE,
    arm_urdf,
    build_arm,
    random_arm,
    stretched_torques,
)
from hic.control.stability.schedule_table import LOG_INFINITY, LOG_ZERO, ForceRowTable
from hic.exceptions import InvalidParameter

SEEDS = range(50)
ATOL_M = 1e-9
ATOL_RAD = 1e-7
SHORT_S = 1.2  # the cell lands at 0.56 s and holds; the slide would start at 1.0 s


def test_the_same_seed_gives_the_same_arm_and_urdf():
    assert random_arm(7) == random_arm(7)
    assert arm_urdf(random_arm(7)) == arm_urdf(random_arm(7))
    assert random_arm(7) != random_arm(8)


@pytest.mark.parametrize("seed", SEEDS)
def test_masses_and_lengths_are_in_their_ranges(seed):
    spec = random_arm(seed)
    assert all(MASS_RANGE[0] <= m <= MASS_RANGE[1] for m in spec.masses)
    assert all(LENGTH_RANGE[0] <= length <= LENGTH_RANGE[1] for length in spec.lengths)
    np.testing.assert_allclose(
        spec.efforts, EFFORT_FACTOR * stretched_torques(spec.masses, spec.lengths)
    )


def test_the_model_is_the_spec():
    spec = random_arm(3)
    robot = build_arm(spec)
    model = robot.model
    np.testing.assert_allclose([model.inertias[i].mass for i in (1, 2, 3)], spec.masses)
    np.testing.assert_allclose(
        [model.jointPlacements[i].translation[0] for i in (2, 3)], spec.lengths[:2]
    )
    np.testing.assert_allclose(robot.effort_limit, spec.efforts)
    np.testing.assert_allclose(model.gravity.linear, GRAVITY)
    tip = robot.frame_position(np.zeros(3))  # stretched along +x
    np.testing.assert_allclose(tip[:2], [spec.reach, 0.0], atol=ATOL_M)
    rod = spec.masses[0] * spec.lengths[0] ** 2 / 12.0
    np.testing.assert_allclose(model.inertias[1].inertia[2, 2], rod)


@pytest.mark.parametrize("seed", range(10))
def test_the_efforts_hold_the_arm_against_gravity_anywhere(seed):
    spec = random_arm(seed)
    robot = build_arm(spec)
    data = robot.model.createData()
    rng = np.random.default_rng(seed)
    for q in rng.uniform(-math.pi, math.pi, size=(50, 3)):
        gravity = pin.computeGeneralizedGravity(robot.model, data, q)
        assert np.all(np.abs(gravity) <= np.asarray(spec.efforts) / EFFORT_FACTOR)


@pytest.mark.parametrize("seed", [-1, 1.5, True, "3", None])
def test_a_bad_seed_names_arm_seed(seed):
    with pytest.raises(InvalidParameter, match="arm_seed"):
        random_arm(seed)


@pytest.mark.parametrize("seed", [0, 16])
@pytest.mark.parametrize("path", range(len(PATHS)))
def test_the_planned_poses_are_held_by_the_posture(seed, path):
    spec = random_arm(seed)
    robot = build_arm(spec)
    task = build_task(robot, spec.reach, spec.inner_reach, PATHS[path], 15.0)
    q0 = task.start_configuration
    target = np.asarray(task.line.sample(task.line.start_time + 0.5).position)
    q = posture_pose(robot, target, q0, q0)
    dynamics = robot.compute_task_dynamics(q, np.zeros(3))
    np.testing.assert_allclose(dynamics.position[:2], target, atol=ATOL_M)
    null = np.eye(3) - dynamics.mass_matrix_inv_jacobian_t @ dynamics.inertia @ dynamics.jacobian
    np.testing.assert_allclose(null @ (q0 - q), 0.0, atol=ATOL_RAD)
    inertia = planned_inertia(robot, task)
    assert inertia.shape == (41,) and np.all(inertia > 0.0)


def _table(stable: list[bool]) -> ForceRowTable:
    n = len(stable)
    return ForceRowTable(
        log_inertia_start=math.log(0.1),
        log_inertia_step=math.log(10.0) / 6.0,
        log_damping=np.zeros(n),
        log_low=np.where(stable, LOG_ZERO, LOG_INFINITY),
        log_high=np.where(stable, LOG_INFINITY, LOG_ZERO),
        environment_stiffness=(1e5, 1e5),
        damping_ratio=1.0,
        unreached=(),
        infeasible=tuple(0.1 * 10 ** (i / 6) for i in range(n) if not stable[i]),
    )


def test_feasible_needs_every_sample_the_schedule_interpolates_between():
    table = _table([True] * 6 + [False] + [True] * 6)  # W_nn 0.1 ... 10 kg, 1 kg unstable
    assert table_feasible(table, 0.12, 0.6)
    assert not table_feasible(table, 0.5, 0.9)  # 0.9 lies between 0.68 and 1 kg
    assert not table_feasible(table, 1.2, 2.0)  # 1.2 lies between 1 and 1.47 kg
    assert table_feasible(table, 1.5, 9.0)
    assert not table_feasible(table, 0.05, 0.2)  # below the table
    assert not table_feasible(table, 5.0, 20.0)  # above it


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"gains": "adaptive"}, "gains"),
        ({"law": "pid"}, "law"),
        ({"path": 2}, "path"),
        ({"arm_seed": -3}, "arm_seed"),
        ({"environment_stiffness": -1.0}, "environment_stiffness"),
        ({"duration_s": math.inf}, "duration_s"),
        ({"substeps": 0}, "substeps"),
    ],
)
def test_a_bad_cell_names_its_parameter(change, name):
    with pytest.raises(InvalidParameter, match=name):
        Planar3Base(**change)
    with pytest.raises(InvalidParameter, match=name):
        run_planar3(Planar3Base(), change, {"refusal": None}, True)


@pytest.mark.parametrize(
    ("axis", "name"),
    [
        ("gains=fixed,adaptive", "gains"),
        ("arm_seed=0.5", "arm_seed"),
        ("law=model_based,pid", "law"),
        ("mass_scale=0.5,1", "grid"),  # the paper's and the scenarios', not planar3's
    ],
)
def test_a_bad_axis_names_its_parameter(axis, name):
    with pytest.raises(InvalidParameter, match=name):
        parse_axis(axis, "planar3")


def test_a_bad_value_stops_the_sweep_before_any_cell(tmp_path):
    pytest.importorskip("pyarrow")
    from hic.apps.sweep import sweep

    with pytest.raises(InvalidParameter, match="path"):
        sweep(Planar3Base(), ["path=0,5"], tmp_path / "a", scheduler="serial")
    with pytest.raises(InvalidParameter, match="environment_stiffness"):
        sweep(Planar3Base(), {"environment_stiffness": [1e5, -1.0]}, tmp_path / "b")
    assert not (tmp_path / "a" / "cells.csv").exists()


def test_planar3_axes_are_parsed_with_their_types():
    assert parse_axis("arm_seed=0:39:40", "planar3").values == tuple(range(40))
    stiffness = parse_axis("environment_stiffness=1e4:1e6:3:log", "planar3")
    np.testing.assert_allclose(stiffness.values, [1e4, 1e5, 1e6])
    assert parse_axis("gains=fixed,scheduled", "planar3").values == ("fixed", "scheduled")


def test_two_cells_through_the_command_line(tmp_path, capsys):
    pytest.importorskip("distributed")
    pytest.importorskip("pyarrow")
    pytest.importorskip("matplotlib")
    from hic.apps.cli import main

    code = main(
        [
            "sweep",
            "planar3",
            "--grid",
            "arm_seed=0",
            "--grid",
            "gains=fixed,scheduled",
            "--grid",
            f"duration_s={SHORT_S}",
            "--law",
            "model_based",
            "--serial",
            "--quiet",
            "--out",
            str(tmp_path),
        ]
    )
    assert code == 0
    out = capsys.readouterr().out
    assert "2 cells" in out and "scheduled: 1 of 1 feasible cells (100.0 %)" in out
    assert (tmp_path / "schedule.png").stat().st_size > 0
    with open(tmp_path / "cells.csv", newline="") as stream:
        rows = {row["gains"]: row for row in csv.DictReader(stream)}
    assert set(rows) == {"fixed", "scheduled"}
    for row in rows.values():
        assert row["outcome"] == "settled" and row["error"] == ""
        assert row["feasible"] == "true" and row["held_contact"] == "true"
        assert row["watchdog_events"] == "0" and row["stability_warnings"] == "0"
        low, high = float(row["path_inertia_min"]), float(row["path_inertia_max"])
        assert low <= float(row["log_inertia_min"]) * 1.01
        assert float(row["log_inertia_max"]) <= high * 1.01
    assert rows["fixed"]["fixed_design_feasible"] == "true"
    assert rows["fixed"]["gains_used"].startswith("B_fd = ")


def test_a_sweep_through_the_api_counts_the_targets(tmp_path):
    pytest.importorskip("pyarrow")
    from hic.apps.sweep import schedule_agreement, sweep

    base = Planar3Base(law="model_based", duration_s=SHORT_S)
    grid = {"arm_seed": [0], "environment_stiffness": [1e5], "gains": ["fixed", "scheduled"]}
    result = sweep(base, grid, tmp_path, scheduler="serial")
    assert result.ran == 2 and result.counts == {"settled": 2}
    counts = schedule_agreement(result.table, base)
    assert (counts.scheduled_feasible, counts.scheduled_clean) == (1, 1)
    assert (counts.fixed_cells, counts.fixed_lost, counts.failed) == (1, 0, 0)
    assert counts.targets_met
