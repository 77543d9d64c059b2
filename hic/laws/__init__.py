"""Control laws: the model-based law Eq. (14) and the disturbance-observer law Eq. (18)."""

from hic.laws.base import ControlLaw, LawInputs
from hic.laws.disturbance_observer import DisturbanceObserverLaw
from hic.laws.model_based import ModelBasedLaw

__all__ = ["ControlLaw", "DisturbanceObserverLaw", "LawInputs", "ModelBasedLaw", "make_law"]


def make_law(name: str, **kwargs: object) -> ControlLaw:
    """Build a law by name: ``"model_based"`` (Eq. (14)) or ``"dob"`` (Eq. (18)).

    Raises:
        InvalidInput: If ``name`` is unknown.
    """
    from hic.exceptions import InvalidInput

    if name in ("model_based", "model", "eq14"):
        return ModelBasedLaw()
    if name in ("dob", "disturbance_observer", "eq18"):
        return DisturbanceObserverLaw(**kwargs)  # type: ignore[arg-type]
    raise InvalidInput("law", "'model_based' or 'dob'", repr(name))
