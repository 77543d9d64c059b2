"""Closed-loop simulation: sensor -> controller -> plant, logged at control ticks."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hic._validation import check_positive
from hic.controller import ControlOutput, HybridImpedanceController
from hic.exceptions import InvalidInput, InvalidParameter
from hic.plant import Plant, PlantState
from hic.reference import TaskReference
from hic.sensing import IdealSensor, Sensor
from hic.trajectory import Trajectory


@dataclass(frozen=True)
class Tick:
    """What :func:`simulate` passes to its ``on_tick`` callback at each control tick.

    Attributes:
        index: Tick number, from 0.
        state: Plant state at the tick (before the torque is applied).
        reference: The reference sampled at ``state.time``.
        output: The controller's output for this tick.
        force: The measured contact force given to the controller, world
            frame, shape (k,) [N].
    """

    index: int
    state: PlantState
    reference: TaskReference
    output: ControlOutput
    force: np.ndarray


TickCallback = Callable[[Tick], None]
"""Signature of ``simulate``'s ``on_tick`` callback (e.g. a live viewer)."""


@dataclass(frozen=True)
class SimulationLog:
    """Signals of a closed-loop run, one row per control tick.

    Attributes:
        time: Tick times, shape (N,) [s].
        q: Joint configurations, shape (N, nq).
        v: Joint velocities, shape (N, nv) [rad/s].
        position: End-effector position, shape (N, 3) [m].
        position_desired: Desired position, shape (N, k) [m].
        error_world: Task error x_d − x, shape (N, m).
        normal: Constraint-frame normal row n̂ in the world (k components), shape (N, k).
        constraint_rotation: R of Eq. (5) from Σ^0 to Σ^c (rows t̂1, t̂2, n̂;
            or t̂, n̂ for planar tasks), shape (N, k, k).
        force: Measured contact force given to the controller, world frame,
            shape (N, k) [N].
        force_normal: Measured λ [N], shape (N,).
        force_desired: λ_d [N], shape (N,).
        in_contact: σ(λ), shape (N,).
        tau: Applied joint torque, shape (N, nv) [N m].
        tau_unsaturated: Commanded torque before saturation, shape (N, nv) [N m].
        saturated: Saturation flags, shape (N,).
        control_period: Control period [s].
    """

    time: np.ndarray
    q: np.ndarray
    v: np.ndarray
    position: np.ndarray
    position_desired: np.ndarray
    error_world: np.ndarray
    normal: np.ndarray
    constraint_rotation: np.ndarray
    force: np.ndarray
    force_normal: np.ndarray
    force_desired: np.ndarray
    in_contact: np.ndarray
    tau: np.ndarray
    tau_unsaturated: np.ndarray
    saturated: np.ndarray
    control_period: float


def simulate(
    controller: HybridImpedanceController,
    plant: Plant,
    trajectory: Trajectory,
    duration: float,
    sensor: Sensor | None = None,
    on_tick: TickCallback | None = None,
) -> SimulationLog:
    """Run the loop for ``duration`` seconds and log every control tick.

    Each tick: measure the plant, sample the trajectory, compute the torque,
    hold it on the plant for one control period.

    Args:
        controller: The controller (its model is the nominal one).
        plant: The plant (the true robot).
        trajectory: Desired motion and force.
        duration: Simulated time [s].
        sensor: Measurement model; ideal if None.
        on_tick: Called with a :class:`Tick` after each control step, before
            the plant integrates (a live viewer, a logger, a stop condition
            raising an exception).

    Returns:
        The log.

    Raises:
        InvalidInput: If controller and plant disagree on the control period.
    """
    check_positive("duration", duration)
    period = controller.control_period
    if not np.isclose(period, plant.control_period):
        raise InvalidInput(
            "plant.control_period", f"{period} s like the controller", f"{plant.control_period}"
        )
    k = controller.translation_dimension
    sensor = sensor or IdealSensor(force_dimension=k)
    steps = round(duration / period)
    if steps < 1:
        raise InvalidParameter(
            "duration", f"at least one control period ({period} s)", f"{duration}"
        )
    robot = controller.robot
    m, nq, nv = controller.task_dimension, robot.nq, robot.nv
    log = {
        "time": np.empty(steps),
        "q": np.empty((steps, nq)),
        "v": np.empty((steps, nv)),
        "position": np.empty((steps, 3)),
        "position_desired": np.empty((steps, k)),
        "error_world": np.empty((steps, m)),
        "normal": np.empty((steps, k)),
        "constraint_rotation": np.empty((steps, k, k)),
        "force": np.empty((steps, k)),
        "force_normal": np.empty(steps),
        "force_desired": np.empty(steps),
        "in_contact": np.empty(steps, dtype=bool),
        "tau": np.empty((steps, nv)),
        "tau_unsaturated": np.empty((steps, nv)),
        "saturated": np.empty(steps, dtype=bool),
    }
    state = plant.state
    for index in range(steps):
        measurement = sensor.measure(state)
        reference = trajectory.sample(state.time)
        output = controller.compute(measurement.q, measurement.v, measurement.force, reference)
        log["time"][index] = state.time
        log["q"][index] = state.q
        log["v"][index] = state.v
        log["position"][index] = state.position
        log["position_desired"][index] = reference.position
        log["error_world"][index] = output.error_world
        log["normal"][index] = output.rotation[controller.normal_row, :k]
        log["constraint_rotation"][index] = output.rotation[:k, :k]
        log["force"][index] = measurement.force
        log["force_normal"][index] = output.force_normal
        log["force_desired"][index] = reference.force_normal
        log["in_contact"][index] = output.in_contact
        log["tau"][index] = output.tau
        log["tau_unsaturated"][index] = output.tau_unsaturated
        log["saturated"][index] = output.saturated
        if on_tick is not None:
            on_tick(Tick(index, state, reference, output, measurement.force))
        state = plant.step(output.tau)
    return SimulationLog(control_period=period, **log)


__all__ = ["SimulationLog", "Tick", "TickCallback", "simulate"]
