"""Discrete-time stability of the contact mode: Eq. (14) and Eqs. (15)-(19) at T.

In contact the normal row of Eq. (10) is a mass–spring–damper in continuous
time only: the controller samples every control period T and holds its
force while the wall acts continuously. The modules follow the analysis:

- :mod:`~hic.control.stability.loop`: the sampled loop along n̂
  (:class:`ContactLoop`), its closed-loop matrix and eigen-analysis;
- :mod:`~hic.control.stability.inertia`: the inertia the wall meets on a
  multi-axis arm, ``1 / (n̂ᵀ W⁻¹ n̂)``;
- :mod:`~hic.control.stability.maps`: the analysis over a grid of two parameters;
- :mod:`~hic.control.stability.boundary`: the stable B_fd range and the stiffest stable wall;
- :mod:`~hic.control.stability.worst_case`: the worst case over ranges of k_e and W_nn;
- :mod:`~hic.control.stability.report`: the sentence on what is unstable and what would not be;
- :mod:`~hic.control.stability.design`: B_fd for a discrete damping ratio ζ;
- :mod:`~hic.control.stability.contact_check`: a controller's or step's check before contact;
- :mod:`~hic.control.stability.impact`: whether a first elastic impact outlasts the loop.
"""

from hic.control.stability.boundary import max_stable_stiffness, stable_damping_interval
from hic.control.stability.contact_check import (
    check_controller_contact,
    check_step_contact,
    stiffness_estimate,
)
from hic.control.stability.design import ForceDampingDesign, design_force_damping
from hic.control.stability.impact import (
    MIN_IMPACT_TICKS,
    describe_impact_limit,
    impact_duration,
)
from hic.control.stability.inertia import effective_normal_inertia
from hic.control.stability.loop import (
    LAWS,
    ContactLoop,
    ContactStability,
    closed_loop_matrix,
    contact_stability,
)
from hic.control.stability.maps import StabilityMap, stability_map
from hic.control.stability.report import describe_instability

__all__ = [
    "LAWS",
    "MIN_IMPACT_TICKS",
    "ContactLoop",
    "ContactStability",
    "ForceDampingDesign",
    "StabilityMap",
    "check_controller_contact",
    "check_step_contact",
    "closed_loop_matrix",
    "contact_stability",
    "describe_impact_limit",
    "describe_instability",
    "design_force_damping",
    "effective_normal_inertia",
    "impact_duration",
    "max_stable_stiffness",
    "stability_map",
    "stable_damping_interval",
    "stiffness_estimate",
]
