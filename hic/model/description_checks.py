"""Robot-description checks: the names of :mod:`hic.model.urdf_checks` and its neighbours.

Bad descriptions are refused when the robot is loaded, naming the link or
joint, instead of failing later inside a control step. The checks live in
one module per concept, each stating its policy:

* :mod:`hic.model.joint_types`: the URDF and Pinocchio joints hic accepts;
* :mod:`hic.model.physical_checks`: masses, inertias, effort and position
  limits, and a positive definite M(q) of the Pinocchio model;
* :mod:`hic.model.urdf_checks`: the URDF file with yourdfpy, and its
  missing visual meshes;
* :mod:`hic.model.joint_limits`: the joint limits of a model and seeded
  configurations within them.

This module re-exports their names, where hic 0.2 kept them.
"""

from __future__ import annotations

from hic.model.joint_limits import (
    GENERIC_SEED,
    UNBOUNDED_ANGLE,
    JointLimits,
    generic_configurations,
    joint_limits,
    sample_configuration,
)
from hic.model.joint_types import (
    CONTINUOUS_JOINTS,
    FLOATING_JOINTS,
    PRISMATIC_JOINTS,
    REVOLUTE_JOINTS,
    URDF_JOINT_TYPES,
)
from hic.model.physical_checks import (
    INERTIA_RTOL,
    MASS_MATRIX_RTOL,
    DescriptionProblem,
    find_model_problem,
    inertia_problem,
)
from hic.model.urdf_checks import missing_meshes, urdf_without_meshes, validate_urdf

__all__ = [
    "CONTINUOUS_JOINTS",
    "FLOATING_JOINTS",
    "GENERIC_SEED",
    "INERTIA_RTOL",
    "MASS_MATRIX_RTOL",
    "PRISMATIC_JOINTS",
    "REVOLUTE_JOINTS",
    "UNBOUNDED_ANGLE",
    "URDF_JOINT_TYPES",
    "DescriptionProblem",
    "JointLimits",
    "find_model_problem",
    "generic_configurations",
    "inertia_problem",
    "joint_limits",
    "missing_meshes",
    "sample_configuration",
    "urdf_without_meshes",
    "validate_urdf",
]
