"""Sensing: what the controller measures of the plant.

A sensor turns a :class:`~hic.sim.base.PlantState` into a :class:`Measurement`.
:class:`IdealSensor` reads the state exactly; :class:`FaultySensor` adds the
faults of real sensors, each seeded and deterministic (:class:`SensorFaults`):
force noise, bias, delay, dropouts and quantisation, encoder noise and
quantisation, and velocity noise.
"""

from __future__ import annotations

import abc
import math
from collections import deque
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from hic._validation import check_count, check_non_negative, check_positive
from hic.exceptions import InvalidInput, InvalidParameter
from hic.sim.base import PlantState


@dataclass(frozen=True)
class Measurement:
    """Measured joint state and contact force.

    Attributes:
        q: Joint configuration, shape (nq,).
        v: Joint velocity, shape (nv,) [rad/s].
        force: Contact force on the environment, world frame, shape (k,) [N];
            NaN during a NaN dropout.
    """

    q: np.ndarray
    v: np.ndarray
    force: np.ndarray


class Sensor(abc.ABC):
    """Maps the plant state to a measurement.

    Args:
        force_dimension: k, the number of force components the controller
            expects (2 for planar tasks, else 3).
    """

    def __init__(self, force_dimension: int = 3) -> None:
        self.force_dimension = check_count("force_dimension", force_dimension, minimum=2)
        if self.force_dimension > 3:
            raise InvalidInput("force_dimension", "2 or 3", repr(force_dimension))

    @abc.abstractmethod
    def measure(self, state: PlantState) -> Measurement:
        """Measure the plant at a control tick."""

    def reset(self) -> None:  # noqa: B027
        """Reset any internal state (noise generators, filters)."""


class IdealSensor(Sensor):
    """Exact joint encoders and force sensor."""

    def measure(self, state: PlantState) -> Measurement:
        """Return the state unchanged (force cut to ``force_dimension``)."""
        return Measurement(
            q=state.q, v=state.v, force=state.contact_force[: self.force_dimension].copy()
        )


@dataclass(frozen=True)
class SensorFaults:
    """The faults of a :class:`FaultySensor`; the defaults add none.

    Attributes:
        force_noise: σ of additive white Gaussian noise on each force axis [N].
        force_bias: Constant bias added to the force, world frame [N]: one
            value for every axis, or one per axis (k values).
        force_delay_ticks: The force arrives this many control ticks late.
        force_quantum: Resolution of the force reading [N]; 0: continuous.
        dropout_rate_hz: Mean number of force dropouts per second (Poisson).
        dropout_duration_s: Length of each dropout [s]; during it the
            sensor repeats its last sample, or gives NaN (``dropout_nan``).
        dropout_windows_s: Dropouts at fixed times, ``((start, duration), ...)`` [s].
        dropout_nan: NaN samples during a dropout instead of held values.
        position_noise: σ of white noise on each joint angle [rad].
        position_quantum: Encoder resolution [rad]; 0: continuous.
        velocity_noise: σ of white noise on each joint velocity [rad/s].
        seed: Seed of the noise and dropout generator (deterministic runs).
    """

    force_noise: float = 0.0
    force_bias: float | tuple[float, ...] = 0.0
    force_delay_ticks: int = 0
    force_quantum: float = 0.0
    dropout_rate_hz: float = 0.0
    dropout_duration_s: float = 0.0
    dropout_windows_s: tuple[tuple[float, float], ...] = field(default=())
    dropout_nan: bool = False
    position_noise: float = 0.0
    position_quantum: float = 0.0
    velocity_noise: float = 0.0
    seed: int = 0

    def __post_init__(self) -> None:
        for name in (
            "force_noise",
            "force_quantum",
            "dropout_rate_hz",
            "dropout_duration_s",
            "position_noise",
            "position_quantum",
            "velocity_noise",
        ):
            object.__setattr__(self, name, check_non_negative(name, getattr(self, name)))
        bias = self.force_bias
        if isinstance(bias, (bool, str)):
            raise InvalidParameter(
                "force_bias", "a number or a sequence of numbers [N]", repr(bias)
            )
        try:
            array = np.asarray(bias, dtype=float)
        except (TypeError, ValueError) as err:
            raise InvalidParameter(
                "force_bias", "a number or a sequence of numbers [N]", repr(bias)
            ) from err
        if array.ndim > 1 or not np.isfinite(array).all() or (array.ndim == 1 and array.size > 3):
            raise InvalidParameter(
                "force_bias", "a finite number or up to 3 numbers [N]", repr(bias)
            )
        object.__setattr__(
            self, "force_bias", float(array) if array.ndim == 0 else tuple(array.tolist())
        )
        object.__setattr__(
            self,
            "force_delay_ticks",
            check_count("force_delay_ticks", self.force_delay_ticks, minimum=0),
        )
        windows = []
        for window in self.dropout_windows_s:
            try:
                start, duration = (float(x) for x in window)
            except (TypeError, ValueError) as err:
                raise InvalidParameter(
                    "dropout_windows_s", "pairs (start, duration) [s]", repr(window)
                ) from err
            if not (math.isfinite(start) and math.isfinite(duration)) or duration < 0.0:
                raise InvalidParameter(
                    "dropout_windows_s", "finite (start, duration >= 0) [s]", repr(window)
                )
            windows.append((start, duration))
        object.__setattr__(self, "dropout_windows_s", tuple(windows))
        if not isinstance(self.dropout_nan, bool):
            raise InvalidParameter("dropout_nan", "True or False", repr(self.dropout_nan))
        if isinstance(self.seed, bool) or not isinstance(self.seed, int) or self.seed < 0:
            raise InvalidParameter("seed", "an integer >= 0", repr(self.seed))


class FaultySensor(Sensor):
    """A sensor with the faults of :class:`SensorFaults`, seeded and deterministic.

    Faults apply in the order a real chain would: the true force is delayed,
    biased, made noisy and quantised; during a dropout the reading is held
    (or NaN). Joint angles get noise then quantisation; velocities noise.
    :meth:`reset` restarts the generator, so two runs give the same samples.

    Args:
        faults: The faults.
        force_dimension: k (2 for planar tasks, else 3).
        control_period: Time between measurements [s] (for dropouts).
    """

    def __init__(
        self, faults: SensorFaults, force_dimension: int = 3, control_period: float = 1.0 / 500.0
    ) -> None:
        super().__init__(force_dimension)
        if not isinstance(faults, SensorFaults):
            raise InvalidInput("faults", "a hic.sim.SensorFaults", type(faults).__name__)
        if isinstance(faults.force_bias, tuple) and len(faults.force_bias) != force_dimension:
            raise InvalidParameter(
                "force_bias",
                f"one value or {force_dimension} values (the force dimension k)",
                repr(faults.force_bias),
            )
        self.faults = faults
        self.control_period = check_positive("control_period", control_period)
        self._bias = np.broadcast_to(
            np.asarray(faults.force_bias, dtype=float), (force_dimension,)
        ).copy()
        self.reset()

    def reset(self) -> None:
        """Restart the noise generator, the delay line and the dropouts."""
        self._rng = np.random.default_rng(self.faults.seed)
        self._history: deque[np.ndarray] = deque(maxlen=self.faults.force_delay_ticks + 1)
        self._last: np.ndarray | None = None
        self._dropout_until = -math.inf

    def _in_dropout(self, time: float) -> bool:
        faults = self.faults
        if faults.dropout_rate_hz > 0.0 and time >= self._dropout_until:
            if self._rng.random() < faults.dropout_rate_hz * self.control_period:
                self._dropout_until = time + faults.dropout_duration_s
        if time < self._dropout_until:
            return True
        return any(start <= time < start + length for start, length in faults.dropout_windows_s)

    def measure(self, state: PlantState) -> Measurement:
        """One faulty measurement of ``state``."""
        faults, rng, k = self.faults, self._rng, self.force_dimension
        self._history.append(state.contact_force[:k].copy())
        force = self._history[0] + self._bias
        if faults.force_noise > 0.0:
            force = force + rng.normal(0.0, faults.force_noise, k)
        if faults.force_quantum > 0.0:
            force = np.round(force / faults.force_quantum) * faults.force_quantum
        if self._in_dropout(state.time):
            if faults.dropout_nan or self._last is None:
                force = np.full(k, np.nan)
            else:
                force = self._last.copy()
        else:
            self._last = force
        q = state.q
        if faults.position_noise > 0.0:
            q = q + rng.normal(0.0, faults.position_noise, q.shape)
        if faults.position_quantum > 0.0:
            q = np.round(q / faults.position_quantum) * faults.position_quantum
        v = state.v
        if faults.velocity_noise > 0.0:
            v = v + rng.normal(0.0, faults.velocity_noise, v.shape)
        return Measurement(q=q, v=v, force=force)


def bias_along(normal: npt.ArrayLike, magnitude: float, force_dimension: int) -> tuple[float, ...]:
    """A bias vector of ``magnitude`` [N] along the unit ``normal`` (first k components)."""
    direction = np.asarray(normal, dtype=float)[:force_dimension]
    return tuple(float(x) for x in magnitude * direction / np.linalg.norm(direction))


__all__ = ["FaultySensor", "IdealSensor", "Measurement", "Sensor", "SensorFaults", "bias_along"]
