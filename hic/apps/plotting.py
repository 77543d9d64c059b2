"""Plots of runs, as in Figs. 5 and 6 of the paper: position error, force, torque (matplotlib).

:func:`plot_log` draws any :class:`~hic.sim.loop.SimulationLog`, from
:func:`hic.simulate` or from a user's own loop recorded with
:class:`hic.LogRecorder` (or read back with :func:`hic.logs.io.load_log`);
:func:`figure_for_log` returns the same figure without saving it;
:func:`plot_study` draws several runs side by side, one column each.

The panels, top to bottom, against time [s]:

(a) position error in the constraint frame [mm]: the norm of its tangential
    part ‖e_t‖ (:func:`hic.logs.metrics.tangential_error`) and its normal part
    e_n = (x_d − x)·n̂, drawn in free motion only (in contact the normal
    direction is force controlled, so e_n there is not a tracking error);
(b) the contact force λ and λ_d [N], and the true λ of the plant when the log
    has it (``force_normal_true``);
(c) the commanded joint torques [N m] (before saturation) with the actuator
    limits, when given, dashed in the same colour;
(d) for pose tasks only (six task coordinates), the orientation error [deg],
    the last three components of ``error_world``.

Ticks in contact (σ = 1) are shaded. matplotlib is an optional dependency
(``pip install 'hic[plot]'``); the figures are built without pyplot, so the
user's matplotlib backend is left as it is.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt

from hic._validation import as_effort_limit
from hic.exceptions import InvalidInput, MissingDependency
from hic.logs.metrics import tangential_error
from hic.sim.loop import SimulationLog

if TYPE_CHECKING:
    from matplotlib.figure import Figure

    from hic.apps.study import CaseResult

PANEL_LABELS = (
    "(a) position error [mm]",
    "(b) force [N]",
    "(c) torque [N m]",
    "(d) orientation error [deg]",
)
"""The y labels of the panels, top to bottom (the last one for pose tasks only)."""
_DPI = 120
_CONTACT_SHADE = {"color": "0.85", "alpha": 0.5, "linewidth": 0.0}


def _figure_class() -> type[Figure]:
    """The class matplotlib.figure.Figure, or MissingDependency naming the ``plot`` extra."""
    try:
        import matplotlib  # noqa: F401  # first: a cached submodule must not hide its package
        from matplotlib.figure import Figure
    except ImportError as err:
        raise MissingDependency("matplotlib", "plot") from err
    return Figure


def _check_log(log: object, name: str = "log") -> SimulationLog:
    if not isinstance(log, SimulationLog):
        raise InvalidInput(name, "a hic.SimulationLog", type(log).__name__)
    if len(log.time) == 0:
        raise InvalidInput(name, "a log with at least one tick", "an empty log")
    return log


def _is_pose(log: SimulationLog) -> bool:
    """True for a pose task: rotational coordinates after the k translational ones."""
    return bool(log.error_world.shape[1] > log.normal.shape[1])


def _shade_contact(ax: Any, time: np.ndarray, in_contact: np.ndarray, label: str | None) -> None:
    """Shade the spans of ticks in contact; the first one carries ``label``."""
    flags = np.asarray(in_contact, dtype=bool)
    edges = np.flatnonzero(np.diff(np.concatenate([[False], flags, [False]]).astype(int)))
    period = float(np.median(np.diff(time))) if len(time) > 1 else 0.0
    for start, stop in zip(edges[::2], edges[1::2], strict=True):
        ax.axvspan(time[start], time[stop - 1] + period, label=label, **_CONTACT_SHADE)
        label = None


def _draw_log(axes: Sequence[Any], log: SimulationLog, effort_limit: np.ndarray | None) -> None:
    """Draw the panels of one log into ``axes`` (3, or 4 for a pose task), top to bottom."""
    k = log.normal.shape[1]
    time = np.asarray(log.time, dtype=float)
    normal_error = np.sum(log.error_world[:, :k] * log.normal, axis=1)
    normal_error = np.where(log.in_contact, np.nan, normal_error)
    tangent_error = np.linalg.norm(tangential_error(log), axis=1)
    ax_error, ax_force, ax_torque = axes[:3]
    ax_error.plot(time, 1e3 * tangent_error, label="tangential ‖e_t‖")
    ax_error.plot(time, 1e3 * normal_error, label="normal e_n (free motion)", alpha=0.8)
    ax_force.plot(time, log.force_normal, label="λ")
    ax_force.plot(time, log.force_desired, "--", label="λ_d")
    if log.force_normal_true is not None:
        ax_force.plot(time, log.force_normal_true, ":", label="λ (true)")
    lines = [
        ax_torque.plot(time, log.tau_unsaturated[:, joint], label=f"τ{joint + 1}")[0]
        for joint in range(log.tau_unsaturated.shape[1])
    ]
    if effort_limit is not None:
        for joint, line in enumerate(lines):
            if not np.isfinite(effort_limit[joint]):
                continue
            for sign in (1.0, -1.0):
                ax_torque.axhline(
                    sign * effort_limit[joint],  # [N m]
                    color=line.get_color(),
                    linestyle="--",
                    linewidth=0.8,
                    label="± limits" if sign > 0 and joint == 0 else None,
                )
    if _is_pose(log):
        orientation = np.degrees(log.error_world[:, k:])
        for axis, name in enumerate("xyz"[: orientation.shape[1]]):
            axes[3].plot(time, orientation[:, axis], label=f"e_θ{name}")
    for number, (ax, label) in enumerate(zip(axes, PANEL_LABELS, strict=False)):
        ax.set_ylabel(label)
        _shade_contact(ax, time, log.in_contact, "in contact (σ = 1)" if number == 0 else None)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=7, loc="best", ncol=2 if len(ax.get_lines()) > 6 else 1)
    axes[-1].set_xlabel("time [s]")


def _limits(effort_limit: float | npt.ArrayLike | None, nv: int) -> np.ndarray | None:
    return None if effort_limit is None else as_effort_limit(effort_limit, nv)


def figure_for_log(
    log: SimulationLog,
    *,
    effort_limit: float | npt.ArrayLike | None = None,
    title: str | None = None,
) -> Figure:
    """The figure of one run (the panels of the module docstring), not saved.

    Args:
        log: The run: of :func:`hic.simulate`, a :class:`hic.LogRecorder`, or
            :func:`hic.logs.io.load_log`.
        effort_limit: Actuator limits to draw, one for every joint or shape
            (nv,) [N m] (``robot.effort_limit``); ``np.inf`` draws none for
            that joint; None draws none.
        title: Title above the panels; None for none.

    Returns:
        A ``matplotlib.figure.Figure`` with 3 panels, or 4 for a pose task,
        sharing the time axis. Save it with ``savefig`` or show it in a notebook.

    Raises:
        MissingDependency: If matplotlib is not installed.
        InvalidInput: If ``log`` is not a non-empty SimulationLog.
        InvalidParameter: If ``effort_limit`` has the wrong size or a value ≤ 0.
    """
    figure_class = _figure_class()
    log = _check_log(log)
    limits = _limits(effort_limit, log.tau_unsaturated.shape[1])
    rows = 4 if _is_pose(log) else 3
    figure = figure_class(figsize=(7.0, 2.4 * rows + (0.4 if title else 0.0)))
    axes = figure.subplots(rows, 1, sharex=True, squeeze=False)[:, 0]
    _draw_log(list(axes), log, limits)
    if title is not None:
        figure.suptitle(str(title), fontsize=10)
    figure.tight_layout()
    return figure


def _save(figure: Figure, path: str | os.PathLike[str]) -> Path:
    if not isinstance(path, (str, os.PathLike)):
        raise InvalidInput("path", "a file path (str or os.PathLike)", repr(path))
    output = Path(path)
    output.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(output, dpi=_DPI)
    return output


def plot_log(
    log: SimulationLog,
    path: str | os.PathLike[str],
    *,
    effort_limit: float | npt.ArrayLike | None = None,
    title: str | None = None,
) -> Path:
    """Draw one run (the figure of :func:`figure_for_log`) and save it to ``path``.

    Args:
        log: The run.
        path: Output image; the extension chooses the format (PNG, PDF, SVG, ...).
            Missing parent directories are created.
        effort_limit: Actuator limits to draw [N m], see :func:`figure_for_log`.
        title: Title above the panels; None for none.

    Returns:
        The path written.

    Raises:
        MissingDependency: If matplotlib is not installed.
        InvalidInput: If ``log`` is not a non-empty SimulationLog or ``path`` not a path.
        OSError: If the file cannot be written.
    """
    return _save(figure_for_log(log, effort_limit=effort_limit, title=title), path)


def plot_study(
    results: Sequence[CaseResult],
    path: str | os.PathLike[str],
    effort_limit: float | Sequence[float] | None = None,
) -> Path:
    """Draw the panels of Figs. 5 and 6 for each case, side by side, and save them.

    One column per case, titled with its name and description, with the
    panels of :func:`figure_for_log` (a fourth row if any case is a pose task).

    Args:
        results: Case results of :func:`hic.apps.study.run_study` or
            :func:`hic.apps.scenarios.run_scenario`.
        path: Output image (PNG, PDF, SVG, ... by extension).
        effort_limit: Actuator limits to draw [N m], one for every joint or
            one per joint.

    Returns:
        The path written.

    Raises:
        MissingDependency: If matplotlib is not installed.
        InvalidInput: If ``results`` is empty.
    """
    figure_class = _figure_class()
    if len(results) == 0:
        raise InvalidInput("results", "at least one case result", "none")
    logs = [_check_log(result.log, f"results[{i}].log") for i, result in enumerate(results)]
    rows = 4 if any(_is_pose(log) for log in logs) else 3
    columns = len(results)
    figure = figure_class(figsize=(4.2 * columns, 8.0 * rows / 3))
    axes = figure.subplots(rows, columns, sharex=True, squeeze=False)
    for column, (result, log) in enumerate(zip(results, logs, strict=True)):
        panels = list(axes[:, column])
        if not _is_pose(log) and rows == 4:
            panels[3].set_visible(False)  # a planar case next to a pose one
            panels = panels[:3]
            panels[2].xaxis.set_tick_params(labelbottom=True)
        _draw_log(panels, log, _limits(effort_limit, log.tau_unsaturated.shape[1]))
        panels[0].set_title(f"{result.case.name}\n{result.case.description}", fontsize=9)
    figure.tight_layout()
    return _save(figure, path)


__all__ = ["PANEL_LABELS", "figure_for_log", "plot_log", "plot_study"]
