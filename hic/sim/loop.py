"""Closed-loop simulation: sensor -> controller -> plant, logged at control ticks.

Before the first tick, :func:`simulate` estimates the work of the run and
refuses (:class:`~hic.exceptions.ResourceLimitExceeded`, naming
``duration``) one that would not finish in reasonable time or memory:

* plant substeps in total, ticks × substeps per tick, above
  :data:`MAX_PLANT_SUBSTEPS`;
* a log above :data:`MAX_LOG_BYTES`, ticks × :func:`log_bytes_per_tick`.

``resource_limits=False`` (or a :func:`resource_limits` block, which the
command line's ``--no-resource-limits`` uses) goes past them on purpose. It
also refuses a run that starts outside the joint limits or pressed into the
surface harder than the actuators can hold (``check_start=False`` to start
there on purpose).
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from hic._validation import MAX_FORCE, check_positive, describe, joint_limit_violation
from hic.control.controller import HybridImpedanceController
from hic.control.output import ControlOutput
from hic.control.reference import TaskReference
from hic.exceptions import InvalidInput, InvalidParameter, ResourceLimitExceeded
from hic.logs.log import SimulationLog, check_record_every
from hic.logs.recording import LogRecorder
from hic.sim.plant import (
    MAX_PENETRATION_M,
    Plant,
    PlantState,
    resource_limits,
    resource_limits_enabled,
)
from hic.sim.sensing import IdealSensor, Sensor
from hic.trajectory import Trajectory

MAX_PLANT_SUBSTEPS = 100_000_000
"""Most plant dynamics evaluations (ticks × substeps per tick) a run may take by default.

An evaluation (one ABA, the contact kinematics: an Euler substep, or one of
the four stages of an RK4 step) takes about :data:`SECONDS_PER_SUBSTEP`, so
1e8 are some 10 minutes of wall time; the paper's run is 4.8e4 (3 s at
500 Hz, 4 RK4 steps of 4 stages; 1.5e5 with Euler's 100 substeps). A run
beyond this is nearly always a typo (``--duration 1e12``, ``--control-rate
1e9``), which would otherwise hang with no message.
"""

MAX_LOG_BYTES = 2_000_000_000
"""Largest log a run may build in memory by default [bytes] (2 GB).

Estimated as logged ticks × :func:`log_bytes_per_tick` (the arrays
:class:`LogRecorder` allocates once for the run). At 232 bytes per tick for
the 2-link arm, this is some 8.6 million ticks: 4.8 hours of simulated time
at 500 Hz (2.3 hours for the Panda's pose task, 488 bytes per tick). Beyond
it, ``simulate(..., log_every=N)`` logs one tick in N and ``log_to=PATH``
streams the log to disk (no memory limit then).
"""

SECONDS_PER_SUBSTEP = 6e-6
"""Wall time of one plant substep, for the estimates in messages [s].

Measured: 5.5 µs for the 2-link arm, 7.4 µs for the Panda (free space)."""

LOG_BYTES_PER_TICK_BASE = 16
"""Fixed part of :func:`log_bytes_per_tick`: the three bool columns, rounded up [bytes]."""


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


class RunSize(NamedTuple):
    """The work of a run, as :func:`check_run_size` estimates it."""

    ticks: int
    """Control ticks, over every run counted."""
    substeps: int
    """Plant integration substeps in total."""
    log_bytes: int
    """Memory of the logs [bytes]."""


def log_bytes_per_tick(nq: int, nv: int, k: int, m: int) -> int:
    """Estimated memory of one logged tick [bytes].

    8 bytes per logged float (the float64 columns of :class:`LogRecorder`,
    allocated once; ``normal`` is a view of the constraint rotation's row)
    and :data:`LOG_BYTES_PER_TICK_BASE` for the bool columns. Measured with
    ``tracemalloc`` over whole runs (the growth from 200 to 500 ticks): 209–219
    bytes per tick for the 2-link arm (estimate 232), 471–474 bytes for the
    Panda's pose task (estimate 488); the arrays hold 219 and 475 bytes per
    row.

    Args:
        nq: Configuration size.
        nv: Velocity size.
        k: Translational task size (2 or 3).
        m: Task size.
    """
    # time, q, v, position, x_d, error, R (k × k), force, λ and λ_d, τ and τ
    # before saturation, the true λ and the true force.
    floats = 1 + nq + nv + 3 + k + m + k * k + k + 2 + 2 * nv + 1 + k
    return LOG_BYTES_PER_TICK_BASE + 8 * floats


def _format_seconds(seconds: float) -> str:
    """A wall-time estimate in words, e.g. ``"about 2.5 h"``."""
    for unit, size in (("years", 3.15e7), ("days", 86400.0), ("h", 3600.0), ("min", 60.0)):
        if seconds >= size:
            return f"about {seconds / size:.3g} {unit}"
    return f"about {seconds:.2g} s"


def check_run_size(
    argument: str,
    ticks: int,
    substeps_per_tick: int,
    bytes_per_tick: int,
    *,
    memory_argument: str | None = None,
    override: str = "resource_limits=False",
    detail: str = "",
) -> RunSize:
    """Refuse a run beyond :data:`MAX_PLANT_SUBSTEPS` or :data:`MAX_LOG_BYTES`.

    Pure arithmetic, done before any work, by :func:`simulate` and by the
    command line (which counts every case of a command and names its flags).

    Args:
        argument: Name of the argument (or flag) blamed for too many substeps.
        ticks: Control ticks in total.
        substeps_per_tick: Plant substeps per tick.
        bytes_per_tick: Log memory per tick (:func:`log_bytes_per_tick`).
        memory_argument: Name blamed for too large a log; ``argument`` if None.
        override: How to go past the limits, for the message.
        detail: How ``ticks`` was counted, for the message (e.g.
            ``"3 s at 500 Hz"``).

    Returns:
        The estimate.

    Raises:
        ResourceLimitExceeded: If the run is too large.
    """
    size = RunSize(ticks, ticks * substeps_per_tick, ticks * bytes_per_tick)
    counted = f" ({detail})" if detail else ""
    if size.substeps > MAX_PLANT_SUBSTEPS:
        raise ResourceLimitExceeded(
            argument,
            f"a run of at most {MAX_PLANT_SUBSTEPS:.3g} plant substeps in total "
            f"(hic.sim.loop.MAX_PLANT_SUBSTEPS, "
            f"{_format_seconds(MAX_PLANT_SUBSTEPS * SECONDS_PER_SUBSTEP)}; {override} to go "
            "past it)",
            f"{size.substeps:.3g} substeps = {ticks:.3g} control ticks{counted} × "
            f"{substeps_per_tick:,} substeps per tick, "
            f"{_format_seconds(size.substeps * SECONDS_PER_SUBSTEP)}",
        )
    if size.log_bytes > MAX_LOG_BYTES:
        raise ResourceLimitExceeded(
            memory_argument or argument,
            f"a log of at most {MAX_LOG_BYTES / 1e9:g} GB (hic.sim.loop.MAX_LOG_BYTES; "
            f"{override} to go past it)",
            f"about {size.log_bytes / 1e9:.3g} GB = {ticks:.3g} control ticks{counted} × "
            f"{bytes_per_tick:,} bytes per tick",
        )
    return size


def _check_start_state(controller: HybridImpedanceController, state: PlantState) -> None:
    """Refuse a run that starts outside the joint limits or pressed harder than it can hold."""
    hint = "; pass check_start=False to start there on purpose"
    robot = controller.robot
    q = np.asarray(state.q, dtype=float)
    violation = joint_limit_violation(robot.model, q)
    if violation is not None:
        raise InvalidParameter("plant", f"a start within the joint limits{hint}", violation)
    penetration = float(state.penetration)
    force_normal = float(state.force_normal)
    if penetration <= 0.0 and force_normal <= 0.0:
        return  # free space: the usual start
    inside = (
        f"the end effector starts {penetration * 1e3:.4g} mm inside the surface "
        f"(λ = {force_normal:.4g} N)"
    )
    if not (penetration <= MAX_PENETRATION_M and force_normal <= MAX_FORCE):
        raise InvalidParameter(
            "plant",
            f"a start the spring environment can hold: penetration <= {MAX_PENETRATION_M:g} m "
            f"(hic.sim.plant.MAX_PENETRATION_M) and λ <= {MAX_FORCE:g} N{hint}",
            inside,
        )
    # Holding the start's contact force f0 takes J^T f0; beyond the actuators the
    # spring throws the arm off the surface at t = 0.
    data = robot.model.createData()
    jacobian = pin.computeFrameJacobian(
        robot.model, data, q, robot.frame_id, pin.LOCAL_WORLD_ALIGNED
    )[:3]
    holding = np.abs(jacobian.T @ np.asarray(state.contact_force, dtype=float)[:3])
    limit = controller.effort_limit
    over = np.flatnonzero(holding > limit)
    if over.size:
        index = int(over[0])
        model = robot.model
        names = [str(model.names[j]) for j in range(1, model.njoints) for _ in range(model.nvs[j])]
        raise InvalidParameter(
            "plant",
            "a start in free space, or pressed no harder than the actuators hold "
            f"(|Jᵀ f0| <= the effort limit on every joint){hint}",
            f"{inside}: holding it takes {holding[index]:.4g} N m on joint "
            f"{names[index]!r}, beyond its {limit[index]:.4g} N m",
        )


def simulate(
    controller: HybridImpedanceController,
    plant: Plant,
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
        plant: The plant (the true robot).
        trajectory: Desired motion and force.
        duration: Simulated time [s].
        sensor: Measurement model; ideal if None.
        on_tick: Called with a :class:`Tick` after each control step, before
            the plant integrates (a live viewer, a logger, a stop condition
            raising an exception).
        period_jitter: Relative jitter of the control period: each torque
            is held for T (1 + u), u uniform in [−jitter, jitter], while the
            controller assumes T (a loop that does not keep time) [1].
        seed: Seed of the jitter.
        resource_limits: False to run past :data:`MAX_PLANT_SUBSTEPS` and
            :data:`MAX_LOG_BYTES` on purpose; None follows the enclosing
            :func:`resource_limits` block (on by default).
        check_start: Refuse a plant at t = 0 whose configuration is outside
            the controller's joint limits, or whose end effector is pressed
            into the surface harder than the actuators can hold (the torque
            ``|Jᵀ f0|`` that the start's contact force f0 needs beyond the
            controller's effort limit on a joint), or deeper than
            :data:`hic.sim.plant.MAX_PENETRATION_M`; False starts there on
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
        InvalidInput: If controller and plant disagree on the control period,
            or ``log_every`` or ``log_to`` is not as described above.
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
        substeps = getattr(plant, "substeps", 1)
        substeps = substeps if isinstance(substeps, int) and substeps > 0 else 1
        # An RK4 step is four dynamics evaluations, each the cost of an Euler substep.
        evaluations = substeps * (4 if getattr(plant, "integrator", None) == "rk4" else 1)
        per_tick = log_bytes_per_tick(robot.nq, robot.nv, k, controller.task_dimension)
        check_run_size(
            "duration",
            steps,
            evaluations,
            0 if log_to is not None else -(-per_tick // log_every),
            detail=f"{duration:g} s at {1.0 / period:g} Hz",
        )
    jitter = np.random.default_rng(seed) if period_jitter > 0.0 else None
    state = plant.state
    if check_start and state.time == 0.0:
        _check_start_state(controller, state)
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
            err.partial_log = recorder.log() if len(recorder) else None  # type: ignore[attr-defined]
            if log_to is not None and len(recorder):
                where += f" and written to {str(log_to)!r}"
        except Exception as failure:  # e.g. a full disk: report it, raise the run's error
            err.partial_log = None  # type: ignore[attr-defined]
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
    "simulate",
]
