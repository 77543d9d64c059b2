"""Robot-description checks: the URDF file (with yourdfpy) and the Pinocchio model.

Bad descriptions are refused when the robot is loaded, naming the link or
joint, instead of failing later inside a control step. The checks, and the
policy decisions they encode:

* **Joints.** Fixed-base arms only: URDF joints ``revolute``,
  ``continuous``, ``prismatic`` and ``fixed``; Pinocchio joints revolute
  (bounded, or continuous with the (cos θ, sin θ) coordinates) and
  prismatic. Floating (free-flyer), planar and spherical joints are refused
  wherever they appear. Origins and axes must be finite, axes non-zero,
  position limits not NaN and ``lower <= upper``.
* **Effort limits.** Every actuated joint's effort limit must be > 0 and not
  NaN, since the controller saturates at it; ``inf`` (Pinocchio's value for
  a continuous joint without ``<limit>``) means "no limit".
* **Masses and inertias.** A link's mass must be finite and >= 0. A mass of
  0 is a massless frame (``tool0``, a TCP) and must come with a zero inertia,
  like a link without ``<inertial>``. A link with mass > 0 needs a finite
  rotational inertia that is positive *semi*-definite and whose principal
  moments satisfy the triangle inequality I₁ + I₂ >= I₃, both within
  :data:`INERTIA_RTOL` of the largest moment. Semi-definite, not definite:
  point masses and slender rods (the shipped planar arm has 1e-6 kg m² about
  its rods' axes, a true rod 0) are valid idealisations. What must be
  definite is the joint-space inertia M(q): it is checked at a seeded
  generic configuration, so that a joint that moves no mass (a massless last
  link, a point mass on the joint axis) is named at load, not met as a
  singular M in the control step.
* **Meshes.** A visual mesh file that cannot be found is not an error (the
  controller does not need it) but a :class:`~hic.exceptions.MissingMeshWarning`
  naming the file; the robot is shown without it.

This module also reads the joint limits of a model (:func:`joint_limits`)
and draws seeded configurations within them (:func:`sample_configuration`),
for the checks above and for :mod:`hic.model.inverse_kinematics`.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from pathlib import Path
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hic.exceptions import RobotDescriptionError

INERTIA_RTOL = 1e-4
"""Tolerance of the inertia checks, relative to the largest principal moment.

Covers the rounding of inertias printed with four or more significant
digits (a slender rod's I₁ + I₂ = I₃ holds only up to it); real violations in
published URDFs are of several percent.
"""

MASS_MATRIX_RTOL = 1e-10
"""Smallest eigenvalue of M(q), relative to the largest, for M to count as definite."""

GENERIC_SEED = 20240607
"""Seed of the generic configurations at which models are checked."""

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

_SUPPORTED_JOINTS = REVOLUTE_JOINTS | CONTINUOUS_JOINTS | PRISMATIC_JOINTS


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


# --------------------------------------------------------------------- URDF
def validate_urdf(path: str | Path) -> None:
    """Check a URDF with yourdfpy before Pinocchio parses it.

    Beyond yourdfpy's own validation, every link and joint is checked as the
    module docstring describes (masses, inertias, joint types, axes, origins,
    limits and effort limits).

    Args:
        path: URDF file.

    Raises:
        RobotDescriptionError: If yourdfpy cannot load the file or reports it
            invalid, or a link or joint breaks a check; the message names it.
    """
    import yourdfpy

    try:
        urdf = yourdfpy.URDF.load(
            str(path), load_meshes=False, build_scene_graph=False, build_collision_scene_graph=False
        )
    except Exception as err:  # yourdfpy raises many unrelated types on bad XML
        raise RobotDescriptionError(str(path), f"yourdfpy cannot load it: {err}") from err
    if not urdf.validate():
        raise RobotDescriptionError(str(path), "yourdfpy reports it invalid")
    problem = _urdf_problem(urdf.robot)
    if problem is not None:
        raise RobotDescriptionError(str(path), problem.reason)


def _urdf_problem(robot: object) -> DescriptionProblem | None:
    """The first physical problem of a yourdfpy ``Robot``, links first."""
    for link in getattr(robot, "links", []):
        inertial = link.inertial
        if inertial is None:
            continue  # a massless frame
        subject = f"link {link.name!r}"
        if inertial.origin is not None and not np.isfinite(inertial.origin).all():
            return DescriptionProblem(subject, "a finite <inertial> origin", "NaN or inf")
        mass = 0.0 if inertial.mass is None else float(inertial.mass)
        inertia = np.zeros((3, 3)) if inertial.inertia is None else inertial.inertia
        found = inertia_problem(mass, inertia)
        if found is not None:
            return DescriptionProblem(subject, *found)
    for joint in getattr(robot, "joints", []):
        found = _urdf_joint_problem(joint)
        if found is not None:
            return DescriptionProblem(f"joint {joint.name!r}", *found)
    return None


def _urdf_joint_problem(joint: object) -> tuple[str, str] | None:
    kind = getattr(joint, "type", None)
    if kind not in URDF_JOINT_TYPES:
        return (
            f"a joint of type {', '.join(URDF_JOINT_TYPES)}: hic controls fixed-base arms",
            f"type {kind!r}",
        )
    origin = getattr(joint, "origin", None)
    if origin is not None and not np.isfinite(origin).all():
        return "a finite <origin>", "NaN or inf"
    if kind == "fixed":
        return None
    axis = getattr(joint, "axis", None)
    if axis is not None and (not np.isfinite(axis).all() or not np.any(axis)):
        return "a finite non-zero <axis>", f"axis {np.asarray(axis).tolist()}"
    limit = getattr(joint, "limit", None)
    if limit is None:
        return None  # continuous without <limit>: no effort limit
    if limit.effort is not None and not float(limit.effort) > 0.0:
        return (
            "an effort limit > 0 [N m or N] (the controller saturates at it)",
            f"effort {limit.effort!r}",
        )
    if kind != "continuous":
        lower = -math.inf if limit.lower is None else float(limit.lower)
        upper = math.inf if limit.upper is None else float(limit.upper)
        if math.isnan(lower) or math.isnan(upper) or lower > upper:
            return "position limits with lower <= upper", f"lower {lower!r}, upper {upper!r}"
    return None


def missing_meshes(path: str | Path, package_dirs: Sequence[str | Path]) -> list[str]:
    """Visual mesh files of a URDF that cannot be found, as written in the file.

    Resolved as Pinocchio does: ``package://`` and relative paths against
    ``package_dirs`` then ``ROS_PACKAGE_PATH``, ``file://`` and absolute paths
    as they are.

    Args:
        path: URDF file (already validated).
        package_dirs: Directories searched for ``package://`` and relative paths.
    """
    root = ElementTree.parse(str(path)).getroot()
    directories = [Path(d) for d in package_dirs] + [
        Path(d) for d in os.environ.get("ROS_PACKAGE_PATH", "").split(os.pathsep) if d
    ]
    missing = []
    for mesh in root.iterfind("./link/visual/geometry/mesh"):
        filename = mesh.get("filename", "")
        if not _mesh_found(filename, directories) and filename not in missing:
            missing.append(filename)
    return missing


def _mesh_found(filename: str, directories: Sequence[Path]) -> bool:
    scheme, separator, rest = filename.partition("://")
    if separator:
        if scheme == "file":
            return Path(rest).is_file()
        if scheme not in ("package", "model"):
            return False
        return any((directory / rest).is_file() for directory in directories)
    if Path(filename).is_absolute():
        return Path(filename).is_file()
    return any((directory / filename).is_file() for directory in directories)


def urdf_without_meshes(path: str | Path, meshes: Sequence[str]) -> str:
    """The URDF's text without the ``<visual>`` elements that use one of ``meshes``."""
    tree = ElementTree.parse(str(path))
    for link in tree.getroot().iterfind("./link"):
        for visual in link.findall("visual"):
            mesh = visual.find("./geometry/mesh")
            if mesh is not None and mesh.get("filename", "") in meshes:
                link.remove(visual)
    return ElementTree.tostring(tree.getroot(), encoding="unicode")


# ------------------------------------------------------------ joint limits
UNBOUNDED_ANGLE = 100.0
"""Revolute limits beyond ±this [rad] (16 turns) count as none: the joint is continuous."""


class JointLimits(NamedTuple):
    """Position limits of a model's configuration coordinates, as hic uses them.

    Attributes:
        lower: Lower limits, shape (nq,); ``-inf`` where unbounded: the
            (cos θ, sin θ) coordinates of continuous joints, and revolute
            joints whose limits are infinite or beyond ±:data:`UNBOUNDED_ANGLE`.
        upper: Upper limits, shape (nq,); ``+inf`` where unbounded.
        angle: True for the coordinate of a bounded revolute joint, shape (nq,).
        turn: True for the coordinate of an unbounded revolute joint (one
            angle, no limit), shape (nq,).
        q_index: Configuration index of each bounded one-coordinate joint
            (revolute or prismatic), shape (n1,).
        v_index: Its velocity index, shape (n1,).
        names: Name of the joint of each configuration coordinate, length nq.
    """

    lower: np.ndarray
    upper: np.ndarray
    angle: np.ndarray
    turn: np.ndarray
    q_index: np.ndarray
    v_index: np.ndarray
    names: tuple[str, ...]


def joint_limits(model: pin.Model) -> JointLimits:
    """The joint limits of ``model`` (see :class:`JointLimits`).

    NaN limits, which :func:`find_model_problem` refuses, count as unbounded.
    """
    lower = np.full(model.nq, -np.inf)
    upper = np.full(model.nq, np.inf)
    angle = np.zeros(model.nq, dtype=bool)
    turn = np.zeros(model.nq, dtype=bool)
    names = [""] * model.nq
    q_index, v_index = [], []
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        start, size = int(joint.idx_q), int(joint.nq)
        names[start : start + size] = [str(model.names[joint_id])] * size
        kind = joint.shortname()
        if size != 1 or kind not in REVOLUTE_JOINTS | PRISMATIC_JOINTS:
            continue
        low = float(model.lowerPositionLimit[start])
        high = float(model.upperPositionLimit[start])
        low = -np.inf if math.isnan(low) else low
        high = np.inf if math.isnan(high) else high
        if kind in REVOLUTE_JOINTS and low <= -UNBOUNDED_ANGLE and high >= UNBOUNDED_ANGLE:
            turn[start] = True
            continue
        lower[start], upper[start] = low, high
        angle[start] = kind in REVOLUTE_JOINTS
        q_index.append(start)
        v_index.append(int(joint.idx_v))
    return JointLimits(
        lower,
        upper,
        angle,
        turn,
        np.array(q_index, dtype=int),
        np.array(v_index, dtype=int),
        tuple(names),
    )


def sample_configuration(
    model: pin.Model, rng: np.random.Generator, limits: JointLimits | None = None
) -> np.ndarray:
    """A random configuration within the joint limits, shape (nq,).

    Bounded angles are drawn within their limits intersected with [−π, π]
    (or the first 2π of the range when that is empty), prismatic coordinates
    within their limits intersected with [−1, 1] m, continuous joints over
    the full turn.

    Args:
        model: Pinocchio model.
        rng: Random generator, e.g. ``np.random.default_rng(seed)``.
        limits: ``joint_limits(model)``, if already computed.
    """
    limits = joint_limits(model) if limits is None else limits
    q = np.array(pin.neutral(model), dtype=float)
    for joint_id in range(1, model.njoints):
        joint = model.joints[joint_id]
        start = int(joint.idx_q)
        kind = joint.shortname()
        if kind in CONTINUOUS_JOINTS:
            theta = rng.uniform(-math.pi, math.pi)
            q[start : start + 2] = (math.cos(theta), math.sin(theta))
        elif int(joint.nq) == 1 and kind in _SUPPORTED_JOINTS:
            span = math.pi if kind in REVOLUTE_JOINTS else 1.0
            low = max(limits.lower[start], -span)
            high = min(limits.upper[start], span)
            if low > high:  # the range lies outside [-span, span]
                if math.isfinite(limits.lower[start]):
                    low = limits.lower[start]
                    high = min(limits.upper[start], low + 2.0 * span)
                else:
                    high = limits.upper[start]
                    low = high - 2.0 * span
            q[start] = rng.uniform(low, high)
    return q


def generic_configurations(model: pin.Model, count: int = 2) -> list[np.ndarray]:
    """``count`` configurations drawn with :data:`GENERIC_SEED`.

    Used instead of the neutral pose, which is often singular (a stretched arm).
    """
    rng = np.random.default_rng(GENERIC_SEED)
    limits = joint_limits(model)
    return [sample_configuration(model, rng, limits) for _ in range(count)]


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
    if kind not in _SUPPORTED_JOINTS:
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
