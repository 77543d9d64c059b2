"""Choosing the simulated plant by name: hic's own or MuJoCo's.

Both implement :class:`~hic.sim.base.SimulatedPlant` (``state``, ``step``,
``control_period``, ``evaluations_per_period``) and close the loop of
:func:`hic.simulate` unchanged.
"""

from __future__ import annotations

import numpy as np

from hic.exceptions import InvalidInput
from hic.model.robot import RobotModel
from hic.sim.base import SimulatedPlant
from hic.sim.environment import SpringEnvironment
from hic.sim.mujoco_plant import MujocoPlant  # imports MuJoCo only when one is built
from hic.sim.plant import Plant

PLANTS = ("hic", "mujoco")
"""Names of the plants :func:`make_plant` builds."""

MUJOCO_SUBSTEPS = 100
"""MuJoCo steps per control period when none are given (``MujocoPlant``'s default)."""


def make_plant(
    name: str,
    robot: RobotModel,
    environment: SpringEnvironment | None,
    q0: np.ndarray,
    *,
    control_period: float,
    substeps: int | None,
    integrator: str = "rk4",
) -> SimulatedPlant:
    """The plant called ``name`` for ``robot`` against ``environment``, starting at ``q0``.

    Args:
        name: ``"hic"`` (:class:`hic.Plant`: Pinocchio's ABA and a spring) or
            ``"mujoco"`` (:class:`hic.sim.mujoco_plant.MujocoPlant`, the
            ``mujoco`` extra).
        robot: The true robot.
        environment: The spring environment, or None.
        q0: Start configuration, shape (nq,).
        control_period: Time a torque is held [s].
        substeps: Integration steps per control period; None for the
            plant's default (hic: its integrator's, :class:`hic.Plant`;
            MuJoCo: 100).
        integrator: hic's integrator, ``"rk4"`` or ``"euler"`` (MuJoCo
            uses its own).

    Raises:
        InvalidInput: On an unknown name (the message lists the plants).
        MissingDependency: For ``"mujoco"`` without MuJoCo installed.
    """
    if name == "hic":
        return Plant(
            robot,
            environment,
            q0,
            control_period=control_period,
            substeps=substeps,
            integrator=integrator,
        )
    if name == "mujoco":
        return MujocoPlant(
            robot,
            environment,
            q0,
            control_period=control_period,
            substeps=MUJOCO_SUBSTEPS if substeps is None else substeps,
        )
    raise InvalidInput("plant", f"one of {list(PLANTS)}", repr(name))


__all__ = ["PLANTS", "make_plant"]
