"""Piecewise-cubic interpolation with C² continuity (clamped, natural or rest ends).

The spline through values y_i at knots t_0 < … < t_n has on each interval
[t_i, t_{i+1}] (h_i = t_{i+1} − t_i) the cubic

    y(t) = y_i + c1 d + M_i d²/2 + (M_{i+1} − M_i) d³/(6 h_i),   d = t − t_i,
    c1 = (y_{i+1} − y_i)/h_i − h_i (2 M_i + M_{i+1})/6,

with the second derivatives M_i (the moments) solving the tridiagonal
continuity equations of y'

    h_{i−1} M_{i−1} + 2 (h_{i−1} + h_i) M_i + h_i M_{i+1}
        = 6 [(y_{i+1} − y_i)/h_i − (y_i − y_{i−1})/h_{i−1}],   0 < i < n,

and one end condition each side: ``"natural"`` M_0 = M_n = 0, or
``"clamped"`` y'(t_0) = y'(t_n) = 0 (2 h_0 M_0 + h_0 M_1 = 6 (y_1 − y_0)/h_0
and its mirror). Position, velocity and acceleration are then continuous
everywhere; the jerk steps at the knots. A clamped spline starts at rest
but with an acceleration M_0 ≠ 0 (a step from the hold before it).

``"rest"`` ends have both y' = 0 and y'' = 0: two free knots are added, in
the middle of the first and the last interval (at thirds if there is only
one), whose values are solved for with the moments (the cubic spline with
assigned initial and final velocities and accelerations of Biagiotti and
Melchiorri, *Trajectory Planning for Automatic Machines and Robots*,
Springer 2008); the spline still passes through every given value.
"""

from __future__ import annotations

import bisect
from typing import NamedTuple

import numpy as np

BOUNDARIES = ("clamped", "natural", "rest")
"""End conditions: zero end velocities; zero end accelerations; both."""


class CubicSample(NamedTuple):
    """A value of the spline and its first two time derivatives."""

    value: np.ndarray
    """y, shape (d,)."""
    rate: np.ndarray
    """dy/dt, shape (d,)."""
    acceleration: np.ndarray
    """d²y/dt², shape (d,)."""


def _moments(knots: np.ndarray, values: np.ndarray, boundary: str) -> np.ndarray:
    """The second derivatives M_i at the knots, shape (n + 1, d)."""
    count = knots.shape[0]
    h = np.diff(knots)
    slopes = np.diff(values, axis=0) / h[:, None]
    matrix = np.zeros((count, count))
    rhs = np.zeros_like(values)
    for i in range(1, count - 1):
        matrix[i, i - 1 : i + 2] = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i])
        rhs[i] = 6.0 * (slopes[i] - slopes[i - 1])
    if boundary == "natural":
        matrix[0, 0] = matrix[-1, -1] = 1.0
    else:
        matrix[0, :2] = (2.0 * h[0], h[0])
        rhs[0] = 6.0 * slopes[0]
        matrix[-1, -2:] = (h[-1], 2.0 * h[-1])
        rhs[-1] = -6.0 * slopes[-1]
    # Row-scaled by the interval lengths, the system is strictly diagonally
    # dominant, so it is never singular.
    return np.asarray(np.linalg.solve(matrix, rhs))


def _rest(knots: np.ndarray, values: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Knots, values and moments of the spline with zero end velocities and accelerations.

    Unknowns: the N + 1 moments of the knots with the two free ones added,
    then the free knots' values; equations: y' continuity at the N − 1
    interior knots, M_0 = M_N = 0, y'(t_0) = y'(t_N) = 0.
    """
    if knots.shape[0] == 2:
        full = np.array(
            [
                knots[0],
                (2.0 * knots[0] + knots[1]) / 3.0,
                (knots[0] + 2.0 * knots[1]) / 3.0,
                knots[1],
            ]
        )
    else:
        full = np.concatenate(
            [
                knots[:1],
                [0.5 * (knots[0] + knots[1])],
                knots[1:-1],
                [0.5 * (knots[-2] + knots[-1])],
                knots[-1:],
            ]
        )
    last = full.shape[0] - 1
    free = {1: last + 1, last - 1: last + 2}  # knot index -> column of its value
    gap = np.zeros((1, values.shape[1]))  # the free knots' places
    known = np.vstack([values[:1], gap, values[1:-1], gap, values[-1:]])
    h = np.diff(full)
    matrix = np.zeros((last + 3, last + 3))
    rhs = np.zeros((last + 3, values.shape[1]))

    def add_value(row: int, knot: int, coefficient: float) -> None:
        if knot in free:
            matrix[row, free[knot]] += coefficient
        else:
            rhs[row] -= coefficient * known[knot]

    for i in range(1, last):
        matrix[i, i - 1 : i + 2] = (h[i - 1], 2.0 * (h[i - 1] + h[i]), h[i])
        add_value(i, i + 1, -6.0 / h[i])
        add_value(i, i, 6.0 / h[i] + 6.0 / h[i - 1])
        add_value(i, i - 1, -6.0 / h[i - 1])
    matrix[0, 0] = matrix[last, last] = 1.0  # M_0 = M_N = 0
    # y'(t_0) = (y_1 − y_0)/h_0 − h_0 (2 M_0 + M_1)/6 = 0, and its mirror at t_N.
    matrix[last + 1, :2] = (-h[0] / 3.0, -h[0] / 6.0)
    add_value(last + 1, 1, 1.0 / h[0])
    add_value(last + 1, 0, -1.0 / h[0])
    matrix[last + 2, last - 1 : last + 1] = (-h[-1] / 6.0, -h[-1] / 3.0)
    add_value(last + 2, last, -1.0 / h[-1])
    add_value(last + 2, last - 1, 1.0 / h[-1])
    solution = np.linalg.solve(matrix, rhs)
    solution[0] = solution[last] = 0.0  # M_0 = M_N = 0 exactly, not to rounding
    full_values = np.vstack(
        [values[:1], solution[last + 1], values[1:-1], solution[last + 2], values[-1:]]
    )
    return full, full_values, np.asarray(solution[: last + 1])


class CubicSpline:
    """A C² cubic spline of vectors through ``values`` at ``knots``, held outside them.

    Before ``knots[0]`` it rests at ``values[0]`` (rates zero), after
    ``knots[-1]`` at ``values[-1]``; with ``"natural"`` ends the velocity
    there is not zero, so the hold steps it.

    Args:
        knots: Strictly increasing finite times, shape (n + 1,) [s], n ≥ 1;
            checked by the caller.
        values: Values at the knots, shape (n + 1, d); checked by the caller.
        boundary: ``"clamped"``, ``"natural"`` or ``"rest"``.
    """

    def __init__(self, knots: np.ndarray, values: np.ndarray, boundary: str) -> None:
        with np.errstate(all="ignore"):  # extreme input overflows: see is_finite
            self._fit(knots, values, boundary)

    def _fit(self, knots: np.ndarray, values: np.ndarray, boundary: str) -> None:
        """Solve for the moments and store the coefficients of each interval."""
        if boundary == "rest":
            knots, values, moments = _rest(knots, values)
        else:
            moments = _moments(knots, values, boundary)
        h = np.diff(knots)[:, None]
        self.knots = knots.copy()
        self.moments = moments
        self._times = knots.tolist()
        self._first = values[0].copy()
        self._last = values[-1].copy()
        self._zero = np.zeros(values.shape[1])
        self._clamped = boundary != "natural"
        # Per interval the rows y_i, c1, M_i/2, (M_{i+1} − M_i)/(6 h_i): shape (n, 4, d).
        slope = np.diff(values, axis=0) / h - h * (2.0 * moments[:-1] + moments[1:]) / 6.0
        if self._clamped:
            slope[0] = 0.0  # zero by the end condition, up to rounding
        self._coefficients = np.stack(
            [values[:-1], slope, 0.5 * moments[:-1], np.diff(moments, axis=0) / (6.0 * h)], axis=1
        )

    def is_finite(self) -> bool:
        """True if every coefficient is finite (no overflow on extreme input)."""
        return bool(np.isfinite(self._coefficients).all())

    def at(self, time: float) -> CubicSample:
        """y, dy/dt and d²y/dt² at ``time`` [s] (a checked finite float).

        At a knot the value is the knot's exactly (the powers of d = 0 drop
        every other term).
        """
        times = self._times
        if time < times[0]:
            return CubicSample(self._first.copy(), self._zero.copy(), self._zero.copy())
        if time > times[-1]:
            return CubicSample(self._last.copy(), self._zero.copy(), self._zero.copy())
        i = min(bisect.bisect_right(times, time) - 1, len(times) - 2)
        d = time - times[i]
        powers = np.array(
            [[1.0, d, d * d, d * d * d], [0.0, 1.0, 2.0 * d, 3.0 * d * d], [0.0, 0.0, 2.0, 6.0 * d]]
        )
        value, rate, acceleration = powers @ self._coefficients[i]
        if time == times[-1]:  # the exact last value; zero speed at a clamped or rest end
            value = self._last.copy()
            if self._clamped:
                rate = self._zero.copy()
        return CubicSample(value, rate, acceleration)


__all__ = ["BOUNDARIES", "CubicSample", "CubicSpline"]
