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
        force_normal_true: The true λ of the plant [N], shape (N,); None for
            a log of a loop without a simulated plant (the metrics then use
            the measured ``force_normal``).
        force_true: The true contact force, world frame, shape (N, k) [N], or None.
        force_held: Ticks whose force sample was invalid and bridged, shape
            (N,), or None.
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
    force_normal_true: np.ndarray | None = None
    force_true: np.ndarray | None = None
    force_held: np.ndarray | None = None


class LogRecorder:
    """Builds a :class:`SimulationLog` from the steps of any control loop.

    :func:`simulate` uses it; in a hand-written loop (or on hardware) call
    :meth:`append` after each ``controller.compute`` and :meth:`log` at the
    end, then use the log with :func:`hic.compute_metrics`, the plots or
    :func:`hic.visualization.export_html`.

    Args:
        controller: The controller whose steps are recorded (for the task
            sizes, the normal row and the control period).
    """

    _FIELDS = (
        "time",
        "q",
        "v",
        "position",
        "position_desired",
        "error_world",
        "normal",
        "constraint_rotation",
        "force",
        "force_normal",
        "force_desired",
        "in_contact",
        "tau",
        "tau_unsaturated",
        "saturated",
        "force_held",
    )

    def __init__(self, controller: HybridImpedanceController) -> None:
        if not isinstance(controller, HybridImpedanceController):
            raise InvalidInput(
                "controller", "a hic.HybridImpedanceController", type(controller).__name__
            )
        self._k = controller.translation_dimension
        self._normal_row = controller.normal_row
        self._period = controller.control_period
        self._rows: dict[str, list[object]] = {name: [] for name in self._FIELDS}
        self._true: dict[str, list[object]] = {"force_normal_true": [], "force_true": []}

    def __len__(self) -> int:
        return len(self._rows["time"])

    def append(
        self,
        time: float,
        reference: TaskReference,
        output: ControlOutput,
        force: np.ndarray,
        *,
        q: np.ndarray | None = None,
        v: np.ndarray | None = None,
        position: np.ndarray | None = None,
        force_true: np.ndarray | None = None,
        force_normal_true: float | None = None,
    ) -> None:
        """Record one control step.

        Args:
            time: Time of the step [s].
            reference: The reference given to ``compute``.
            output: What ``compute`` returned.
            force: The measured force given to ``compute``, world, shape (k,) [N].
            q: Joint configuration to log; the measured one (``output.dynamics.q``)
                if None (a simulation passes the plant's true state).
            v: Joint velocity to log [rad/s]; the measured one if None.
            position: End-effector position to log, shape (3,) [m]; the
                controller's from the measured q if None.
            force_true: The true contact force, world, shape (k,) or (3,) [N],
                when it is known (a simulation); give it at every step or never.
            force_normal_true: The true λ [N], with ``force_true``.
        """
        k, rows, dynamics = self._k, self._rows, output.dynamics
        rows["time"].append(float(time))
        rows["q"].append(dynamics.q if q is None else q)
        rows["v"].append(dynamics.v if v is None else v)
        rows["position"].append(dynamics.position if position is None else position)
        rows["position_desired"].append(reference.position)
        rows["error_world"].append(output.error_world)
        rows["normal"].append(output.rotation[self._normal_row, :k])
        rows["constraint_rotation"].append(output.rotation[:k, :k])
        rows["force"].append(np.asarray(force, dtype=float)[:k])
        rows["force_normal"].append(output.force_normal)
        rows["force_desired"].append(reference.force_normal)
        rows["in_contact"].append(output.in_contact)
        rows["tau"].append(output.tau)
        rows["tau_unsaturated"].append(output.tau_unsaturated)
        rows["saturated"].append(output.saturated)
        rows["force_held"].append(output.force_held)
        if force_true is not None:
            self._true["force_true"].append(np.asarray(force_true, dtype=float)[:k])
            self._true["force_normal_true"].append(float(force_normal_true or 0.0))

    def log(self) -> SimulationLog:
        """The steps recorded so far, as arrays (one row per step).

        Raises:
            InvalidParameter: If nothing was recorded.
        """
        if not len(self):
            raise InvalidParameter("LogRecorder", "at least one appended step", "none")
        arrays = {name: np.array(values) for name, values in self._rows.items()}
        complete = len(self._true["force_true"]) == len(self)
        return SimulationLog(
            control_period=self._period,
            force_normal_true=np.array(self._true["force_normal_true"]) if complete else None,
            force_true=np.array(self._true["force_true"]) if complete else None,
            **arrays,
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
) -> SimulationLog:
    """Run the loop for ``duration`` seconds and log every control tick.

    Each tick: measure the plant, sample the trajectory, compute the torque,
    hold it on the plant for one control period. If anything raises inside
    the loop (a sensor fault, a callback, Ctrl-C), the log of the ticks
    done so far is attached to the exception as ``err.partial_log`` (a
    :class:`SimulationLog`, or None before the first tick) and the exception
    propagates: nothing is lost.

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
    if isinstance(period_jitter, bool) or not 0.0 <= float(period_jitter) < 1.0:
        raise InvalidParameter("period_jitter", "a fraction in [0, 1)", repr(period_jitter))
    jitter = np.random.default_rng(seed) if period_jitter > 0.0 else None
    recorder = LogRecorder(controller)
    state = plant.state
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
        err.partial_log = recorder.log() if len(recorder) else None  # type: ignore[attr-defined]
        if hasattr(err, "add_note"):
            err.add_note(
                f"hic.simulate: stopped after {len(recorder)} ticks; the log so far is "
                "attached as err.partial_log"
            )
        raise
    return recorder.log()


__all__ = ["LogRecorder", "SimulationLog", "Tick", "TickCallback", "simulate"]
