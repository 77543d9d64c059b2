"""The contact stiffness measured from a touch (issue 22, item 3), validated on both plants.

    python docs/make_stiffness_figures.py      # about a minute

The paper's arm and path (hic.apps.study), ζ = 1 gains designed for the true
k_e, on hic's plant and on MuJoCo, k_e = 1e3 … 1e6 N/m, both laws, three
sensors: ideal; "realistic" (force noise σ = 0.05 N, encoder noise σ = 1e-6
rad); "noisy" (0.2 N, 5e-6 rad). The estimators see what a user has: the
measured λ and the end-effector position of the controller's model from the
measured q (``output.dynamics.position``), not the plant's. The control rate
is 500 Hz up to 1e5 N/m and 5 kHz at 1e6 N/m (at 500 Hz the paper's arm
rebounds from 1e6 N/m before the loop can act:
:func:`hic.control.stability.describe_impact_limit`).

MuJoCo's effective stiffness is measured on its own, independently of hic's
surface and of the estimators: λ and MuJoCo's penetration (−contact.dist) at
rest under λ_d = 10 and 30 N, k = Δλ / Δδ.

Writes ``docs/stiffness_estimate.png``:

(a) offline estimate / true k_e with its 95 % interval, every case;
(b) the online estimate / true k_e at the end of the run, every case;
(c) λ against δ of one stiff touch (MuJoCo, 1e6 N/m, DOB, noisy sensor) and
    the fitted line, with the least-squares line that the δ noise flattens;
(d) the online estimate after touchdown, the realistic sensor, hic's plant;

and ``docs/stiffness_estimate.json`` (every number).
"""

from __future__ import annotations

import dataclasses
import json
import math
import time
import warnings
from dataclasses import dataclass, field, fields
from pathlib import Path

import numpy as np

from hic.apps.study import StudyConfig, first_contact_inertia, run_case, single_case
from hic.apps.study_config import PAPER_SURFACE
from hic.control.stiffness_estimator import OnlineStiffness
from hic.logs.log import SimulationLog
from hic.logs.stiffness import compute_penetration, estimate_contact_stiffness
from hic.sim.loop import Tick
from hic.sim.sensing import SensorFaults

DOCS = Path(__file__).resolve().parent
STIFFNESSES = (1e3, 1e4, 1e5, 1e6)  # [N/m]
LAWS = {"model_based": 1.0, "dob": 0.5}  # law: nominal mass scale
PLANTS = ("hic", "mujoco")
SENSORS = {
    "ideal": SensorFaults(),
    "realistic": SensorFaults(force_noise=0.05, position_noise=1e-6, seed=1),
    "noisy": SensorFaults(force_noise=0.2, position_noise=5e-6, seed=1),
}
TOLERANCE = 0.2
SENSOR_SHIFT = {"ideal": -0.015, "realistic": 0.0, "noisy": 0.015}


def config(plant: str, stiffness: float, sensor: str, force: float = 20.0) -> StudyConfig:
    """The study at k_e, ζ = 1, the rate that catches the impact, the sensor's faults."""
    rate = 500.0 if stiffness <= 1e5 else 5000.0
    return StudyConfig(
        environment_stiffness=stiffness,
        damping_ratio=1.0,
        control_rate_hz=rate,
        duration_s=1.7,
        force_desired=force,
        plant=plant,
        substeps=10 if plant == "mujoco" and rate > 1000.0 else None,
        sensor_faults=SENSORS[sensor],
    )


@dataclass
class Row:
    """One case: what it ran, the estimates, and (not in the JSON) its log and online trace."""

    plant: str
    stiffness: float
    law: str
    sensor: str
    control_rate_hz: float
    offline: float
    offline_low: float
    offline_high: float
    offline_samples: int
    interval_covers_truth: bool
    least_squares: float
    ringing: float | None
    contact_offset_m: float
    penetration_noise_m: float
    force_noise_n: float
    online: float | None
    online_standard_error: float | None
    online_first_tick_after_touchdown: int | None
    seconds: float
    log: SimulationLog = field(repr=False)
    online_trace: np.ndarray = field(repr=False)
    touchdown: int = 0

    def ratio(self, key: str) -> float:
        """``key``'s value over the true k_e (NaN for None)."""
        value = getattr(self, key)
        return math.nan if value is None else float(value) / self.stiffness

    def public(self) -> dict[str, object]:
        """The JSON fields."""
        return {key: getattr(self, key) for key in JSON_FIELDS}


def run(plant: str, stiffness: float, law: str, sensor: str) -> Row:
    """One touch: the offline and the online estimates from what the controller saw."""
    cfg = config(plant, stiffness, sensor)
    online = OnlineStiffness(PAPER_SURFACE)
    positions: list[np.ndarray] = []
    trace: list[float | None] = []

    def on_tick(tick: Tick) -> None:
        position = tick.output.dynamics.position
        positions.append(np.array(position))
        trace.append(online.update(position, tick.output.force_normal, tick.output.in_contact))

    started = time.perf_counter()
    result = run_case(cfg, single_case(law, LAWS[law]), on_tick=on_tick)
    log = dataclasses.replace(result.log, position=np.array(positions))
    estimate = estimate_contact_stiffness(
        log, PAPER_SURFACE, normal_inertia=first_contact_inertia(cfg), alpha=cfg.alpha
    )
    touchdown = int(np.argmax(log.time >= estimate.touchdown_time))
    depth = compute_penetration(PAPER_SURFACE, log.position)
    used = (log.force_normal > estimate.force_threshold) & (log.time <= estimate.end_time)
    values = np.array([np.nan if value is None else value for value in trace])
    first = np.flatnonzero(np.isfinite(values))
    return Row(
        plant=plant,
        stiffness=stiffness,
        law=law,
        sensor=sensor,
        control_rate_hz=cfg.control_rate_hz,
        offline=estimate.stiffness,
        offline_low=estimate.low,
        offline_high=estimate.high,
        offline_samples=estimate.samples,
        interval_covers_truth=bool(estimate.low <= stiffness <= estimate.high),
        least_squares=float(np.polyfit(depth[used], log.force_normal[used], 1)[0]),
        ringing=estimate.ringing_stiffness,
        contact_offset_m=estimate.contact_offset,
        penetration_noise_m=estimate.penetration_noise,
        force_noise_n=estimate.force_noise,
        online=online.stiffness,
        online_standard_error=online.standard_error,
        online_first_tick_after_touchdown=int(first[0] - touchdown) if len(first) else None,
        seconds=time.perf_counter() - started,
        log=log,
        online_trace=values,
        touchdown=touchdown,
    )


JSON_FIELDS = [item.name for item in fields(Row) if item.name not in ("log", "online_trace")]


def mujoco_static_stiffness(stiffness: float) -> float:
    """MuJoCo's own Δλ / Δδ at rest under 10 and 30 N (its contact.dist, not hic's surface)."""
    points = []
    for force in (10.0, 30.0):
        cfg = dataclasses.replace(config("mujoco", stiffness, "ideal", force), duration_s=2.6)
        rest: list[tuple[float, float]] = []

        def on_tick(tick: Tick, rest: list[tuple[float, float]] = rest) -> None:
            state = tick.state
            if state.time >= 2.4:  # the path ends at 2.2 s
                rest.append((state.penetration, state.force_normal))

        run_case(cfg, single_case("model_based"), on_tick=on_tick)
        points.append(np.mean(rest, axis=0))
    (depth_low, force_low), (depth_high, force_high) = points
    return float((force_high - force_low) / (depth_high - depth_low))


def figure(rows: list[Row], path: Path) -> None:
    """The four panels of the module docstring, into ``path``."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 9))
    markers = {"ideal": "o", "realistic": "s", "noisy": "^"}
    colours = {
        ("hic", "model_based"): "C0",
        ("hic", "dob"): "C1",
        ("mujoco", "model_based"): "C2",
        ("mujoco", "dob"): "C3",
    }
    offsets = dict(zip(colours, (-0.09, -0.03, 0.03, 0.09), strict=True))
    for ax, key, title in (
        (axes[0, 0], "offline", "(a) offline estimate (95 % interval)"),
        (axes[0, 1], "online", "(b) online estimate at the end of the run"),
    ):
        for row in rows:
            group = (row.plant, row.law)
            x = np.log10(row.stiffness) + offsets[group] + SENSOR_SHIFT[row.sensor]
            y = row.ratio(key)
            if key == "offline":
                low, high = row.ratio("offline_low"), row.ratio("offline_high")
                ax.errorbar(x, y, [[y - low], [high - y]], fmt="none", ecolor=colours[group], lw=1)
            ax.plot(x, y, markers[row.sensor], color=colours[group], ms=6, mfc="none")
        missing = [row for row in rows if getattr(row, key) is None]
        if missing:
            names = ", ".join(
                f"{row.plant} {row.stiffness:.0e} {row.law} {row.sensor}" for row in missing
            )
            ax.text(0.02, 0.03, f"gated, no estimate: {names}", transform=ax.transAxes, fontsize=7)
        ax.axhspan(1 - TOLERANCE, 1 + TOLERANCE, color="0.92", zorder=0)
        ax.axhline(1.0, color="0.5", lw=0.8)
        ax.set_xticks(np.log10(STIFFNESSES), [f"{k:.0e}" for k in STIFFNESSES])
        ax.set_xlabel("true k_e [N/m]")
        ax.set_ylabel("estimate / true")
        ax.set_ylim(0.75, 1.25)
        ax.set_title(title)
    for (plant, law), colour in colours.items():
        axes[0, 0].plot([], [], "-", color=colour, label=f"{plant}, {law}")
    for sensor, marker in markers.items():
        axes[0, 0].plot([], [], marker, color="k", mfc="none", label=f"{sensor} sensor")
    axes[0, 0].legend(fontsize=8, ncol=2, loc="lower left")

    stiff = next(
        row
        for row in rows
        if (row.plant, row.stiffness, row.law, row.sensor) == ("mujoco", 1e6, "dob", "noisy")
    )
    log = stiff.log
    estimate = estimate_contact_stiffness(log, PAPER_SURFACE)
    depth = compute_penetration(PAPER_SURFACE, log.position)
    force = log.force_normal
    used = (force > estimate.force_threshold) & (log.time <= estimate.end_time)
    ax = axes[1, 0]
    ax.plot(depth[used] * 1e6, force[used], ".", ms=3, color="0.4", label="samples (measured)")
    line = np.linspace(depth[used].min(), depth[used].max(), 2)
    ax.plot(line * 1e6, estimate.stiffness * line + estimate.offset, "C3", label=(
        f"Deming + Huber: {estimate.stiffness:.3g} N/m"))  # fmt: skip
    slope, intercept = np.polyfit(depth[used], force[used], 1)
    ax.plot(line * 1e6, slope * line + intercept, "C0--", label=f"least squares: {slope:.3g} N/m")
    ax.set_xlabel("δ along n̂, from the controller's model [µm]")
    ax.set_ylabel("measured λ [N]")
    ax.set_title("(c) MuJoCo, k_e = 1e6 N/m, DOB, noisy sensor")
    ax.legend(fontsize=8)

    ax = axes[1, 1]
    for row in rows:
        if row.plant != "hic" or row.sensor != "realistic":
            continue
        ticks = np.arange(len(row.online_trace)) - row.touchdown
        style = "-" if row.law == "model_based" else "--"
        label = f"{row.stiffness:.0e}, {row.law}"
        ax.plot(
            ticks / row.control_rate_hz * 1e3, row.online_trace / row.stiffness, style, label=label
        )
    ax.axhspan(1 - TOLERANCE, 1 + TOLERANCE, color="0.92", zorder=0)
    ax.set_xlim(-5, 100)
    ax.set_ylim(0.75, 1.25)
    ax.set_xlabel("time after touchdown [ms]")
    ax.set_ylabel("online estimate / true")
    ax.set_title("(d) OnlineStiffness, hic's plant, realistic sensor")
    ax.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(path, dpi=90)


def main() -> None:
    warnings.simplefilter("ignore")  # the designs' ζ warnings and the run-time checks
    rows = [
        run(plant, stiffness, law, sensor)
        for plant in PLANTS
        for stiffness in STIFFNESSES
        for law in LAWS
        for sensor in SENSORS
    ]
    static = {f"{k:g}": mujoco_static_stiffness(k) for k in STIFFNESSES}
    figure(rows, DOCS / "stiffness_estimate.png")
    worst = {
        key: max(abs(row.ratio(key) - 1.0) for row in rows if getattr(row, key) is not None)
        for key in ("offline", "online", "least_squares")
    }
    record = {
        "tolerance": TOLERANCE,
        "worst_relative_error": worst,
        "online_missing": [
            {"plant": row.plant, "stiffness": row.stiffness, "law": row.law, "sensor": row.sensor}
            for row in rows
            if row.online is None
        ],
        "mujoco_static_stiffness": static,
        "cases": [row.public() for row in rows],
    }
    (DOCS / "stiffness_estimate.json").write_text(json.dumps(record, indent=2) + "\n")
    print("| plant | k_e [N/m] | law | sensor | offline [N/m] (95 %) | online [N/m] | ringing |")
    print("|---|---|---|---|---|---|---|")
    for row in rows:
        ringing = "—" if row.ringing is None else f"{row.ringing:.4g}"
        online = "—" if row.online is None else f"{row.online:.4g}"
        print(
            f"| {row.plant} | {row.stiffness:.0e} | {row.law} | {row.sensor} "
            f"| {row.offline:.4g} [{row.offline_low:.4g}, {row.offline_high:.4g}] "
            f"| {online} | {ringing} |"
        )
    print("MuJoCo static Δλ/Δδ:", {key: f"{value:.6g}" for key, value in static.items()})
    print("worst relative error:", worst)


if __name__ == "__main__":
    main()
