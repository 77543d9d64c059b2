"""Tests of hic.apps.plotting: the figure of a log (panels, lines, labels) and the study plot."""

from __future__ import annotations

import dataclasses
import sys
import types

import numpy as np
import pytest

from hic.apps.plotting import PANEL_LABELS, figure_for_log, plot_log, plot_study
from hic.control.controller import HybridImpedanceController
from hic.exceptions import InvalidInput, InvalidParameter, MissingDependency
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.surfaces import Plane
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import LogRecorder, SimulationLog
from hic.sim.plant import Plant
from hic.trajectory import LineTrajectory

pytest.importorskip("matplotlib")

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
LIMITS = (45.0, 15.0)  # [N m]


def labels(ax) -> list[str]:
    return [line.get_label() for line in ax.get_lines()]


def line(ax, label: str):
    (found,) = [line for line in ax.get_lines() if line.get_label() == label]
    return found


def pose_log(ticks: int = 40, nv: int = 6, seed: int = 0) -> SimulationLog:
    """A log shaped like a pose task's (m = 6, k = 3), values random."""
    rng = np.random.default_rng(seed)
    unit_normal = np.tile([0.0, 0.0, -1.0], (ticks, 1))
    return SimulationLog(
        time=np.arange(ticks) * 0.002,
        q=rng.standard_normal((ticks, nv)),
        v=rng.standard_normal((ticks, nv)),
        position=rng.standard_normal((ticks, 3)),
        position_desired=rng.standard_normal((ticks, 3)),
        error_world=1e-3 * rng.standard_normal((ticks, 6)),
        normal=unit_normal,
        constraint_rotation=np.tile(np.eye(3), (ticks, 1, 1)),
        force=rng.standard_normal((ticks, 3)),
        force_normal=rng.standard_normal(ticks),
        force_desired=np.full(ticks, 10.0),
        in_contact=np.arange(ticks) >= ticks // 2,
        tau=rng.standard_normal((ticks, nv)),
        tau_unsaturated=rng.standard_normal((ticks, nv)),
        saturated=np.zeros(ticks, dtype=bool),
        control_period=0.002,
    )


@pytest.fixture(scope="module")
def user_loop_log(planar_robot) -> SimulationLog:
    """A hand-written loop recorded with LogRecorder: no true force in the log."""
    plane = Plane((5.0, 1.0, 0.0), -2.0)
    controller = HybridImpedanceController(planar_robot, plane, control_period=1 / 500)
    q0 = solve_position_ik(planar_robot, [0.38, -0.03], [0.0, 1.5])
    plant = Plant(planar_robot, SpringEnvironment(plane), q0, substeps=5)
    trajectory = LineTrajectory([0.38, -0.03], [0.37, 0.23], 0.5, force_normal=20.0)
    recorder = LogRecorder(controller)
    for _ in range(60):
        state = plant.state
        reference = trajectory.sample(state.time)
        output = controller.compute(state.q, state.v, state.contact_force[:2], reference)
        recorder.append(state.time, reference, output, state.contact_force[:2])
        plant.step(output.tau)
    return recorder.log()


# --------------------------------------------------------------- one log
def test_planar_run_has_three_panels_with_their_lines(contact_log):
    figure = figure_for_log(contact_log, effort_limit=LIMITS)
    axes = figure.get_axes()
    assert len(axes) == 3
    assert [ax.get_ylabel() for ax in axes] == list(PANEL_LABELS[:3])
    assert axes[-1].get_xlabel() == "time [s]"
    ax_error, ax_force, ax_torque = axes
    assert labels(ax_error) == ["tangential ‖e_t‖", "normal e_n (free motion)"]
    assert labels(ax_force) == ["λ", "λ_d", "λ (true)"]
    assert labels(ax_torque)[:2] == ["τ1", "τ2"]
    for ax in axes:
        np.testing.assert_array_equal(ax.get_lines()[0].get_xdata(), contact_log.time)
        assert ax.get_legend() is not None


def test_lines_carry_the_logged_values_in_the_stated_units(contact_log):
    ax_error, ax_force, ax_torque = figure_for_log(contact_log).get_axes()
    np.testing.assert_array_equal(line(ax_force, "λ").get_ydata(), contact_log.force_normal)
    np.testing.assert_array_equal(line(ax_force, "λ_d").get_ydata(), contact_log.force_desired)
    np.testing.assert_array_equal(
        line(ax_force, "λ (true)").get_ydata(), contact_log.force_normal_true
    )
    np.testing.assert_array_equal(
        line(ax_torque, "τ2").get_ydata(), contact_log.tau_unsaturated[:, 1]
    )
    normal = np.asarray(line(ax_error, "normal e_n (free motion)").get_ydata(), dtype=float)
    assert np.all(np.isnan(normal[contact_log.in_contact]))  # force controlled there
    free = ~contact_log.in_contact
    expected = 1e3 * np.sum(contact_log.error_world * contact_log.normal, axis=1)  # [mm]
    np.testing.assert_allclose(normal[free], expected[free])
    tangential = np.asarray(line(ax_error, "tangential ‖e_t‖").get_ydata(), dtype=float)
    assert np.all(tangential >= 0.0) and tangential.max() > 0.0


def test_effort_limits_are_drawn_in_each_joints_colour(contact_log):
    ax_torque = figure_for_log(contact_log, effort_limit=LIMITS).get_axes()[2]
    limits = [line for line in ax_torque.get_lines() if line.get_linestyle() == "--"]
    levels = sorted(float(line.get_ydata()[0]) for line in limits)
    assert levels == [-45.0, -15.0, 15.0, 45.0]
    for joint, limit in enumerate(LIMITS):
        colour = line(ax_torque, f"τ{joint + 1}").get_color()
        assert {float(x.get_ydata()[0]) for x in limits if x.get_color() == colour} == {
            limit,
            -limit,
        }
    # An infinite limit (none) draws nothing; without limits, only the torques.
    ax_torque = figure_for_log(contact_log, effort_limit=[np.inf, 15.0]).get_axes()[2]
    assert len(ax_torque.get_lines()) == 2 + 2
    assert len(figure_for_log(contact_log).get_axes()[2].get_lines()) == 2


def test_contact_is_shaded(contact_log):
    ax_error = figure_for_log(contact_log).get_axes()[0]
    spans = [p for p in ax_error.patches if p.get_label() == "in contact (σ = 1)"]
    assert len(spans) == 1
    first = contact_log.time[np.argmax(contact_log.in_contact)]
    assert spans[0].get_x() == pytest.approx(first)


def test_a_users_loop_without_the_true_force(user_loop_log):
    assert user_loop_log.force_normal_true is None
    figure = figure_for_log(user_loop_log, title="my loop")
    assert len(figure.get_axes()) == 3
    assert labels(figure.get_axes()[1]) == ["λ", "λ_d"]
    assert figure._suptitle.get_text() == "my loop"


def test_pose_task_adds_the_orientation_panel():
    log = pose_log()
    figure = figure_for_log(log, effort_limit=100.0)
    axes = figure.get_axes()
    assert len(axes) == 4
    assert [ax.get_ylabel() for ax in axes] == list(PANEL_LABELS)
    assert axes[-1].get_xlabel() == "time [s]" and axes[2].get_xlabel() == ""
    assert labels(axes[3]) == ["e_θx", "e_θy", "e_θz"]
    np.testing.assert_allclose(line(axes[3], "e_θz").get_ydata(), np.degrees(log.error_world[:, 5]))
    assert labels(axes[2])[:6] == [f"τ{j}" for j in range(1, 7)]
    assert labels(axes[1]) == ["λ", "λ_d"]


def test_plot_log_writes_the_image_and_returns_its_path(contact_log, tmp_path):
    target = tmp_path / "new" / "run.png"
    assert plot_log(contact_log, target, effort_limit=LIMITS, title="run") == target
    assert target.read_bytes()[:8] == PNG_MAGIC
    svg = plot_log(pose_log(), str(tmp_path / "pose.svg"))
    assert svg.read_text().lstrip().startswith("<?xml")


def test_plot_log_accepts_a_log_read_back_from_disk(contact_log, tmp_path):
    from hic.logs.io import load_log, save_log

    log = load_log(save_log(contact_log, tmp_path / "run.npz"))
    assert plot_log(log, tmp_path / "run.png").is_file()


def test_bad_arguments_are_named(contact_log, tmp_path):
    with pytest.raises(InvalidInput, match=r"^log"):
        figure_for_log("not a log")
    empty = dataclasses.replace(contact_log, time=contact_log.time[:0])
    with pytest.raises(InvalidInput, match=r"^log"):
        figure_for_log(empty)
    with pytest.raises(InvalidParameter, match="effort_limit"):
        figure_for_log(contact_log, effort_limit=[1.0, 2.0, 3.0])
    with pytest.raises(InvalidInput, match=r"^path"):
        plot_log(contact_log, 3)
    with pytest.raises(InvalidInput, match=r"^results"):
        plot_study([], tmp_path / "x.png")


def test_missing_matplotlib_names_the_extra(contact_log, monkeypatch, tmp_path):
    monkeypatch.setitem(sys.modules, "matplotlib", None)
    monkeypatch.setitem(sys.modules, "matplotlib.figure", None)
    for call in (
        lambda: figure_for_log(contact_log),
        lambda: plot_log(contact_log, tmp_path / "x.png"),
        lambda: plot_study([], tmp_path / "x.png"),
    ):
        with pytest.raises(MissingDependency, match=r"hic\[plot\]"):
            call()
    assert not list(tmp_path.iterdir())


# ----------------------------------------------------------------- study
def case_result(name: str, log: SimulationLog):
    case = types.SimpleNamespace(name=name, description=f"{name} description")
    return types.SimpleNamespace(case=case, log=log)


def test_plot_study_draws_one_column_per_case(contact_log, user_loop_log, tmp_path, monkeypatch):
    import matplotlib.figure

    built = []
    original = matplotlib.figure.Figure.savefig

    def keep(self, *args, **kwargs):
        built.append(self)
        return original(self, *args, **kwargs)

    monkeypatch.setattr(matplotlib.figure.Figure, "savefig", keep)
    results = [case_result("sim", contact_log), case_result("loop", user_loop_log)]
    path = plot_study(results, tmp_path / "study.png", effort_limit=list(LIMITS))
    assert path.read_bytes()[:8] == PNG_MAGIC
    axes = built[0].get_axes()
    assert len(axes) == 6
    grid = np.array(axes).reshape(3, 2)
    assert grid[0, 0].get_title() == "sim\nsim description"
    assert grid[0, 1].get_title() == "loop\nloop description"
    assert [ax.get_ylabel() for ax in grid[:, 1]] == list(PANEL_LABELS[:3])
    assert labels(grid[1, 0]) == ["λ", "λ_d", "λ (true)"]
    assert labels(grid[1, 1]) == ["λ", "λ_d"]
    assert sum(line.get_linestyle() == "--" for line in grid[2, 0].get_lines()) == 4


def test_plot_study_of_planar_and_pose_cases_hides_the_unused_panel(
    contact_log, tmp_path, monkeypatch
):
    import matplotlib.figure

    built = []
    original = matplotlib.figure.Figure.savefig
    monkeypatch.setattr(
        matplotlib.figure.Figure,
        "savefig",
        lambda self, *a, **k: (built.append(self), original(self, *a, **k))[1],
    )
    plot_study(
        [case_result("planar", contact_log), case_result("pose", pose_log())],
        tmp_path / "mixed.png",
    )
    grid = np.array(built[0].get_axes()).reshape(4, 2)
    assert not grid[3, 0].get_visible() and grid[3, 1].get_visible()
    assert grid[2, 0].get_xlabel() == "time [s]"
    assert labels(grid[3, 1]) == ["e_θx", "e_θy", "e_θz"]
