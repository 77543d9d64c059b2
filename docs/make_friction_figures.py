"""Figure and figures of merit of docs/friction_notes.md (Coulomb friction on the surface).

    python docs/make_friction_figures.py      # about a minute

Writes ``docs/friction.png``:

(a) the paper's arm, μ = 0.3, stiff slope c = 2000 N s/m, hic's plant: the
    tangential error of both laws with the tangential rows fed the measured
    force (the paper, which yields α f_t / K_d to friction) and the normal
    component only (the DOB rejects friction);
(b) the same on the Panda's tilted plane;
(c) the true λ of the DOB on the paper's arm, μ = 0.3: hic's plant, MuJoCo
    with its elliptic cone (the plant's default) and with a pyramidal cone
    (the artefact: the cone mixes normal and friction rows, the contact is
    about 1000 times stiffer than k_e, and it chatters);
(d) the mechanism, analytically: the per-period factor of the tangential
    velocity in the viscous (stick) regime of the friction, against
    a = c T / W_t. Friction integrated continuously with the law's held
    compensation (1 − α) c v_k stays inside the unit circle for every c;
    friction sampled at the control rate (a plant that updates the contact
    force only at ticks) leaves it at α a = 2; integrated at the substep
    dt = T / N, at a = 2N.

and ``docs/friction.json`` (the metrics of every run in (a)-(c)).
Needs matplotlib (``pip install 'hic[plot]'``) and, for (c), mujoco.
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

from hic.apps.scenarios import get_scenario, prepare_scenario, run_scenario, scenario_cases
from hic.apps.study import StudyConfig, paper_cases, run_case
from hic.logs.metrics import tangential_error

DOCS = Path(__file__).resolve().parent
MU = 0.3
SLOPE = 2000.0  # [N s/m]
SUBSTEPS = 20
MODES = ("measured", "normal_only")
ALPHA = 0.8


def _paper(mode: str, law_index: int, plant: str = "hic", **plant_options: object):
    config = StudyConfig(
        friction=MU,
        friction_slope=SLOPE,
        substeps=SUBSTEPS,
        plant=plant,
        tangential_force_feedback=mode,
    )
    case = paper_cases()[law_index]
    if not plant_options:
        return case, run_case(config, case)
    import hic.apps.study as study
    import hic.sim.factory as plants
    from hic.sim.mujoco_plant import MujocoPlant

    def make(name, robot, environment, q0, *, control_period, substeps):
        return MujocoPlant(
            robot,
            environment,
            q0,
            control_period=control_period,
            substeps=substeps,
            **plant_options,
        )

    study.make_plant = make  # this script's own runs only
    try:
        return case, run_case(config, case)
    finally:
        study.make_plant = plants.make_plant


def _metrics(result) -> dict[str, object]:
    m = result.metrics
    return {
        "contact_losses": m.contact_losses,
        "peak_force_n": m.peak_force_n,
        "steady_force_error_n": m.steady_force_error_n,
        "max_tangential_error_mm": None
        if m.max_tangential_error_contact_m is None
        else 1e3 * m.max_tangential_error_contact_m,
    }


def velocity_factors(a: np.ndarray, substeps: int = SUBSTEPS) -> dict[str, np.ndarray]:
    """Per-period factor of v_t in the viscous regime, a = c T / W_t (see the docstring)."""
    decay = np.exp(-a)
    return {
        "continuous friction, held (1 − α) compensation": decay + (1.0 - ALPHA) * (1.0 - decay),
        "friction sampled at the control rate": 1.0 - ALPHA * a,
        f"friction integrated at T/{substeps}": (1.0 - a / substeps) ** substeps
        + (1.0 - ALPHA) * (1.0 - (1.0 - a / substeps) ** substeps),
    }


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    warnings.simplefilter("ignore")
    record: dict[str, object] = {"mu": MU, "slope_n_s_per_m": SLOPE, "substeps": SUBSTEPS}
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    # (a) the paper's arm.
    runs = {}
    for mode in MODES:
        for index in (0, 1):
            case, result = _paper(mode, index)
            runs[f"paper/{case.law}/{mode}"] = _metrics(result)
            log = result.log
            error = np.linalg.norm(tangential_error(log), axis=1) * 1e3
            error[~(log.force_normal_true > 0.0)] = np.nan
            axes[0, 0].plot(log.time, error, label=f"{case.law}, {mode}")
    axes[0, 0].set(
        title=f"(a) paper's arm, μ = {MU}, c = {SLOPE:g} N s/m (hic plant)",
        xlabel="t [s]",
        ylabel="tangential error in contact [mm]",
    )
    axes[0, 0].legend()
    # (b) the Panda's tilted plane.
    prepared = prepare_scenario(get_scenario("panda_tilted_plane"))
    for mode in MODES:
        for case in scenario_cases(prepared.scenario):
            result = run_scenario(
                prepared,
                case,
                substeps=SUBSTEPS,
                friction=MU,
                friction_slope=SLOPE,
                tangential_force_feedback=mode,
            )
            runs[f"{case.name}/{mode}"] = _metrics(result)
            log = result.log
            error = np.linalg.norm(tangential_error(log), axis=1) * 1e3
            error[~(log.force_normal_true > 0.0)] = np.nan
            axes[0, 1].plot(log.time, error, label=f"{case.law}, {mode}")
    axes[0, 1].set(
        title=f"(b) Panda tilted plane, μ = {MU} (hic plant)",
        xlabel="t [s]",
        ylabel="tangential error in contact [mm]",
    )
    axes[0, 1].legend()
    # (c) λ in hic's plant and MuJoCo's, elliptic and pyramidal cones.
    variants: list[tuple[str, str, dict[str, object]]] = [("hic plant", "hic", {})]
    try:
        import mujoco  # noqa: F401

        variants += [
            ("MuJoCo, elliptic cone", "mujoco", {"cone": "elliptic"}),
            ("MuJoCo, pyramidal cone", "mujoco", {"cone": "pyramidal"}),
        ]
    except ImportError:
        pass
    for label, plant, options in variants:
        case, result = _paper("measured", 1, plant, **options)
        runs[f"paper/dob/measured/{label}"] = _metrics(result)
        log = result.log
        axes[1, 0].plot(log.time, log.force_normal_true, label=label, lw=1)
    axes[1, 0].set(
        title=f"(c) DOB on the paper's arm, μ = {MU}: true λ",
        xlabel="t [s]",
        ylabel="λ [N] (hic's plant under MuJoCo's elliptic)",
        xlim=(1.2, 3.0),
        ylim=(0.0, 60.0),
    )
    axes[1, 0].legend()
    # (d) the mechanism.
    a = np.linspace(0.0, 12.0, 400)
    for label, factor in velocity_factors(a).items():
        axes[1, 1].plot(a, factor, label=label)
    axes[1, 1].axhline(-1.0, color="k", lw=0.8, ls=":")
    axes[1, 1].axhline(1.0, color="k", lw=0.8, ls=":")
    paper_a = SLOPE * 0.002 / 1.08
    axes[1, 1].axvline(paper_a, color="grey", lw=0.8, ls="--")
    axes[1, 1].annotate(" paper's arm: c = 2000 N s/m, W_t = 1.08 kg", (paper_a, -3.5), fontsize=8)
    axes[1, 1].set(
        title="(d) per-period factor of v_t in the stick (viscous) regime, α = 0.8",
        xlabel="a = c T / W_t",
        ylabel="v_t[k+1] / v_t[k]",
        ylim=(-4.0, 1.5),
    )
    axes[1, 1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(DOCS / "friction.png", dpi=110)
    record["runs"] = runs
    (DOCS / "friction.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(runs, indent=2))


if __name__ == "__main__":
    main()
