"""Figures of merit of a closed-loop run, as reported by ``hic paper``.

Contact events and forces are those of the *true* contact when the log has
them (a simulation: ``SimulationLog.force_normal_true``), so that a noisy or
biased sensor cannot hide what the arm really did; the controller's own
decision σ is judged against them (``false_contact_ticks``). Logs of a
user's loop without a true force fall back to the measured one.

A log of every Nth tick (``SimulationLog.record_every = N``, from
``simulate(..., log_every=N)``) is read at its own sample period
N × T: the speeds divide by it and the steady window is counted in its rows.
The metrics are then those of the logged ticks: a first contact is seen up
to (N − 1) T late, the impact speed is the mean over the N periods before
it, an event shorter than N T (a bounce, a σ switch) can fall between two
rows, and the tick counts (``false_contact_ticks``, ``force_held_ticks``)
count logged rows, one per N ticks. Log every tick for the paper's figures.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

from hic.exceptions import InvalidParameter
from hic.logs.log import SimulationLog

STEADY_WINDOW_S = 0.5
"""Length of the final window for the steady-state force error [s]."""


@dataclass(frozen=True)
class RunMetrics:
    """Metrics of one run (all from the control-tick log).

    Attributes:
        first_contact_time_s: Time of the first tick in (true) contact, λ > 0 [s],
            or None if contact never happened.
        peak_force_n: Largest (true) λ [N].
        steady_force_error_n: Largest |λ − λ_d| over the steady window [N]
            (the last 0.5 s by default; a scenario's sliding window), or None
            without contact.
        impact_speed_m_s: Speed along n̂ at first contact [m/s] (keep it
            under ≈ 0.08 m/s at λ_d = 20 N, or the arm rebounds), or None
            without contact.
        contact_losses: Number of true contact-to-free transitions after
            first contact.
        max_tangential_error_contact_m: Largest tracking error tangent to the
            surface while in contact [m], or None without contact.
        rms_tracking_error_free_m: RMS of ‖x_d − x‖ before first contact [m].
        peak_torque_nm: Largest commanded |τ| per joint, before saturation [N m].
        saturated: True if any commanded torque exceeded an actuator limit;
            None if the controller had no finite limit (nothing could saturate).
        steady_force_rms_error_n: RMS of λ − λ_d over the steady window
            [N], or None without contact.
        false_contact_ticks: Ticks with σ = 1 (force control) while the true
            contact force is zero, i.e. the end effector is off the surface
            (logged ticks: of a log of every Nth tick, one in N).
        contact_switches: Number of changes of S (σ switching on or off).
        contact_switch_ticks: The control tick of each change of S: the
            first tick with the new σ, counted from the log's first row
            (row i is tick i × ``record_every``), so that
            ``len(contact_switch_ticks) == contact_switches``; times are
            ``log.time[0] + tick × control_period``.
        force_held_ticks: Ticks whose force sample was invalid and bridged
            (logged ticks).
    """

    first_contact_time_s: float | None
    peak_force_n: float
    steady_force_error_n: float | None
    impact_speed_m_s: float | None
    contact_losses: int
    max_tangential_error_contact_m: float | None
    rms_tracking_error_free_m: float
    peak_torque_nm: list[float]
    saturated: bool | None
    steady_force_rms_error_n: float | None = None
    false_contact_ticks: int = 0
    contact_switches: int = 0
    contact_switch_ticks: list[int] = field(default_factory=list)
    force_held_ticks: int = 0

    def to_dict(self) -> dict[str, object]:
        """Plain-JSON form."""
        return asdict(self)


def tangential_error(log: SimulationLog) -> np.ndarray:
    """Translational error with its component along n̂ removed, shape (N, k) [m]."""
    k = log.normal.shape[1]
    error = log.error_world[:, :k]
    along = np.sum(error * log.normal, axis=1)
    return error - along[:, None] * log.normal


def _normal_speed(log: SimulationLog, index: int) -> float:
    """Speed along n̂ at row ``index``, from the logged end-effector positions [m/s].

    The mean over the sample period before the row (one control period for a
    log of every tick).
    """
    if index == 0:
        return 0.0
    k = log.normal.shape[1]
    step = log.position[index, :k] - log.position[index - 1, :k]
    return float(step @ log.normal[index]) / log.sample_period


def compute_metrics(
    log: SimulationLog,
    steady_window_s: float = STEADY_WINDOW_S,
    *,
    steady_interval_s: tuple[float, float] | None = None,
) -> RunMetrics:
    """Compute :class:`RunMetrics` from a log.

    Args:
        log: The run; a log of every Nth tick is read at its sample period
            (see the module's docstring for what decimation changes).
        steady_window_s: Length of the final window for the steady force error [s].
        steady_interval_s: ``(start, end)`` times [s] of the steady window
            instead, e.g. the sliding phase of a scenario; overrides
            ``steady_window_s``.

    Returns:
        The metrics.

    Raises:
        InvalidParameter: If the interval holds no tick of the log.
    """
    force_normal = log.force_normal if log.force_normal_true is None else log.force_normal_true
    contact = log.in_contact if log.force_normal_true is None else force_normal > 0.0
    k = log.normal.shape[1]
    translational = log.error_world[:, :k]
    if contact.any():
        first = int(np.argmax(contact))
        first_time: float | None = float(log.time[first])
        after = contact[first:].astype(int)
        losses = int(np.sum(np.diff(after) == -1))
        if steady_interval_s is None:
            window = log.time >= log.time[-1] - steady_window_s + 0.5 * log.sample_period
        else:
            start, end = steady_interval_s
            window = (log.time >= start) & (log.time <= end)
            if not window.any():
                raise InvalidParameter(
                    "steady_interval_s",
                    f"an interval inside the run [{log.time[0]:g}, {log.time[-1]:g}] s",
                    repr(steady_interval_s),
                )
        steady_error = force_normal[window] - log.force_desired[window]
        steady: float | None = float(np.max(np.abs(steady_error)))
        steady_rms: float | None = float(np.sqrt(np.mean(steady_error**2)))
        tangential: float | None = float(
            np.max(np.linalg.norm(tangential_error(log)[contact], axis=1))
        )
        impact: float | None = _normal_speed(log, first)
    else:
        first, first_time, losses, steady, tangential = len(contact), None, 0, None, None
        impact, steady_rms = None, None
    switch_rows = np.flatnonzero(np.diff(log.in_contact.astype(int)) != 0) + 1
    free = translational[:first]
    rms_free = float(np.sqrt(np.mean(np.sum(free**2, axis=1)))) if len(free) else 0.0
    return RunMetrics(
        first_contact_time_s=first_time,
        peak_force_n=float(np.max(force_normal)),
        steady_force_error_n=steady,
        impact_speed_m_s=impact,
        contact_losses=losses,
        max_tangential_error_contact_m=tangential,
        rms_tracking_error_free_m=rms_free,
        peak_torque_nm=[float(x) for x in np.max(np.abs(log.tau_unsaturated), axis=0)],
        saturated=None if log.saturated is None else bool(np.any(log.saturated)),
        steady_force_rms_error_n=steady_rms,
        false_contact_ticks=int(np.sum(log.in_contact & (force_normal <= 0.0)))
        if log.force_normal_true is not None
        else 0,
        contact_switches=len(switch_rows),
        force_held_ticks=0 if log.force_held is None else int(np.sum(log.force_held)),
        contact_switch_ticks=[int(row) * log.record_every for row in switch_rows],
    )


__all__ = ["STEADY_WINDOW_S", "RunMetrics", "compute_metrics", "tangential_error"]
