"""Recorded closed-loop inputs in contact, and their replay into a fresh controller.

:func:`record_inputs` runs a case's real closed loop (hic's plant, the ideal
sensor) and keeps, at every control tick from the first, what the
controller was given (q, v, the measured force, the reference) and what it
returned (τ, σ, λ, Ṙ). The run stops once the **window** is full: ``calls``
consecutive ticks in contact and sliding (σ = 1 and |ẋ_d| above
:data:`SLIDING_SPEED_M_S`), starting :data:`SETTLE_TICKS` ticks after the
contact began (the impact is over, λ is near λ_d). On the sphere these ticks
have Ṙ ≠ 0, so the rotating-frame branch runs.

:func:`replay` drives a fresh controller to the recorded contact state: it
feeds it every recorded tick in order, from the first, so that its state
(held tangent, contact detector, DOB) is the closed loop's at the window,
and returns the largest difference between its torques over the window and
the run's (zero up to rounding when the controller is built as the run's
is). The timing rounds then replay the window again and again: each round
starts from the state the previous one left (a jump back along the path of
at most ``calls`` ticks, still in contact), which changes no branch taken.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hic.apps.bench.case import BenchCase
from hic.control.controller import HybridImpedanceController
from hic.control.reference import TaskReference
from hic.exceptions import InvalidParameter
from hic.sim.loop import Tick

SETTLE_TICKS = 25
"""Ticks in contact skipped before the window starts (50 ms at 500 Hz: the impact transient)."""

SLIDING_SPEED_M_S = 1e-4
"""Desired speed along the surface (normal part removed) above which a tick slides [m/s]."""


@dataclass(frozen=True)
class StepInput:
    """One control tick of a recorded run.

    Attributes:
        q: Joint configuration given to ``compute``, shape (nq,).
        v: Joint velocity, shape (nv,) [rad/s].
        force: Measured contact force, world, shape (k,) [N].
        reference: The reference of the tick.
        tau: The torque the run's controller returned, shape (nv,) [N m].
        in_contact: σ of Eq. (11) at the tick.
        force_normal: Measured λ [N].
        rotation_rate: max |Ṙ_ij| at the tick [1/s] (0 where the Ṙ branch is skipped).
        sliding_speed: |ẋ_d| along the surface, its part along n̂ removed [m/s].
    """

    q: np.ndarray
    v: np.ndarray
    force: np.ndarray
    reference: TaskReference
    tau: np.ndarray
    in_contact: bool
    force_normal: float
    rotation_rate: float
    sliding_speed: float

    @property
    def sliding(self) -> bool:
        """Whether the reference moves along the surface faster than :data:`SLIDING_SPEED_M_S`."""
        return self.sliding_speed > SLIDING_SPEED_M_S


@dataclass(frozen=True)
class RecordedInputs:
    """The ticks of a run up to the end of its contact window.

    Attributes:
        case: The case's name.
        ticks: Every tick from the first up to the end of the window.
        window_start: Index in ``ticks`` of the window's first tick.
    """

    case: str
    ticks: tuple[StepInput, ...]
    window_start: int

    @property
    def window(self) -> tuple[StepInput, ...]:
        """The ticks in contact and sliding that the benchmark times."""
        return self.ticks[self.window_start :]


class _WindowFull(Exception):
    """Stops the recording run once the window is full (raised from ``on_tick``)."""


def record_inputs(case: BenchCase, calls: int) -> RecordedInputs:
    """Run ``case``'s closed loop and record its ticks up to a window of ``calls`` in contact.

    Args:
        case: The case (its real closed loop, hic's plant).
        calls: Ticks in the window; fewer if the run's sliding contact is
            shorter (the window is then all of it).

    Raises:
        InvalidParameter: ``calls``, if the run never slides in contact for
            more than :data:`SETTLE_TICKS` ticks.
    """
    ticks: list[StepInput] = []
    start: int | None = None
    chain = 0  # consecutive ticks in contact and sliding

    def on_tick(tick: Tick) -> None:
        nonlocal start, chain
        output = tick.output
        k = len(tick.reference.position)
        normal = np.asarray(output.rotation)[k - 1, :k]  # n̂, the last row of R (Eq. 5)
        velocity = np.asarray(tick.reference.velocity[:k], dtype=float)
        rate = getattr(output, "rotation_rate", None)  # None: a step that skipped Ṙ
        recorded = StepInput(
            q=np.array(tick.state.q, dtype=float),
            v=np.array(tick.state.v, dtype=float),
            force=np.array(tick.force, dtype=float),
            reference=tick.reference,
            tau=np.array(output.tau, dtype=float),
            in_contact=bool(output.in_contact),
            force_normal=float(output.force_normal),
            rotation_rate=0.0 if rate is None else float(np.abs(rate).max()),
            sliding_speed=float(np.linalg.norm(velocity - (velocity @ normal) * normal)),
        )
        ticks.append(recorded)
        if recorded.in_contact and recorded.sliding:
            chain += 1
            if start is None and chain > SETTLE_TICKS:
                start = len(ticks) - 1
        else:
            chain = 0
            if start is not None:  # the window broke off: keep what it had
                raise _WindowFull
        if start is not None and len(ticks) - start >= calls:
            raise _WindowFull

    try:
        case.run("hic", None, on_tick)
    except _WindowFull:
        pass
    if start is None:
        raise InvalidParameter(
            "calls",
            f"a case that slides in contact for more than {SETTLE_TICKS} ticks",
            f"{case.name} never does",
        )
    end = start
    while end < len(ticks) and ticks[end].in_contact and ticks[end].sliding:
        end += 1
    return RecordedInputs(case.name, tuple(ticks[:end]), start)


def replay(controller: HybridImpedanceController, recorded: RecordedInputs) -> float:
    """Drive ``controller`` through every recorded tick in order; the torque mismatch.

    Returns:
        max |τ − τ_run| over the window [N m]: 0 up to rounding if the
        controller is built as the run's, so the timed steps take the
        run's branches (contact, Ṙ, saturation).
    """
    compute = controller.compute
    for tick in recorded.ticks[: recorded.window_start]:
        compute(tick.q, tick.v, tick.force, tick.reference)
    error = 0.0
    for tick in recorded.window:
        tau = compute(tick.q, tick.v, tick.force, tick.reference).tau
        error = max(error, float(np.abs(tau - tick.tau).max()))
    return error


__all__ = [
    "SETTLE_TICKS",
    "SLIDING_SPEED_M_S",
    "RecordedInputs",
    "StepInput",
    "record_inputs",
    "replay",
]
