"""What the controller watches after each step: the gains' check and the watchdog.

:class:`StepSupervisor` runs, after every committed step, the run-time
stability check's warnings (:class:`~hic.control.gain_monitor.GainMonitor`)
and, when asked for, the watchdog (:class:`~hic.control.watchdog.Watchdog`)
with its reaction: warn, raise, or switch the step to gains scheduled on the
current W(q) (the step's safe mode, :meth:`~hic.control.step.StepBackend.enter_safe_mode`).
"""

from __future__ import annotations

import warnings

import numpy as np
import numpy.typing as npt

from hic.control.gain_monitor import GainMonitor
from hic.control.output import ControlOutput
from hic.control.step import StepBackend
from hic.control.watchdog import Watchdog, WatchdogSettings
from hic.exceptions import InstabilityDetected


class StepSupervisor:
    """The checks after each step of one controller.

    Args:
        monitor: The gains' run-time check.
        watchdog: The watchdog's settings, or None (no watchdog).
        joint_count: nv.
        control_period: T [s].
        translation_dimension: k.
    """

    def __init__(
        self,
        monitor: GainMonitor,
        watchdog: WatchdogSettings | None,
        joint_count: int,
        control_period: float,
        translation_dimension: int,
    ) -> None:
        self.monitor = monitor
        self.settings = watchdog
        self.watchdog = (
            None if watchdog is None else Watchdog(watchdog, joint_count, control_period)
        )
        self.translation_dimension = translation_dimension
        self.tick = 0
        self.events: list[InstabilityDetected] = []

    @property
    def busy(self) -> bool:
        """Whether a tick with every row inside its interval needs :meth:`observe`.

        True while an excursion is open or the watchdog runs; else the
        controller only counts the tick.
        """
        return bool(self.monitor.excursions) or self.watchdog is not None

    def reset(self) -> None:
        """Forget the excursions, the watchdog's history and the tick count (not the events)."""
        self.monitor.reset()
        self.tick = 0
        if self.watchdog is not None:
            self.watchdog.reset()

    def observe(
        self,
        output: ControlOutput,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        step: StepBackend,
        stacklevel: int,
    ) -> None:
        """One tick: the gains' warnings, then the watchdog and its reaction.

        Raises:
            InstabilityDetected: With the reaction ``"raise"``, on an event.
        """
        self.monitor.observe(output, q, self.tick, stacklevel=stacklevel + 1)
        self.tick += 1
        if self.watchdog is None:
            return
        k = self.translation_dimension
        speed = float(np.linalg.norm(output.dynamics.velocity[:k])) if output.saturated else 0.0
        event = self.watchdog.observe(
            np.asarray(v, dtype=float),
            output.force_normal,
            output.in_contact,
            bool(output.saturated),
            speed,
            force_noise_std=step.state.noise_std if output.in_contact else 0.0,
        )
        if event is None:
            return
        self.events.append(event)
        assert self.settings is not None
        if self.settings.reaction == "raise":
            raise event
        if self.settings.reaction == "safe":
            step.enter_safe_mode()
            event = InstabilityDetected(
                event.tick,
                event.channel,
                event.growth_per_tick,
                f"{event.reason}; switched to gains scheduled on the current W(q) (safe mode)",
            )
        warnings.warn(event, stacklevel=stacklevel + 1)


__all__ = ["StepSupervisor"]
