"""Closed-loop simulation: sensor -> controller -> plant, logged at control ticks.

:func:`simulate` runs any :class:`~hic.sim.base.SimulatedPlant`
(:class:`hic.Plant`, :class:`~hic.sim.mujoco_plant.MujocoPlant`, one's own).
Before the first tick it estimates the work of the run and refuses
(:class:`~hic.exceptions.ResourceLimitExceeded`, naming ``duration``) one that
would not finish in reasonable time or memory (:mod:`hic.sim.resource_limits`):

* plant dynamics evaluations in total, ticks ×
  :attr:`~hic.sim.base.SimulatedPlant.evaluations_per_period`, above
  :data:`MAX_PLANT_SUBSTEPS`;
* a log above :data:`MAX_LOG_BYTES`, ticks × :func:`log_bytes_per_tick`.

``resource_limits=False`` (or a :func:`resource_limits` block, which the
command line's ``--no-resource-limits`` uses) goes past them on purpose. It
also refuses a run that starts outside the joint limits or pressed into the
surface harder than the actuators can hold
(:func:`hic.sim.bounds.check_closed_loop_start`; ``check_start=False`` to
start there on purpose).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from hic._validation import check_positive, describe
from hic.control.controller import HybridImpedanceController
from hic.control.output import ControlOutput
from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput, InvalidParameter
from hic.logs.log import SimulationLog, check_record_every
from hic.logs.recording import LogRecorder
from hic.sim.base import PlantState, SimulatedPlant
from hic.sim.bounds import check_closed_loop_start
from hic.sim.resource_limits import (
    LOG_BYTES_PER_TICK_BASE,
    MAX_LOG_BYTES,
    MAX_PLANT_SUBSTEPS,
    SECONDS_PER_SUBSTEP,
    RunSize,
    check_run_size,
    log_bytes_per_tick,
    resource_limits,
    resource_limits_enabled,
)
from hic.sim.sensing import IdealSensor, Sensor
from hic.trajectory import Trajectory

_PARTIAL_LOG = "partial_log"
"""The attribute of an exception raised inside the loop that holds the log so far."""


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


def simulate(
    controller: HybridImpedanceController,
    plant: SimulatedPlant,
    trajectory: Trajectory,
    duration: float,
    sensor: Sensor | None = None,
    on_tick: TickCallback | None = None,
    *,
    period_jitter: float = 0.0,
    seed: int = 0,
    resource_limits: bool | None = None,
    check_start: bool = True,
    log_every: int = 1,
    log_to: str | os.PathLike[str] | None = None,
) -> SimulationLog:
    """Run the loop for ``duration`` seconds and log its control ticks.

    Each tick: measure the plant, sample the trajectory, compute the torque,
    hold it on the plant for one control period. If anything raises inside
    the loop (a sensor fault, a callback, Ctrl-C), the log of the ticks
    done so far is attached to the exception as ``err.partial_log`` (a
    :class:`SimulationLog`, or None before the first tick) and the exception
    propagates: nothing is lost. With ``log_to``, the file of the ticks done
    is written then too.

    The log is allocated once for the run (:class:`LogRecorder`), about
    :func:`log_bytes_per_tick` per logged tick; for long runs, ``log_every``
    keeps one tick in N and ``log_to`` streams the log to disk, holding
    :data:`hic.logs.stream.CHUNK_ROWS` rows in memory.

    Args:
        controller: The controller (its model is the nominal one).
        plant: The plant (the true robot): :class:`hic.Plant`,
            :class:`~hic.sim.mujoco_plant.MujocoPlant` or any
            :class:`~hic.sim.base.SimulatedPlant`.
        trajectory: Desired motion and force.
        duration: Simulated time [s].
        sensor: Measurement model; ideal if None.
        on_tick: Called with a :class:`Tick` after each control step, before
            the plant integrates (a live viewer, a logger, a stop condition
            raising an exception).
        period_jitter: Relative jitter of the control period: each torque
            is held for T (1 + u), u uniform in [−jitter, jitter], while the
            controller assumes T (a loop that does not keep time) [1]; passed
            to the plant as ``step(tau, duration=T (1 + u))``.
        seed: Seed of the jitter.
        resource_limits: False to run past :data:`MAX_PLANT_SUBSTEPS` and
            :data:`MAX_LOG_BYTES` on purpose; None follows the enclosing
            :func:`resource_limits` block (on by default).
        check_start: Refuse a plant at t = 0 whose configuration is outside
            the controller's joint limits, or whose end effector is pressed
            into the surface harder than the actuators can hold (the torque
            ``|Jᵀ f0|`` that the start's contact force f0 needs beyond the
            controller's effort limit on a joint), or deeper than
            :data:`hic.sim.bounds.MAX_PENETRATION_M`; False starts there on
            purpose. A start in free space, or resting on the surface with a
            force the arm holds, passes. A plant already past t = 0 (a run
            continued) is not checked.
        log_every: Log ticks 0, N, 2N, … only (the log's ``record_every``;
            :func:`hic.compute_metrics` then sees the run at that period).
        log_to: Stream the log to this ``.npz`` file as the run goes (written
            atomically at the end, or when the run raises); the log returned
            (and ``err.partial_log``) is then mapped from the file
            (:func:`hic.load_log` with ``mmap=True``). The log-memory limit
            does not apply.

    Returns:
        The log.

    Raises:
        InvalidInput: If ``plant`` is not a :class:`~hic.sim.base.SimulatedPlant`,
            controller and plant disagree on the control period, or
            ``log_every`` or ``log_to`` is not as described above.
        ResourceLimitExceeded: ``duration``, if the run is too large; raised
            before the first tick.
        InvalidParameter: ``plant``, on a start outside the joint limits or
            pressed harder than the arm holds (the message names the depth).
        PlantDiverged: If the plant leaves its physical bounds (a wall too
            stiff for its substeps); ``err.partial_log`` holds the run so far.
    """
    check_positive("duration", duration)
    if not isinstance(check_start, bool):
        raise InvalidInput("check_start", "True or False", describe(check_start))
    if not isinstance(plant, SimulatedPlant):
        raise InvalidInput(
            "plant",
            "a hic.sim.SimulatedPlant (hic.Plant, hic.MujocoPlant or a subclass of one's own)",
            type(plant).__name__,
        )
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
    if isinstance(period_jitter, bool) or not 0.0 <= float(period_jitter) < 1.0:
        raise InvalidParameter("period_jitter", "a fraction in [0, 1)", repr(period_jitter))
    log_every = check_record_every("log_every", log_every)
    rows = -(-steps // log_every)
    if resource_limits_enabled(resource_limits):
        robot = controller.robot
        per_tick = log_bytes_per_tick(robot.nq, robot.nv, k, controller.task_dimension)
        check_run_size(
            "duration",
            steps,
            plant.evaluations_per_period,
            0 if log_to is not None else -(-per_tick // log_every),
            detail=f"{duration:g} s at {1.0 / period:g} Hz",
        )
    jitter = np.random.default_rng(seed) if period_jitter > 0.0 else None
    state = plant.state
    if check_start and state.time == 0.0:
        check_closed_loop_start(controller, state)
    recorder = LogRecorder(controller, every=log_every, capacity=rows, stream_to=_log_path(log_to))
    try:
        for index in range(steps):
            measurement = sensor.measure(state)
            reference = trajectory.sample(state.time)
            output = controller.compute(measurement.q, measurement.v, measurement.force, reference)
            recorder.append(
                state.time,
                reference,
                output,
                measurement.force,
                q=state.q,
                v=state.v,
                position=state.position,
                force_true=state.contact_force,
                force_normal_true=state.force_normal,
            )
            if on_tick is not None:
                on_tick(Tick(index, state, reference, output, measurement.force))
            if jitter is None:
                state = plant.step(output.tau)
            else:
                held = period * (1.0 + period_jitter * jitter.uniform(-1.0, 1.0))
                state = plant.step(output.tau, duration=held)
    except BaseException as err:
        where = "attached as err.partial_log"
        try:
            setattr(err, _PARTIAL_LOG, recorder.log() if len(recorder) else None)
            if log_to is not None and len(recorder):
                where += f" and written to {str(log_to)!r}"
        except Exception as failure:  # e.g. a full disk: report it, raise the run's error
            setattr(err, _PARTIAL_LOG, None)
            where = f"not saved ({type(failure).__name__}: {failure})"
        finally:
            recorder.discard()  # the parts of a streamed log that was not written
        if hasattr(err, "add_note"):
            err.add_note(
                f"hic.simulate: stopped after {recorder.ticks} ticks; the log so far is {where}"
            )
        raise
    return recorder.log()


def _log_path(log_to: object) -> str | os.PathLike[str] | None:
    """``log_to``, checked to be None or a path ending in ``.npz``."""
    if log_to is None:
        return None
    if not isinstance(log_to, (str, os.PathLike)) or not os.fspath(log_to).lower().endswith(".npz"):
        raise InvalidInput("log_to", "a file path ending in .npz, or None", describe(log_to))
    return log_to


__all__ = [
    "LOG_BYTES_PER_TICK_BASE",
    "MAX_LOG_BYTES",
    "MAX_PLANT_SUBSTEPS",
    "SECONDS_PER_SUBSTEP",
    "LogRecorder",
    "RunSize",
    "SimulationLog",
    "Tick",
    "TickCallback",
    "check_run_size",
    "log_bytes_per_tick",
    "resource_limits",
    "resource_limits_enabled",
    "simulate",
]
