"""Checks of a URDF file with yourdfpy, and its visual meshes.

A user's URDF is checked before Pinocchio parses it, so that a bad link or
joint is named in the error. The policy:

* **Joints.** URDF joints ``revolute``, ``continuous``, ``prismatic`` and
  ``fixed`` only (:data:`~hic.model.joint_types.URDF_JOINT_TYPES`: hic
  controls fixed-base arms). Origins and axes must be finite, axes non-zero,
  position limits not NaN and ``lower <= upper``, effort limits > 0 (the
  controller saturates at them).
* **Links.** Masses and inertias as :func:`hic.model.physical_checks.inertia_problem`
  requires; a finite ``<inertial>`` origin.
* **Meshes.** A visual mesh file that cannot be found is not an error (the
  controller does not need it) but a :class:`~hic.exceptions.MissingMeshWarning`
  naming the file (:func:`missing_meshes`, :func:`urdf_without_meshes`); the
  robot is shown without it.

yourdfpy (which imports trimesh and scipy) is imported when a file is
checked, not with hic.
"""

from __future__ import annotations

import math
import os
import xml.etree.ElementTree as ElementTree
from collections.abc import Sequence
from pathlib import Path

import numpy as np

from hic.exceptions import RobotDescriptionError
from hic.model.joint_types import URDF_JOINT_TYPES
from hic.model.physical_checks import DescriptionProblem, inertia_problem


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
    import yourdfpy  # optional at import time: it imports trimesh and scipy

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


# ------------------------------------------------------------------- meshes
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


__all__ = ["missing_meshes", "urdf_without_meshes", "validate_urdf"]
