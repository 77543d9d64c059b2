"""The run-time stability check's warnings: one per excursion of a row out of its stable interval.

Every tick the step reports, as a bit per row of Σ^c, whether that row's
damping is outside its stable interval at the current W(q)
(``ControlOutput.unstable_rows``, :mod:`hic.control.gain_schedule`).
:class:`GainMonitor` turns the bits into a
:class:`~hic.exceptions.ContactStabilityWarning` the first tick a row
leaves its interval, naming the tick, the pose, the row's inertia, the gain
and the interval. The excursion ends once the row has been inside again
for :data:`EXCURSION_END_TICKS` ticks, so a row that grazes the boundary
warns once, not every tick. The check is linear: what it cannot see
(the unilateral contact, saturation) is the watchdog's
(:mod:`hic.control.watchdog`).
"""

from __future__ import annotations

import math
import warnings

import numpy as np
import numpy.typing as npt

from hic.control.output import ControlOutput
from hic.control.stability.schedule_table import ForceRowTable
from hic.exceptions import ContactStabilityWarning

EXCURSION_END_TICKS = 50
"""Ticks inside its interval after which a row's excursion is over (0.1 s at 500 Hz)."""


def _bound(value: float) -> str:
    """An interval's end in words: 0 and ∞ for the table's 1e-304 and 1e304."""
    if value < 1e-300:
        return "0"
    if value > 1e300:
        return "∞"
    return f"{value:.4g}"


def row_names(task_dimension: int, translation_dimension: int) -> tuple[str, ...]:
    """The rows of Σ^c in words: tangents, the normal, the rotations about them."""
    axes: tuple[str, ...] = ("t̂", "n̂") if translation_dimension == 2 else ("t̂1", "t̂2", "n̂")
    names = tuple(f"{'tangent' if a != 'n̂' else 'normal'} {a}" for a in axes)
    if task_dimension > translation_dimension:
        names += tuple(f"rotation about {a}" for a in axes)
    return names


class GainMonitor:
    """Warns once per excursion of a row's damping out of its stable interval.

    Args:
        task_dimension: m.
        translation_dimension: k.
        normal_row: The row of n̂.
        law: The law's name, for the message.
        environment_stiffness: The k_e range of the force row's check [N/m],
            or None.
    """

    def __init__(
        self,
        task_dimension: int,
        translation_dimension: int,
        normal_row: int,
        law: str,
        environment_stiffness: tuple[float, float] | None,
    ) -> None:
        self.names = row_names(task_dimension, translation_dimension)
        self.translation_dimension = translation_dimension
        self.normal_row = normal_row
        self.law = law
        self.environment_stiffness = environment_stiffness
        self.excursions = 0  # bit i: row i is in an excursion
        # Ticks back inside, per row in an excursion; the last entry is the
        # rows together (bit m of unstable_rows, gain_schedule.coupled_damping).
        self._inside = [0] * (task_dimension + 1)
        self.warnings = 0
        """Warnings issued since the last :meth:`reset`."""

    def reset(self) -> None:
        """Forget the excursions."""
        self.excursions = 0
        self._inside = [0] * len(self._inside)
        self.warnings = 0

    def observe(self, output: ControlOutput, q: npt.ArrayLike, tick: int, stacklevel: int) -> None:
        """Warn for each row that left its interval this tick (see the module docstring)."""
        rows = output.unstable_rows
        if not (rows or self.excursions):
            return
        for i in range(len(self._inside)):
            bit = 1 << i
            if rows & bit:
                self._inside[i] = 0
                if not self.excursions & bit:
                    self.excursions |= bit
                    self.warnings += 1
                    warnings.warn(
                        self.message(output, q, tick, i),
                        ContactStabilityWarning,
                        stacklevel=stacklevel + 1,
                    )
            elif self.excursions & bit:
                self._inside[i] += 1
                if self._inside[i] >= EXCURSION_END_TICKS:
                    self.excursions &= ~bit
                    self._inside[i] = 0

    def message(self, output: ControlOutput, q: npt.ArrayLike, tick: int, row: int) -> str:
        """The warning for ``row`` leaving its interval."""
        gains = output.gains
        assert gains is not None  # unstable_rows is 0 without a schedule
        pose = f"tick {tick}, q = {np.round(np.asarray(q, dtype=float), 4).tolist()}"
        if row == len(self.names):
            damping_text = ", ".join(f"{b:.4g}" for b in gains.damping)
            inertia_text = ", ".join(f"{w:.3g}" for w in gains.row_inertia)
            return (
                f"{pose}: the rows' damping together is unstable at the sampling period: "
                f"T λ_max(W_c⁻¹ B) = {gains.coupling:.3g} ≥ 2 with B = ({damping_text}) and "
                f"row inertias w = ({inertia_text}): a period-2 oscillation will grow (W_c "
                "couples the rows; each row alone may look stable): lower the dampings, or use "
                "hic.ScheduledGains"
            )
        damping, inertia = float(gains.damping[row]), float(gains.row_inertia[row])
        low, high = float(gains.damping_low[row]), float(gains.damping_high[row])
        rotational = row >= self.translation_dimension
        damping_unit = "N m s/rad" if rotational else "N s/m"
        inertia_unit = "kg m²" if rotational else "kg"
        force_row = row == self.normal_row and output.in_contact
        symbol = "W_nn" if force_row else f"w_{row}"
        where = f"{pose}: {self.names[row]} row, {symbol} = {inertia:.4g} {inertia_unit}"
        gain = "B_fd" if force_row else "B_pd"
        if math.isnan(low) or math.isnan(high):
            return (
                f"{where}: {symbol} is outside the range of the gain schedule's table, so "
                f"{gain} = {damping:.4g} {damping_unit} cannot be checked (widen "
                "ScheduledGains.inertia_range)"
            )
        if force_row:
            stiffness = self.environment_stiffness
            context = (
                f"for k_e = {stiffness[0]:.3g}–{stiffness[1]:.3g} N/m ({self.law}); the contact "
                "will oscillate and may be lost: use hic.ScheduledGains, or a B_fd inside the "
                "interval over the path (hic.check_path)"
                if stiffness is not None
                else ""
            )
        else:
            context = (
                "(the sampled row K T/2 < B < 2 w/T); the row will oscillate: lower B_pd or "
                "use hic.ScheduledGains"
            )
        return (
            f"{where}: {gain} = {damping:.4g} {damping_unit} is outside its stable interval "
            f"({_bound(low)}, {_bound(high)}) {damping_unit} {context}"
        )


def warn_schedule_table(table: ForceRowTable, law: str) -> None:
    """Warn where no B_fd of the table is stable.

    Where ζ_f is only not reached, the table holds the best-damped B_fd,
    listed in ``table.unreached``, without a warning.
    """
    if table.infeasible:
        warnings.warn(
            f"ScheduledGains: no B_fd is stable ({law}) for W_nn in "
            f"[{min(table.infeasible):.3g}, {max(table.infeasible):.3g}] kg at k_e = "
            f"{table.environment_stiffness[0]:.3g}–{table.environment_stiffness[1]:.3g} N/m; "
            "the run-time check warns if the arm gets there",
            ContactStabilityWarning,
            stacklevel=4,
        )


__all__ = ["EXCURSION_END_TICKS", "GainMonitor", "row_names", "warn_schedule_table"]
