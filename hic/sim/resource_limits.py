"""hic's resource limits: runs refused before they start because they would not finish.

A typo (``--duration 1e12``, ``--substeps 1000000000``) would otherwise hang
with no message. Three limits, each refused with
:class:`~hic.exceptions.ResourceLimitExceeded` naming the argument:

* a :class:`hic.Plant` of more than :data:`MAX_SUBSTEPS_PER_PERIOD`
  substeps per control period (``substeps``);
* a :func:`hic.simulate` run of more than :data:`MAX_PLANT_SUBSTEPS` plant
  dynamics evaluations in total, ticks × evaluations per tick
  (``duration``);
* a log above :data:`MAX_LOG_BYTES`, ticks × :func:`log_bytes_per_tick`
  (``duration``).

``resource_limits=False`` (or a :func:`resource_limits` block, which the
command line's ``--no-resource-limits`` uses) goes past them on purpose.
"""

from __future__ import annotations

import contextvars
from collections.abc import Iterator
from contextlib import contextmanager
from typing import NamedTuple

from hic._validation import describe
from hic.exceptions import InvalidInput, ResourceLimitExceeded

MAX_SUBSTEPS_PER_PERIOD = 100_000
"""Most integration substeps per control period a :class:`hic.Plant` accepts by default.

The paper uses 100 (Euler); RK4 needs 4, a dozen for a stiff wall, and Euler
on stiff walls a few thousand (ω dt = √(k_e / W_nn) dt small, see
:class:`~hic.exceptions.PlantDiverged`). At about 6 µs per Euler substep
(measured, 2-link arm and Panda; an RK4 step is four such evaluations), 1e5
substeps make one control period last 0.6 s of wall time: a 3 s run at
500 Hz would take 15 minutes.
Beyond that a value is a typo (``--substeps 1000000000`` would take hours
per control period). ``resource_limits=False`` goes past it.
"""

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
:class:`~hic.logs.recording.LogRecorder` allocates once for the run). At 232
bytes per tick for the 2-link arm, this is some 8.6 million ticks: 4.8 hours
of simulated time at 500 Hz (2.3 hours for the Panda's pose task, 488 bytes
per tick). Beyond it, ``simulate(..., log_every=N)`` logs one tick in N and
``log_to=PATH`` streams the log to disk (no memory limit then).
"""

SECONDS_PER_SUBSTEP = 6e-6
"""Wall time of one plant substep, for the estimates in messages [s].

Measured: 5.5 µs for the 2-link arm, 7.4 µs for the Panda (free space)."""

LOG_BYTES_PER_TICK_BASE = 16
"""Fixed part of :func:`log_bytes_per_tick`: the three bool columns, rounded up [bytes]."""

_RESOURCE_LIMITS: contextvars.ContextVar[bool] = contextvars.ContextVar(
    "hic_resource_limits", default=True
)


@contextmanager
def resource_limits(enabled: bool) -> Iterator[None]:
    """Turn hic's resource limits on or off inside a ``with`` block.

    The limits (:data:`MAX_SUBSTEPS_PER_PERIOD`, :data:`MAX_PLANT_SUBSTEPS`,
    :data:`MAX_LOG_BYTES`) apply to every :class:`hic.Plant` built and every
    :func:`hic.simulate` run in the block that does not pass
    ``resource_limits=`` itself; code that builds them for you
    (:func:`hic.apps.study.run_case`, :func:`hic.apps.scenarios.run_scenario`)
    thus follows the block. ``hic --no-resource-limits`` runs inside
    ``resource_limits(False)``. The setting is per thread and per asyncio
    task (a :class:`contextvars.ContextVar`).

    Args:
        enabled: False to go past the limits on purpose.

    Raises:
        InvalidInput: If ``enabled`` is not a bool.
    """
    if not isinstance(enabled, bool):
        raise InvalidInput("enabled", "True or False", describe(enabled))
    token = _RESOURCE_LIMITS.set(enabled)
    try:
        yield
    finally:
        _RESOURCE_LIMITS.reset(token)


def resource_limits_enabled(resource_limits: bool | None = None) -> bool:
    """Whether the resource limits apply: ``resource_limits`` if given, else the block's.

    Args:
        resource_limits: A caller's explicit choice, or None for the setting
            of the enclosing :func:`resource_limits` block (on by default).

    Raises:
        InvalidInput: If ``resource_limits`` is neither None nor a bool.
    """
    if resource_limits is None:
        return _RESOURCE_LIMITS.get()
    if not isinstance(resource_limits, bool):
        raise InvalidInput("resource_limits", "True, False or None", describe(resource_limits))
    return resource_limits


def check_substeps_per_period(substeps: int, resource_limits: bool | None) -> None:
    """Refuse more than :data:`MAX_SUBSTEPS_PER_PERIOD` substeps unless the limits are off.

    Args:
        substeps: Integration steps per control period.
        resource_limits: As :func:`resource_limits_enabled`'s.

    Raises:
        ResourceLimitExceeded: ``substeps``, above the limit.
    """
    limited = resource_limits_enabled(resource_limits)  # checks the argument in any case
    if substeps > MAX_SUBSTEPS_PER_PERIOD and limited:
        raise ResourceLimitExceeded(
            "substeps",
            f"at most {MAX_SUBSTEPS_PER_PERIOD:,} substeps per control period "
            "(hic.sim.resource_limits.MAX_SUBSTEPS_PER_PERIOD; pass resource_limits=False to go "
            "past it)",
            f"{substeps:,}",
        )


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

    8 bytes per logged float (the float64 columns of
    :class:`~hic.logs.recording.LogRecorder`, allocated once; ``normal`` is a
    view of the constraint rotation's row) and
    :data:`LOG_BYTES_PER_TICK_BASE` for the bool columns. Measured with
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

    Pure arithmetic, done before any work, by :func:`hic.simulate` and by the
    command line (which counts every case of a command and names its flags).

    Args:
        argument: Name of the argument (or flag) blamed for too many substeps.
        ticks: Control ticks in total.
        substeps_per_tick: Plant substeps (dynamics evaluations) per tick.
        bytes_per_tick: Log memory per tick (:func:`log_bytes_per_tick`) [bytes].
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
            f"(hic.sim.resource_limits.MAX_PLANT_SUBSTEPS, "
            f"{_format_seconds(MAX_PLANT_SUBSTEPS * SECONDS_PER_SUBSTEP)}; {override} to go "
            "past it)",
            f"{size.substeps:.3g} substeps = {ticks:.3g} control ticks{counted} × "
            f"{substeps_per_tick:,} substeps per tick, "
            f"{_format_seconds(size.substeps * SECONDS_PER_SUBSTEP)}",
        )
    if size.log_bytes > MAX_LOG_BYTES:
        raise ResourceLimitExceeded(
            memory_argument or argument,
            f"a log of at most {MAX_LOG_BYTES / 1e9:g} GB (hic.sim.resource_limits.MAX_LOG_BYTES; "
            f"{override} to go past it)",
            f"about {size.log_bytes / 1e9:.3g} GB = {ticks:.3g} control ticks{counted} × "
            f"{bytes_per_tick:,} bytes per tick",
        )
    return size


__all__ = [
    "LOG_BYTES_PER_TICK_BASE",
    "MAX_LOG_BYTES",
    "MAX_PLANT_SUBSTEPS",
    "MAX_SUBSTEPS_PER_PERIOD",
    "SECONDS_PER_SUBSTEP",
    "RunSize",
    "check_run_size",
    "check_substeps_per_period",
    "log_bytes_per_tick",
    "resource_limits",
    "resource_limits_enabled",
]
