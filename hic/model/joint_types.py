"""The joint types hic accepts, by their URDF and Pinocchio names.

Fixed-base arms only: URDF joints ``revolute``, ``continuous``,
``prismatic`` and ``fixed``; Pinocchio joints revolute (bounded, or
continuous with the (cos θ, sin θ) coordinates) and prismatic. The checks of
:mod:`hic.model.urdf_checks` and :mod:`hic.model.physical_checks` refuse the
others, the joint limits (:mod:`hic.model.joint_limits`) and the compiled
step read the coordinates by these kinds.
"""

from __future__ import annotations

URDF_JOINT_TYPES = ("revolute", "continuous", "prismatic", "fixed")
"""URDF joint types hic accepts (no ``floating`` or ``planar`` joints)."""

REVOLUTE_JOINTS = frozenset(
    {"JointModelRX", "JointModelRY", "JointModelRZ", "JointModelRevoluteUnaligned"}
)
"""Pinocchio's bounded revolute joints: one angle coordinate [rad]."""

CONTINUOUS_JOINTS = frozenset(
    {"JointModelRUBX", "JointModelRUBY", "JointModelRUBZ", "JointModelRevoluteUnboundedUnaligned"}
)
"""Pinocchio's continuous revolute joints: coordinates (cos θ, sin θ), nq = 2, nv = 1.

Pinocchio gives their coordinates limits of ±1.01, which are not angle limits.
"""

PRISMATIC_JOINTS = frozenset(
    {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}
)
"""Pinocchio's prismatic joints: one coordinate [m]."""

FLOATING_JOINTS = frozenset(
    {
        "JointModelFreeFlyer",
        "JointModelPlanar",
        "JointModelSpherical",
        "JointModelSphericalZYX",
        "JointModelTranslation",
    }
)
"""Joints of mobile or legged bases, which hic's fixed-base controller cannot drive."""

SUPPORTED_JOINTS = REVOLUTE_JOINTS | CONTINUOUS_JOINTS | PRISMATIC_JOINTS
"""Every Pinocchio joint hic accepts."""

__all__ = [
    "CONTINUOUS_JOINTS",
    "FLOATING_JOINTS",
    "PRISMATIC_JOINTS",
    "REVOLUTE_JOINTS",
    "SUPPORTED_JOINTS",
    "URDF_JOINT_TYPES",
]
