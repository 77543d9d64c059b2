"""hic's own plant against MuJoCo: the figure and numbers of the README's "A second plant".

    python docs/make_mujoco_figures.py      # about 40 s

Runs the same controller on both plants, frictionless: the paper's three
cases (100 substeps) and two Panda scenarios (10 substeps, as in the
README's table), and draws, for each run, the true λ and the tangential
error of both engines overlaid, with their difference (MuJoCo − hic) on a
second axis. Writes ``docs/mujoco_vs_hic.png`` and ``docs/mujoco_vs_hic.json``
(each run's metrics on both plants and the largest differences). Public API
only; needs matplotlib and mujoco (``pip install 'hic[plot,mujoco]'``). No
network.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

import hic
import hic.apps.scenarios
import hic.apps.study

DOCS = Path(__file__).resolve().parent
PLANTS = ("hic", "mujoco")
PAPER_SUBSTEPS = 100
SCENARIO_SUBSTEPS = 10
SCENARIOS = (("panda_tilted_plane", 1), ("panda_sphere_circle", 0))  # (name, case index)


def _runs() -> dict[str, dict[str, hic.apps.study.CaseResult]]:
    """Every run on both plants: {run label: {plant: result}}."""
    runs: dict[str, dict[str, hic.apps.study.CaseResult]] = {}
    for index, case in enumerate(hic.apps.study.paper_cases()):
        label = f"paper case {index + 1}: {case.law}, mass x{case.mass_scale:g}"
        runs[label] = {
            plant: hic.apps.study.run_case(
                hic.apps.study.StudyConfig(substeps=PAPER_SUBSTEPS, plant=plant), case
            )
            for plant in PLANTS
        }
    for name, index in SCENARIOS:
        prepared = hic.apps.scenarios.prepare_scenario(hic.apps.scenarios.get_scenario(name))
        case = hic.apps.scenarios.scenario_cases(prepared.scenario)[index]
        runs[f"{name}: {case.law}"] = {
            plant: hic.apps.scenarios.run_scenario(
                prepared, case, substeps=SCENARIO_SUBSTEPS, plant=plant
            )
            for plant in PLANTS
        }
    return runs


def _true_force(log: hic.SimulationLog) -> np.ndarray:
    """The plant's true λ [N] (the measured one if the log has none)."""
    return log.force_normal if log.force_normal_true is None else log.force_normal_true


def _tangential_error_mm(log: hic.SimulationLog) -> np.ndarray:
    """‖e − (e·n̂) n̂‖ of the position error, NaN out of contact [mm]."""
    error = log.error_world[:, : log.normal.shape[1]]
    normal_part = np.sum(error * log.normal, axis=1)[:, None] * log.normal
    tangential = 1e3 * np.linalg.norm(error - normal_part, axis=1)
    tangential[~log.in_contact.astype(bool)] = np.nan
    return tangential


def _metrics(result: hic.apps.study.CaseResult) -> dict[str, object]:
    m = result.metrics
    return {
        "peak_force_n": m.peak_force_n,
        "steady_force_error_n": m.steady_force_error_n,
        "max_tangential_error_mm": None
        if m.max_tangential_error_contact_m is None
        else 1e3 * m.max_tangential_error_contact_m,
        "contact_losses": m.contact_losses,
    }


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    warnings.simplefilter("ignore")
    runs = _runs()
    fig, axes = plt.subplots(len(runs), 2, figsize=(13, 2.6 * len(runs)), squeeze=False)
    numbers: dict[str, object] = {}
    for row, (label, by_plant) in enumerate(runs.items()):
        logs = {plant: result.log for plant, result in by_plant.items()}
        time = logs["hic"].time
        signals: dict[str, dict[str, np.ndarray]] = {
            "λ [N]": {plant: _true_force(log) for plant, log in logs.items()},
            "tangential error [mm]": {
                plant: _tangential_error_mm(log) for plant, log in logs.items()
            },
        }
        differences: dict[str, float] = {}
        for column, (name, by_engine) in enumerate(signals.items()):
            axis = axes[row, column]
            axis.plot(time, by_engine["hic"], lw=1.6, label="hic plant")
            axis.plot(time, by_engine["mujoco"], lw=1.0, ls="--", label="MuJoCo")
            difference = by_engine["mujoco"] - by_engine["hic"]
            differences[name] = float(np.nanmax(np.abs(difference)))
            twin = axis.twinx()
            twin.plot(time, difference, color="tab:red", lw=0.7, alpha=0.8)
            twin.set_ylabel("MuJoCo − hic", color="tab:red", fontsize=8)
            twin.tick_params(axis="y", labelcolor="tab:red", labelsize=7)
            axis.set_ylabel(name, fontsize=8)
            axis.set_title(f"{label}: {name} (max |diff| {differences[name]:.3g})", fontsize=9)
            if row == 0:
                axis.legend(fontsize=8, loc="upper left")
        axes[row, 0].set_ylim(-1.0, 1.15 * float(np.nanmax(signals["λ [N]"]["hic"])) + 1.0)
        numbers[label] = {
            "metrics": {plant: _metrics(result) for plant, result in by_plant.items()},
            "max_abs_difference": {
                "force_normal_n": differences["λ [N]"],
                "tangential_error_mm": differences["tangential error [mm]"],
            },
        }
    for axis in axes[-1]:
        axis.set_xlabel("t [s]")
    fig.tight_layout()
    fig.savefig(DOCS / "mujoco_vs_hic.png", dpi=90)
    record = {
        "substeps": {"paper": PAPER_SUBSTEPS, "scenarios": SCENARIO_SUBSTEPS},
        "runs": numbers,
    }
    (DOCS / "mujoco_vs_hic.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(numbers, indent=2))


if __name__ == "__main__":
    main()
