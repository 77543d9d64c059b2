"""Closing the loop in simulation: plants, the spring environment, sensors, ``simulate``.

Imports :mod:`hic.logs` and below. ``MujocoPlant`` (the ``mujoco`` extra)
is in :mod:`hic.sim.mujoco_plant`.
"""

from hic.sim.environment import SpringEnvironment
from hic.sim.factory import make_plant
from hic.sim.loop import Tick, simulate
from hic.sim.plant import Plant, PlantState
from hic.sim.sensing import FaultySensor, IdealSensor, Measurement, Sensor, SensorFaults, bias_along

__all__ = [
    "FaultySensor",
    "IdealSensor",
    "Measurement",
    "Plant",
    "PlantState",
    "Sensor",
    "SensorFaults",
    "SpringEnvironment",
    "Tick",
    "bias_along",
    "make_plant",
    "simulate",
]
