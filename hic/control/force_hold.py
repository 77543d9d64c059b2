"""Bridging force-sensor outages: a missing or non-finite sample replaced by the last valid one.

Both backends of the step use :class:`ForceHold` the same way: :meth:`sample`
before the step (it raises, changing nothing, when there is nothing to
hold or the outage is too long), :meth:`commit` once the step succeeded.
"""

from __future__ import annotations

import warnings

import numpy as np
import numpy.typing as npt

from hic._validation import as_force_vector
from hic.exceptions import InvalidInput, NonFiniteInput, SensorFault, SensorFaultWarning

HOLD_WARNING = (
    "force: invalid sample replaced by the last valid one (ContactDetection.max_force_hold_s)"
)
"""The text of the :class:`~hic.exceptions.SensorFaultWarning` of a held sample."""


class ForceHold:
    """The last valid force sample and how long it has been held.

    Args:
        force_dimension: k, the size of a force sample.
        control_period: T [s].
        max_hold_s: Longest outage bridged [s]
            (``ContactDetection.max_force_hold_s``).
    """

    def __init__(self, force_dimension: int, control_period: float, max_hold_s: float) -> None:
        self.force_dimension = force_dimension
        self.control_period = control_period
        self.max_hold_s = max_hold_s
        self.last: np.ndarray | None = None
        self.held_ticks = 0

    def reset(self) -> None:
        """Forget the last valid sample."""
        self.last = None
        self.held_ticks = 0

    def sample(self, force: npt.ArrayLike | None) -> tuple[np.ndarray, bool]:
        """The force to use this step and whether it is the held last valid one.

        Raises:
            InvalidShape: On a wrong shape.
            NonFiniteInput: On a non-finite sample before any valid one.
            InvalidInput: On a missing sample before any valid one.
            SensorFault: If the outage would exceed ``max_hold_s``.
        """
        k, last = self.force_dimension, self.last
        if force is not None:
            try:
                return as_force_vector("force", force, k), False
            except NonFiniteInput:
                if last is None:  # nothing to hold: the sample itself is the error
                    raise
        elif last is None:
            raise InvalidInput("force", f"a force sample of shape ({k},)", "None before any")
        outage = (self.held_ticks + 1) * self.control_period
        if outage > self.max_hold_s * (1.0 + 1e-9):
            raise SensorFault("force", outage, self.max_hold_s)
        return last, True

    def commit(self, force: np.ndarray, held: bool, stacklevel: int) -> None:
        """Count a held sample (and warn, ``stacklevel`` above the caller), or keep a valid one."""
        if held:
            self.held_ticks += 1
            warnings.warn(HOLD_WARNING, SensorFaultWarning, stacklevel=stacklevel + 1)
        else:
            self.last = force.copy()
            self.held_ticks = 0

    def accept(self, force: np.ndarray) -> None:
        """Keep ``force`` (not copied: the caller's own copy) as the last valid sample."""
        self.last = force
        self.held_ticks = 0


__all__ = ["HOLD_WARNING", "ForceHold"]
