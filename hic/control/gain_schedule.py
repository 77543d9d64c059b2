"""The gains of one tick for the current W(q): scheduled, and checked against the sampled loop.

Every tick the step has W of Eq. (9) and R of Eqs. (2)-(5). The inertia
each row of Σ^c meets is ``w_i = 1 / (R W⁻¹ Rᵀ)_ii`` (for the normal row
W_nn, :func:`~hic.control.stability.effective_normal_inertia`). From it
:func:`schedule_rows` gives, for each row of Σ^c:

- the damping the step uses: the fixed B_d of
  :class:`~hic.control.gains.ImpedanceGains`, or, scheduled
  (:class:`~hic.control.scheduled_gains.ScheduledGains`), B_fd from the
  force row's table (:mod:`hic.control.stability.schedule_table`) on the
  normal row in contact and ``min(2 ζ_p √(K_i w_i), w_i / T)`` on the motion rows;
- the stable interval of that damping at this W: on the force row the
  table's (worst case over the k_e range), on a motion row
  :func:`motion_damping_interval`;
- a bit per row whose damping is outside its interval.

This is the readable twin of ``cpp/schedule.cpp`` (tested against it to
1e-12, ``tests/test_native_concepts.py``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic.control.scheduled_gains import DEFAULT_INERTIA_RANGE, ScheduledGains
from hic.control.stability.schedule_table import ForceRowTable, force_row_table
from hic.exceptions import InvalidInput
from hic.model._linalg import inverse_symmetric


@dataclass(frozen=True)
class GainSchedule:
    """The step's schedule and check (part of :class:`~hic.control.step.StepDescription`).

    Attributes:
        scheduled: True: the damping comes from the schedule; False: the
            fixed B_d, only checked.
        position_damping_ratio: ζ_p of the scheduled motion rows.
        force_table: The force row's table, or None when k_e is unknown
            (the force row is then neither scheduled nor checked).
    """

    scheduled: bool
    position_damping_ratio: float
    force_table: ForceRowTable | None


class ScheduledRows(NamedTuple):
    """The gains of one tick, per row of Σ^c (:func:`schedule_rows`)."""

    damping: np.ndarray
    """B_d used this tick, shape (m,) [N s/m, N m s/rad]."""
    row_inertia: np.ndarray
    """w_i = 1 / (R W⁻¹ Rᵀ)_ii, shape (m,) [kg, kg m²]."""
    damping_low: np.ndarray
    """Lower end of each row's stable interval, shape (m,); NaN outside the table."""
    damping_high: np.ndarray
    """Upper end, shape (m,); NaN outside the table."""
    unstable_rows: int
    """Bit i set when row i's damping is outside its interval, bit m when the
    rows together are unstable (``coupling`` ≥ 2); 0: all stable."""
    coupling: float
    """``T λ_max(W_c⁻¹ B)`` of the damping used (:func:`coupled_damping`), stable below 2;
    when it is certainly below 1, the bound that shows it (:func:`coupled_damping_bound`)."""


def interpolate_log(values: np.ndarray, start: float, step: float, log_x: float) -> float:
    """Linear interpolation of a table at uniform ``start + i step``; NaN outside it.

    Args:
        values: The table, shape (n,), n ≥ 2.
        start: The abscissa of ``values[0]``.
        step: The spacing, > 0.
        log_x: Where to interpolate.
    """
    u = (log_x - start) / step
    last = values.size - 1
    if not (0.0 <= u <= last):
        return math.nan
    i = min(math.floor(u), last - 1)
    t = u - i
    return float(values[i] + t * (values[i + 1] - values[i]))


def motion_damping_interval(
    stiffness: float, inertia: float, control_period: float
) -> tuple[float, float]:
    """The stable damping of a sampled mass–spring–damper row, ``(K T / 2, 2 w / T)``.

    A motion row of Eq. (10) with ``M_d = W_c`` is ``w ë + B ė + K e = 0``
    with B and K applied from samples held over T. Its exact ZOH map has
    the characteristic polynomial ``z² − (2 − a/2 − b) z + (1 − b + a/2)``
    with ``a = K T² / w``, ``b = B T / w``; Jury's test gives stability iff
    ``a/2 < b < 2``. The upper end also bounds the coupled rows: the
    largest eigenvalue of ``W_c⁻¹ B`` is at least ``B_i (W_c⁻¹)_ii``, so
    ``B_i T / w_i ≥ 2`` with ``w_i = 1 / (W_c⁻¹)_ii`` is unstable whatever
    the other rows do.

    Args:
        stiffness: K [N/m or N m/rad].
        inertia: w [kg or kg m²].
        control_period: T [s].

    Returns:
        ``(low, high)`` [N s/m or N m s/rad], open.
    """
    return 0.5 * stiffness * control_period, 2.0 * inertia / control_period


def inverse_inertia_c(inertia: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``W_c⁻¹ = R W⁻¹ Rᵀ``, shape (m, m); NaN if W is not invertible."""
    inverse = inverse_symmetric(np.asarray(inertia, dtype=float))
    if inverse is None:
        return np.full(rotation.shape, math.nan)
    return rotation @ inverse @ rotation.T


def row_inertias(inertia: np.ndarray, rotation: np.ndarray) -> np.ndarray:
    """``w_i = 1 / (R W⁻¹ Rᵀ)_ii``: the inertia each row of Σ^c meets, shape (m,).

    NaN everywhere if W is not invertible.
    """
    return 1.0 / np.diag(inverse_inertia_c(inertia, rotation))


def coupled_damping(inverse_c: np.ndarray, damping: np.ndarray, control_period: float) -> float:
    """``T λ_max(W_c⁻¹ B)``: the sampled damping loop of all rows together; stable below 2.

    With ``M_d = W_c`` the rows' damping is ``ṙ_{k+1} ≈ (I − T W_c⁻¹ B) ṙ_k``
    between the springs: an eigenvalue of ``T W_c⁻¹ B`` above 2 is a mode
    that flips sign and grows every tick (a period-2 oscillation), whatever
    each row alone would do. On a light distal link W_c⁻¹ couples the rows
    strongly and this comes before any row's own limit ``2 w_i / T``
    (:func:`motion_damping_interval`); it is the instability of issue 20's
    3-link arm, predicted to the tick by the full sampled loop. Computed as
    the largest eigenvalue of the symmetric ``T B^½ W_c⁻¹ B^½``.

    Args:
        inverse_c: W_c⁻¹, shape (m, m).
        damping: The diagonal of B, shape (m,), > 0.
        control_period: T [s].
    """
    m = len(damping)
    root = [math.sqrt(b) for b in np.asarray(damping, dtype=float).tolist()]
    values = np.asarray(inverse_c, dtype=float).tolist()
    matrix = [
        [control_period * (root[i] * values[i][j] * root[j]) for j in range(m)] for i in range(m)
    ]
    if not all(math.isfinite(x) for row in matrix for x in row):
        return math.nan
    if m == 2:  # the closed form of the larger eigenvalue of a symmetric 2 x 2
        (a, b), (_, d) = matrix
        return 0.5 * (a + d) + math.hypot(0.5 * (a - d), b)
    return float(np.linalg.eigvalsh(np.array(matrix))[-1])


def coupled_damping_bound(
    inverse_c: np.ndarray, damping: np.ndarray, control_period: float
) -> float:
    """Gershgorin's bound on :func:`coupled_damping`: ``max_i Σ_j T √B_i |(W_c⁻¹)_ij| √B_j``.

    At least ``T λ_max(W_c⁻¹ B)``; the step computes the eigenvalue only
    when this bound is not below 1 (the usual case is far below: one pass
    over W_c⁻¹ instead of a symmetric eigenvalue problem a tick).
    """
    m = len(damping)
    root = [math.sqrt(b) for b in np.asarray(damping, dtype=float).tolist()]
    values = np.asarray(inverse_c, dtype=float).tolist()
    best = 0.0
    for i in range(m):
        total = 0.0
        for j in range(m):
            total += control_period * (root[i] * abs(values[i][j]) * root[j])
        if not math.isfinite(total):
            return math.nan
        best = max(best, total)
    return best


def make_gain_schedule(
    *,
    scheduled: ScheduledGains | None,
    check: bool,
    safe_mode: bool,
    law_kind: str,
    q_cutoff_hz: float,
    prewarp: bool,
    control_period: float,
    alpha: float,
    environment_stiffness: tuple[float, float] | None,
) -> GainSchedule | None:
    """The schedule of a controller, or None when it neither schedules nor checks.

    Args:
        scheduled: The controller's :class:`ScheduledGains`, or None (fixed gains).
        check: Check fixed gains every tick.
        safe_mode: Fixed gains that may fall back to scheduled ones (the
            watchdog's ``"safe"``): the table is designed too (ζ_f = ζ_p = 1).
        law_kind: ``"model_based"``, ``"dob"`` or ``"custom"``.
        q_cutoff_hz: The DOB's Q-filter cut-off [Hz].
        prewarp: The Q-filter's pre-warp.
        control_period: T [s].
        alpha: α of Eq. (10).
        environment_stiffness: The controller's k_e range, or None.

    Raises:
        InvalidInput: If scheduled (or safe) gains are asked for a custom law,
            or safe mode without a k_e estimate.
        UnstableContact: If no W_nn of the range has a stable B_fd.
    """
    designed = scheduled is not None or safe_mode
    if designed and law_kind not in ("model_based", "dob"):
        raise InvalidInput(
            "gains",
            "fixed ImpedanceGains for a custom law (only the built-in laws are designed)",
            "ScheduledGains" if scheduled is not None else "the watchdog's safe mode",
        )
    stiffness: tuple[float, float] | None
    if scheduled is not None:
        assert isinstance(scheduled.environment_stiffness, tuple)  # normalised by ScheduledGains
        stiffness = scheduled.environment_stiffness
        span, delay = scheduled.inertia_range, scheduled.delay_ticks
        nominal = scheduled.nominal_inertia_ratio
        ratio: float | None = scheduled.force_damping_ratio
        position_ratio = scheduled.position_damping_ratio
    else:
        if not (check or safe_mode):
            return None
        if safe_mode and environment_stiffness is None:
            raise InvalidInput(
                "environment_stiffness",
                "an estimate of k_e [N/m] for the watchdog's safe mode (it designs B_fd)",
                "None",
            )
        stiffness, span, delay, nominal = environment_stiffness, DEFAULT_INERTIA_RANGE, 0, 1.0
        ratio, position_ratio = (1.0 if safe_mode else None), 1.0
    table = None
    if stiffness is not None and law_kind in ("model_based", "dob"):
        table = force_row_table(
            law=law_kind,
            control_period=control_period,
            alpha=alpha,
            environment_stiffness=stiffness,
            inertia_range=span,
            damping_ratio=ratio,
            q_cutoff_hz=q_cutoff_hz,
            prewarp=prewarp,
            delay_ticks=delay,
            nominal_inertia_ratio=nominal,
        )
    return GainSchedule(scheduled is not None, position_ratio, table)


def schedule_rows(
    schedule: GainSchedule,
    scheduled: bool,
    inertia: np.ndarray,
    rotation: np.ndarray,
    damping_fixed: np.ndarray,
    stiffness: np.ndarray,
    control_period: float,
    normal_row: int,
    in_contact: bool,
) -> ScheduledRows:
    """The damping of this tick and its check, row by row.

    Args:
        schedule: The step's schedule.
        scheduled: Use the schedule's damping (else ``damping_fixed``,
            checked only): the schedule's mode, or its safe mode.
        inertia: W of Eq. (9), world, shape (m, m).
        rotation: R, shape (m, m).
        damping_fixed: The fixed B_d of this contact state, shape (m,).
        stiffness: K_d, shape (m,).
        control_period: T [s].
        normal_row: The row of n̂.
        in_contact: σ of Eq. (11) this tick.
    """
    inverse_c = inverse_inertia_c(inertia, rotation)
    m = inverse_c.shape[0]
    w = [1.0 / inverse_c[i, i] for i in range(m)]  # Python floats: a fifth of numpy's cost here
    k = np.asarray(stiffness, dtype=float).tolist()
    damping = np.asarray(damping_fixed, dtype=float).tolist()
    low, high = [0.0] * m, [0.0] * m
    table = schedule.force_table
    for i in range(m):
        if i == normal_row and in_contact:
            if table is None:
                low[i], high[i] = 0.0, math.inf
            else:
                x = math.log(w[i])
                start, step = table.log_inertia_start, table.log_inertia_step
                low[i] = math.exp(interpolate_log(table.log_low, start, step, x))
                high[i] = math.exp(interpolate_log(table.log_high, start, step, x))
                if scheduled:
                    u = min(max(x, start), start + (table.size - 1) * step)
                    damping[i] = math.exp(interpolate_log(table.log_damping, start, step, u))
        else:
            low[i], high[i] = motion_damping_interval(k[i], w[i], control_period)
            if scheduled:
                ratio = schedule.position_damping_ratio
                damping[i] = min(2.0 * ratio * math.sqrt(k[i] * w[i]), w[i] / control_period)
    coupling = coupled_damping_bound(inverse_c, damping, control_period)
    if not coupling < 1.0:  # the bound does not settle it: the eigenvalue
        coupling = coupled_damping(inverse_c, damping, control_period)
    if scheduled and coupling > 1.0:  # all rows together at half their limit, as each row
        damping = [b / coupling for b in damping]
        coupling = 1.0
    unstable = 0
    for i in range(m):
        if not (low[i] < damping[i] < high[i]):
            unstable |= 1 << i
    if not coupling < 2.0:
        unstable |= 1 << m
    return ScheduledRows(
        np.array(damping), np.array(w), np.array(low), np.array(high), unstable, coupling
    )


__all__ = [
    "GainSchedule",
    "ScheduledRows",
    "coupled_damping",
    "coupled_damping_bound",
    "interpolate_log",
    "inverse_inertia_c",
    "make_gain_schedule",
    "motion_damping_interval",
    "row_inertias",
    "schedule_rows",
]
