"""Surfaces known only roughly: docs/surface_study.png, .json and .csv.

The issue's three runs (:data:`hic.apps.surface_study.STUDY_TARGETS`): the
paper's arm with the prior tilted 10° and moved 2 cm, the Panda's tilted
plane with the prior tilted 10°, the Panda's sphere with the prior the
tangent plane at the circle's centre; μ = 0.3 and σ = 0.5 N, on hic's plant
and on MuJoCo, both laws, the controller told the true surface, the prior
as exact, or the prior to estimate from. Prints the table; the targets are
checked in docs/surfaces-you-do-not-know.md.

    python docs/make_surface_figures.py
"""

from __future__ import annotations

import csv
import json
import warnings
from pathlib import Path

from hic.apps.surface_study import STUDY_TARGETS, SurfaceRun, run_surface_target

HERE = Path(__file__).resolve().parent
PLANTS = ("hic", "mujoco")
BACKEND = "auto"
"""The controllers' step (the compiled one; the readable one gives the same to 1e-12)."""
COLOURS = {"true": "black", "prior": "tab:red", "estimate": "tab:blue"}


def _rows(runs: list[tuple[str, SurfaceRun]]) -> list[dict[str, object]]:
    return [{"plant": plant, **run.row()} for plant, run in runs]


def _figure(runs: list[tuple[str, SurfaceRun]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    targets = list(STUDY_TARGETS)
    figure, axes = plt.subplots(len(targets), 2, figsize=(11, 3.2 * len(targets)))
    for row, target in enumerate(targets):
        normal_axis, force_axis = axes[row]
        for plant, run in runs:
            if run.target != target or plant != "hic":
                continue
            log = run.result.log
            style = "-" if run.case.law == "model_based" else "--"
            label = f"{run.mode}, {run.case.law}"
            if run.mode != "true":
                normal_axis.plot(
                    log.time,
                    run.surface.normal_error_deg,
                    style,
                    color=COLOURS[run.mode],
                    label=label,
                    linewidth=1,
                )
            force_axis.plot(
                log.time,
                log.force_normal_true,
                style,
                color=COLOURS[run.mode],
                label=label,
                linewidth=1,
            )
        error = STUDY_TARGETS[target]
        title = f"{target}: prior tilted {error.tilt_deg:g}°, moved {error.offset_m * 1e3:g} mm"
        normal_axis.set_title(title, fontsize=9)
        normal_axis.set_ylabel("normal error [deg]")
        normal_axis.set_yscale("log")
        normal_axis.set_ylim(1e-2, 60)
        normal_axis.axhline(1.0, color="grey", linewidth=0.5)
        force_axis.set_ylabel("true λ [N]")
        force_axis.set_ylim(0, 40)
        force_axis.set_title("hic's plant, μ = 0.3, σ = 0.5 N", fontsize=9)
        for axis in (normal_axis, force_axis):
            axis.set_xlabel("time [s]")
            axis.legend(fontsize=6, loc="upper right")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main() -> None:
    runs: list[tuple[str, SurfaceRun]] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for plant in PLANTS:
            for target in STUDY_TARGETS:
                study = run_surface_target(target, plant=plant, backend=BACKEND)
                runs += [(plant, run) for run in study]
    rows = _rows(runs)
    (HERE / "surface_study.json").write_text(json.dumps(rows, indent=1) + "\n")
    with (HERE / "surface_study.csv").open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)
    _figure(runs, HERE / "surface_study.png")
    for row in rows:
        normal = row["normal_error_after_deg"]
        print(
            f"{row['plant']:6s} {row['case']:34s} {row['mode']:8s} "
            f"force {row['steady_force_error_n']:.3f} N  losses {row['contact_losses']}  "
            f"normal {'-' if normal is None else f'{normal:.2f}'} deg  "
            f"tangential {row['tangential_error_m'] * 1e3:.2f} mm  "
            f"impact {row['impact_speed_m_s']:.4f} m/s"
        )


if __name__ == "__main__":
    main()
