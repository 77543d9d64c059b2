"""The objects of a viewer's scene: the robot, Σ^c, the force arrow, the desired point, the path.

:class:`SceneObjects` creates them once under the scene root and computes,
for one state (q, R of Eq. (5), λ, σ of Eq. (11), x_d), the transform, scale
and visibility of each (a ``_Frame``), which the viewer sends live or puts in
an animation.
"""

from __future__ import annotations

import warnings
from typing import Any

import numpy as np
import numpy.typing as npt
import pinocchio as pin

from hic._validation import as_vector
from hic.apps.visualization._scene import (
    _AXIS_COLORS,
    _FORCE_COLOR,
    _PATH_COLOR,
    _embed,
    _Frame,
    _rotation_y_to,
    _transform,
)
from hic.exceptions import InvalidShape
from hic.model.robot import RobotModel

_COLLAPSED = 1e-6
"""Scale of the force arrow's parts out of contact."""


class SceneObjects:
    """The drawn objects of one robot's scene and their state per frame.

    Args:
        robot: The robot; its ``visual_model`` is drawn (joints as spheres if None).
        vis: The ``meshcat.Visualizer``.
        root: Its node ``hic``, under which the objects are created.
        mg: The ``meshcat.geometry`` module.
        force_scale: Arrow length per contact force [m/N].
        frame_length: Length of the constraint-frame axes [m].
    """

    def __init__(
        self,
        robot: RobotModel,
        vis: Any,
        root: Any,
        mg: Any,
        force_scale: float,
        frame_length: float,
    ) -> None:
        self.robot, self.vis, self.root, self.mg = robot, vis, root, mg
        self.force_scale, self.frame_length = force_scale, frame_length
        self.k = robot.task_axes.translation_dimension
        self.model = robot.model
        self.data = self.model.createData()
        self.visual = robot.visual_model
        self.visual_data: Any = None if self.visual is None else self.visual.createData()
        self.geometry_paths: list[tuple[int, str, np.ndarray]] = []
        self.head_length = 0.3 * frame_length

    def material(self, color: int, opacity: float = 1.0) -> Any:
        """A MeshCat Phong material."""
        return self.mg.MeshPhongMaterial(color=color, opacity=opacity)

    def build(self) -> None:
        """Create the robot and the marker objects (once)."""
        mg, root, length = self.mg, self.root, self.frame_length
        if self.visual is not None:
            from pinocchio.visualize import MeshcatVisualizer

            loader = MeshcatVisualizer(self.model, None, self.visual)
            loader.initViewer(viewer=self.vis)
            loader.loadViewerModel(rootNodeName="hic/robot")
            self.geometry_paths = [
                (index, f"robot/visuals/{geometry.name}", np.asarray(geometry.meshScale, float))
                for index, geometry in enumerate(self.visual.geometryObjects)
            ]
        else:
            warnings.warn(
                f"robot {self.robot.name!r} has no visual model: its joints are drawn as spheres",
                stacklevel=3,
            )
            self.geometry_paths = []
            for joint in range(1, self.model.njoints):
                path = f"robot/joints/{self.model.names[joint]}"
                root[path].set_object(mg.Sphere(length / 5), self.material(0x999999))
        root["robot/end_effector"].set_object(mg.Sphere(length / 20), self.material(0x333333))
        for name, color in zip(("t1", "t2", "n"), _AXIS_COLORS, strict=True):
            shaft = root[f"frame/{name}/shaft"]
            shaft.set_object(mg.Cylinder(length, length / 30), self.material(color))
            shaft.set_transform(_transform(None, (0.0, length / 2, 0.0)))
        self.head_length = 0.3 * length
        root["force/shaft"].set_object(mg.Cylinder(1.0, length / 25), self.material(_FORCE_COLOR))
        head = mg.Cylinder(self.head_length, radiusTop=0.0, radiusBottom=length / 10)
        root["force/head"].set_object(head, self.material(_FORCE_COLOR))
        root["desired"].set_object(mg.Sphere(length / 12), self.material(_PATH_COLOR, 0.8))
        # MeshCat's world axes would read as a second constraint frame: hidden.
        self.vis["/Axes"].set_property("visible", False)

    def compute_frame(
        self,
        q: npt.ArrayLike,
        rotation: npt.ArrayLike | None,
        force: npt.ArrayLike | None,
        in_contact: bool,
        desired: npt.ArrayLike | None,
    ) -> _Frame:
        k, model, data = self.k, self.model, self.data
        frame = _Frame()
        pin.forwardKinematics(model, data, as_vector("q", q, self.robot.nq))
        pin.updateFramePlacement(model, data, self.robot.frame_id)
        end_effector = data.oMf[self.robot.frame_id].translation.copy()
        if self.visual is not None:
            pin.updateGeometryPlacements(model, data, self.visual, self.visual_data)
            for index, path, scale in self.geometry_paths:
                frame.transforms[path] = self.visual_data.oMg[index].homogeneous
                if not np.allclose(scale, 1.0):
                    frame.scales[path] = scale.tolist()
        else:
            for joint in range(1, model.njoints):
                frame.transforms[f"robot/joints/{model.names[joint]}"] = data.oMi[joint].homogeneous
        frame.transforms["robot/end_effector"] = _transform(None, end_effector)
        frame.visible["frame"] = rotation is not None
        if rotation is not None:
            matrix = np.asarray(rotation, dtype=float)
            if matrix.shape == (6, 6) and k == 3:  # ControlOutput.rotation of a pose task
                matrix = matrix[:3, :3]
            if matrix.shape != (k, k) or not np.all(np.isfinite(matrix)):
                raise InvalidShape(
                    "rotation",
                    f"a finite ({k}, {k}) matrix (or (6, 6) for pose)",
                    f"{matrix.shape}",
                )
            rows = [_embed(row) for row in matrix]
            axes = rows if k == 3 else [rows[0], np.array([0.0, 0.0, 1.0]), rows[1]]
            for name, axis in zip(("t1", "t2", "n"), axes, strict=True):
                unit = axis / max(float(np.linalg.norm(axis)), 1e-12)
                frame.transforms[f"frame/{name}"] = _transform(_rotation_y_to(unit), end_effector)
        vector = None if force is None else _embed(as_vector("force", force, k))
        norm = 0.0 if vector is None else float(np.linalg.norm(vector))
        frame.visible["force"] = shown = bool(in_contact) and norm > 1e-9
        if not shown:  # collapsed at the end effector (recordings animate this)
            frame.transforms["force"] = _transform(None, end_effector)
            frame.transforms["force/shaft"] = frame.transforms["force/head"] = np.eye(4)
            frame.scales["force/shaft"] = frame.scales["force/head"] = [_COLLAPSED] * 3
        elif vector is not None:
            length = self.force_scale * norm
            head = min(self.head_length, length)
            shaft = max(length - head, 1e-6)
            frame.transforms["force"] = _transform(_rotation_y_to(vector / norm), end_effector)
            frame.transforms["force/shaft"] = _transform(None, (0.0, shaft / 2, 0.0))
            frame.scales["force/shaft"] = [1.0, shaft, 1.0]
            frame.transforms["force/head"] = _transform(None, (0.0, shaft + head / 2, 0.0))
            frame.scales["force/head"] = [head / self.head_length] * 3
        frame.visible["desired"] = desired is not None
        if desired is not None:
            frame.transforms["desired"] = _transform(None, _embed(as_vector("desired", desired, k)))
        return frame

    def draw_path(self, points: np.ndarray) -> None:
        mg = self.mg
        geometry = mg.PointsGeometry(points.T.astype(np.float32))
        self.root["path"].set_object(mg.Line(geometry, mg.LineBasicMaterial(color=_PATH_COLOR)))


__all__ = ["SceneObjects"]
