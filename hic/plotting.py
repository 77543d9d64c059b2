"""Figures 5 and 6 of the paper: position error, force and torque (matplotlib).

matplotlib is an optional dependency (``pip install hic[plot]``).
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hic.exceptions import MissingDependency
from hic.metrics import tangential_error

if TYPE_CHECKING:
    from hic.study import CaseResult


def plot_study(
    results: Sequence[CaseResult],
    path: str | Path,
    effort_limit: Sequence[float] | None = None,
) -> Path:
    """Draw the panels of Figs. 5 and 6 for each case and save them.

    One column per case; rows: (a) position error in the constraint frame,
    tangential and, in free motion, normal [mm]; (b) force λ and λ_d [N]; (c) joint torques
    [N m] with the actuator limits dashed.

    Args:
        results: Case results of :func:`hic.study.run_study`.
        path: Output image (PNG, PDF, SVG, ... by extension).
        effort_limit: Actuator limits to draw [N m].

    Returns:
        The path written.

    Raises:
        MissingDependency: If matplotlib is not installed.
    """
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError as err:
        raise MissingDependency("matplotlib", "plot") from err
    columns = len(results)
    figure, axes = plt.subplots(
        3, columns, figsize=(4.2 * columns, 8.0), sharex=True, squeeze=False
    )
    for column, result in enumerate(results):
        log = result.log
        k = log.normal.shape[1]
        normal_error = np.sum(log.error_world[:, :k] * log.normal, axis=1)
        # Along n̂ the error is meaningful only under position control (free motion).
        normal_error = np.where(log.in_contact, np.nan, normal_error)
        tangent_error = np.linalg.norm(tangential_error(log), axis=1)
        ax_error, ax_force, ax_torque = axes[:, column]
        ax_error.plot(log.time, 1e3 * tangent_error, label="tangential |e_t|")
        ax_error.plot(log.time, 1e3 * normal_error, label="normal e_n (free motion)", alpha=0.8)
        ax_error.set_title(f"{result.case.name}\n{result.case.description}", fontsize=9)
        ax_error.set_ylabel("(a) position error [mm]")
        ax_force.plot(log.time, log.force_normal, label="λ")
        ax_force.plot(log.time, log.force_desired, "--", label="λ_d")
        ax_force.set_ylabel("(b) force [N]")
        for joint in range(log.tau.shape[1]):
            ax_torque.plot(log.time, log.tau_unsaturated[:, joint], label=f"τ{joint + 1}")
        if effort_limit is not None:
            for limit in effort_limit:
                ax_torque.axhline(limit, color="grey", linestyle=":", linewidth=0.8)
                ax_torque.axhline(-limit, color="grey", linestyle=":", linewidth=0.8)
        ax_torque.set_ylabel("(c) torque [N m]")
        ax_torque.set_xlabel("time [s]")
        for ax in (ax_error, ax_force, ax_torque):
            ax.grid(True, alpha=0.3)
            ax.legend(fontsize=7, loc="best")
    figure.tight_layout()
    output = Path(path)
    output.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(output, dpi=120)
    plt.close(figure)
    return output


__all__ = ["plot_study"]
