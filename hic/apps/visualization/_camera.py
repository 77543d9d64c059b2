"""The viewer's camera: where it looks from, and how the MeshCat scene is moved to aim it."""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from hic.apps.visualization._scene import _transform, frame_scene, surface_points_near
from hic.model.surfaces import Surface


def aim_camera(vis: Any, target: np.ndarray, position: np.ndarray) -> None:
    """Aim MeshCat's camera from ``position`` at ``target`` (world frame, shape (3,) [m]).

    MeshCat's viewer (0.3.2) always aims its camera at the origin of the
    three.js scene: a transform of ``/Cameras/default`` moves the point the
    mouse orbits but not the one the camera faces (meshcat-python issue 133).
    So the drawn world is moved instead: the ``/meshcat`` tree (the robot and
    everything drawn through ``Viewer.meshcat``), the grid and the axes are
    translated by −``target``, and the camera is placed at ``position`` −
    ``target``.
    """
    offset = position - target
    shift = _transform(None, -target)
    for node in (vis, vis["/Grid"], vis["/Axes"]):
        node.set_transform(shift)
    # The camera lives in MeshCat's y-up frame: world (x, y, z) is (x, z, -y) there.
    vis["/Cameras/default/rotated/<object>"].set_property(
        "position", [float(offset[0]), float(offset[2]), float(-offset[1])]
    )


def frame_view(
    model: Any,
    data: Any,
    path: np.ndarray | None,
    surface: Surface | None,
    planar: bool,
) -> tuple[np.ndarray, float, np.ndarray]:
    """Centre, radius [m] and camera position framing the robot, the path and the surface.

    The robot is taken at the configuration of ``data`` (every frame of the
    model, so tools and fingers count), the path if one is shown, and the
    point of the surface nearest to them.
    """
    pin.updateFramePlacements(model, data)  # at the configuration last drawn
    points = [np.asarray(placement.translation) for placement in data.oMi]
    points.extend(np.asarray(placement.translation) for placement in data.oMf)
    if path is not None:
        points.extend(path)
    cloud = np.array(points)
    view = np.array([0.0, -0.35, 1.0]) if planar else np.array([1.0, -1.3, 0.8])
    if surface is not None:
        center, radius, _ = frame_scene(cloud, view)
        cloud = np.vstack([cloud, surface_points_near(surface, center, radius)])
    return frame_scene(cloud, view)


__all__ = ["aim_camera", "frame_view"]
