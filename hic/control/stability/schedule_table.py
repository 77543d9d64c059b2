"""The force row's gain as a table over W_nn: the designed B_fd and its stable interval.

W(q) changes along a path, and with it the inertia the wall meets,
``W_nn = 1 / (n̂ᵀ W⁻¹ n̂)`` (:mod:`~hic.control.stability.inertia`); the
stable B_fd and the B_fd of a given discrete damping ratio change with it.
The controller cannot design at every tick (a design takes 10-50 ms), so
:func:`force_row_table` designs once, at log-spaced W_nn over a range, and
the step interpolates linearly in (ln W_nn, ln B_fd)
(:func:`hic.control.gain_schedule.interpolate_log`). For each sample it
holds:

- the B_fd of :func:`~hic.control.stability.design_force_damping` for ζ_f,
  worst case over the k_e range (the scheduled gain);
- the stable interval ``(low, high)`` of B_fd over the same k_e range (the
  run-time check of fixed gains).

B_fd grows smoothly with W_nn (about as W_nn^0.6-0.9 on the paper's
500 Hz loop), so six samples a decade interpolate it to about 1 %
(``tests/test_gain_schedule.py`` measures it between samples).
"""

from __future__ import annotations

import functools
import math
import warnings
from dataclasses import dataclass

import numpy as np

from hic.control.stability.boundary import _BISECTIONS, _GRID_PER_DECADE, _damping_scale
from hic.control.stability.design import _design, _nyquist_walls
from hic.control.stability.loop import ContactLoop
from hic.control.stability.worst_case import _range_samples, _WorstCase
from hic.exceptions import ContactStabilityWarning, InvalidGains, UnstableContact

LOG_ZERO = -700.0
"""ln of a bound that is 0 (stable down to any B_fd > 0); exp of it is 1e-304."""
LOG_INFINITY = 700.0
"""ln of a bound that is ∞ (stable up to the top of the scan); exp of it is 1e304."""
SAMPLES_PER_DECADE = 6
"""Table samples per decade of W_nn."""


@dataclass(frozen=True)
class ForceRowTable:
    """B_fd and its stable interval at log-spaced W_nn (arrays read-only).

    Attributes:
        log_inertia_start: ln of the first W_nn sample [ln kg].
        log_inertia_step: Spacing of the samples in ln W_nn.
        log_damping: ln of the designed B_fd at each sample [ln (N s/m)];
            where no B_fd is stable, the nearest stable sample's.
        log_low: ln of the lower end of the stable interval
            (:data:`LOG_ZERO` for 0; :data:`LOG_INFINITY` where none is stable).
        log_high: ln of the upper end (:data:`LOG_INFINITY` for ∞;
            :data:`LOG_ZERO` where none is stable).
        environment_stiffness: The k_e range the table holds for [N/m].
        damping_ratio: The ζ_f designed for, or None (intervals only).
        unreached: W_nn samples where ζ_f is not reachable (the best ζ is used) [kg].
        infeasible: W_nn samples where no B_fd is stable [kg].
    """

    log_inertia_start: float
    log_inertia_step: float
    log_damping: np.ndarray
    log_low: np.ndarray
    log_high: np.ndarray
    environment_stiffness: tuple[float, float]
    damping_ratio: float | None
    unreached: tuple[float, ...]
    infeasible: tuple[float, ...]

    def __post_init__(self) -> None:
        for name in ("log_damping", "log_low", "log_high"):
            array = np.array(getattr(self, name), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)

    @property
    def size(self) -> int:
        """Number of W_nn samples."""
        return int(self.log_low.size)

    @property
    def inertia_range(self) -> tuple[float, float]:
        """The W_nn range of the samples [kg]."""
        last = self.log_inertia_start + (self.size - 1) * self.log_inertia_step
        return (math.exp(self.log_inertia_start), math.exp(last))


def _stable_range(worst: _WorstCase, scale: float) -> tuple[float, float] | None:
    """The stable B_fd interval over every sample of ``worst``, ends refined; None if none.

    The B_fd scan of :func:`~hic.control.stability.stable_damping_interval`,
    worst case (largest spectral radius) over the samples; of several
    stable runs, the one with the largest margin.
    """
    grid = scale * np.logspace(-6.0, 3.0, 9 * _GRID_PER_DECADE + 1)
    _, margins = worst(grid)
    stable = margins > 0.0
    if not stable.any():
        return None
    best = int(np.argmax(margins))
    start = end = best
    while start > 0 and stable[start - 1]:
        start -= 1
    while end + 1 < grid.size and stable[end + 1]:
        end += 1

    def refine(good: float, bad: float) -> float:
        for _ in range(_BISECTIONS):
            middle = math.sqrt(good * bad)
            good, bad = (middle, bad) if worst(middle)[1][0] > 0.0 else (good, middle)
        return good

    low = 0.0 if start == 0 else refine(float(grid[start]), float(grid[start - 1]))
    high = math.inf if end == grid.size - 1 else refine(float(grid[end]), float(grid[end + 1]))
    return low, high


def _log(value: float) -> float:
    """Ln of a bound, with 0 and ∞ as :data:`LOG_ZERO` and :data:`LOG_INFINITY`."""
    if value <= 0.0:
        return LOG_ZERO
    if math.isinf(value):
        return LOG_INFINITY
    return math.log(value)


@functools.lru_cache(maxsize=64)
def force_row_table(
    *,
    law: str,
    control_period: float,
    alpha: float,
    environment_stiffness: tuple[float, float],
    inertia_range: tuple[float, float],
    damping_ratio: float | None,
    nominal_inertia_ratio: float = 1.0,
    q_cutoff_hz: float = 60.0,
    prewarp: bool = True,
    delay_ticks: int = 0,
) -> ForceRowTable:
    """The force row's table over ``inertia_range`` (cached: equal arguments, one table).

    Args:
        law: ``"model_based"`` or ``"dob"``.
        control_period: T [s].
        alpha: α of Eq. (10).
        environment_stiffness: The k_e range ``(low, high)`` [N/m].
        inertia_range: The W_nn range ``(low, high)`` of the controller's
            model [kg], sampled at :data:`SAMPLES_PER_DECADE` a decade, ends
            included (the table's abscissa: what the step computes).
        damping_ratio: ζ_f to design B_fd for, or None for the stable
            intervals only (no design: the check of fixed gains).
        nominal_inertia_ratio: Ŵ/W, the model over the true robot: each
            sample's loop is analysed at the true ``W_nn / nominal_inertia_ratio``.
        q_cutoff_hz: The DOB's Q-filter cut-off [Hz].
        prewarp: The Q-filter's pre-warp.
        delay_ticks: Force-sample delay [ticks].

    Returns:
        The table.

    Raises:
        InvalidGains: On a bad range or ratio.
        UnstableContact: If ζ_f is asked for and no W_nn of the range has a
            stable B_fd.
    """
    low, high = inertia_range
    inertia = _range_samples("inertia_range", (low, high), SAMPLES_PER_DECADE, 10_000)
    if inertia.size < 2:
        raise InvalidGains(
            "inertia_range", "a range (low, high) with low < high [kg]", repr(inertia_range)
        )
    stiffness = _range_samples("environment_stiffness", environment_stiffness, 12.0, 25)
    loop = ContactLoop(
        control_period,
        float(stiffness[0]),
        alpha,
        1.0,
        float(inertia[0]),
        law,
        nominal_inertia_ratio,
        q_cutoff_hz,
        prewarp,
        delay_ticks,
    )
    log_low, log_high, log_damping = [], [], []
    unreached, infeasible = [], []
    for sample in (float(x) for x in inertia):
        w = sample / nominal_inertia_ratio  # the true W_nn of the model's sample
        worst = _WorstCase(loop, stiffness, np.full(stiffness.size, w))
        for wall_k, wall_w in _nyquist_walls(stiffness, np.array([w]), control_period):
            worst.add(wall_k, wall_w)
        interval = _stable_range(worst, _damping_scale(loop, float(stiffness.max()), w))
        if interval is None:
            infeasible.append(sample)
            log_low.append(LOG_INFINITY)
            log_high.append(LOG_ZERO)
            log_damping.append(math.nan)
            continue
        log_low.append(_log(interval[0]))
        log_high.append(_log(interval[1]))
        if damping_ratio is None:
            log_damping.append(math.nan)
            continue
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ContactStabilityWarning)
            try:
                design = _design(
                    damping_ratio,
                    alpha,
                    environment_stiffness,
                    w,
                    control_period,
                    law,
                    nominal_inertia_ratio,
                    q_cutoff_hz,
                    delay_ticks,
                    prewarp,
                    stacklevel=2,
                )
            except UnstableContact:  # stable on the scan, not on the design's samples
                infeasible.append(sample)
                log_damping.append(math.nan)
                continue
        if caught or not design.achieved:
            unreached.append(sample)
        log_damping.append(math.log(design.damping_force))
    damping = np.array(log_damping)
    if damping_ratio is not None:
        known = np.flatnonzero(np.isfinite(damping))
        if not known.size:
            raise UnstableContact(
                "inertia_range",
                f"a W_nn range with a stable B_fd for k_e = {environment_stiffness} N/m at "
                f"T = {control_period:g} s ({law}); none has one",
                f"{inertia_range} kg",
            )
        for i in np.flatnonzero(~np.isfinite(damping)):  # hold the nearest stable sample's
            damping[i] = damping[known[np.argmin(np.abs(known - i))]]
    else:
        damping[:] = LOG_ZERO
    step = math.log(float(inertia[1]) / float(inertia[0]))
    return ForceRowTable(
        log_inertia_start=math.log(float(inertia[0])),
        log_inertia_step=step,
        log_damping=damping,
        log_low=np.array(log_low),
        log_high=np.array(log_high),
        environment_stiffness=(float(environment_stiffness[0]), float(environment_stiffness[1])),
        damping_ratio=damping_ratio,
        unreached=tuple(unreached),
        infeasible=tuple(infeasible),
    )


__all__ = ["LOG_INFINITY", "LOG_ZERO", "SAMPLES_PER_DECADE", "ForceRowTable", "force_row_table"]
