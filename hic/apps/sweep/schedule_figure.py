"""The planar3 sweep's verdict: scheduled gains in feasible cells, fixed gains' losses and warnings.

:func:`schedule_agreement` counts, over a planar3 table
(:mod:`hic.apps.sweep.planar3`), issue 20's two targets:

- scheduled gains hold contact with no watchdog event in at least 99 % of
  the cells the analysis calls feasible (``feasible``; also counted on the
  table's part alone, ``table_feasible``);
- fixed gains are warned in every cell that loses contact (and whether the
  warning came at or before the first loss, and before the first loss after
  the touch-down).

:func:`plot_schedule_sweep` draws them: the hold rate per law and k_e, the
fixed cells' losses by warning, and the map of every cell over the W_nn the
path meets and k_e, with the impact limit ``W_nn = k_e (2T/π)²`` and the
Nyquist wall ``W_nn = k_e (T/π)²``. Needs matplotlib (``hic[plot]``).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from hic.apps.sweep.figures import _pyplot, _rows
from hic.apps.sweep.planar3 import CONTROL_PERIOD, Planar3Base

HOLD_TARGET = 0.99
"""Share of feasible cells in which scheduled gains must hold contact cleanly."""

FIXED_CLASSES = (
    "held",
    "warned before loss",
    "warned after loss",
    "not warned, touch-down rebound only",
    "not warned, later loss",
    "no design",
)
"""What happened in a fixed-gain cell, as drawn."""

FIXED_COLOURS = ("#4daf4a", "#377eb8", "#ff7f00", "#f781bf", "#e41a1c", "#bdbdbd")
"""Colours of :data:`FIXED_CLASSES`."""

SCHEDULED_CLASSES = ("held, no event", "touch-down rebound only", "later loss or event", "refused")
"""What happened in a scheduled cell, as drawn."""

SCHEDULED_COLOURS = ("#4daf4a", "#f781bf", "#e41a1c", "#bdbdbd")
"""Colours of :data:`SCHEDULED_CLASSES`."""


@dataclass(frozen=True)
class ScheduleAgreement:
    """Issue 20's targets over a planar3 table (see the module docstring).

    Attributes:
        scheduled_feasible: Scheduled cells called feasible and simulated.
        scheduled_clean: Of those, cells that held contact with no watchdog event.
        scheduled_table_feasible: Scheduled cells whose table part alone is feasible.
        scheduled_table_clean: Of those, cells that held contact with no watchdog event.
        fixed_cells: Fixed-gain cells.
        fixed_no_design: Of those, cells the design refused (nothing run).
        fixed_lost: Simulated fixed cells that lost contact.
        fixed_lost_warned: Of those, cells with a warning during the run.
        fixed_lost_warned_before: Of those, cells warned at or before the first loss.
        fixed_late_lost: Simulated fixed cells with a loss after the touch-down.
        fixed_late_warned_before: Of those, cells warned at or before that loss.
        failed: Cells that raised.
    """

    scheduled_feasible: int
    scheduled_clean: int
    scheduled_table_feasible: int
    scheduled_table_clean: int
    fixed_cells: int
    fixed_no_design: int
    fixed_lost: int
    fixed_lost_warned: int
    fixed_lost_warned_before: int
    fixed_late_lost: int
    fixed_late_warned_before: int
    failed: int

    @property
    def hold_rate(self) -> float:
        """Share of feasible scheduled cells held cleanly (NaN if none)."""
        return (
            self.scheduled_clean / self.scheduled_feasible if self.scheduled_feasible else math.nan
        )

    @property
    def targets_met(self) -> bool:
        """Both targets: the hold rate at least :data:`HOLD_TARGET`, every loss warned."""
        return self.hold_rate >= HOLD_TARGET and self.fixed_lost_warned == self.fixed_lost

    def lines(self) -> list[str]:
        """The counts in words."""
        return [
            f"scheduled: {self.scheduled_clean} of {self.scheduled_feasible} feasible cells "
            f"({100.0 * self.hold_rate:.1f} %) held contact with no watchdog event "
            f"(target {100.0 * HOLD_TARGET:.0f} %); on the table's part alone "
            f"{self.scheduled_table_clean} of {self.scheduled_table_feasible}",
            f"fixed: {self.fixed_lost} of {self.fixed_cells - self.fixed_no_design} simulated "
            f"cells lost contact; {self.fixed_lost_warned} were warned, "
            f"{self.fixed_lost_warned_before} at or before the first loss; "
            f"{self.fixed_late_lost} lost it after the touch-down, "
            f"{self.fixed_late_warned_before} warned before that; "
            f"{self.fixed_no_design} had no design",
            f"failed cells: {self.failed}",
        ]


def complete_rows(table: Any, base: Planar3Base | None = None) -> list[dict[str, Any]]:
    """The rows of ``table``, with the parameters it does not sweep taken from ``base``.

    ``gains``, ``law`` and ``environment_stiffness`` come from ``base``
    (default :class:`~hic.apps.sweep.planar3.Planar3Base` ()) where not swept.
    """
    base = base or Planar3Base()
    defaults = {
        "gains": base.gains,
        "law": base.law,
        "environment_stiffness": base.environment_stiffness,
    }
    return [{**defaults, **row} for row in _rows(table)]


def _simulated(row: dict[str, Any]) -> bool:
    return row["outcome"] not in ("refused", "failed")


def _clean(row: dict[str, Any]) -> bool:
    return bool(row["held_contact"]) and not row["watchdog_events"]


def schedule_agreement(table: Any, base: Planar3Base | None = None) -> ScheduleAgreement:
    """The counts of :class:`ScheduleAgreement` over a planar3 table (or list of rows).

    Args:
        table: The sweep's table (a ``pyarrow.Table`` or a list of row dicts).
        base: The sweep's base, for the parameters it does not sweep.
    """
    rows = complete_rows(table, base)
    scheduled = [r for r in rows if r["gains"] == "scheduled" and _simulated(r)]
    fixed = [r for r in rows if r["gains"] == "fixed"]
    run = [r for r in fixed if _simulated(r)]
    lost = [r for r in run if not r["held_contact"]]
    late = [r for r in run if r["late_losses"]]
    feasible = [r for r in scheduled if r["feasible"]]
    in_table = [r for r in scheduled if r["table_feasible"]]
    return ScheduleAgreement(
        scheduled_feasible=len(feasible),
        scheduled_clean=sum(_clean(r) for r in feasible),
        scheduled_table_feasible=len(in_table),
        scheduled_table_clean=sum(_clean(r) for r in in_table),
        fixed_cells=len(fixed),
        fixed_no_design=sum(r["fixed_design_feasible"] is False for r in fixed),
        fixed_lost=len(lost),
        fixed_lost_warned=sum(bool(r["stability_warnings"]) for r in lost),
        fixed_lost_warned_before=sum(bool(r["warned_before_loss"]) for r in lost),
        fixed_late_lost=len(late),
        fixed_late_warned_before=sum(bool(r["warned_before_late_loss"]) for r in late),
        failed=sum(r["outcome"] == "failed" for r in rows),
    )


def fixed_class(row: dict[str, Any]) -> str:
    """The :data:`FIXED_CLASSES` entry of a fixed-gain row."""
    if row["fixed_design_feasible"] is False or not _simulated(row):
        return "no design"
    if row["held_contact"]:
        return "held"
    if row["warned_before_loss"]:
        return "warned before loss"
    if row["stability_warnings"]:
        return "warned after loss"
    return "not warned, later loss" if row["late_losses"] else "not warned, touch-down rebound only"


def scheduled_class(row: dict[str, Any]) -> str:
    """The :data:`SCHEDULED_CLASSES` entry of a scheduled row."""
    if not _simulated(row):
        return "refused"
    if _clean(row):
        return "held, no event"
    if row["late_losses"] or row["watchdog_events"]:
        return "later loss or event"
    return "touch-down rebound only"


def _groups(rows: Sequence[dict[str, Any]]) -> list[tuple[str, float]]:
    return sorted({(r["law"], float(r["environment_stiffness"])) for r in rows})


def _label(law: str, stiffness: float) -> str:
    return f"{'MB' if law == 'model_based' else 'DOB'}\n{stiffness:.0e}"


def _hold_bars(ax: Any, rows: list[dict[str, Any]]) -> None:
    scheduled = [r for r in rows if r["gains"] == "scheduled" and _simulated(r)]
    groups = _groups(scheduled)
    for i, (law, stiffness) in enumerate(groups):
        cells = [r for r in scheduled if (r["law"], r["environment_stiffness"]) == (law, stiffness)]
        feasible = [r for r in cells if r["feasible"]]
        clean = sum(_clean(r) for r in feasible)
        share = clean / len(feasible) if feasible else 0.0
        ax.bar(i, share, color="#4daf4a" if share >= HOLD_TARGET else "#e41a1c")
        ax.text(i, share + 0.02, f"{clean}/{len(feasible)}", ha="center", fontsize=7)
        rebounds = sum(scheduled_class(r) == "touch-down rebound only" for r in feasible)
        note = f"{len(cells) - len(feasible)}\nnot\nfeas."
        if rebounds:
            note = f"{rebounds}\nre-\nbound\n\n{note}"
        ax.text(i, 0.03, note, ha="center", fontsize=6)
    ax.axhline(HOLD_TARGET, color="k", ls="--", lw=0.8)
    ax.set_xticks(range(len(groups)), [_label(*g) for g in groups], fontsize=7)
    ax.set_ylim(0.0, 1.12)
    ax.set_ylabel("share held, no watchdog event")
    ax.set_title("scheduled gains in the feasible cells (held/feasible; dashed: 99 %)", fontsize=9)


def _fixed_bars(ax: Any, rows: list[dict[str, Any]]) -> None:
    fixed = [r for r in rows if r["gains"] == "fixed" and r["outcome"] != "failed"]
    groups = _groups(fixed)
    bottom = np.zeros(len(groups))
    for name, colour in zip(FIXED_CLASSES, FIXED_COLOURS, strict=True):
        counts = np.array(
            [
                sum(
                    fixed_class(r) == name
                    for r in fixed
                    if (r["law"], r["environment_stiffness"]) == group
                )
                for group in groups
            ],
            dtype=float,
        )
        ax.bar(range(len(groups)), counts, bottom=bottom, color=colour, label=name)
        bottom += counts
    ax.set_xticks(range(len(groups)), [_label(*g) for g in groups], fontsize=7)
    ax.set_ylabel("cells")
    ax.set_title("fixed gains: contact losses and the run-time check", fontsize=9)
    ax.legend(fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))


def _limits(ax: Any, stiffness: Iterable[float]) -> list[Any]:
    """Draw the impact limit π √(W_nn / k_e) = 2 T and the Nyquist wall k_e = W_nn (π / T)²."""
    left, right = ax.get_xlim()
    k = np.geomspace(min(stiffness) / 1.5, max(stiffness) * 1.5, 50)
    period = CONTROL_PERIOD
    lines = ax.plot(k * (2.0 * period / math.pi) ** 2, k, "k--", lw=0.8, label="impact limit (2 T)")
    lines += ax.plot(k * (period / math.pi) ** 2, k, "k:", lw=0.8, label="Nyquist wall")
    ax.set_xlim(left, right)
    return list(lines)


def _map(ax: Any, rows: list[dict[str, Any]], gains: str) -> None:
    cells = [r for r in rows if r["gains"] == gains and r["contact_inertia"] is not None]
    if not cells:
        return
    offsets = {"model_based": 0.9, "dob": 1.1}
    markers = {"model_based": "o", "dob": "s"}
    names, colours, classify = (
        (SCHEDULED_CLASSES, SCHEDULED_COLOURS, scheduled_class)
        if gains == "scheduled"
        else (FIXED_CLASSES, FIXED_COLOURS, fixed_class)
    )
    for name, colour in zip(names, colours, strict=True):
        for law, marker in markers.items():
            for feasible in (True, False):
                chosen = [
                    r
                    for r in cells
                    if classify(r) == name and r["law"] == law and bool(r["feasible"]) == feasible
                ]
                if not chosen:
                    continue
                ax.scatter(
                    [r["contact_inertia"] for r in chosen],
                    [r["environment_stiffness"] * offsets[law] for r in chosen],
                    s=16,
                    marker=marker,
                    facecolors=colour if feasible else "none",
                    edgecolors=colour,
                    linewidths=0.8,
                )
    from matplotlib.lines import Line2D
    from matplotlib.ticker import NullFormatter

    inertia = [r["contact_inertia"] for r in cells]
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlim(min(inertia) / 1.5, max(inertia) * 1.5)
    lines = _limits(ax, [r["environment_stiffness"] for r in cells])
    handles = [
        Line2D([], [], ls="", marker="o", ms=5, color=colour, label=name)
        for name, colour in zip(names, colours, strict=True)
    ]
    left, right = ax.get_xlim()
    shown = [t for t in (0.1, 0.2, 0.3, 0.5, 1.0, 2.0, 3.0, 5.0, 10.0, 20.0) if left <= t <= right]
    ax.set_xticks(shown, [f"{t:g}" for t in shown])
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("W_nn where the tip lands [kg]")
    ax.set_ylabel("k_e [N/m]   (o model-based, □ DOB)")
    ax.set_title(f"{gains} gains, every cell (hollow: not feasible)", fontsize=9)
    ax.legend(handles=handles + lines, fontsize=6, loc="upper left", bbox_to_anchor=(1.0, 1.0))


def plot_schedule_sweep(table: Any, path: str | Path, base: Planar3Base | None = None) -> Path:
    """The four panels of the module docstring, to ``path``.

    Args:
        table: The sweep's table (a ``pyarrow.Table`` or a list of row dicts).
        path: Image file to write.
        base: The sweep's base, for the parameters it does not sweep.

    Raises:
        MissingDependency: If matplotlib is not installed.
    """
    plt = _pyplot()
    rows = complete_rows(table, base)
    figure, axes = plt.subplots(2, 2, figsize=(14.0, 9.0))
    _hold_bars(axes[0, 0], rows)
    _fixed_bars(axes[0, 1], rows)
    _map(axes[1, 0], rows, "scheduled")
    _map(axes[1, 1], rows, "fixed")
    summary = schedule_agreement(rows)
    figure.suptitle("\n".join(summary.lines()[:2]), fontsize=8)
    figure.tight_layout()
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, dpi=110)
    plt.close(figure)
    return target


__all__ = [
    "FIXED_CLASSES",
    "FIXED_COLOURS",
    "HOLD_TARGET",
    "SCHEDULED_CLASSES",
    "SCHEDULED_COLOURS",
    "ScheduleAgreement",
    "complete_rows",
    "fixed_class",
    "plot_schedule_sweep",
    "schedule_agreement",
    "scheduled_class",
]
