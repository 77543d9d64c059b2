"""Issue 20's case: fixed gains on a light-distal-link arm go unstable along the path.

The 3-link planar arm of ``robots/planar_3link`` (vertical plane, gravity −y,
efforts 60/30/10 N m, a 0.4 kg third link) presses λ_d = 15 N on a floor
(k_e = 1e5 N/m) while sliding 10 cm along it in 2 s, at 500 Hz, with a
null-space posture and 50 plant substeps. B_fd is designed the way a new
user would: ``hic.force_damping_for_ratio(1.0, 0.8, 1e5, W_nn)`` with the
inertia the floor meets, W_nn = 1 / (n̂ᵀ W⁻¹ n̂)
(``hic.control.stability.effective_normal_inertia``), at the start pose, and
then held fixed. Along the line the light third link tilts and W_nn falls
about 2.6×, B_fd T / W_nn rises from 0.6 to 1.6, and near the end of the
line both laws go into a period-2 oscillation that grows every tick until
the torques reach the effort limits. No warning is raised.

It prints W_nn along the logged path, the onset of the period-2 oscillation
(:func:`period_two_onset`), torques and force errors per law. A variant with
other gains reuses :func:`build_case` and :func:`run_case`.

    python examples/scheduled_gains_case.py
    python examples/scheduled_gains_case.py --law dob --no-posture
"""

from __future__ import annotations

import argparse
import warnings
from dataclasses import dataclass, field
from typing import Any

import numpy as np

import hic
import hic.control.stability
import hic.logs
import hic.trajectory

FLOOR_HEIGHT = -0.20  # the floor y = FLOOR_HEIGHT, material below [m]
LINE_START = np.array([0.60, FLOOR_HEIGHT])  # where the slide starts, on the floor [m]
LINE_LENGTH = 0.10  # along +x [m]
LINE_DURATION = 2.0  # [s]
APPROACH_HEIGHT = 0.03  # the start pose is this far above LINE_START [m]
APPROACH_DURATION = 1.0  # [s], from t = 0.2 s; the line starts at t = 1.5 s
DEPTH = 0.003  # the desired path lies this far into the floor [m]
FORCE = 15.0  # λ_d [N]
STIFFNESS = 1.0e5  # the floor's k_e [N/m]
PERIOD = 1.0 / 500.0  # control period T [s]
SUBSTEPS = 50  # plant steps per control period
ALPHA = 0.8  # α of Eq. (10)
DAMPING_RATIO = 1.0  # ζ asked of force_damping_for_ratio
DURATION = 4.0  # simulated time [s]: the line ends at 3.5 s
STEADY_WINDOW = 0.5  # the last 0.5 s of the run [s]
START_GUESS = (0.60, -1.20, -1.06)  # selects the IK branch: link 3 about 5° past vertical [rad]
LAWS = ("model_based", "dob")


@dataclass(frozen=True)
class Case:
    """Issue 20's case, ready to run: everything but the gains.

    Attributes:
        robot: The arm (``hic.load_robot("planar_3link")``), the controller's
            model and the plant's.
        surface: The floor, n̂ = (0, −1) pointing into it.
        line: The 10 cm line at λ_d, from t = 1.5 s to 3.5 s.
        trajectory: The approach from 3 cm above, then ``line``.
        plant: A fresh plant at ``start_configuration`` (one run only).
        controller_options: Keyword arguments of
            ``hic.HybridImpedanceController`` besides robot, surface and
            gains (law, control period, posture).
        start_configuration: The start pose, shape (3,) [rad].
        normal_inertia_start: W_nn at the start pose [kg].
        fixed_gains: The gains a new user picks: B_fd from
            ``hic.force_damping_for_ratio`` at ``normal_inertia_start``, the
            other gains the defaults.
    """

    robot: hic.RobotModel
    surface: hic.Surface
    line: hic.LineTrajectory
    trajectory: hic.trajectory.Trajectory
    plant: hic.Plant
    controller_options: dict[str, Any] = field(repr=False)
    start_configuration: np.ndarray
    normal_inertia_start: float
    fixed_gains: hic.ImpedanceGains


def floor_normal(surface: hic.Surface) -> np.ndarray:
    """n̂ of the floor in task coordinates (x, y), shape (2,)."""
    return np.asarray(surface.normal(np.array([*LINE_START, 0.0])), dtype=float)[:2]


def normal_inertia(robot: hic.RobotModel, q: np.ndarray, normal: np.ndarray) -> float:
    """W_nn = 1 / (n̂ᵀ W⁻¹ n̂) at configuration ``q`` [kg]."""
    inertia = robot.compute_task_dynamics(q, np.zeros(robot.nv)).inertia
    return hic.control.stability.effective_normal_inertia(inertia, normal)


def build_case(law: str, *, posture: bool = True, substeps: int = SUBSTEPS) -> Case:
    """The arm, the floor, the path, a fresh plant and the controller's options.

    Args:
        law: ``"model_based"`` or ``"dob"``.
        posture: Hold the redundant direction with a ``hic.NullSpacePosture``
            at the start pose (the issue's case); False leaves it free.
        substeps: Plant steps per control period.
    """
    robot = hic.load_robot("planar_3link")  # "ee", task "xy", gravity −y
    floor = hic.Plane.from_point_normal((0.0, FLOOR_HEIGHT, 0.0), (0.0, 1.0, 0.0))
    normal = floor_normal(floor)  # (0, −1)
    start = LINE_START + DEPTH * normal
    line = hic.LineTrajectory(
        start,
        start + np.array([LINE_LENGTH, 0.0]),
        LINE_DURATION,
        start_time=0.2 + APPROACH_DURATION + 0.3,
        force_normal=FORCE,
    )
    above = LINE_START - APPROACH_HEIGHT * normal
    trajectory = hic.approach_then(line, above, APPROACH_DURATION, start_time=0.2)
    q_start = hic.solve_position_ik(robot, above, START_GUESS)
    inertia_start = normal_inertia(robot, q_start, normal)
    damping_force = hic.force_damping_for_ratio(DAMPING_RATIO, ALPHA, STIFFNESS, inertia_start)
    plant = hic.Plant(
        robot,
        hic.SpringEnvironment(floor, STIFFNESS),
        q_start,
        control_period=PERIOD,
        substeps=substeps,
    )
    options: dict[str, Any] = {
        "law": law,
        "control_period": PERIOD,
        "posture": hic.NullSpacePosture(robot, q_start) if posture else None,
    }
    return Case(
        robot=robot,
        surface=floor,
        line=line,
        trajectory=trajectory,
        plant=plant,
        controller_options=options,
        start_configuration=q_start,
        normal_inertia_start=inertia_start,
        fixed_gains=hic.ImpedanceGains(alpha=ALPHA, damping_force=damping_force),
    )


def run_case(
    law: str,
    gains: hic.ImpedanceGains | None = None,
    *,
    posture: bool = True,
    duration: float = DURATION,
    substeps: int = SUBSTEPS,
    case: Case | None = None,
) -> hic.SimulationLog:
    """Run the case with ``gains`` and return the log.

    Args:
        law: ``"model_based"`` or ``"dob"``.
        gains: The controller's gains; None: the case's fixed gains.
        posture: See :func:`build_case`.
        duration: Simulated time [s].
        substeps: See :func:`build_case`.
        case: A case from :func:`build_case` with the same ``law`` whose
            plant has not run yet (this run uses it up); None builds one
            (``posture`` and ``substeps`` apply only then).
    """
    if case is None:
        case = build_case(law, posture=posture, substeps=substeps)
    controller = hic.HybridImpedanceController(
        case.robot,
        case.surface,
        case.fixed_gains if gains is None else gains,
        **case.controller_options,
    )
    return hic.simulate(controller, case.plant, case.trajectory, duration)


@dataclass(frozen=True)
class PeriodTwoOnset:
    """The start of a growing period-2 oscillation of one joint velocity.

    Attributes:
        joint: Joint index, from 1.
        tick: Control tick at which it starts.
        time: Its time [s].
        amplitude: Period-2 amplitude at the onset [rad/s].
        growth_per_tick: Mean factor by which the amplitude grows per tick
            over the run in which it grows every tick.
        run_ticks: Length of that run.
        peak_amplitude: Largest period-2 amplitude from the onset on [rad/s].
        peak_time: When it is reached [s].
        peak_speed: Largest |v| of the joint from the onset on [rad/s].
    """

    joint: int
    tick: int
    time: float
    amplitude: float
    growth_per_tick: float
    run_ticks: int
    peak_amplitude: float
    peak_time: float
    peak_speed: float


def period_two_onset(
    time: np.ndarray, velocity: np.ndarray, *, min_ticks: int = 10, noise_floor: float = 1e-9
) -> PeriodTwoOnset | None:
    """The earliest growing period-2 oscillation in the joint velocities, if any.

    The period-2 part of v is read from its second difference,
    ``p_k = (v_k − 2 v_{k−1} + v_{k−2}) / 4``, which is ``±A`` for
    ``v = c + A (−1)^k`` and about ``T² v⃛ / 4`` for a smooth motion. An
    oscillation starts at the first tick of a run of at least ``min_ticks``
    ticks in which ``p`` changes sign and grows in magnitude every tick.

    Args:
        time: Tick times, shape (N,) [s].
        velocity: Joint velocities, shape (N, nv) [rad/s].
        min_ticks: Shortest run that counts.
        noise_floor: Magnitudes of p below this [rad/s] are numerical noise.
    """
    p = (velocity[2:] - 2.0 * velocity[1:-1] + velocity[:-2]) / 4.0
    growing = (
        (p[1:] * p[:-1] < 0.0) & (np.abs(p[1:]) > np.abs(p[:-1])) & (np.abs(p[:-1]) > noise_floor)
    )
    best: PeriodTwoOnset | None = None
    for joint in range(velocity.shape[1]):
        run = 0
        for k in range(growing.shape[0]):
            run = run + 1 if growing[k, joint] else 0
            if run < min_ticks:
                continue
            first = k - run + 1  # growing[first] compares p[first + 1] with p[first]
            end = first + run
            while end < growing.shape[0] and growing[end, joint]:
                end += 1
            length = end - first
            tick = first + 2  # p[i] belongs to tick i + 2
            amplitude = float(abs(p[first, joint]))
            later = np.abs(p[first:, joint])
            peak = int(np.argmax(later))
            onset = PeriodTwoOnset(
                joint=joint + 1,
                tick=tick,
                time=float(time[tick]),
                amplitude=amplitude,
                growth_per_tick=float((abs(p[end, joint]) / amplitude) ** (1.0 / length)),
                run_ticks=length,
                peak_amplitude=float(later[peak]),
                peak_time=float(time[tick + peak]),
                peak_speed=float(np.abs(velocity[tick:, joint]).max()),
            )
            if best is None or onset.tick < best.tick:
                best = onset
            break
    return best


@dataclass(frozen=True)
class CaseReport:
    """What one run shows (see :func:`analyse`).

    Attributes:
        law: The law.
        damping_force: B_fd of the case's fixed gains [N s/m], which the
            ratios B_fd T / W_nn are computed with (whatever gains ran).
        normal_inertia: W_nn at every logged tick, shape (N,) [kg].
        inertia_start_pose: W_nn at the start pose [kg].
        inertia_line_start: W_nn where the line starts (t = 1.5 s) [kg];
            NaN if the run ends before.
        inertia_line_end: W_nn at the last tick on the line (t = 3.5 s) [kg], or NaN.
        inertia_line_range: (min, max) of W_nn on the line [kg], or NaNs.
        onset: The period-2 oscillation, or None.
        inertia_at_onset: W_nn at its onset [kg], or None.
        peak_torque: Largest commanded |τ| per joint, before saturation [N m].
        first_saturation_time: First tick at an effort limit [s], or None.
        force_steady_range: (min, max) of the true λ over the last 0.5 s [N].
        force_error_mean: Mean λ_d − λ over the last 0.5 s [N].
        metrics: ``hic.compute_metrics`` of the log.
    """

    law: str
    damping_force: float
    normal_inertia: np.ndarray
    inertia_start_pose: float
    inertia_line_start: float
    inertia_line_end: float
    inertia_line_range: tuple[float, float]
    onset: PeriodTwoOnset | None
    inertia_at_onset: float | None
    peak_torque: np.ndarray
    first_saturation_time: float | None
    force_steady_range: tuple[float, float]
    force_error_mean: float
    metrics: hic.logs.RunMetrics


def analyse(log: hic.SimulationLog, case: Case, law: str) -> CaseReport:
    """W_nn along the logged path, the oscillation's onset, torques and force error."""
    normal = floor_normal(case.surface)
    inertia = np.array([normal_inertia(case.robot, q, normal) for q in log.q])
    on_line = np.flatnonzero((log.time >= case.line.start_time) & (log.time <= case.line.end_time))
    line = inertia[on_line] if on_line.size else np.full(1, np.nan)
    onset = period_two_onset(log.time, log.v)
    saturated = np.flatnonzero(log.saturated)
    steady = log.time >= log.time[-1] - STEADY_WINDOW
    force = log.force_normal if log.force_normal_true is None else log.force_normal_true
    return CaseReport(
        law=law,
        damping_force=float(np.asarray(case.fixed_gains.damping_force).max()),
        normal_inertia=inertia,
        inertia_start_pose=case.normal_inertia_start,
        inertia_line_start=float(line[0]),
        inertia_line_end=float(line[-1]),
        inertia_line_range=(float(line.min()), float(line.max())),
        onset=onset,
        inertia_at_onset=None if onset is None else float(inertia[onset.tick]),
        peak_torque=np.abs(log.tau_unsaturated).max(axis=0),
        first_saturation_time=float(log.time[saturated[0]]) if saturated.size else None,
        force_steady_range=(float(force[steady].min()), float(force[steady].max())),
        force_error_mean=float(np.mean(log.force_desired[steady] - force[steady])),
        metrics=hic.compute_metrics(log),
    )


def report_cells(report: CaseReport) -> dict[str, str]:
    """One table column: row name to cell text."""
    onset, at_onset = report.onset, report.inertia_at_onset
    ratio = report.damping_force * PERIOD  # B_fd T, divided by W_nn below
    low, high = report.inertia_line_range
    error = report.metrics.steady_force_error_n
    return {
        "B_fd [N s/m]": f"{report.damping_force:.1f}",
        "W_nn at the start pose [kg]": f"{report.inertia_start_pose:.3f}",
        "W_nn line start → end [kg]": (
            f"{report.inertia_line_start:.3f} → {report.inertia_line_end:.3f}"
        ),
        "W_nn on the line, min–max [kg]": f"{low:.3f}–{high:.3f}",
        "B_fd T / W_nn line start → end": (
            f"{ratio / report.inertia_line_start:.2f} → {ratio / report.inertia_line_end:.2f}"
        ),
        "period-2 onset": "none"
        if onset is None
        else f"tick {onset.tick} (t = {onset.time:.3f} s), joint {onset.joint}",
        "W_nn, B_fd T / W_nn at onset": "–"
        if at_onset is None
        else f"{at_onset:.3f} kg, {ratio / at_onset:.2f}",
        "period-2 amplitude": "–"
        if onset is None
        else f"{onset.amplitude:.2g} rad/s, ×{onset.growth_per_tick:.2f}/tick over "
        f"{onset.run_ticks} ticks, to {onset.peak_amplitude:.2f} rad/s at "
        f"{onset.peak_time:.3f} s; peak speed {onset.peak_speed:.2f} rad/s",
        "peak unsaturated τ, abs. [N m] (limits 60/30/10)": " / ".join(
            f"{value:.1f}" for value in report.peak_torque
        ),
        "first tick at an effort limit [s]": "never"
        if report.first_saturation_time is None
        else f"{report.first_saturation_time:.3f}",
        f"λ over the last {STEADY_WINDOW:g} s, min–max [N]": (
            f"{report.force_steady_range[0]:.2f}–{report.force_steady_range[1]:.2f}"
        ),
        "mean λ_d − λ there [N]": f"{report.force_error_mean:.2f}",
        "steady force error, max abs(λ − λ_d) [N]": "–" if error is None else f"{error:.2f}",
        "contact losses": str(report.metrics.contact_losses),
    }


def format_table(reports: list[tuple[str, CaseReport]]) -> str:
    """A Markdown table, one column per labelled run (:func:`report_cells`)."""
    columns = [report_cells(report) for _, report in reports]
    lines = [
        "| | " + " | ".join(label for label, _ in reports) + " |",
        "|---|" + "---|" * len(reports),
    ]
    for name in columns[0]:
        lines.append(f"| {name} | " + " | ".join(column[name] for column in columns) + " |")
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--law", choices=[*LAWS, "both"], default="both")
    parser.add_argument("--duration", type=float, default=DURATION, help="simulated time [s]")
    parser.add_argument("--substeps", type=int, default=SUBSTEPS, help="plant steps per period")
    parser.add_argument("--no-posture", action="store_true", help="no null-space posture")
    args = parser.parse_args()

    laws = LAWS if args.law == "both" else (args.law,)
    reports: list[tuple[str, CaseReport]] = []
    for law in laws:
        case = build_case(law, posture=not args.no_posture, substeps=args.substeps)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            log = run_case(law, duration=args.duration, case=case)
        report = analyse(log, case, law)
        reports.append((f"{law}, fixed gains", report))
        names = sorted({warning.category.__name__ for warning in caught})
        print(f"{law}: {len(caught)} warnings {names if names else ''}".rstrip())
    print(format_table(reports))


if __name__ == "__main__":
    main()
