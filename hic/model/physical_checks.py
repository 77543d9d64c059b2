"""Physical checks of a robot: masses and inertias, and the Pinocchio model.

A model hic cannot control is refused when the robot is built, naming the
joint, instead of failing later inside a control step. The policy:

* **Joints.** Fixed-base arms only (:mod:`hic.model.joint_types`):
  Pinocchio joints revolute (bounded, or continuous with the (cos θ, sin θ)
  coordinates) and prismatic. Floating (free-flyer), planar and spherical
  joints are refused wherever they appear. Placements must be finite,
  position limits not NaN and ``lower <= upper``.
* **Effort limits.** Every actuated joint's effort limit must be > 0 and not
  NaN, since the controller saturates at it; ``inf`` (Pinocchio's value for
  a continuous joint without ``<limit>``) means "no limit".
* **Masses and inertias** (:func:`inertia_problem`, also applied to the
  URDF's links by :mod:`hic.model.urdf_checks`). A link's mass must be
  finite and >= 0. A mass of 0 is a massless frame (``tool0``, a TCP) and
  must come with a zero inertia, like a link without ``<inertial>``. A link
  with mass > 0 needs a finite rotational inertia that is positive
  *semi*-definite and whose principal moments satisfy the triangle
  inequality I₁ + I₂ >= I₃, both within :data:`INERTIA_RTOL` of the largest
  moment. Semi-definite, not definite: point masses and slender rods (the
  shipped planar arm has 1e-6 kg m² about its rods' axes, a true rod 0) are
  valid idealisations. What must be definite is the joint-space inertia
  M(q): it is checked at a seeded generic configuration, so that a joint
  that moves no mass (a massless last link, a point mass on the joint axis)
  is named at load, not met as a singular M in the control step.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hic.model.joint_limits import generic_configurations
from hic.model.joint_types import FLOATING_JOINTS, SUPPORTED_JOINTS

INERTIA_RTOL = 1e-4
"""Tolerance of the inertia checks, relative to the largest principal moment.

Covers the rounding of inertias printed with four or more significant
digits (a slender rod's I₁ + I₂ = I₃ holds only up to it); real violations in
published URDFs are of several percent.
"""

MASS_MATRIX_RTOL = 1e-10
"""Smallest eigenvalue of M(q), relative to the largest, for M to count as definite."""


class DescriptionProblem(NamedTuple):
    """One reason a robot description is refused.

    Attributes:
        subject: What is wrong (``"link 'link2'"``, ``"joint 'joint2'"``).
        expected: What was expected, in words.
        got: What was found.
    """

    subject: str
    expected: str
    got: str

    @property
    def reason(self) -> str:
        """``"<subject>: <got>; expected <expected>"``."""
        return f"{self.subject}: {self.got}; expected {self.expected}"


# ------------------------------------------------------------------ inertia
def inertia_problem(mass: float, inertia: np.ndarray) -> tuple[str, str] | None:
    """Why a rigid body's mass and rotational inertia are not physical, if they are not.

    Args:
        mass: Mass [kg].
        inertia: Rotational inertia about the centre of mass, shape (3, 3) [kg m²].

    Returns:
        ``(expected, got)`` in words, or None if the body is valid (see the
        module docstring for the policy and :data:`INERTIA_RTOL`).
    """
    if not math.isfinite(mass) or mass < 0.0:
        return "a finite mass >= 0 kg", f"mass {mass:g} kg"
    matrix = np.asarray(inertia, dtype=float)
    if matrix.shape != (3, 3) or not np.isfinite(matrix).all():
        return "a finite (3, 3) rotational inertia [kg m²]", f"inertia {matrix.tolist()}"
    moments = np.linalg.eigvalsh(0.5 * (matrix + matrix.T))
    scale = float(np.abs(moments).max())
    if mass == 0.0:
        if scale > 0.0:
            return (
                "a zero inertia for a massless link (or a mass > 0 kg)",
                f"mass 0 kg with principal moments {_round(moments)} kg m²",
            )
        return None
    tolerance = INERTIA_RTOL * scale
    if moments[0] < -tolerance:
        return (
            "a positive semi-definite inertia (principal moments >= 0)",
            f"principal moments {_round(moments)} kg m²",
        )
    if moments[0] + moments[1] < moments[2] - tolerance:
        return (
            "principal moments satisfying the triangle inequality I1 + I2 >= I3",
            f"principal moments {_round(moments)} kg m²",
        )
    return None


def _round(values: np.ndarray) -> list[float]:
    return [float(f"{value:.4g}") for value in values]


# -------------------------------------------------------------- the model
def find_model_problem(model: pin.Model) -> DescriptionProblem | None:
    """The first reason a Pinocchio model is not a robot hic can control, if any.

    Checks, in order: joint types, finite placements, each joint body's mass
    and inertia (bodies fixed to each other are merged by Pinocchio), effort
    and position limits, gravity, and that M(q) is finite and positive
    definite at a generic configuration (see the module docstring).

    Args:
        model: Pinocchio model.

    Returns:
        The problem, or None.
    """
    for joint_id in range(1, model.njoints):
        found = _joint_problem(model, joint_id)
        if found is not None:
            return DescriptionProblem(f"joint {str(model.names[joint_id])!r}", *found)
    for frame in model.frames:
        if not _finite_placement(frame.placement):
            return DescriptionProblem(f"frame {frame.name!r}", "a finite placement", "NaN or inf")
    if not np.isfinite(model.gravity.linear).all():
        return DescriptionProblem(
            "gravity", "a finite vector [m/s²]", str(model.gravity.linear.tolist())
        )
    if model.nv == 0:
        return DescriptionProblem("the model", "at least one joint", "no joint")
    for q in generic_configurations(model, 1):
        mass_matrix = np.array(pin.crba(model, model.createData(), q))
        mass_matrix = np.triu(mass_matrix) + np.triu(mass_matrix, 1).T
        if not np.isfinite(mass_matrix).all():
            return DescriptionProblem(
                "the joint-space inertia M", "finite values", "NaN or inf at a generic pose"
            )
        eigenvalues, eigenvectors = np.linalg.eigh(mass_matrix)
        if eigenvalues[0] <= MASS_MATRIX_RTOL * max(float(eigenvalues[-1]), 0.0):
            velocity_index = int(np.argmax(np.abs(eigenvectors[:, 0])))
            return DescriptionProblem(
                f"joint {_joint_of_velocity(model, velocity_index)!r}",
                "links with mass and inertia about the joint axis (M positive definite)",
                "a joint that moves no mass: the joint-space inertia M is singular "
                f"(smallest eigenvalue {eigenvalues[0]:.3g})",
            )
    return None


def _joint_problem(model: pin.Model, joint_id: int) -> tuple[str, str] | None:
    joint = model.joints[joint_id]
    kind = joint.shortname()
    if kind not in SUPPORTED_JOINTS:
        what = "a floating joint" if kind in FLOATING_JOINTS else "an unsupported joint"
        return (
            "revolute (bounded or continuous) or prismatic joints: hic controls fixed-base arms",
            f"{what} ({kind})",
        )
    if not _finite_placement(model.jointPlacements[joint_id]):
        return "a finite placement (URDF <origin>)", "NaN or inf"
    inertia = model.inertias[joint_id]
    if not np.isfinite(inertia.lever).all():
        return "a finite centre of mass", f"lever {inertia.lever.tolist()}"
    found = inertia_problem(float(inertia.mass), np.array(inertia.inertia))
    if found is not None:
        expected, got = found
        return expected, f"its body has {got}"
    start_v, size_v = int(joint.idx_v), int(joint.nv)
    effort = np.asarray(model.effortLimit[start_v : start_v + size_v], dtype=float)
    if np.isnan(effort).any() or (effort <= 0.0).any():
        return (
            "an effort limit > 0 [N m or N] (the controller saturates at it; inf for none)",
            f"effort limit {effort.tolist()}",
        )
    if int(joint.nq) == 1:
        start_q = int(joint.idx_q)
        lower = float(model.lowerPositionLimit[start_q])
        upper = float(model.upperPositionLimit[start_q])
        if math.isnan(lower) or math.isnan(upper) or lower > upper:
            return "position limits with lower <= upper", f"lower {lower!r}, upper {upper!r}"
    return None


def _finite_placement(placement: pin.SE3) -> bool:
    return bool(np.isfinite(placement.translation).all() and np.isfinite(placement.rotation).all())


def _joint_of_velocity(model: pin.Model, velocity_index: int) -> str:
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        if joint.idx_v <= velocity_index < joint.idx_v + joint.nv:
            return str(model.names[joint_id])
    return "?"  # pragma: no cover - every velocity index belongs to a joint


__all__ = [
    "INERTIA_RTOL",
    "MASS_MATRIX_RTOL",
    "DescriptionProblem",
    "find_model_problem",
    "inertia_problem",
]
