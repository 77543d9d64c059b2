"""Closing the loop in simulation: plants, the spring environment, sensors, ``simulate``.

Imports :mod:`hic.logs` and below. Every plant implements
:class:`SimulatedPlant` (:mod:`hic.sim.base`): hic's :class:`Plant`
(:mod:`hic.sim.plant`) and ``MujocoPlant`` (the ``mujoco`` extra,
:mod:`hic.sim.mujoco_plant`); :func:`make_plant` builds one by name.
"""

from hic.sim.base import PlantState, SimulatedPlant
from hic.sim.environment import SpringEnvironment
from hic.sim.factory import make_plant
from hic.sim.loop import Tick, simulate
from hic.sim.path_check import PathCheck, check_path
from hic.sim.plant import Plant
from hic.sim.sensing import FaultySensor, IdealSensor, Measurement, Sensor, SensorFaults, bias_along

__all__ = [
    "FaultySensor",
    "IdealSensor",
    "Measurement",
    "PathCheck",
    "Plant",
    "PlantState",
    "Sensor",
    "SensorFaults",
    "SimulatedPlant",
    "SpringEnvironment",
    "Tick",
    "bias_along",
    "check_path",
    "make_plant",
    "simulate",
]
