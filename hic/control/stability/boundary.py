"""Stability boundaries: the stable range of B_fd and the stiffest stable wall.

Both scan the sampled contact loop on a log grid (vectorised over the grid)
and refine the first change of stability by bisection on a log scale.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace

import numpy as np

from hic.control.stability.loop import ContactLoop, _spectrum, contact_stability

_GRID_PER_DECADE = 24
"""Log-grid density of the scans over B_fd and k_e (a step of 10 %)."""
_SEARCH_PER_DECADE = 6
"""Log-grid density of the B_fd search of the design (a step of 47 %)."""
_BISECTIONS = 20
"""Bisection (and golden-section) steps that refine a value found on a grid."""
_RATIO_ATOL = 1e-9
"""Tolerance on an achieved damping ratio."""
_STIFFNESS_TOP = 1e13
"""Stiffest environment scanned by :func:`max_stable_stiffness` [N/m]."""


def _boundary(test: Callable[[float], bool], good: float, bad: float) -> float:
    """Bisect (log scale) between ``test(good)`` True and ``test(bad)`` False; the good end."""
    for _ in range(_BISECTIONS):
        middle = math.sqrt(good * bad)
        if test(middle):
            good = middle
        else:
            bad = middle
    return good


def _damping_scale(loop: ContactLoop, stiffness: float, inertia: float) -> float:
    """A B_fd of the order of the stability limits [N s/m]: √(k_e W) or Ŵ/T."""
    nominal = max(1.0, loop.nominal_inertia_ratio) if loop.law == "dob" else 1.0
    return max(math.sqrt(stiffness * inertia), nominal * inertia / loop.control_period)


def _stable_intervals(loop: ContactLoop) -> list[tuple[float, float, float]]:
    """Stable B_fd intervals ``(low, high, smallest radius)`` of the scan, ends refined."""
    scale = _damping_scale(loop, loop.environment_stiffness, loop.normal_inertia)
    grid = scale * np.logspace(-6.0, 3.0, 9 * _GRID_PER_DECADE + 1)
    radius, _ = _spectrum(loop, loop.environment_stiffness, loop.alpha, grid, loop.normal_inertia)
    stable = radius < 1.0

    def test(damping: float) -> bool:
        return contact_stability(replace(loop, damping_force=damping)).stable

    intervals = []
    for start in np.flatnonzero(stable & ~np.r_[False, stable[:-1]]):
        end = start
        while end + 1 < grid.size and stable[end + 1]:
            end += 1
        low = 0.0 if start == 0 else _boundary(test, grid[start], grid[start - 1])
        last = end == grid.size - 1
        high = math.inf if last else _boundary(test, grid[end], grid[end + 1])
        intervals.append((low, high, float(radius[start : end + 1].min())))
    return intervals


def stable_damping_interval(loop: ContactLoop) -> tuple[float, float] | None:
    """The range of B_fd that keeps the sampled contact stable, other parameters fixed.

    ``loop.damping_force`` is ignored. B_fd is scanned on a log grid (10 %
    steps from 10⁻⁶ to 10³ times max(√(k_e W), Ŵ/T)) and the ends are
    refined by bisection. If the scan finds several stable intervals (it can
    near aliasing, ω T ≈ nπ), the one holding the most stable point is
    returned; intervals narrower than a grid step can be missed.

    Args:
        loop: The contact loop.

    Returns:
        ``(low, high)`` [N s/m], an open interval; ``low = 0`` when the loop
        is stable down to the bottom of the scan (any small B_fd > 0 then
        is); None if no B_fd is stable.
    """
    intervals = _stable_intervals(loop)
    if not intervals:
        return None
    low, high, _ = min(intervals, key=lambda interval: interval[2])
    return low, high


def max_stable_stiffness(loop: ContactLoop) -> float:
    """Largest k_e for which the loop's gains stay stable [N/m].

    From ``loop.environment_stiffness``, k_e is scanned on a log grid (10 %
    steps) up to 10¹³ N/m when the loop is stable there, or down to 10⁻⁹ of
    it when it is not, and the first change is refined by bisection (log
    scale). Narrow stable bands past the first instability (aliasing,
    ω T ≈ nπ) are not counted.

    Args:
        loop: The contact loop.

    Returns:
        The limit [N/m]; ``inf`` if stable up to 10¹³ N/m; 0 if no k_e down
        to 10⁻⁹ of the loop's is stable.
    """
    start = loop.environment_stiffness

    def test(stiffness: float) -> bool:
        return contact_stability(replace(loop, environment_stiffness=stiffness)).stable

    stable_here = test(start)
    if stable_here:
        top = max(_STIFFNESS_TOP, 10.0 * start)
        grid = np.geomspace(start, top, int(_GRID_PER_DECADE * math.log10(top / start)) + 2)
    else:
        grid = start * np.logspace(0.0, -9.0, 9 * _GRID_PER_DECADE + 1)
    radius, _ = _spectrum(loop, grid, loop.alpha, loop.damping_force, loop.normal_inertia)
    changes = np.flatnonzero((radius < 1.0) != stable_here)
    if not changes.size:
        return math.inf if stable_here else 0.0
    index = int(changes[0])
    if stable_here:
        return _boundary(test, float(grid[index - 1]), float(grid[index]))
    return _boundary(test, float(grid[index]), float(grid[index - 1]))


__all__ = ["max_stable_stiffness", "stable_damping_interval"]
