"""Validate hic.control.stability against closed-loop simulations and draw the stability maps.

    python docs/make_stability_figures.py              # 240 cells, 2 processes (~3 min)
    python docs/make_stability_figures.py --cells 40 --jobs 1
    python docs/make_stability_figures.py --replot     # figures from the JSON

Each cell is a point-mass Cartesian robot (robots/point_mass_xy: two
prismatic joints, so W = diag(m_x + m_y, m_y) exactly and W_nn = m_y on the
plane y = 0 with normal +y) pressing λ_d = 20 N on a spring wall, run by the
real ``hic.HybridImpedanceController`` (either law) and ``hic.Plant``
through ``hic.simulate``, and compared with ``hic.control.stability.contact_stability``
of the same (T, k_e, α, B_fd, W_nn, law, Ŵ/W, delay).

Simulation criterion (stated in the JSON): start at rest in contact at
λ = λ_d + 1 N, run N control ticks with plant substeps resolving the wall
(ω dt ≤ 0.03 rad, ω = √(k_e/W_nn)), e = λ − λ_d at the ticks. N is long
enough to see the predicted growth or decay, N = 2 / |ln ρ| for the
predicted spectral radius ρ, clipped to [400, 8000]. The run is
*stable* iff (1) it finishes with finite values, (2) λ > 0 at every tick (no
contact loss seen), (3) max |e| over the last quarter is below max |e| over
the second quarter (a decaying envelope) or below 1e-9 N (converged), and
(4) max |e| over the last quarter is at most 2 N (twice the initial
perturbation: a bounded bouncing limit cycle, with contact lost between
ticks, fails here). For each cell the distance to the predicted boundary is
the smallest relative change of B_fd or k_e (×(1 ± f)) that flips the
prediction. The figure also compares, where the run stays linear, the
simulated growth of the error envelope per tick with the predicted ρ.

The paper's point (T = 2 ms, α = 0.8, B_fd = 100 N s/m, k_e = 1e5 N/m) is
analysed with the 2-link arm's contact-mode inertia at first contact, both
1/(n̂ᵀ W⁻¹ n̂) (the right one) and n̂ᵀ W n̂, and the arm itself is simulated
pressing on its plane for B_fd from 300 to 440 N s/m.

Writes docs/stability_validation.json, docs/stability_validation.png and
docs/stability_map.png (the maps k_e × B_fd and k_e × α at the paper's point).
"""

from __future__ import annotations

import argparse
import json
import math
import multiprocessing
import time
from collections import deque
from dataclasses import asdict, dataclass
from pathlib import Path

import numpy as np

import hic
import hic.sim
from hic.control.stability import (
    ContactLoop,
    contact_stability,
    effective_normal_inertia,
    max_stable_stiffness,
    stable_damping_interval,
)

DOCS = Path(__file__).resolve().parent
URDF = DOCS.parent / "robots" / "point_mass_xy" / "point_mass_xy.urdf"
FORCE_DESIRED = 20.0
"""λ_d [N]."""
PERTURBATION = 1.0
"""Initial λ − λ_d [N]."""
TICKS = (400, 8000)
"""Fewest and most control ticks per run."""
SUBSTEP_PHASE = 0.03
"""Largest ω dt of a plant substep [rad]."""
CONVERGED = 1e-9
"""|e| below which a run counts as converged [N]."""
GROWTH_LIMIT = 2.0 * PERTURBATION
"""|e| in the last quarter above which a run counts as unstable [N]."""
PERIODS = (1 / 250, 1 / 500, 1 / 1000, 1 / 2000)
"""Control periods of the cells [s]."""
FLIP_SEARCH = 0.5
"""Largest relative change searched for the boundary distance."""


@dataclass(frozen=True)
class Cell:
    """One validation cell: the parameters of a :class:`ContactLoop`."""

    law: str
    control_period: float
    environment_stiffness: float
    alpha: float
    damping_force: float
    normal_inertia: float
    nominal_inertia_ratio: float = 1.0
    delay_ticks: int = 0

    def loop(self) -> ContactLoop:
        return ContactLoop(
            self.control_period,
            self.environment_stiffness,
            self.alpha,
            self.damping_force,
            self.normal_inertia,
            law=self.law,
            nominal_inertia_ratio=self.nominal_inertia_ratio,
            delay_ticks=self.delay_ticks,
        )


class DelayedForceSensor(hic.sim.Sensor):
    """Exact joints; the force of ``delay_ticks`` ticks ago (the first one before that)."""

    def __init__(self, delay_ticks: int) -> None:
        super().__init__(force_dimension=2)
        self.delay_ticks = delay_ticks
        self._forces: deque[np.ndarray] = deque()

    def measure(self, state: hic.sim.PlantState) -> hic.sim.Measurement:
        force = state.contact_force[:2].copy()
        if not self._forces:
            self._forces.extend([force] * self.delay_ticks)
        self._forces.append(force)
        return hic.sim.Measurement(q=state.q, v=state.v, force=self._forces.popleft())


_BASE: hic.RobotModel | None = None


def base_robot() -> hic.RobotModel:
    """The point-mass robot of robots/point_mass_xy (m_y = 1 kg), loaded once per process."""
    global _BASE
    if _BASE is None:
        _BASE = hic.RobotModel.from_urdf(URDF, "ee", "xy", gravity=(0.0, 0.0, -9.81))
    return _BASE


def run_ticks(spectral_radius: float) -> int:
    """Ticks to resolve a growth or decay of e² at the spectral radius ρ: 2 / |ln ρ|, clipped."""
    rate = abs(math.log(spectral_radius)) if spectral_radius > 0.0 else math.inf
    return int(min(TICKS[1], max(TICKS[0], math.ceil(2.0 / rate) if rate > 0 else TICKS[1])))


def simulate_cell(cell: Cell, ticks: int = TICKS[0]) -> dict:
    """Run the real controller and plant for one cell and classify the run."""
    true_robot = base_robot().with_mass_scale(cell.normal_inertia)
    nominal = (
        true_robot.with_mass_scale(cell.nominal_inertia_ratio) if cell.law == "dob" else true_robot
    )
    surface = hic.Plane((0.0, 1.0, 0.0), 0.0)  # n̂ = +y, the wall fills y > 0
    law = hic.control.laws.make_law(cell.law, hic.ObserverParams(cutoff_hz=60.0))
    controller = hic.HybridImpedanceController(
        nominal,
        surface,
        hic.ImpedanceGains(alpha=cell.alpha, damping_force=cell.damping_force),
        law,
        control_period=cell.control_period,
        effort_limit=np.inf,
    )
    omega = math.sqrt(cell.environment_stiffness / cell.normal_inertia)
    substeps = max(10, math.ceil(omega * cell.control_period / SUBSTEP_PHASE))
    rest = FORCE_DESIRED / cell.environment_stiffness
    plant = hic.Plant(
        true_robot,
        hic.SpringEnvironment(surface, cell.environment_stiffness),
        np.array([0.0, (FORCE_DESIRED + PERTURBATION) / cell.environment_stiffness]),
        control_period=cell.control_period,
        substeps=substeps,
        effort_limit=np.inf,
    )
    hold = hic.LineTrajectory([0.0, rest], [0.0, rest], 1.0, force_normal=FORCE_DESIRED)
    sensor = DelayedForceSensor(cell.delay_ticks) if cell.delay_ticks else None
    outcome = {"substeps": substeps, "ticks": ticks}
    try:
        log = hic.simulate(controller, plant, hold, ticks * cell.control_period, sensor=sensor)
    except (hic.HicError, FloatingPointError) as err:  # a divergence the library caught
        return outcome | {"stable": False, "reason": f"{type(err).__name__}: {err}"}
    force = log.force_normal if not cell.delay_ticks else log.force[:, 1]
    return outcome | classify(np.asarray(force, dtype=float))


def classify(force: np.ndarray) -> dict:
    """Apply the criterion of the module docstring to λ at the ticks."""
    error = np.abs(force - FORCE_DESIRED)
    n = error.size
    early = float(error[n // 4 : n // 2].max())
    late = float(error[3 * n // 4 :].max())
    summary = {
        "early_error_n": early,
        "late_error_n": late,
        "min_force_n": float(force.min()),
        "growth_per_tick": envelope_growth(error),
    }
    if not np.isfinite(force).all():
        return summary | {"stable": False, "reason": "non-finite force"}
    if (force <= 0.0).any():
        return summary | {"stable": False, "reason": "contact lost"}
    if late > GROWTH_LIMIT:
        return summary | {"stable": False, "reason": "error grew beyond 2 N"}
    if late >= early and late > CONVERGED:
        return summary | {"stable": False, "reason": "error envelope not decaying"}
    return summary | {"stable": True, "reason": "decaying"}


def envelope_growth(error: np.ndarray) -> float | None:
    """Growth per tick of the envelope of |e| while the loop is linear (1e-8 N < |e| < 10 N).

    Block maxima (blocks of N/40 ticks, at least 8) after the first two
    blocks; the growth between the first and the last block inside the band.
    None when fewer than two blocks qualify.
    """
    block = max(8, error.size // 40)
    peaks = error[: error.size // block * block].reshape(-1, block).max(axis=1)
    inside = [i for i in range(2, peaks.size) if 1e-8 < peaks[i] < 10.0]
    if len(inside) < 2:
        return None
    first, last = inside[0], inside[-1]
    return float((peaks[last] / peaks[first]) ** (1.0 / ((last - first) * block)))


def boundary_distance(loop: ContactLoop) -> float:
    """Smallest f such that B_fd or k_e times (1 ± f) flips the prediction (≤ FLIP_SEARCH)."""
    stable = contact_stability(loop).stable
    for f in np.geomspace(1e-4, FLIP_SEARCH, 80):
        for name in ("damping_force", "environment_stiffness"):
            for sign in (1.0, -1.0):
                value = getattr(loop, name) * (1.0 + sign * f)
                if contact_stability(loop.with_(**{name: value})).stable != stable:
                    return float(f)
    return FLIP_SEARCH


def sample_cells(count: int, seed: int = 20240) -> list[Cell]:
    """Random cells over the ranges of the brief, B_fd around each cell's boundary."""
    rng = np.random.default_rng(seed)
    cells = []
    while len(cells) < count:
        law = ("model_based", "dob")[len(cells) % 2]
        period = float(rng.choice(PERIODS))
        stiffness = float(10 ** rng.uniform(3.0, 7.0))
        alpha = float(rng.uniform(0.2, 1.5))
        inertia = float(10 ** rng.uniform(math.log10(0.3), 1.0))
        ratio = (
            1.0 if law == "model_based" or rng.random() < 0.5 else float(2 ** rng.uniform(-1, 1))
        )
        delay = int(rng.choice([0, 0, 0, 0, 1, 2]))
        probe = ContactLoop(period, stiffness, alpha, 1.0, inertia, law, ratio, delay_ticks=delay)
        interval = stable_damping_interval(probe)
        if interval is None:
            damping = 2.0 * math.sqrt(alpha * stiffness * inertia) * float(10 ** rng.uniform(-1, 1))
        else:
            low, high = interval
            if rng.random() < 0.15:  # well inside
                damping = math.sqrt(low * high) if low > 0 else high / 4.0
            else:
                edge = low if (low > 0 and rng.random() < 0.5) else high
                damping = edge * float(math.exp(rng.uniform(-0.4, 0.4)))
        cells.append(Cell(law, period, stiffness, alpha, damping, inertia, ratio, delay))
    return cells


def evaluate(cell: Cell) -> dict:
    """Prediction, simulation and boundary distance of one cell."""
    loop = cell.loop()
    stability = contact_stability(loop)
    start = time.perf_counter()
    simulation = simulate_cell(cell, run_ticks(stability.spectral_radius))
    return {
        "cell": asdict(cell),
        "predicted_stable": stability.stable,
        "spectral_radius": stability.spectral_radius,
        "boundary_distance": boundary_distance(loop),
        "simulated_stable": simulation.pop("stable"),
        "simulation": simulation,
        "run_time_s": time.perf_counter() - start,
    }


def paper_arm() -> tuple[hic.RobotModel, np.ndarray, np.ndarray, np.ndarray]:
    """The paper's 2-link arm, its first contact point on 5x + y − 2 = 0, n̂, and W there."""
    from hic.apps.study import StudyConfig

    config = StudyConfig()
    start, end = np.array(config.start), np.array(config.end)
    gradient = np.array([5.0, 1.0])
    s = (2.0 - gradient @ start) / (gradient @ (end - start))
    contact = start + s * (end - start)
    robot = hic.load_robot("planar_2link")
    q = hic.solve_position_ik(robot, contact, config.elbow_guess)
    normal = gradient / np.linalg.norm(gradient)
    return robot, contact, normal, robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia


def paper_normal_inertia() -> tuple[float, float]:
    """The paper arm's n̂ᵀ W n̂ and 1/(n̂ᵀ W⁻¹ n̂) at first contact [kg]."""
    _, _, normal, inertia = paper_arm()
    return float(normal @ inertia @ normal), effective_normal_inertia(inertia, normal)


def paper_arm_scan(law: str, dampings: tuple[float, ...]) -> list[dict]:
    """The paper's arm pressing λ_d on its plane at 500 Hz, k_e = 1e5 N/m, for several B_fd."""
    robot, contact, normal, _ = paper_arm()
    surface = hic.Plane((5.0, 1.0, 0.0), -2.0)
    start = contact - 0.01 * normal
    q_start = hic.solve_position_ik(robot, start, (0.0, 1.5))
    rows = []
    for damping in dampings:
        controller = hic.HybridImpedanceController(
            robot,
            surface,
            hic.ImpedanceGains(alpha=0.8, damping_force=damping),
            hic.control.laws.make_law(law),
            effort_limit=np.inf,
        )
        plant = hic.Plant(
            robot, hic.SpringEnvironment(surface, 1e5), q_start, substeps=40, effort_limit=np.inf
        )
        path = hic.LineTrajectory(start, contact + 0.002 * normal, 0.3, force_normal=20.0)
        force = hic.simulate(controller, plant, path, 1.0).force_normal
        first = int(np.argmax(force > 0.0))
        rows.append(
            {
                "damping_force": damping,
                "contact_lost_ticks": int((force[first:] <= 0.0).sum()),
                "last_100_ticks_max_error_n": float(np.abs(force[-100:] - 20.0).max()),
            }
        )
    return rows


def plot_validation(results: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    figure, (growth, distance) = plt.subplots(1, 2, figsize=(12, 4.8))
    for law, colour in (("model_based", "tab:blue"), ("dob", "tab:orange")):
        rows = [r for r in results if r["cell"]["law"] == law]
        for marker, stable in (("o", True), ("x", False)):
            chosen = [
                r
                for r in rows
                if r["simulated_stable"] == stable and r["simulation"].get("growth_per_tick")
            ]
            growth.scatter(
                [r["spectral_radius"] for r in chosen],
                [r["simulation"]["growth_per_tick"] for r in chosen],
                marker=marker,
                s=18,
                c=colour,
                label=f"{law}, simulated {'stable' if stable else 'unstable'}",
            )
    wrong = [r for r in results if r["predicted_stable"] != r["simulated_stable"]]
    measured = [r for r in wrong if r["simulation"].get("growth_per_tick")]
    growth.scatter(
        [r["spectral_radius"] for r in measured],
        [r["simulation"]["growth_per_tick"] for r in measured],
        s=120,
        facecolors="none",
        edgecolors="red",
        label="disagreement",
    )
    growth.plot([0.4, 2.5], [0.4, 2.5], "k:", lw=0.8, label="simulated = predicted")
    growth.set_xlim(0.4, 2.5)
    growth.set_ylim(0.4, 2.5)
    growth.axhline(1.0, color="k", lw=0.6)
    growth.axvline(1.0, color="k", lw=0.6)
    growth.set_xscale("log")
    growth.set_yscale("log")
    growth.set_xlabel("predicted spectral radius ρ")
    growth.set_ylabel("simulated growth of the |λ − λ_d| envelope per tick")
    growth.set_title(f"{len(results)} cells: prediction vs closed-loop simulation", fontsize=10)
    growth.legend(fontsize=7, loc="upper left")
    bins = np.geomspace(1e-4, FLIP_SEARCH, 30)
    agree = [r["boundary_distance"] for r in results if r not in wrong]
    distance.hist(agree, bins=bins, color="tab:green", alpha=0.7, label="agree")
    distance.hist([r["boundary_distance"] for r in wrong], bins=bins, color="red", label="disagree")
    distance.axvline(0.1, color="k", ls="--", lw=0.8, label="10 % of the boundary")
    distance.set_xscale("log")
    distance.set_xlabel("distance to the predicted boundary (B_fd or k_e × (1 ± f)), f")
    distance.set_ylabel("cells")
    share = 1.0 - len(wrong) / len(results)
    distance.set_title(f"agreement {100 * share:.1f} %", fontsize=10)
    distance.legend(fontsize=8)
    figure.tight_layout()
    figure.savefig(path, dpi=130)
    plt.close(figure)


def criterion() -> str:
    """The simulation criterion, as stated in the module docstring."""
    text = __doc__.split("Simulation criterion (stated in the JSON): ")[1]
    return " ".join(text.split()).split(" The figure also")[0]


def summarise(results: list[dict], elapsed: float) -> dict:
    """Agreement, disagreements and their boundary distance, growth-rate comparison."""
    agree = [r["predicted_stable"] == r["simulated_stable"] for r in results]
    wrong = [r for r, a in zip(results, agree, strict=True) if not a]
    measured = [r for r in results if r["simulation"].get("growth_per_tick")]
    deviation = [
        abs(math.log(r["simulation"]["growth_per_tick"] / r["spectral_radius"])) for r in measured
    ]
    return {
        "cells": len(results),
        "agreement": float(np.mean(agree)),
        "disagreements": len(wrong),
        "disagreement_boundary_distances": [r["boundary_distance"] for r in wrong],
        "predicted_stable_cells": int(sum(r["predicted_stable"] for r in results)),
        "cells_within_10_percent_of_boundary": int(
            sum(r["boundary_distance"] <= 0.1 for r in results)
        ),
        "by_law": {
            law: float(
                np.mean([a for r, a in zip(results, agree, strict=True) if r["cell"]["law"] == law])
            )
            for law in ("model_based", "dob")
        },
        "cells_with_delay": int(sum(r["cell"]["delay_ticks"] > 0 for r in results)),
        "growth_measured_cells": len(measured),
        "growth_vs_radius_median_abs_log": float(np.median(deviation)) if deviation else None,
        "wall_time_s": elapsed,
    }


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cells", type=int, default=240)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--seed", type=int, default=20240)
    parser.add_argument(
        "--replot", action="store_true", help="redraw the figures from the existing JSON"
    )
    args = parser.parse_args()
    if args.replot:
        path = DOCS / "stability_validation.json"
        payload = json.loads(path.read_text())
        elapsed = payload["summary"]["wall_time_s"]
        payload["summary"] = summarise(payload["results"], elapsed)
        payload["criterion"] = criterion()
        print(json.dumps(payload["summary"], indent=2))
        path.write_text(json.dumps(payload, indent=1) + "\n")
        plot_validation(payload["results"], DOCS / "stability_validation.png")
        return
    cells = sample_cells(args.cells, args.seed)
    start = time.perf_counter()
    with multiprocessing.get_context("fork").Pool(args.jobs) as pool:
        results = pool.map(evaluate, cells, chunksize=1)
    elapsed = time.perf_counter() - start
    summary = summarise(results, elapsed)
    disagreements = [r for r in results if r["predicted_stable"] != r["simulated_stable"]]
    print(json.dumps(summary, indent=2))
    for r in disagreements:
        print(
            "disagreement:",
            r["cell"],
            r["predicted_stable"],
            r["boundary_distance"],
            r["simulation"],
        )
    along, effective = paper_normal_inertia()
    paper: dict = {"n_W_n_kg": along, "effective_inertia_kg": effective}
    for name, inertia in (("with_effective_inertia", effective), ("with_n_W_n", along)):
        for law in ("model_based", "dob"):
            loop = ContactLoop(0.002, 1e5, 0.8, 100.0, inertia, law=law)
            stability = contact_stability(loop)
            paper[f"{law}_{name}"] = {
                "margin": stability.margin,
                "spectral_radius": stability.spectral_radius,
                "damping_ratio": stability.damping_ratio,
                "stable_damping_interval": stable_damping_interval(loop),
                "max_stable_stiffness": max_stable_stiffness(loop),
            }
    scan = (300.0, 330.0, 345.0, 360.0, 400.0, 440.0)
    paper["closed_loop_scan"] = {law: paper_arm_scan(law, scan) for law in ("model_based", "dob")}
    print(json.dumps(paper, indent=1))
    payload = {
        "criterion": criterion(),
        "robot": "robots/point_mass_xy/point_mass_xy.urdf with RobotModel.with_mass_scale(W_nn)",
        "force_desired_n": FORCE_DESIRED,
        "ticks": list(TICKS),
        "q_cutoff_hz": 60.0,
        "summary": summary,
        "paper_point": {"control_period_s": 0.002, "alpha": 0.8, "k_e": 1e5, **paper},
        "results": results,
    }
    (DOCS / "stability_validation.json").write_text(json.dumps(payload, indent=1) + "\n")
    plot_validation(results, DOCS / "stability_validation.png")
    from hic.apps.cli.stability import plot_stability_maps

    plot_stability_maps(
        ContactLoop(0.002, 1e5, 0.8, 100.0, effective), DOCS / "stability_map.png", both_laws=True
    )
    print("wrote docs/stability_validation.json, stability_validation.png, stability_map.png")


if __name__ == "__main__":
    main()
