"""The breakaway from sticking on the Panda cylinder arc (docs/friction_notes.md).

    python docs/make_breakaway_figure.py      # about a minute

Stiff Coulomb friction (μ = 0.5, c = 2000 N s/m, hic's plant, 20 substeps).
Every path starts from rest, so the arm first sticks, then breaks away and
catches up with the path. With M_d = W_c the normal row of Eq. (10) carries
W_nt ë_t, so λ moves by about −W_nt ë_t / α. Writes
``docs/friction_breakaway.png``:

(a) λ − λ_d against time since the path starts, for the former 3 s arc and
    the scenario's 5.5 s arc (model-based law, the paper's ``measured``
    feedback), with the prediction −W_nt ë_t / α computed from the logged q
    and position error (W_c = R W Rᵀ of the controller's model);
(b) the arm's tangential speed and the path's;
(c) the friction force ‖f_t‖ and the Coulomb bound μλ;
(d) the steady (sliding-window) force error against the arc's travel time,
    both laws, both feedback modes.

and ``docs/friction_breakaway.json`` (the numbers of (a) and (d)).
"""

from __future__ import annotations

import json
import warnings
from pathlib import Path

import numpy as np

import hic.apps.scenarios as scenarios
import hic.apps.scenarios.catalog as catalog
from hic import SimulationLog

DOCS = Path(__file__).resolve().parent
MU = 0.5
SLOPE = 2000.0  # [N s/m]
SUBSTEPS = 20
DURATIONS = (3.0, 4.0, 5.5, 7.0)  # arc travel times [s]
SHOWN = (3.0, 5.5)
MODES = ("measured", "normal_only")


def _prepared(duration: float) -> scenarios.PreparedScenario:
    """The cylinder scenario with its arc travelled in ``duration`` seconds."""
    default = catalog.CYLINDER_ARC_DURATION_S
    catalog.CYLINDER_ARC_DURATION_S = duration  # read when the path is built
    try:
        return scenarios.prepare_scenario(scenarios.get_scenario("panda_cylinder_arc"))
    finally:
        catalog.CYLINDER_ARC_DURATION_S = default


def _run(prepared: scenarios.PreparedScenario, law_index: int, mode: str) -> scenarios.CaseResult:
    case = scenarios.scenario_cases(prepared.scenario)[law_index]
    return scenarios.run_scenario(
        prepared,
        case,
        substeps=SUBSTEPS,
        friction=MU,
        friction_slope=SLOPE,
        tangential_force_feedback=mode,
    )


def _signals(prepared: scenarios.PreparedScenario, log: SimulationLog) -> dict[str, np.ndarray]:
    """λ − λ_d, its prediction −W_nt ë_t / α (ë_t = r̈_t − r̈_d,t), speeds, friction."""
    if log.force_true is None or log.force_normal_true is None:
        raise ValueError("the log of a simulated run has the true contact force")
    lam = log.force_normal_true
    time = log.time
    rotation = log.constraint_rotation  # rows t̂1, t̂2, n̂
    # ë = r̈ − r̈_d of Eq. (10) (the log's error is x_d − x, hence the sign).
    error = -log.error_world
    error_acceleration = np.gradient(np.gradient(error, time, axis=0), time, axis=0)
    robot = prepared.robot
    coupling = np.empty(len(time))
    for k in range(len(time)):
        inertia = robot.compute_task_dynamics(log.q[k], log.v[k]).inertia
        inertia_c = rotation[k] @ inertia @ rotation[k].T
        coupling[k] = inertia_c[2, :2] @ (rotation[k] @ error_acceleration[k])[:2]
    normal = log.normal
    velocity = np.gradient(log.position, time, axis=0)
    velocity_desired = np.gradient(log.position_desired, time, axis=0)
    force = log.force_true
    force_normal = np.sum(force * normal, axis=1)
    return {
        "force_error": lam - log.force_desired,
        "predicted": -coupling / prepared.gains.alpha,
        "speed": np.linalg.norm(
            velocity - np.sum(velocity * normal, axis=1)[:, None] * normal, axis=1
        ),
        "speed_desired": np.linalg.norm(velocity_desired, axis=1),
        "friction": np.linalg.norm(force - force_normal[:, None] * normal, axis=1),
        "bound": MU * lam,
    }


def main() -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    warnings.simplefilter("ignore")
    fig, axes = plt.subplots(2, 2, figsize=(12, 8))
    record: dict[str, object] = {"mu": MU, "slope_n_s_per_m": SLOPE, "substeps": SUBSTEPS}
    shown: dict[str, object] = {}
    errors: dict[str, dict[str, float]] = {}
    for duration in DURATIONS:
        prepared = _prepared(duration)
        path_start = prepared.steady_interval_s[0] - prepared.scenario.settle_s
        for law_index in (0, 1):
            for mode in MODES:
                result = _run(prepared, law_index, mode)
                key = f"{result.case.law}/{mode}"
                error = result.metrics.steady_force_error_n
                errors.setdefault(key, {})[f"{duration:g}"] = float(error or 0.0)
                if duration not in SHOWN or (law_index, mode) != (0, "measured"):
                    continue
                signals = _signals(prepared, result.log)
                t = result.log.time - path_start
                window = (t > 0.0) & (t < 2.0)
                (line,) = axes[0, 0].plot(
                    t[window], signals["force_error"][window], label=f"{duration:g} s arc"
                )
                axes[0, 0].plot(
                    t[window],
                    signals["predicted"][window],
                    ls="--",
                    color=line.get_color(),
                    label=f"{duration:g} s arc: −W_nt ë_t / α",
                )
                axes[0, 1].plot(t[window], 1e3 * signals["speed"][window], color=line.get_color())
                axes[0, 1].plot(
                    t[window],
                    1e3 * signals["speed_desired"][window],
                    ls=":",
                    color=line.get_color(),
                    label=f"{duration:g} s arc (dotted: the path)",
                )
                axes[1, 0].plot(
                    t[window],
                    signals["friction"][window],
                    color=line.get_color(),
                    label=f"{duration:g} s arc",
                )
                axes[1, 0].plot(t[window], signals["bound"][window], ls=":", color="k", lw=0.8)
                sliding = (t > prepared.scenario.settle_s) & (t < duration)
                peak = int(np.argmax(np.abs(signals["force_error"]) * sliding))
                shown[f"{duration:g}"] = {
                    "steady_force_error_n": error,
                    "peak_time_since_path_start_s": float(t[peak]),
                    "force_error_at_peak_n": float(signals["force_error"][peak]),
                    "predicted_at_peak_n": float(signals["predicted"][peak]),
                    "path_speed_at_peak_mm_s": float(1e3 * signals["speed_desired"][peak]),
                }
    axes[0, 0].axvline(0.3, color="grey", lw=0.8, ls=":")
    axes[0, 0].annotate(" sliding window starts", (0.3, 0.5), fontsize=8)
    axes[0, 0].set(
        title=f"(a) λ − λ_d, model-based, measured feedback, μ = {MU}",
        xlabel="time since the path starts [s]",
        ylabel="[N]",
    )
    axes[0, 0].legend(fontsize=8)
    axes[0, 1].set(
        title="(b) tangential speed: arm (solid) and path (dotted)",
        xlabel="time since the path starts [s]",
        ylabel="[mm/s]",
    )
    axes[0, 1].legend(fontsize=8)
    axes[1, 0].set(
        title="(c) friction ‖f_t‖ (dotted: μλ); breakaway where they meet",
        xlabel="time since the path starts [s]",
        ylabel="[N]",
    )
    axes[1, 0].legend(fontsize=8)
    for key, by_duration in errors.items():
        axes[1, 1].plot(
            [float(d) for d in by_duration], list(by_duration.values()), marker="o", label=key
        )
    axes[1, 1].axhline(0.5, color="k", lw=0.8, ls=":")
    axes[1, 1].annotate(" the 0.5 N bound", (DURATIONS[0], 0.51), fontsize=8)
    axes[1, 1].axvline(scenarios.CYLINDER_ARC_DURATION_S, color="grey", lw=0.8, ls="--")
    axes[1, 1].set(
        title=f"(d) steady force error against the arc's travel time, μ = {MU}",
        xlabel="arc travel time [s] (dashed: the scenario's)",
        ylabel="[N]",
        ylim=(0.0, 0.8),
    )
    axes[1, 1].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(DOCS / "friction_breakaway.png", dpi=100)
    record["shown_model_based_measured"] = shown
    record["steady_force_error_n_by_duration"] = errors
    (DOCS / "friction_breakaway.json").write_text(json.dumps(record, indent=2) + "\n")
    print(json.dumps(record, indent=2))


if __name__ == "__main__":
    main()
