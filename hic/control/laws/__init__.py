"""Control laws: the model-based law Eq. (14) and the disturbance-observer law Eq. (18)."""

from hic.control.laws.base import ControlLaw, LawInputs
from hic.control.laws.disturbance_observer import DisturbanceObserverLaw
from hic.control.laws.factory import LAW_NAMES, make_law
from hic.control.laws.model_based import ModelBasedLaw

__all__ = [
    "LAW_NAMES",
    "ControlLaw",
    "DisturbanceObserverLaw",
    "LawInputs",
    "ModelBasedLaw",
    "make_law",
]
