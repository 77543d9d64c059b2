"""Recorded runs in the viewer: the rows of a log drawn as frames, and a run as an animation."""

from __future__ import annotations

from typing import Any

import numpy as np

from hic._validation import check_positive
from hic.apps.visualization._scene import _frame_indices
from hic.apps.visualization._scene_objects import SceneObjects
from hic.exceptions import InvalidInput, InvalidShape
from hic.sim.loop import SimulationLog


def log_frame_indices(log: SimulationLog, nq: int, fps: float) -> np.ndarray:
    """The rows of ``log`` drawn at ``fps`` frames per simulated second [Hz].

    Raises:
        InvalidInput: If ``log`` is not a :class:`~hic.sim.loop.SimulationLog`
            or ``fps`` is not > 0.
        InvalidShape: If its ``q`` is not of shape (N, nq), N ≥ 1.
    """
    if not isinstance(log, SimulationLog):
        raise InvalidInput("log", "a hic.SimulationLog", type(log).__name__)
    if log.q.ndim != 2 or log.q.shape[1] != nq or len(log.time) == 0:
        raise InvalidShape("log.q", f"shape (N, {nq}), N >= 1", f"{log.q.shape}")
    return _frame_indices(np.asarray(log.time, dtype=float), check_positive("fps", fps))


def log_state(log: SimulationLog, index: int) -> dict[str, Any]:
    """Row ``index`` of ``log`` as the keyword arguments of ``Viewer.display``."""
    return {
        "q": log.q[index],
        "rotation": log.constraint_rotation[index],
        "force": log.force[index],
        "in_contact": bool(log.in_contact[index]),
        "desired": log.position_desired[index],
    }


def build_animation(
    animation_module: Any,
    objects: SceneObjects,
    log: SimulationLog,
    indices: np.ndarray,
    fps: float,
) -> Any:
    """The rows ``indices`` of ``log`` as a MeshCat animation, one frame each.

    Args:
        animation_module: The ``meshcat.animation`` module.
        objects: The scene's objects (their states per row).
        log: The run.
        indices: Rows of ``log``, from :func:`log_frame_indices`.
        fps: Animation frames per second [Hz].

    Returns:
        The ``meshcat.animation.Animation``.
    """
    animation = animation_module.Animation(default_framerate=fps)
    for number, index in enumerate(indices):
        state = objects.compute_frame(**log_state(log, index))
        with animation.at_frame(objects.root, number) as target:
            for path, matrix in state.transforms.items():
                target[path].set_transform(matrix)
            for path, scale in state.scales.items():
                target[path].set_property("scale", "vector3", scale)
            for path, flag in state.visible.items():
                if path != "force":  # see Viewer.record
                    target[path].set_property("visible", "boolean", flag)
    return animation


__all__ = ["build_animation", "log_frame_indices", "log_state"]
