"""From a URDF file to a checked Pinocchio model and its visual geometry.

What :meth:`hic.RobotModel.from_urdf` does before it builds the robot: the
file is validated with yourdfpy (:mod:`hic.model.urdf_checks`, unless asked
not to), parsed by Pinocchio, and the model checked
(:func:`hic.model.physical_checks.find_model_problem`); the visual geometry
is then built, without the meshes that cannot be found (a
:class:`~hic.exceptions.MissingMeshWarning` names them).
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import NamedTuple

import pinocchio as pin

from hic.exceptions import InvalidInput, MissingMeshWarning, RobotDescriptionError
from hic.model.physical_checks import find_model_problem
from hic.model.urdf_checks import missing_meshes, urdf_without_meshes, validate_urdf


class UrdfModel(NamedTuple):
    """A URDF file read by :func:`read_urdf`."""

    model: pin.Model
    """The checked Pinocchio model."""
    path: Path
    """The URDF file."""
    visual_model: pin.GeometryModel | None
    """Its visual geometry, without the missing meshes; None if Pinocchio cannot build it."""


def read_urdf(urdf_path: object, check_urdf: object = True, stacklevel: int = 1) -> UrdfModel:
    """Read and check a URDF file (see the module docstring).

    Args:
        urdf_path: Path to the URDF file (str or pathlib.Path).
        check_urdf: Validate the file with yourdfpy first (see
            :meth:`hic.RobotModel.from_urdf` for when not to).
        stacklevel: Where the warnings point: 1 at the caller of this
            function, 2 at its caller's caller.

    Raises:
        RobotDescriptionError: If the file is missing or invalid, or breaks
            a physical check (the message names the link or joint).
        InvalidInput: If ``urdf_path`` is not a path or ``check_urdf`` not a bool.

    Warns:
        MissingMeshWarning: Naming the visual mesh files that are not found.
    """
    if not isinstance(urdf_path, (str, Path)):
        raise InvalidInput("urdf_path", "a path (str or pathlib.Path)", repr(urdf_path))
    path = Path(urdf_path)
    if not path.is_file():
        raise RobotDescriptionError(str(path), "file not found")
    if not isinstance(check_urdf, bool):
        raise InvalidInput("check_urdf", "True or False", repr(check_urdf))
    if check_urdf:
        validate_urdf(path)
    try:
        model = pin.buildModelFromUrdf(str(path))
    except (RuntimeError, ValueError) as err:
        raise RobotDescriptionError(str(path), f"Pinocchio cannot parse it: {err}") from err
    problem = find_model_problem(model)
    if problem is not None:
        raise RobotDescriptionError(str(path), problem.reason)
    return UrdfModel(model, path, load_visual_model(model, path, stacklevel + 1))


def load_visual_model(
    model: pin.Model, path: Path, stacklevel: int = 1
) -> pin.GeometryModel | None:
    """The URDF's visual geometry; missing meshes are left out with a :class:`MissingMeshWarning`.

    ``package://`` paths are searched from the URDF's directory and its two
    parents (a package laid out as ``<package>/urdf/<robot>.urdf``).

    Args:
        model: The Pinocchio model built from ``path``.
        path: The URDF file.
        stacklevel: Where the warnings point: 1 at the caller of this
            function, 2 at its caller's caller.
    """
    package_dirs = [str(directory) for directory in (path.parent, *path.parent.parents[:2])]
    missing = missing_meshes(path, package_dirs)
    try:
        if not missing:
            return pin.buildGeomFromUrdf(
                model, str(path), pin.GeometryType.VISUAL, package_dirs=package_dirs
            )
        warnings.warn(
            f"URDF {str(path)!r}: visual mesh file(s) not found, the robot is shown without "
            f"them: {', '.join(missing)} (searched {', '.join(package_dirs)})",
            MissingMeshWarning,
            stacklevel=stacklevel + 1,
        )
        return pin.buildGeomFromUrdfString(
            model,
            urdf_without_meshes(path, missing),
            pin.GeometryType.VISUAL,
            package_dirs=package_dirs,
        )
    except (RuntimeError, ValueError) as err:  # a mesh Pinocchio cannot read
        warnings.warn(
            f"URDF {str(path)!r}: no visual model ({err})",
            MissingMeshWarning,
            stacklevel=stacklevel + 1,
        )
        return None


__all__ = ["UrdfModel", "load_visual_model", "read_urdf"]
