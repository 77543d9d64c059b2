"""What a planar3 cell records: every tick of its run, then its columns.

:class:`TickRecorder` is the run's ``on_tick`` (:func:`hic.simulate`): W_nn
of the controller's normal row in contact (``ControlOutput.gains``), the
ticks the run-time check calls unstable (``unstable_rows``), the tick of
every :class:`~hic.exceptions.ContactStabilityWarning`, and a
:class:`~hic.control.watchdog.Watchdog` fed v, λ, σ, the saturation flag
and the task speed ``‖J q̇‖``. :func:`record_run` turns it and the log into
the columns of :data:`PLANAR3_COLUMNS`.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np

from hic.apps.sweep.planar3_setup import table_feasible
from hic.control.stability.schedule_table import ForceRowTable
from hic.control.watchdog import Watchdog, WatchdogSettings
from hic.exceptions import ContactStabilityWarning, InstabilityDetected
from hic.logs.log import SimulationLog
from hic.logs.metrics import RunMetrics, compute_metrics
from hic.sim.loop import Tick

TOUCHDOWN_WINDOW_S = 0.1
"""A loss that begins within this of the first contact is the touch-down's rebound [s]."""

PLANAR3_COLUMNS: dict[str, str] = {
    "arm": "string",
    "gains_used": "string",
    "feasible": "bool",
    "table_feasible": "bool",
    "impact_feasible": "bool",
    "feasible_logged": "bool",
    "fixed_design_feasible": "bool",
    "design_warned": "bool",
    "schedule_unreached": "bool",
    "fixed_predicted_stable": "bool",
    "contact_inertia": "double",
    "impact_ticks": "double",
    "path_inertia_min": "double",
    "path_inertia_max": "double",
    "log_inertia_min": "double",
    "log_inertia_max": "double",
    "held_contact": "bool",
    "first_loss_time_s": "double",
    "touchdown_loss": "bool",
    "late_losses": "int64",
    "first_late_loss_time_s": "double",
    "stability_warnings": "int64",
    "first_warning_time_s": "double",
    "warned_before_loss": "bool",
    "warned_before_late_loss": "bool",
    "unstable_ticks": "int64",
    "first_unstable_time_s": "double",
    "max_coupling": "double",
    "watchdog_events": "int64",
    "first_watchdog_time_s": "double",
    "watchdog_channel": "string",
    "watchdog_source": "string",
    "diverged": "bool",
    "substeps_used": "int64",
}
"""The planar3 columns after :data:`hic.apps.sweep.results.COLUMNS`, with Arrow types:
the arm (masses, lengths, efforts); the gains (B_fd of the fixed ones, or
"scheduled"); ``feasible`` and its two parts (module docstring), the table's
part judged on the W_nn logged in contact (``feasible_logged``), whether the
fixed design exists, whether it warned (ζ not reachable: its best ζ is
used), whether the schedule's ζ_f is unreachable somewhere on the planned
W_nn (its best ζ used there), whether the fixed B_fd stays stable over
the planned W_nn; W_nn at
the line's first point, where the tip lands [kg], and how many control
periods the first impact lasts there, π √(W_nn / k_e) / T; the planned
and logged W_nn ranges [kg]; contact held (first contact made, no loss
after), the first loss [s], whether a loss began within
:data:`TOUCHDOWN_WINDOW_S` of the first contact (the touch-down's rebound),
the losses that began later and the first of them [s]; warnings during the
run, the first [s], whether it came at or before the first loss and the
first later loss; ticks the check calls unstable, the first [s], the largest
``T λ_max(W_c⁻¹ B)``; watchdog events, the first [s] and its channel, and
whose watchdog it was (``"controller"``: ``watchdog=`` of the controller;
``"sweep"``: one run beside it on the same signals); whether the plant
diverged (the run is then cut there); the substeps."""


class TickRecorder:
    """The ``on_tick`` of a cell's run: W_nn in contact, the check's bits, warnings, the watchdog.

    Args:
        joint_count: nv.
        control_period: T [s].
        caught: The list a ``warnings.catch_warnings(record=True)`` around the
            run fills; a warning first seen at a tick belongs to that tick.
        watchdog: Run a :class:`~hic.control.watchdog.Watchdog` here, with
            the default settings (False when the controller runs its own:
            its events are then read from it, :meth:`add_events`).
    """

    def __init__(
        self,
        joint_count: int,
        control_period: float,
        caught: list[warnings.WarningMessage],
        watchdog: bool = True,
    ) -> None:
        self.control_period = control_period
        self.caught = caught
        self.seen = len(caught)
        self.warning_ticks: list[int] = []
        self.unstable_ticks: list[int] = []
        self.inertia: list[float] = []
        self.coupling = 0.0
        self.watchdog = (
            Watchdog(WatchdogSettings(), joint_count, control_period) if watchdog else None
        )
        self.events: list[tuple[int, str]] = []

    def add_events(self, events: list[InstabilityDetected]) -> None:
        """Take the events of the controller's own watchdog."""
        self.events += [(event.tick, event.channel) for event in events]

    def __call__(self, tick: Tick) -> None:
        """Record one tick."""
        output = tick.output
        fresh = [w for w in self.caught[self.seen :] if _is_stability(w)]
        self.seen = len(self.caught)
        self.warning_ticks += [tick.index] * len(fresh)
        if output.unstable_rows:
            self.unstable_ticks.append(tick.index)
        gains = output.gains
        if gains is not None:
            self.coupling = max(self.coupling, float(gains.coupling))
            if output.in_contact:
                self.inertia.append(float(gains.row_inertia[-1]))
        if self.watchdog is None:
            return
        event = self.watchdog.observe(
            np.asarray(tick.state.v, dtype=float),
            float(output.force_normal),
            bool(output.in_contact),
            bool(output.saturated),
            float(np.linalg.norm(output.dynamics.velocity)),
        )
        if event is not None:
            self.events.append((event.tick, event.channel))


def _is_stability(warning: warnings.WarningMessage) -> bool:
    """A warning of the run-time check (not the watchdog's :class:`InstabilityDetected`)."""
    category = warning.category
    return issubclass(category, ContactStabilityWarning) and not issubclass(
        category, InstabilityDetected
    )


def loss_times(log: SimulationLog) -> tuple[float | None, np.ndarray]:
    """The first contact's time and the times the losses after it begin [s]."""
    force = log.force_normal if log.force_normal_true is None else log.force_normal_true
    contact = force > 0.0
    if not contact.any():
        return None, np.zeros(0)
    first = int(np.argmax(contact))
    after = contact[first:].astype(int)
    starts = first + 1 + np.flatnonzero(np.diff(after) == -1)
    return float(log.time[first]), np.asarray(log.time[starts], dtype=float)


def record_run(
    log: SimulationLog,
    recorder: TickRecorder,
    table: ForceRowTable,
    row: dict[str, Any],
    steady_start: float,
) -> RunMetrics:
    """The run's columns (:data:`PLANAR3_COLUMNS`) in ``row``; the run's metrics.

    Args:
        log: The run.
        recorder: Its ``on_tick``.
        table: The schedule's table (``feasible_logged``).
        row: The cell's row.
        steady_start: The force errors are taken from this time on [s] (the
            whole run's last 0.5 s if it ends before).
    """
    period = recorder.control_period
    end = float(log.time[-1])
    interval = (steady_start, end) if end > steady_start else None
    metrics = compute_metrics(log, steady_interval_s=interval)
    contact, losses = loss_times(log)
    loss = float(losses[0]) if losses.size else None
    late = losses[losses > (contact or 0.0) + TOUCHDOWN_WINDOW_S + 1e-9]
    row["held_contact"] = contact is not None and loss is None
    row["first_loss_time_s"] = loss
    row["touchdown_loss"] = bool(losses.size > late.size)
    row["late_losses"] = int(late.size)
    row["first_late_loss_time_s"] = float(late[0]) if late.size else None
    row["stability_warnings"] = len(recorder.warning_ticks)
    first_warning = recorder.warning_ticks[0] * period if recorder.warning_ticks else None
    row["first_warning_time_s"] = first_warning
    if loss is not None:
        row["warned_before_loss"] = first_warning is not None and first_warning <= loss + 1e-9
    if late.size:
        row["warned_before_late_loss"] = (
            first_warning is not None and first_warning <= float(late[0]) + 1e-9
        )
    row["unstable_ticks"] = len(recorder.unstable_ticks)
    row["first_unstable_time_s"] = (
        recorder.unstable_ticks[0] * period if recorder.unstable_ticks else None
    )
    row["max_coupling"] = recorder.coupling
    row["watchdog_events"] = len(recorder.events)
    if recorder.events:
        row["first_watchdog_time_s"] = recorder.events[0][0] * period
        row["watchdog_channel"] = recorder.events[0][1]
    if recorder.inertia:
        low, high = min(recorder.inertia), max(recorder.inertia)
        row["log_inertia_min"], row["log_inertia_max"] = low, high
        row["feasible_logged"] = table_feasible(table, low, high)
    return metrics


__all__ = ["PLANAR3_COLUMNS", "TOUCHDOWN_WINDOW_S", "TickRecorder", "loss_times", "record_run"]
