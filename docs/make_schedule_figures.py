"""Fixed gains against ``hic.ScheduledGains`` on three arms (issue 20's validation).

    python docs/make_schedule_figures.py               # 28 runs, about 100 s on one core
    python docs/make_schedule_figures.py --substeps 20 # about 45 s; onsets move a few ticks
    python docs/make_schedule_figures.py --replot      # the figure from the JSON

Four cases, both laws, each run twice: (a) fixed gains designed the way the
docs and examples design them today, with ``environment_stiffness=`` given
so that the run-time stability check covers the force row too; (b)
``hic.ScheduledGains(k_e)``, re-designed for the current W(q) every tick.

- ``planar_3link``: issue 20's case (``examples/scheduled_gains_case.py``):
  15 N on a floor, 10 cm in 2 s; B_fd of ``hic.force_damping_for_ratio``
  at the start pose, the other gains the defaults.
- ``kinova``: ``examples/your_own_robot.py``: 20 N on a table at z = 0.30 m
  along a 20 cm line; B_fd of ``design_force_damping`` over the W_nn of
  five IK poses of the line (ζ 1 for the model-based law, 0.4 for the DOB),
  K_d = 1600 N/m, B_pd = 80 N s/m.
- ``xarm7``: the same line on a table at z = 0.10 m, the IK branch that
  the example's guess (the neutral configuration) selects.
- ``xarm7_story``: the branch of docs/your-own-robot.md's story, selected by
  :data:`STORY_GUESS` (the neutral guess does not reach it), whose IK poses
  meet W_nn = 2.5 kg; the DOB's B_fd is designed there at its best
  reachable ζ, as in the story.

On the three spatial cases the model-based law runs on the exact model,
the DOB on a 0.8x model (the example's default ``--mass-scale``); the
3-link case runs both laws on the exact model, as the issue does. The
scheduled force row asks ζ_f = 1 of the model-based law and ζ_f =
:data:`DOB_FORCE_RATIO` of the DOB, whose Q-filter lag caps the reachable ζ
at 500 Hz (exact model: 0.36 at W_nn = 0.3 kg, 0.57 at 1 kg, 0.73 at
2.5 kg); 0.4 is reached for W_nn ≥ 0.28 kg, so on every path here
(``ScheduledGains`` warns for the table's low end, below 0.28 kg, and uses
the best-damped B_fd there). The scheduled DOB also runs at ζ_f = 0.3, 0.5
and 1 (the best reachable at every W_nn), for the record of that choice.
``ScheduledGains`` designs for Ŵ = W: on the 0.8x model it schedules on the
model's W_nn, hence the true loop's ρ below.

Per run (docs/schedule_validation.json): the warnings (construction, and
the run-time check's with their tick), the period-2 onset
(``period_two_onset`` of the example), contact losses
(``hic.compute_metrics``), λ over the line and over the hold after it, the
events of the controller's watchdog (``watchdog=hic.WatchdogSettings()``,
reaction ``"warn"``, which changes no torque), W_nn of the true arm along
the log, the B_fd the controller used (``ControlOutput.gains``) and the
spectral radius of the true contact loop (true W_nn, the DOB's Ŵ/W) with
that B_fd, tick by tick. docs/schedule_validation.png: λ over
time per arm and law, fixed against scheduled, the warning tick marked,
and W_nn along the path. Needs matplotlib (``pip install 'hic[plot]'``).
"""

from __future__ import annotations

import argparse
import dataclasses
import importlib.util
import json
import re
import sys
import time
import warnings
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np

import hic
import hic.control.stability as stability
import hic.exceptions

DOCS = Path(__file__).resolve().parent
EXAMPLES = DOCS.parent / "examples"
PERIOD = 1.0 / 500.0  # T [s]
STIFFNESS = 1.0e5  # k_e of every surface [N/m]
ALPHA = 0.8  # α of Eq. (10)
SUBSTEPS = 50  # plant steps per control period (issue 20's)
DOB_FORCE_RATIO = 0.4  # ζ_f asked of the scheduled DOB: reached for W_nn ≥ 0.3 kg
SPATIAL_SCALE = {"model_based": 1.0, "dob": 0.8}  # the controller's model / the true masses
SPATIAL_RATIO = {"model_based": 1.0, "dob": 0.4}  # ζ of examples/your_own_robot.py
STORY_RATIO = {"model_based": 1.0, "dob": 1.0}  # the story: the DOB at its best ζ (0.52)
STORY_GUESS = (-3.4, -2.0, -1.9, 3.1, 1.2, 2.8, -2.8)  # the xArm7 branch of the story [rad]
TOLERANCE = 0.5  # the force target, |λ − λ_d| [N]
LAWS = ("model_based", "dob")
KINDS = ("fixed", "scheduled")
STRIDE = 10  # the JSON keeps one tick in STRIDE of the time series
SENSITIVITY_RATIOS = (0.3, 0.5, 1.0)  # other ζ_f of the scheduled DOB, for the record


@dataclasses.dataclass(frozen=True)
class Arm:
    """One robot, surface and path, with both laws' gains (see the module docstring)."""

    name: str
    robot: hic.RobotModel
    surface: hic.Surface
    normal: np.ndarray  # n̂ in task coordinates, shape (k,)
    line: hic.LineTrajectory
    trajectory: Any
    q_start: np.ndarray
    duration: float  # [s]
    design_span: tuple[float, float]  # W_nn the fixed B_fd was designed for [kg]
    mass_scale: dict[str, float]  # the controller's model / the true masses, per law
    fixed: dict[str, hic.ImpedanceGains]
    fixed_ratio: dict[str, float]  # ζ the fixed B_fd reaches over design_span
    scheduled: dict[str, hic.ScheduledGains]


def load_example(name: str) -> ModuleType:
    """``examples/<name>.py`` as a module."""
    spec = importlib.util.spec_from_file_location(name, EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


def normal_inertia(robot: hic.RobotModel, q: np.ndarray, normal: np.ndarray) -> float:
    """W_nn = 1 / (n̂ᵀ W⁻¹ n̂) of ``robot`` at ``q`` [kg]."""
    inertia = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
    return stability.effective_normal_inertia(inertia, normal)


def scheduled_gains(stiffness: float) -> dict[str, hic.ScheduledGains]:
    """ζ_f = 1 (model-based), :data:`DOB_FORCE_RATIO` (DOB); K_d as the fixed gains'."""
    return {
        law: hic.ScheduledGains(
            STIFFNESS,
            stiffness=stiffness,
            force_damping_ratio=1.0 if law == "model_based" else DOB_FORCE_RATIO,
            alpha=ALPHA,
        )
        for law in LAWS
    }


def planar_arm(example: ModuleType) -> Arm:
    """Issue 20's case, from ``examples/scheduled_gains_case.py``."""
    case = example.build_case("model_based")
    normal = example.floor_normal(case.surface)
    damping = float(np.max(case.fixed_gains.damping_force))
    start = case.normal_inertia_start
    ratio = {
        law: stability.contact_stability(
            stability.ContactLoop(PERIOD, STIFFNESS, ALPHA, damping, start, law)
        ).damping_ratio
        for law in LAWS
    }
    return Arm(
        name="planar_3link",
        robot=case.robot,
        surface=case.surface,
        normal=normal,
        line=case.line,
        trajectory=case.trajectory,
        q_start=case.start_configuration,
        duration=example.DURATION,
        design_span=(start, start),
        mass_scale={law: 1.0 for law in LAWS},
        fixed={law: case.fixed_gains for law in LAWS},
        fixed_ratio={law: float(ratio[law]) for law in LAWS},
        scheduled=scheduled_gains(400.0),
    )


def spatial_arm(
    name: str, robot_name: str, frame: str, height: float, guess: Any, ratios: dict[str, float]
) -> Arm:
    """A 20 N, 20 cm line on a table, with the gains of ``examples/your_own_robot.py``."""
    robot = hic.load_robot(robot_name, "xyz", end_effector_frame=frame)
    table = hic.Plane.table(height)
    ends = (np.array([0.55, -0.10, height]), np.array([0.55, 0.10, height]))  # [m]
    normal = np.asarray(table.normal(ends[0]), dtype=float)  # (0, 0, −1)
    start, end = (point + 0.003 * normal for point in ends)
    line = hic.LineTrajectory(start, end, 2.0, start_time=1.7, force_normal=20.0)
    above = ends[0] - 0.03 * normal
    trajectory = hic.approach_then(line, above, 1.5, start_time=0.2)
    q_start = hic.solve_position_ik(
        robot, above, robot.neutral_configuration() if guess is None else np.asarray(guess)
    )
    inertias, q = [], q_start
    for s in np.linspace(0.0, 1.0, 5):
        q = hic.solve_position_ik(robot, (1.0 - s) * ends[0] + s * ends[1], q)
        inertias.append(normal_inertia(robot, q, normal))
    span = (min(inertias), max(inertias))
    fixed, reached = {}, {}
    for law in LAWS:
        with warnings.catch_warnings():  # "ζ = 1 is not reachable" for the DOB: its best
            warnings.simplefilter("ignore", hic.exceptions.ContactStabilityWarning)
            design = stability.design_force_damping(
                ratios[law],
                ALPHA,
                STIFFNESS,
                span,
                PERIOD,
                law=law,
                nominal_inertia_ratio=SPATIAL_SCALE[law],
            )
        fixed[law] = hic.ImpedanceGains(
            alpha=ALPHA, damping_position=80.0, damping_force=design.damping_force, stiffness=1600.0
        )
        reached[law] = design.damping_ratio
    return Arm(
        name=name,
        robot=robot,
        surface=table,
        normal=normal,
        line=line,
        trajectory=trajectory,
        q_start=q_start,
        duration=4.5,
        design_span=span,
        mass_scale=dict(SPATIAL_SCALE),
        fixed=fixed,
        fixed_ratio=reached,
        scheduled=scheduled_gains(1600.0),
    )


def build_arms(example: ModuleType) -> list[Arm]:
    """The four cases of the module docstring."""
    kinova = ("kinova", "j2s6s200_end_effector", 0.30)
    return [
        planar_arm(example),
        spatial_arm("kinova", *kinova, None, SPATIAL_RATIO),
        spatial_arm("xarm7", "xarm7", "link_eef", 0.10, None, SPATIAL_RATIO),
        spatial_arm("xarm7_story", "xarm7", "link_eef", 0.10, STORY_GUESS, STORY_RATIO),
    ]


def spectral_radius(law: str, damping: float, inertia: float, scale: float) -> float:
    """ρ of the true contact loop: B_fd at the true W_nn, the DOB on its Ŵ/W = ``scale`` [1]."""
    loop = stability.ContactLoop(
        PERIOD, STIFFNESS, ALPHA, damping, inertia, law, nominal_inertia_ratio=scale
    )
    return float(stability.contact_stability(loop).spectral_radius)


def envelope(values: np.ndarray, pick: Any) -> list[float]:
    """``pick`` (np.minimum or np.maximum) of each block of STRIDE ticks: a period-2 stays seen."""
    return pick.reduceat(values, np.arange(0, values.size, STRIDE)).round(3).tolist()


def window(values: np.ndarray, mask: np.ndarray) -> dict[str, float] | None:
    """min, max and mean of ``values[mask]``, or None if empty."""
    if not mask.any():
        return None
    picked = values[mask]
    return {"min": float(picked.min()), "max": float(picked.max()), "mean": float(picked.mean())}


def run(arm: Arm, law: str, kind: str, substeps: int, onset_of: Any) -> dict[str, Any]:
    """One closed-loop run and what it shows (see the module docstring)."""
    scale = arm.mass_scale[law]
    model = arm.robot.with_mass_scale(scale) if scale != 1.0 else arm.robot
    gains = arm.fixed[law] if kind == "fixed" else arm.scheduled[law]
    ticks: list[tuple[float, float, float, int]] = []

    def record(tick: Any) -> None:  # hic.sim.loop.Tick
        rows = tick.output.gains
        if rows is None:
            ticks.append((np.nan, np.nan, np.nan, 0))
        else:
            ticks.append(
                (rows.damping[row], rows.row_inertia[row], rows.coupling, tick.output.unstable_rows)
            )

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        controller = hic.HybridImpedanceController(
            model,
            arm.surface,
            gains,
            law,
            control_period=PERIOD,
            posture=hic.NullSpacePosture(model, arm.q_start),
            environment_stiffness=STIFFNESS if kind == "fixed" else None,
            watchdog=hic.WatchdogSettings(),  # reaction "warn": changes no torque
        )
        built = len(caught)
        row = controller.normal_row
        plant = hic.Plant(
            arm.robot,
            hic.SpringEnvironment(arm.surface, STIFFNESS),
            arm.q_start,
            control_period=PERIOD,
            substeps=substeps,
        )
        log = hic.simulate(controller, plant, arm.trajectory, arm.duration, on_tick=record)
    step = np.array(ticks)
    force = log.force_normal_true
    desired = arm.line.force_normal
    line = (log.time >= arm.line.start_time) & (log.time <= arm.line.end_time)
    tail = line & (log.time >= arm.line.end_time - 0.5 * arm.line.duration)
    hold = log.time > arm.line.end_time
    contact = log.in_contact.astype(bool)
    inertia = np.array([normal_inertia(arm.robot, q, arm.normal) for q in log.q])
    radius = np.full(log.time.size, np.nan)
    for k in np.flatnonzero(contact):
        radius[k] = spectral_radius(law, float(step[k, 0]), float(inertia[k]), scale)
    runtime = []
    for warning in caught[built:]:
        if issubclass(warning.category, hic.exceptions.InstabilityDetected):
            continue  # the watchdog's: in controller.instability_events
        text = str(warning.message)
        found = re.match(r"tick (\d+)", text)
        runtime.append({"tick": int(found.group(1)) if found else None, "text": text})
    onset = onset_of(log.time, log.v)
    metrics = hic.compute_metrics(log)
    unstable = np.flatnonzero(radius >= 1.0)
    events = [
        {"tick": e.tick, "channel": e.channel, "growth": e.growth_per_tick}
        for e in controller.instability_events
    ]
    error = force - desired
    return {
        "arm": arm.name,
        "law": law,
        "gains": kind,
        "mass_scale": scale,
        "fixed_damping_force": float(np.asarray(arm.fixed[law].damping_force).max()),
        "force_damping_ratio": (
            arm.fixed_ratio[law] if kind == "fixed" else arm.scheduled[law].force_damping_ratio
        ),
        "construction_warnings": [str(w.message) for w in caught[:built]],
        "runtime_warnings": runtime,
        "first_warning_tick": runtime[0]["tick"] if runtime else None,
        "first_warning": runtime[0]["text"] if runtime else None,
        "period_two_onset": None
        if onset is None
        else {"tick": onset.tick, "time": onset.time, "joint": onset.joint},
        "contact_losses": metrics.contact_losses,
        "first_contact_time": metrics.first_contact_time_s,
        "saturated": metrics.saturated,
        "force_peak": metrics.peak_force_n,
        "force_desired": desired,
        "force_line": window(force, line),
        "force_error_line_mean": float(error[line].mean()),
        "force_error_line_max": float(np.abs(error[line]).max()),
        "force_error_line_tail_max": float(np.abs(error[tail]).max()),
        "force_hold": window(force, hold),
        "force_error_hold_max": float(np.abs(error[hold]).max()) if hold.any() else None,
        "watchdog_events": events,
        "normal_inertia_design": list(arm.design_span),
        "normal_inertia_contact": window(inertia, contact),
        "normal_inertia_line": window(inertia, line),
        "normal_inertia_model_contact": window(step[:, 1], contact),
        "damping_force_used": window(step[:, 0], contact),
        "coupling_max": float(np.nanmax(step[contact, 2])) if contact.any() else None,
        "unstable_ticks": int(np.count_nonzero(step[:, 3])),
        "spectral_radius_max": float(np.nanmax(radius)) if contact.any() else None,
        "first_unstable_tick": int(unstable[0]) if unstable.size else None,
        "series": {
            "time": log.time[::STRIDE].round(4).tolist(),
            "force_low": envelope(force, np.minimum),
            "force_high": envelope(force, np.maximum),
            "normal_inertia": inertia[::STRIDE].round(4).tolist(),
        },
        "line": [arm.line.start_time, arm.line.end_time],
        "period": PERIOD,
    }


def dob_ratio_sensitivity(arm: Arm, ratio: float, substeps: int, onset_of: Any) -> dict[str, Any]:
    """The scheduled DOB at another ζ_f: what the choice of :data:`DOB_FORCE_RATIO` changes."""
    scheduled = dict(arm.scheduled)
    scheduled["dob"] = dataclasses.replace(arm.scheduled["dob"], force_damping_ratio=ratio)
    r = run(dataclasses.replace(arm, scheduled=scheduled), "dob", "scheduled", substeps, onset_of)
    keep = (
        "force_peak",
        "force_error_line_max",
        "force_error_hold_max",
        "contact_losses",
        "damping_force_used",
        "spectral_radius_max",
    )
    return {
        "arm": arm.name,
        "force_damping_ratio": ratio,
        "watchdog_events": len(r["watchdog_events"]),
        "period_two": r["period_two_onset"] is not None,
        "construction_warnings": r["construction_warnings"],
        **{key: r[key] for key in keep},
    }


def verdicts(runs: list[dict[str, Any]]) -> dict[str, Any]:
    """The issue's targets, per run."""
    out: dict[str, Any] = {}
    for r in runs:
        key = f"{r['arm']}/{r['law']}/{r['gains']}"
        if r["gains"] == "scheduled":
            out[key] = {
                "holds_within_0.5_N": r["force_error_line_max"] <= TOLERANCE
                and (r["force_error_hold_max"] or 0.0) <= TOLERANCE,
                "no_contact_loss": r["contact_losses"] == 0,
                "no_watchdog_event": not r["watchdog_events"],
                "no_period_two": r["period_two_onset"] is None,
            }
        else:
            left = r["unstable_ticks"] > 0 or r["first_unstable_tick"] is not None
            onset = r["period_two_onset"]
            first = r["first_warning_tick"]
            out[key] = {
                "left_stable_interval": left,
                "oscillated": onset is not None,
                "warned_before_oscillation": None
                if onset is None
                else (first is not None and first < onset["tick"]),
            }
    return out


def force_panel(ax: Any, fixed: dict[str, Any], scheduled: dict[str, Any]) -> None:
    """λ (its envelope over STRIDE ticks) of both runs, the warning and the period-2 onset."""
    desired = fixed["force_desired"]
    for r, colour in ((fixed, "tab:red"), (scheduled, "tab:blue")):
        series = r["series"]
        label = f"{r['gains']}, ζ_f {r['force_damping_ratio']:.2f}"
        ax.fill_between(series["time"], series["force_low"], series["force_high"], color=colour,
                        lw=0.8, alpha=0.6, label=label)  # fmt: skip
    ax.axvspan(*fixed["line"], color="0.93", zorder=0)
    ax.axhline(desired, color="k", lw=0.6, ls="--")
    if fixed["first_warning_tick"] is not None:
        tick = fixed["first_warning_tick"]
        ax.axvline(
            tick * fixed["period"], color="tab:orange", lw=1.4, label=f"warning, tick {tick}"
        )
    if fixed["period_two_onset"] is not None:
        onset = fixed["period_two_onset"]
        ax.axvline(
            onset["time"], color="k", lw=1.0, ls=":", label=f"period 2, tick {onset['tick']}"
        )
    ax.set_ylim(desired - 6.0, desired + 6.0)
    ax.set_xlim(fixed["line"][0] - 0.4, fixed["series"]["time"][-1])
    ax.set_title(f"{fixed['arm']}, {fixed['law']}: true λ [N] (line shaded)", fontsize=9)
    ax.legend(fontsize=7, loc="lower left")


def inertia_panel(ax: Any, runs: dict[tuple[str, str, str], dict[str, Any]], arm: str) -> None:
    """W_nn of the true arm along each run, and the W_nn the fixed B_fd was designed for."""
    for law, colour in zip(LAWS, ("tab:purple", "tab:green"), strict=True):
        for kind in KINDS:
            r = runs[(arm, law, kind)]
            ax.plot(r["series"]["time"], r["series"]["normal_inertia"], color=colour, lw=1.0,
                    ls="-" if kind == "fixed" else "--", label=f"{law}, {kind}")  # fmt: skip
    first = runs[(arm, "model_based", "fixed")]
    low, high = first["normal_inertia_design"]
    ax.axhspan(
        low * 0.99, high * 1.01, color="tab:orange", alpha=0.35, label="fixed B_fd designed at"
    )
    ax.axvspan(*first["line"], color="0.93", zorder=0)
    ax.set_title(f"{arm}: W_nn of the true arm [kg]", fontsize=9)
    ax.legend(fontsize=7)


def plot(result: dict[str, Any], path: Path) -> None:
    """λ over time per arm and law, fixed against scheduled, and W_nn along the path."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = {(r["arm"], r["law"], r["gains"]): r for r in result["runs"]}
    arms = list(dict.fromkeys(r["arm"] for r in result["runs"]))
    figure, axes = plt.subplots(len(arms), 3, figsize=(15, 3.1 * len(arms)), squeeze=False)
    for row, arm in enumerate(arms):
        for column, law in enumerate(LAWS):
            force_panel(axes[row, column], runs[(arm, law, "fixed")], runs[(arm, law, "scheduled")])
        inertia_panel(axes[row, 2], runs, arm)
    for ax in axes[-1]:
        ax.set_xlabel("t [s]")
    figure.tight_layout()
    figure.savefig(path, dpi=110)
    plt.close(figure)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--substeps", type=int, default=SUBSTEPS, help="plant steps per period")
    parser.add_argument("--json", type=Path, default=DOCS / "schedule_validation.json")
    parser.add_argument("--png", type=Path, default=DOCS / "schedule_validation.png")
    parser.add_argument("--replot", action="store_true", help="only redraw from the JSON")
    args = parser.parse_args()
    if args.replot:
        plot(json.loads(args.json.read_text()), args.png)
        return
    started = time.perf_counter()
    example = load_example("scheduled_gains_case")
    arms = build_arms(example)
    runs = []
    for arm in arms:
        for law in LAWS:
            for kind in KINDS:
                r = run(arm, law, kind, args.substeps, example.period_two_onset)
                runs.append(r)
                onset = r["period_two_onset"]
                print(
                    f"{arm.name:13s} {law:11s} {kind:9s} warn {r['first_warning_tick']}, "
                    f"period 2 {onset and onset['tick']}, losses {r['contact_losses']}, "
                    f"λ {r['force_line']['min']:.2f}–{r['force_line']['max']:.2f} N, "
                    f"watchdog {len(r['watchdog_events'])}, W_nn "
                    f"{r['normal_inertia_contact']['min']:.2f}–"
                    f"{r['normal_inertia_contact']['max']:.2f} kg",
                    flush=True,
                )
    sensitivity = [
        dob_ratio_sensitivity(arm, ratio, args.substeps, example.period_two_onset)
        for arm in arms
        for ratio in SENSITIVITY_RATIOS
    ]
    result = {
        "settings": {
            "control_period_s": PERIOD,
            "environment_stiffness_n_per_m": STIFFNESS,
            "alpha": ALPHA,
            "substeps": args.substeps,
            "mass_scale_spatial": SPATIAL_SCALE,
            "scheduled_force_damping_ratio": {"model_based": 1.0, "dob": DOB_FORCE_RATIO},
            "story_guess_rad": list(STORY_GUESS),
            "tolerance_n": TOLERANCE,
            "series_stride_ticks": STRIDE,
            "runtime_s": round(time.perf_counter() - started, 1),
        },
        "verdicts": verdicts(runs),
        "dob_force_ratio_sensitivity": sensitivity,
        "runs": runs,
    }
    args.json.write_text(json.dumps(result, indent=1, ensure_ascii=False) + "\n")
    plot(result, args.png)
    print(f"wrote {args.json} and {args.png} in {result['settings']['runtime_s']} s")


if __name__ == "__main__":
    main()
