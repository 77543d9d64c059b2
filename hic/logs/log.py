"""The log of a closed-loop run: :class:`SimulationLog`, one row per logged tick.

:class:`hic.LogRecorder` builds it (:func:`hic.simulate` uses one);
:mod:`hic.logs.io` saves and loads it; :func:`hic.compute_metrics`, the plots
and :func:`hic.apps.visualization.export_html` read it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

import numpy as np

from hic.exceptions import InvalidInput


@dataclass(frozen=True)
class SimulationLog:
    """Signals of a closed-loop run, one row per logged control tick.

    A log of every tick has ``record_every == 1``; one of every Nth tick
    (``hic.simulate(..., log_every=N)``, ``LogRecorder(..., every=N)``) keeps
    ticks 0, N, 2N, … and rows ``sample_period = N × control_period`` apart.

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
        saturated: Saturation flags, shape (N,); None when the controller had
            no finite effort limit (no saturation was possible).
        control_period: Control period of the controller [s] (not the rows'
            spacing when ``record_every > 1``: see :attr:`sample_period`).
        force_normal_true: The true λ of the plant [N], shape (N,); None for
            a log of a loop without a simulated plant (the metrics then use
            the measured ``force_normal``).
        force_true: The true contact force, world frame, shape (N, k) [N], or None.
        force_held: Ticks whose force sample was invalid and bridged, shape
            (N,), or None.
        record_every: The log keeps one tick in ``record_every`` (1: every tick).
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
    saturated: np.ndarray | None
    control_period: float
    force_normal_true: np.ndarray | None = None
    force_true: np.ndarray | None = None
    force_held: np.ndarray | None = None
    record_every: int = 1

    @property
    def sample_period(self) -> float:
        """Nominal time between two rows, ``record_every × control_period`` [s]."""
        return self.record_every * self.control_period

    def every(self, n: int) -> SimulationLog:
        """Every ``n``-th row of this log (rows 0, n, 2n, …), as views.

        Args:
            n: Keep one row in ``n``; ``record_every`` of the result is
                ``record_every × n``.

        Raises:
            InvalidInput: ``n``, if it is not an integer >= 1.
        """
        n = check_record_every("n", n)
        if n == 1:
            return self
        rows: dict[str, Any] = {
            name: None if value is None else value[::n]
            for name, value in ((name, getattr(self, name)) for name in ARRAY_FIELDS)
        }
        return dataclasses.replace(self, record_every=self.record_every * n, **rows)


def check_record_every(name: str, value: object) -> int:
    """``value`` as an int >= 1 (not a bool), or :class:`InvalidInput` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or int(value) < 1:
        raise InvalidInput(name, "an integer >= 1 (keep one tick in N)", repr(value))
    return int(value)


ARRAY_FIELDS = tuple(
    field.name
    for field in dataclasses.fields(SimulationLog)
    if field.name not in ("control_period", "record_every")
)
"""The fields of :class:`SimulationLog` that hold one row per tick."""

OPTIONAL_FIELDS = ("saturated", "force_normal_true", "force_true", "force_held")
"""The array fields that may be None."""

__all__ = ["ARRAY_FIELDS", "OPTIONAL_FIELDS", "SimulationLog", "check_record_every"]
