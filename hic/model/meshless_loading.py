"""Loading example-robot-data arms without their meshes: the kinematic model now, visuals later.

``example_robot_data.load(name)`` builds the model, the collision and the
visual geometry, loading every mesh: 0.5 s for the Panda, paid by every
``hic run`` although only a viewer needs the meshes. For a robot whose
loader is example-robot-data's plain :class:`RobotLoader` (a URDF, an
optional SRDF, nothing overridden), :func:`load_example_robot_data` does
what that loader does for the model (``buildModelFromUrdf``, then
``readParamsFromSrdf`` for the armature and the reference posture) and
defers the visual geometry to the first read of
:attr:`hic.RobotModel.visual_model`. Any other loader runs as
example-robot-data runs it. ``tests/test_robots_loading.py`` checks that
both routes give the same model.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from os.path import join
from typing import Any

import numpy as np
import pinocchio as pin


@dataclass(frozen=True)
class LoadedRobot:
    """A robot of example-robot-data: its model, reference posture, URDF and lazy visuals.

    Attributes:
        model: The kinematic and dynamic model.
        q0: The reference configuration (the SRDF's, or neutral), shape (nq,).
        urdf: Path of the URDF, or None.
        visual_model: A function building the visual geometry of ``model``.
    """

    model: pin.Model
    q0: np.ndarray
    urdf: str | None
    visual_model: Callable[[], pin.GeometryModel | None]

    def reduced(self, locked_joints: tuple[str, ...]) -> LoadedRobot:
        """The robot with ``locked_joints`` fixed at ``q0`` (Pinocchio's buildReducedModel)."""
        ids = [self.model.getJointId(joint) for joint in locked_joints]
        full_model, q0, visual = self.model, self.q0, self.visual_model
        model = pin.buildReducedModel(full_model, ids, q0)

        def reduced_visual() -> pin.GeometryModel | None:
            geometry = visual()
            if geometry is None:
                return None
            return pin.buildReducedModel(full_model, geometry, ids, q0)[1]

        return LoadedRobot(model, pin.neutral(model), self.urdf, reduced_visual)


def load_example_robot_data(name: str) -> LoadedRobot:
    """Load ``name`` from example-robot-data, its meshes deferred where the loader allows."""
    from example_robot_data import robots_loader as erd

    loader: Any = erd.ROBOTS.get(name)
    if (
        loader is None
        or loader.__init__ is not erd.RobotLoader.__init__
        or not loader.urdf_filename
        or loader.sdf_filename
        or loader.free_flyer
    ):
        wrapper = erd.load(name)
        geometry = wrapper.visual_model
        return LoadedRobot(
            wrapper.model, wrapper.q0, getattr(wrapper, "urdf", None), lambda: geometry
        )
    relative = join(loader.path, loader.urdf_subpath, loader.urdf_filename)
    model_path = loader.model_path or erd.getModelPath(relative)
    urdf = join(model_path, relative)
    model = pin.buildModelFromUrdf(urdf)
    if loader.srdf_filename:
        srdf = join(model_path, loader.path, loader.srdf_subpath, loader.srdf_filename)
        q0 = erd.readParamsFromSrdf(
            model, srdf, False, loader.has_rotor_parameters, loader.ref_posture
        )
    else:
        q0 = pin.neutral(model)
    package_dirs = [join(model_path, "../..")]

    def visual_model() -> pin.GeometryModel:
        return pin.buildGeomFromUrdf(
            model, urdf, pin.GeometryType.VISUAL, package_dirs=package_dirs
        )

    root = erd.getModelPath(loader.path)
    return LoadedRobot(model, q0, join(root, relative), visual_model)


__all__ = ["LoadedRobot", "load_example_robot_data"]
