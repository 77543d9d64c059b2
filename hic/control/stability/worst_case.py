"""The worst case of the contact loop over sampled ranges of k_e and W_nn, and its best B_fd."""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import numpy.typing as npt

from hic._validation import check_positive
from hic.control.stability.boundary import _BISECTIONS
from hic.control.stability.loop import ContactLoop, _spectrum
from hic.exceptions import InvalidGains


class _WorstCase:
    """ζ and margin of one law and period, worst case over samples of k_e and W_nn."""

    def __init__(self, loop: ContactLoop, stiffness: np.ndarray, inertia: np.ndarray) -> None:
        self.loop = loop
        self.stiffness, self.inertia = stiffness, inertia

    def add(self, stiffness: float, inertia: float) -> None:
        self.stiffness = np.append(self.stiffness, stiffness)
        self.inertia = np.append(self.inertia, inertia)

    def __call__(self, damping: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Worst ζ and worst margin for each B_fd of ``damping``, shape (M,)."""
        values = np.atleast_1d(np.asarray(damping, dtype=float))[:, None]
        radius, ratio = _spectrum(
            self.loop, self.stiffness[None, :], self.loop.alpha, values, self.inertia[None, :]
        )
        return ratio.min(axis=1), 1.0 - radius.max(axis=1)

    def ratio(self, damping: float) -> float:
        return float(self(damping)[0][0])


def _range_samples(
    name: str, value: float | tuple[float, float], per_decade: float, most: int
) -> np.ndarray:
    """A value, or log-spaced samples of a ``(low, high)`` range (ends included, ≤ ``most``)."""
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise InvalidGains(name, "a number > 0 or a (low, high) range", repr(value))
        low, high = (check_positive(name, v, InvalidGains) for v in value)
        if low > high:
            raise InvalidGains(name, "a range (low, high) with low <= high", repr(value))
        count = 1 if low == high else 2 + int(per_decade * math.log10(high / low))
        return np.geomspace(low, high, min(count, most))
    return np.array([check_positive(name, value, InvalidGains)])


def _maximise(function: Callable[[float], float], low: float, high: float) -> float:
    """Golden-section search (log scale) for the maximum of a unimodal function."""
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = math.log(low), math.log(high)
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = function(math.exp(c)), function(math.exp(d))
    for _ in range(_BISECTIONS):
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = function(math.exp(c))
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = function(math.exp(d))
    return math.exp(c if fc >= fd else d)


def _best_damping(worst: _WorstCase, grid: np.ndarray, ratios: np.ndarray) -> float:
    """The B_fd maximising the worst-case ζ: the best grid point, refined."""
    index = int(np.argmax(ratios))
    low, high = grid[max(index - 1, 0)], grid[min(index + 1, grid.size - 1)]
    best = _maximise(worst.ratio, float(low), float(high))
    return best if worst.ratio(best) >= ratios[index] else float(grid[index])


__all__: list[str] = []
