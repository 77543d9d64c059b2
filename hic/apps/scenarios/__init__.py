"""Spatial-arm scenarios: the paper's controller on the UR5 and the Panda.

Each :class:`Scenario` is a robot from example-robot-data, a surface, a
contact path on it and the gains that suit that arm. A run approaches the
path's first point along the surface normal (slowly: under 0.08 m/s at
impact, so that the arm does not rebound at λ_d = 20 N), then slides along
the path while pressing λ_d, then holds. ``hic run <name>`` runs both laws,
the model-based Eq. (14) on a perfect model and the DOB of Eqs. (15)-(19)
on a model whose masses are scaled by 0.7, and prints the metrics table of
``hic paper``; ``hic list`` lists the scenarios.

Gains per scenario, not the paper's: with ``M_d = W_c`` the closed loop of
Eq. (10) has bandwidth √(K/W) and damping rate B/W on each axis, so the
paper's gains tuned for its ≈ 1 kg arm do not carry over. The force-direction
damping comes from a damping ratio, ``B_fd = 2ζ√(α k_e W_nn)``
(:func:`hic.control.gains.force_damping_for_ratio`) with W_nn at the first contact
point. W_nn changes along a path (on the sphere it falls to about 1 kg),
so the damping ratio there differs; the runs stay calm.
Redundant tasks (m < nv) get the inertia-weighted null-space posture of
:mod:`hic.control.posture`, holding the start configuration.

The modules: :mod:`~hic.apps.scenarios.scenario` (what a scenario is),
:mod:`~hic.apps.scenarios.catalog` (the four of ``hic run``),
:mod:`~hic.apps.scenarios.reach` (inverse kinematics along the path),
:mod:`~hic.apps.scenarios.design` (B_fd and the contact limits),
:mod:`~hic.apps.scenarios.preparation` (:func:`prepare_scenario`) and
:mod:`~hic.apps.scenarios.running` (:func:`run_scenario`).
"""

from hic.apps.scenarios.catalog import CYLINDER_ARC_DURATION_S as CYLINDER_ARC_DURATION_S
from hic.apps.scenarios.catalog import SCENARIOS, get_scenario
from hic.apps.scenarios.design import MIN_DESIGN_DAMPING_RATIO as MIN_DESIGN_DAMPING_RATIO
from hic.apps.scenarios.design import scenario_contact_limit
from hic.apps.scenarios.preparation import PreparedScenario, prepare_scenario
from hic.apps.scenarios.reach import PATH_SAMPLES as PATH_SAMPLES
from hic.apps.scenarios.reach import PATH_SURFACE_TOLERANCE_M as PATH_SURFACE_TOLERANCE_M
from hic.apps.scenarios.running import (
    rough_surface_settings,
    run_scenario,
    scenario_cases,
    scenario_controller,
    scenario_rough_surface,
)
from hic.apps.scenarios.scenario import CONTROL_PERIOD_S as CONTROL_PERIOD_S
from hic.apps.scenarios.scenario import PathFactory as PathFactory
from hic.apps.scenarios.scenario import Scenario

__all__ = [
    "SCENARIOS",
    "PreparedScenario",
    "Scenario",
    "get_scenario",
    "prepare_scenario",
    "rough_surface_settings",
    "run_scenario",
    "scenario_cases",
    "scenario_contact_limit",
    "scenario_controller",
    "scenario_rough_surface",
]
