"""The trajectory interface and the minimum-jerk time scaling."""

from __future__ import annotations

import abc
import math
from typing import NamedTuple

import numpy as np

from hic._validation import check_finite
from hic.control.reference import TaskReference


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
        InvalidInput: If ``time`` is not a finite real number (booleans and
            strings are not times).
    """
    if type(time) is float and math.isfinite(time):
        return time  # the per-tick path
    return check_finite("time", time)


def scaling_at(time: float, start_time: float, duration: float) -> TimeScaling:
    """The quintic scaling at a time: ``(s, ds/dt [1/s], d²s/dt² [1/s²])``.

    At rest (derivatives exactly zero) before ``start_time`` and after
    ``start_time + duration``.

    Raises:
        InvalidInput: If ``time`` is not finite.
    """
    phase = (_check_time(time) - start_time) / duration
    s, ds, dds = quintic_time_scaling(phase)
    if phase < 0.0 or phase > 1.0:
        return TimeScaling(s, 0.0, 0.0)
    return TimeScaling(s, ds / duration, dds / duration**2)


def make_reference(
    position: np.ndarray,
    velocity: np.ndarray,
    acceleration: np.ndarray,
    force_normal: float,
    rotation: np.ndarray | None,
) -> TaskReference:
    """A reference with a constant orientation (zero angular rows) when ``rotation`` is given."""
    if rotation is not None:
        velocity = np.concatenate([velocity, np.zeros(3)])
        acceleration = np.concatenate([acceleration, np.zeros(3)])
    return TaskReference(
        position=position,
        velocity=velocity,
        acceleration=acceleration,
        force_normal=force_normal,
        rotation=None if rotation is None else rotation.copy(),
    )
