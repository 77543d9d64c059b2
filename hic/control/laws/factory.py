"""Build a control law from its name."""

from __future__ import annotations

from hic.control.gains import ObserverParams
from hic.control.laws.base import ControlLaw
from hic.control.laws.disturbance_observer import DisturbanceObserverLaw
from hic.control.laws.model_based import ModelBasedLaw
from hic.exceptions import InvalidInput

LAW_NAMES = ("model_based", "dob")
"""Names accepted by :func:`make_law`."""


def make_law(name: str, observer: ObserverParams | None = None) -> ControlLaw:
    """A law by name: ``"model_based"`` (Eq. (14)) or ``"dob"`` (Eqs. (15)-(19)).

    Args:
        name: The law's name.
        observer: Observer parameters for ``"dob"``; the paper's if None.

    Raises:
        InvalidInput: If ``name`` is unknown.
    """
    if name == "model_based":
        return ModelBasedLaw()
    if name == "dob":
        return DisturbanceObserverLaw(observer)
    raise InvalidInput("law", f"one of {list(LAW_NAMES)} or a ControlLaw", repr(name))


__all__ = ["LAW_NAMES", "make_law"]
