"""One control step: the controller and its parts, the laws, the stability design.

Imports :mod:`hic.model` only. The data of a step flows through the modules
in this order: constraint frame (Eqs. 2-5) -> contact detection and
selection (Eq. 11) -> impedance (Eqs. 12-13) -> law (Eq. 14 or Eqs. 15-19)
-> posture and saturation; :mod:`hic.control.controller` is the glue.
"""

from hic.control.approach import GuardedApproach
from hic.control.constraint_frame import ConstraintFrame, compute_constraint_rotation
from hic.control.contact import ContactDetection, ContactDetector
from hic.control.controller import ControlOutput, HybridImpedanceController
from hic.control.gains import ImpedanceGains, ObserverParams, force_damping_for_ratio
from hic.control.laws import ControlLaw, DisturbanceObserverLaw, LawInputs, ModelBasedLaw
from hic.control.posture import NullSpacePosture, PostureGains
from hic.control.qfilter import QFilter
from hic.control.reference import TaskReference
from hic.control.saturation import compute_saturated_torque
from hic.control.scheduled_gains import ScheduledGains
from hic.control.selection import Selection, compute_selection
from hic.control.stiffness_estimator import OnlineStiffness
from hic.control.surface_estimate import SurfaceEstimate
from hic.control.watchdog import WatchdogSettings

__all__ = [
    "ConstraintFrame",
    "ContactDetection",
    "ContactDetector",
    "ControlLaw",
    "ControlOutput",
    "DisturbanceObserverLaw",
    "GuardedApproach",
    "HybridImpedanceController",
    "ImpedanceGains",
    "LawInputs",
    "ModelBasedLaw",
    "NullSpacePosture",
    "ObserverParams",
    "OnlineStiffness",
    "PostureGains",
    "QFilter",
    "ScheduledGains",
    "Selection",
    "SurfaceEstimate",
    "TaskReference",
    "WatchdogSettings",
    "compute_constraint_rotation",
    "compute_saturated_torque",
    "compute_selection",
    "force_damping_for_ratio",
]
