"""The trajectory interface and the minimum-jerk time scaling."""

from __future__ import annotations

import abc
import math
import numbers
from typing import NamedTuple

from hic.exceptions import InvalidInput
from hic.reference import TaskReference


class Trajectory(abc.ABC):
    """A desired motion and force as a function of time."""

    @abc.abstractmethod
    def sample(self, time: float) -> TaskReference:
        """The reference at ``time`` [s]."""


class TimeScaling(NamedTuple):
    """A time scaling s(τ) and its derivatives with respect to the phase τ."""

    s: float
    """Path parameter in [0, 1]."""
    ds: float
    """ds/dτ."""
    dds: float
    """d²s/dτ²."""


def quintic_time_scaling(phase: float) -> TimeScaling:
    """Minimum-jerk scaling ``s = 10τ³ − 15τ⁴ + 6τ⁵`` and its derivatives.

    Args:
        phase: τ in [0, 1] (clipped outside).

    Returns:
        ``(s, ds/dτ, d²s/dτ²)``; the derivatives vanish at both ends.
    """
    tau = min(max(phase, 0.0), 1.0)
    tau2 = tau * tau
    s = tau2 * tau * (10.0 - 15.0 * tau + 6.0 * tau2)
    ds = 30.0 * tau2 * (1.0 - tau) ** 2
    dds = 60.0 * tau * (1.0 - tau) * (1.0 - 2.0 * tau)
    return TimeScaling(s, ds, dds)


def _check_time(time: float) -> float:
    """Return ``time`` [s] after checking it is a finite real number.

    Raises:
        InvalidInput: If ``time`` is not a finite real number.
    """
    if not isinstance(time, numbers.Real) or not math.isfinite(time):
        raise InvalidInput("time", "a finite time [s]", repr(time))
    return float(time)
