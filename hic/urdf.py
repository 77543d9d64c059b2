"""URDF checks with yourdfpy, independent of Pinocchio's parser."""

from __future__ import annotations

from pathlib import Path

from hic.exceptions import RobotDescriptionError


def validate_urdf(path: str | Path) -> None:
    """Check a URDF with yourdfpy before Pinocchio parses it.

    Args:
        path: URDF file.

    Raises:
        RobotDescriptionError: If yourdfpy cannot load the file or reports it
            invalid.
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


__all__ = ["validate_urdf"]
