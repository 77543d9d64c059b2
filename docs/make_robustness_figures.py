"""Figures and figures of merit of the README's "Faults and robustness" section.

    python docs/make_robustness_figures.py      # about three minutes

Runs the paper's 2-link study (both laws: the model-based Eq. (14) on a
perfect model, the DOB on a 0.5x model) under each fault, before this
work's defaults and after, and writes ``docs/robustness.png`` (one panel per
fault: the true contact force λ over time), ``docs/robustness_soak.png`` (a
60 s soak) and ``docs/robustness.json`` (the metrics of every run).

"Before" means: the paper's bare sign test (``ContactDetection.paper()``),
per-joint clipping of saturated torques, a step that raises on the first
NaN sample (``max_force_hold_s=0``), the paper's gains at 500 Hz. For the
wall-stiffness step, "after" is B_fd from ``hic.force_damping_for_ratio``
over k_e ∈ [1e5, 1e6] N/m at the 2 kHz it asks for (at 500 Hz no B_fd damps
a 1e6 N/m wall on this 0.37 kg arm: the helper warns that ζ ≤ 0.09 there).
Needs matplotlib (``pip install 'hic[plot]'``).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

import numpy as np

import hic
import hic.control.backends.python
import hic.control.controller
import hic.logs
import hic.sim
import hic.trajectory
from hic.apps.study import PAPER_SURFACE, StudyConfig, first_contact_inertia, paper_cases
from hic.control.saturation import SaturationResult
from hic.logs.metrics import tangential_error

DOCS = Path(__file__).resolve().parent
SUBSTEPS = 40
NORMAL = PAPER_SURFACE.normal(np.zeros(3))
CASES = paper_cases()[:2]
DROPOUTS = hic.sim.SensorFaults(
    dropout_windows_s=tuple((1.6 + 0.2 * i, 0.006) for i in range(5)), dropout_nan=True
)


def _clip(parts, limit):  # hic 0.1's per-joint clipping, for the "before" runs
    total = np.sum(parts, axis=0)
    saturated = bool((np.abs(total) > limit).any())
    return SaturationResult(np.clip(total, -limit, limit), (1.0,) * len(parts), saturated)


def run(
    case: hic.apps.study.Case,
    *,
    faults: hic.sim.SensorFaults | None = None,
    detection: hic.ContactDetection | None = None,
    damping_force: float = 100.0,
    trajectory: hic.trajectory.Trajectory | None = None,
    on_tick: Callable[[hic.Plant, hic.sim.Tick], None] | None = None,
    jitter: float = 0.0,
    duration: float = 3.0,
    control_rate_hz: float = 500.0,
    backend: str = "auto",
) -> tuple[hic.SimulationLog, hic.logs.RunMetrics]:
    """One run of the paper's setup with the given fault and settings."""
    config = StudyConfig(
        substeps=SUBSTEPS, damping_force=damping_force, control_rate_hz=control_rate_hz
    )
    robot = hic.load_robot("planar_2link")
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    q0 = hic.solve_position_ik(robot, config.start, config.elbow_guess)
    law = hic.control.laws.make_law(case.law, hic.ObserverParams(cutoff_hz=config.q_cutoff_hz))
    controller = hic.HybridImpedanceController(
        nominal,
        PAPER_SURFACE,
        config.gains(),
        law,
        control_period=config.control_period,
        contact_detection=detection,
        backend=backend,
    )
    plant = hic.Plant(
        robot,
        hic.SpringEnvironment(PAPER_SURFACE, 1e5),
        q0,
        control_period=config.control_period,
        substeps=SUBSTEPS,
    )
    sensor = hic.sim.FaultySensor(faults or hic.sim.SensorFaults(), 2, config.control_period)

    def tick(state: hic.sim.Tick) -> None:
        if on_tick is not None:
            on_tick(plant, state)

    log = hic.simulate(
        controller,
        plant,
        trajectory or config.trajectory(),
        duration,
        sensor,
        tick,
        period_jitter=jitter,
    )
    return log, hic.compute_metrics(log)


def _swap_at(time: float, environment: hic.SpringEnvironment):
    def swap(plant: hic.Plant, tick: hic.sim.Tick) -> None:
        if abs(tick.state.time - time) < 0.5 * plant.control_period:
            plant.environment = environment

    return swap


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    paper = hic.ContactDetection.paper()
    moved = hic.Plane((5.0, 1.0, 0.0), -2.0 - 0.05 * np.sqrt(26.0))
    step = hic.trajectory.ForceProfile(
        StudyConfig().trajectory(), [(2.0, 120.0), (2.3, 120.0), (2.5, 20.0)]
    )
    faults: list[tuple[str, dict, dict]] = [
        (
            "noise σ = 0.5 N",
            {"faults": hic.sim.SensorFaults(force_noise=0.5, seed=1), "detection": paper},
            {"faults": hic.sim.SensorFaults(force_noise=0.5, seed=1)},
        ),
        (
            "noise σ = 2 N",
            {"faults": hic.sim.SensorFaults(force_noise=2.0, seed=1), "detection": paper},
            {"faults": hic.sim.SensorFaults(force_noise=2.0, seed=1)},
        ),
        (
            "bias +3 N along n̂",
            {
                "faults": hic.sim.SensorFaults(force_bias=hic.sim.bias_along(NORMAL, 3.0, 2)),
                "detection": paper,
            },
            {"faults": hic.sim.SensorFaults(force_bias=hic.sim.bias_along(NORMAL, 3.0, 2))},
        ),
        (
            "NaN dropouts, 5 × 6 ms in contact",
            {"faults": DROPOUTS, "detection": hic.ContactDetection(max_force_hold_s=0.0)},
            {"faults": DROPOUTS},
        ),
        (
            "wall 1e5 → 1e6 N/m at 2 s",
            {"on_tick": _swap_at(2.0, hic.SpringEnvironment(PAPER_SURFACE, 1e6))},
            {
                "on_tick": _swap_at(2.0, hic.SpringEnvironment(PAPER_SURFACE, 1e6)),
                "design": True,
                "control_rate_hz": 2000.0,
            },
        ),
        (
            "λ_d step to 120 N (saturates)",
            {"trajectory": step, "clip": True},
            {"trajectory": step},
        ),
        (
            "wall moves 5 cm away at 2 s",
            {"on_tick": _swap_at(2.0, hic.SpringEnvironment(moved, 1e5)), "detection": paper},
            {"on_tick": _swap_at(2.0, hic.SpringEnvironment(moved, 1e5))},
        ),
        (
            "period jitter ±20 %",
            {"jitter": 0.2, "detection": paper},
            {"jitter": 0.2},
        ),
        (
            "sensor delay 2 ticks",
            {"faults": hic.sim.SensorFaults(force_delay_ticks=2), "detection": paper},
            {"faults": hic.sim.SensorFaults(force_delay_ticks=2)},
        ),
    ]
    inertia = first_contact_inertia(StudyConfig())  # W_nn = 1/(n̂ᵀ W⁻¹ n̂), 0.369 kg
    figure, axes = plt.subplots(len(faults), 2, figsize=(12, 2.2 * len(faults)), sharex=True)
    results: dict[str, dict[str, object]] = {}
    original = hic.control.backends.python.compute_saturated_torque
    for row, (name, before, after) in enumerate(faults):
        results[name] = {}
        for column, case in enumerate(CASES):
            for label, settings in (("before", before), ("after", after)):
                settings = dict(settings)
                if settings.pop("clip", False):  # per-joint clipping: the readable step's
                    hic.control.backends.python.compute_saturated_torque = _clip
                    settings["backend"] = "python"
                if settings.pop("design", False):
                    settings["damping_force"] = hic.force_damping_for_ratio(
                        1.0,
                        0.8,
                        (1e5, 1e6),
                        inertia,
                        control_period=1.0 / settings["control_rate_hz"],
                        law=case.law,
                        nominal_inertia_ratio=case.mass_scale,
                    )
                try:
                    log, metrics = run(case, **settings)
                except hic.HicError as err:  # the strict policy stops at the first NaN
                    log = err.partial_log  # type: ignore[attr-defined]
                    metrics = hic.compute_metrics(log)
                    label += f" (stopped at {log.time[-1]:.2f} s: {type(err).__name__})"
                finally:
                    hic.control.backends.python.compute_saturated_torque = original
                results[name][f"{case.name}/{label.split(' (')[0]}"] = {
                    "damping_force": settings.get("damping_force", 100.0),
                    **metrics.to_dict(),
                }
                axis = axes[row, column]
                axis.plot(log.time, log.force_normal_true, lw=0.8, label=label)
            axis.plot(log.time, log.force_desired, "k--", lw=0.6, label="λ_d")
            axis.set_title(f"{name}: {case.name}", fontsize=9)
            axis.set_ylabel("true λ [N]")
            axis.set_ylim(-2, 60 if "step" not in name else 160)
        print(f"{name}: done")
    axes[0, 0].legend(loc="upper left", fontsize=8)
    for axis in axes[-1]:
        axis.set_xlabel("time [s]")
    figure.tight_layout()
    figure.savefig(DOCS / "robustness.png", dpi=90)
    results["soak"] = soak_figure(plt)
    (DOCS / "robustness.json").write_text(json.dumps(results, indent=2) + "\n")
    print("wrote docs/robustness.png, docs/robustness_soak.png, docs/robustness.json")


def soak_figure(plt) -> dict[str, object]:  # type: ignore[no-untyped-def]
    """60 s of 2-s strokes along the surface with σ = 0.5 N and a +3 N bias, both laws."""
    config = StudyConfig()
    strokes: list[hic.trajectory.Trajectory] = [config.trajectory()]
    ends = [np.array(config.end), np.array([0.376, 0.12])]  # both on or behind φ = 0
    start = config.move_start_s + config.move_duration_s
    while start + 2.0 <= 60.0:
        strokes.append(
            hic.LineTrajectory(ends[0], ends[1], 2.0, start_time=start, force_normal=20.0)
        )
        ends.reverse()
        start += 2.0
    faults = hic.sim.SensorFaults(
        force_noise=0.5, force_bias=hic.sim.bias_along(NORMAL, 3.0, 2), seed=5
    )
    figure, axes = plt.subplots(2, 1, figsize=(12, 5), sharex=True)
    summary: dict[str, object] = {}
    for case in CASES:
        log, metrics = run(
            case,
            faults=faults,
            trajectory=hic.trajectory.SequenceTrajectory(strokes),
            duration=60.0,
        )
        summary[case.name] = metrics.to_dict()
        axes[0].plot(log.time, log.force_normal_true, lw=0.5, label=case.name)
        error = np.linalg.norm(tangential_error(log), axis=1) * 1e3
        axes[1].plot(log.time, np.where(log.in_contact, error, np.nan), lw=0.5, label=case.name)
    axes[0].set_ylabel("true λ [N]")
    axes[0].set_title("60 s soak: strokes along the surface, σ = 0.5 N, +3 N bias (tared)")
    axes[0].legend(loc="lower right", fontsize=8)
    axes[1].set_ylabel("tangential error [mm]")
    axes[1].set_xlabel("time [s]")
    figure.tight_layout()
    figure.savefig(DOCS / "robustness_soak.png", dpi=90)
    return summary


if __name__ == "__main__":
    main()
