"""Run-time watchdog: growing oscillations, and stalls at the torque limits.

:mod:`hic.control.stability` analyses a *linear* contact. What it cannot
see (a wall stiffer than designed for, a late force sample, gains edited
past the boundary, contact loss, saturation) shows in the closed loop as an
oscillation whose amplitude grows. :class:`Watchdog` returns it the first
tick the evidence is complete; the controller reacts
(:attr:`WatchdogSettings.reaction`).

**Channels**: each joint velocity v_j [rad/s] (``"joint j velocity"``, j
from 1) and, while σ = 1, the normal force λ [N] (``"normal force"``, its
history dropped when contact is made or lost: a touch is a step, not a cycle).

**Half-cycles.** A channel is differenced, d_k = x_k − x_{k−1} (a ramp or an
approach is a slow d, not cycles). A run of d of one sign (a zero extends
it) is a half-cycle, its size its *swing* |x_end − x_start|: 2 A for an
oscillation of amplitude A at any period (the peak |d|, 2 A sin(π/P), needs
P, and so rescaled, white noise of σ = 0.4 floor fired 3.5 times as often).
A run longer than half of ``max_period_s`` is motion and breaks the chain.

**Event**: the last ``half_cycles`` swings each exceed ``min_growth`` times
the one before, all of the chain's swings reach :data:`CHAIN_GATE` of
2 × floor and the newest (which need not be over) exceeds 2 × floor.
``growth_per_tick`` is ln(newest / oldest swing) over the ticks between. Why:

* the gate: without it the impact at first contact is "growth" from the
  wiggles of free motion, and noise makes rising chains (four i.i.d. swings
  rise once in 24); with it white noise of σ ≤ floor/2 gave no event in
  300 000 ticks. It delays a fast grower until it reaches half the floor.
* ``min_growth = 1.05`` per half-cycle, a damping ratio of −0.016: faster
  growth is caught, slower takes 14 half-cycles to double; lower, the
  sampling beat of a steady oscillation fakes three rises more often.
* ``half_cycles = 3``: two rises occur in the sampled peaks of a decaying
  ring; three did not, for rings of period ≥ 2.6 ticks and ζ ≥ 0.01.

**Noise.** The loop colours sensor noise into a narrow-band wobble that
rises and falls like a weak oscillation. Each channel's floor is at least
:data:`NOISE_FACTOR` times its median amplitude (and 5 σ̂ of the force
sensor, if given), the median tracked in steps of ``min_growth **
LEVEL_EXPONENT`` per half-cycle: a growing oscillation outruns it; a channel
far above its floor may fire once while it climbs (tenfold: 80 half-cycles).

**One excursion, one event**: after an oscillation event no channel fires
until *every* one has been quiet (swing below 2 × floor, a run too long to
be a half-cycle, or no contact) for ``max_period_s``; the chains then
restart. The event names the other channels already above the gate.

**Stall**: torque saturated and task speed below ``stall_speed_m_s`` for
``stall_ticks`` consecutive ticks: ``"joint torque"``, growth 0, once per
episode. Limits: a ring within 15 % of the Nyquist frequency (period < 2.5
ticks), or an undamped one (ζ < 0.01) of period 3.5 to 4.5 ticks, can fire
through the sampling beat; a steady oscillation is not an event.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hic._validation import as_real, check_positive, describe
from hic.exceptions import InstabilityDetected, InvalidInput, InvalidParameter, InvalidShape

REACTIONS = ("warn", "raise", "safe")
"""What the controller does on an event; see :attr:`WatchdogSettings.reaction`."""

CHAIN_GATE = 0.5
"""Every swing of a growing chain is at least this fraction of 2 × floor [1]."""

STALL_CHANNEL = "joint torque"
"""Channel name of a stall event."""

FORCE_CHANNEL = "normal force"
"""Channel name of the contact force λ."""

NOISE_FACTOR = 5.0
"""A channel's floor is at least this times its median amplitude (and σ̂ of the force) [1]."""

LEVEL_EXPONENT = 0.6
"""A channel's median swing moves by ``min_growth ** LEVEL_EXPONENT`` per half-cycle [1]."""


def _check_int(name: str, value: object, minimum: int) -> int:
    """``value`` as an int >= ``minimum``, else :class:`InvalidParameter` naming ``name``."""
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise InvalidParameter(name, f"an integer >= {minimum}", describe(value))
    return int(value)


@dataclass(frozen=True)
class WatchdogSettings:
    """Parameters of :class:`Watchdog`; the defaults suit the paper's arm at 500 Hz.

    Attributes:
        reaction: What the controller does on an event (the watchdog only
            reports): ``"warn"`` (the :class:`~hic.exceptions.InstabilityDetected`
            as a warning, once per event), ``"raise"`` (raise it) or ``"safe"``
            (switch to gains scheduled on the current inertia).
        half_cycles: Consecutive growing half-cycles that make an event, >= 2.
        min_growth: Each half-cycle's swing is at least this times the one
            before, > 1 [1]; 1.05 is a damping ratio of −0.016.
        velocity_floor_rad_s: Joint-velocity oscillations of smaller
            amplitude are noise, never an event [rad/s], > 0.
        force_floor_n: The same for the normal force λ [N], > 0.
        stall_ticks: Consecutive ticks of saturated torque with the end
            effector still that make a stall event, >= 1 (50: 0.1 s at 500 Hz,
            where an impact saturates for a few ticks).
        stall_speed_m_s: "Still" is a task speed below this [m/s], > 0.
        max_period_s: The slowest oscillation watched [s], > 0 (5 Hz is below
            the contact modes and the Q-filter): a longer run of d is motion;
            also how long all channels are quiet before the next event.

    Raises:
        InvalidParameter: Naming the field that is out of range.
    """

    reaction: str = "warn"
    half_cycles: int = 3
    min_growth: float = 1.05
    velocity_floor_rad_s: float = 0.05
    force_floor_n: float = 0.5
    stall_ticks: int = 50
    stall_speed_m_s: float = 0.005
    max_period_s: float = 0.2

    def __post_init__(self) -> None:
        if not isinstance(self.reaction, str) or self.reaction not in REACTIONS:
            raise InvalidParameter("reaction", f"one of {list(REACTIONS)}", describe(self.reaction))
        object.__setattr__(self, "half_cycles", _check_int("half_cycles", self.half_cycles, 2))
        growth = as_real("min_growth", self.min_growth, "a finite number > 1", InvalidParameter)
        if not 1.0 < growth < math.inf:
            raise InvalidParameter("min_growth", "a finite number > 1", describe(self.min_growth))
        object.__setattr__(self, "min_growth", growth)
        for name in ("velocity_floor_rad_s", "force_floor_n", "stall_speed_m_s", "max_period_s"):
            object.__setattr__(self, name, check_positive(name, getattr(self, name)))
        object.__setattr__(self, "stall_ticks", _check_int("stall_ticks", self.stall_ticks, 1))


class _Channel:
    """Half-cycles of one signal: the current run and a ring of the completed ones."""

    def __init__(self, name: str, floor: float, size: int, step: float) -> None:
        self.name = name
        self.step = step  # factor by which level moves per half-cycle
        self.floor = floor  # the settings' amplitude floor [rad/s or N]
        self.swings = [0.0] * size  # of the completed half-cycles, the oldest at start
        self.ends = [0] * size  # their last ticks
        self.level = 2.0 * floor / NOISE_FACTOR  # the median swing [rad/s or N]
        self.clear()

    def clear(self) -> None:
        """Forget the signal (a reset, a new contact)."""
        self.previous = math.nan
        self.origin = math.nan
        self.sign = 0.0
        self.swing = 0.0
        self.run_length = 0
        self.start = 0
        self.count = 0

    def update(self, x: float, tick: int, max_length: int) -> None:
        """Advance by the sample ``x`` of tick ``tick``."""
        previous = self.previous
        self.previous = x
        if previous != previous:  # NaN: the first sample
            self.origin = x
            return
        d = x - previous
        sign = 1.0 if d > 0.0 else -1.0 if d < 0.0 else self.sign
        if sign != self.sign and self.sign != 0.0:
            self._push(tick - 1, max_length)
            self.origin, self.run_length = previous, 1
        else:
            self.run_length += 1
        self.sign = sign
        self.swing = abs(x - self.origin)

    def _push(self, tick: int, max_length: int) -> None:
        """Close the current run, ended at ``tick``: into the ring, or break the chain."""
        if self.run_length > max_length:
            self.count = 0
            return
        if self.swing > self.level:
            self.level *= self.step
        else:  # bounded below, so that it can climb again
            self.level = max(self.level / self.step, 1e-6 * self.floor)
        size = len(self.swings)
        slot = (self.start + self.count) % size
        if self.count == size:
            self.start = (self.start + 1) % size
        else:
            self.count += 1
        self.swings[slot] = self.swing
        self.ends[slot] = tick

    def floor_now(self) -> float:
        """The floor in force: the given one or NOISE_FACTOR times the median amplitude."""
        return max(self.floor, 0.5 * NOISE_FACTOR * self.level)

    def quiet(self, max_length: int) -> bool:
        """True if the current run is below the floor or too long to be a half-cycle."""
        return self.swing < 2.0 * self.floor_now() or self.run_length > max_length

    def recent_swing(self) -> float:
        """Swing of the newest half-cycle, current or last completed [rad/s or N]."""
        if self.count:
            return max(self.swing, self.swings[(self.start + self.count - 1) % len(self.swings)])
        return self.swing

    def growing(self, growth: float, max_length: int, tick: int) -> tuple[float, int] | None:
        """``(ln(newest / oldest swing), ticks between)`` if the chain makes an event, else None."""
        size = len(self.swings)
        if self.count < size or self.run_length > max_length:
            return None
        floor = self.floor_now()
        if self.swing < 2.0 * floor or self.swing < growth * self.swings[self.start - 1]:
            return None  # swings[start - 1] is the newest completed: the ring is full
        gate = 2.0 * CHAIN_GATE * floor
        before = 0.0
        for i in range(size):
            swing = self.swings[(self.start + i) % size]
            if swing < gate or swing < growth * before:
                return None
            before = swing
        return math.log(self.swing / self.swings[self.start]), tick - self.ends[self.start]


class Watchdog:
    """Watches one controller's signals for growing oscillations and stalls.

    Call :meth:`observe` once per control tick (the rule: the module
    docstring). It trusts its inputs, the controller's checked values, but
    for the shape of ``v``; a tick costs a few microseconds and no arrays.

    Args:
        settings: The detection parameters.
        joint_count: Number of joint velocities nv, >= 1.
        control_period: Control period T [s], > 0.

    Raises:
        InvalidInput: If ``settings`` is not a :class:`WatchdogSettings`.
        InvalidParameter: On a bad ``joint_count`` or ``control_period``,
            or a ``max_period_s`` shorter than two control periods.
    """

    def __init__(self, settings: WatchdogSettings, joint_count: int, control_period: float) -> None:
        if not isinstance(settings, WatchdogSettings):
            raise InvalidInput("settings", "a WatchdogSettings", type(settings).__name__)
        self.settings = settings
        self.joint_count = _check_int("joint_count", joint_count, 1)
        self.control_period = check_positive("control_period", control_period)
        # The longest run that is a half-cycle, and the quiet ticks that re-arm [ticks].
        self._max_length = int(settings.max_period_s / (2.0 * self.control_period) + 1e-9)
        if self._max_length < 1:
            raise InvalidParameter(
                "max_period_s",
                f"at least two control periods ({2.0 * self.control_period:g} s)",
                describe(settings.max_period_s),
            )
        self._rearm_ticks = 2 * self._max_length
        size, step = settings.half_cycles, settings.min_growth**LEVEL_EXPONENT
        floor = settings.velocity_floor_rad_s
        self._joints = tuple(
            _Channel(f"joint {j + 1} velocity", floor, size, step) for j in range(self.joint_count)
        )
        self._force = _Channel(FORCE_CHANNEL, settings.force_floor_n, size, step)
        self._all = (*self._joints, self._force)
        self._shape = (self.joint_count,)
        self.reset()

    def reset(self) -> None:
        """Forget every signal, latch and count; the next tick is tick 0."""
        for channel in self._all:
            channel.clear()
            channel.level = 2.0 * channel.floor / NOISE_FACTOR
        self._in_contact = False
        self._latched = False
        self._quiet_ticks = 0
        self._stall_ticks = 0
        self._stall_reported = False
        self._tick = 0

    @property
    def tick(self) -> int:
        """Ticks observed since construction or :meth:`reset`: the index of the next one."""
        return self._tick

    def observe(
        self,
        v: np.ndarray,
        force_normal: float,
        in_contact: bool,
        saturated: bool,
        task_speed: float,
        force_noise_std: float = 0.0,
    ) -> InstabilityDetected | None:
        """One control tick: an event the first tick its evidence is complete, else None.

        The event is returned, neither raised nor warned: the caller decides
        (:attr:`WatchdogSettings.reaction`).

        Args:
            v: Joint velocities, shape (nv,) [rad/s].
            force_normal: Measured normal force λ [N].
            in_contact: σ(λ) of Eq. (11) at this tick.
            saturated: True if a joint torque was clipped at its limit.
            task_speed: End-effector speed ‖ẋ‖ [m/s].
            force_noise_std: The force sensor's noise σ̂ [N] (the contact
                detector's, ``controller.state.noise_std``): the force floor
                is then at least :data:`NOISE_FACTOR` σ̂.

        Returns:
            The :class:`~hic.exceptions.InstabilityDetected`, or None.

        Raises:
            InvalidShape: If ``v`` does not have shape (nv,).
        """
        if np.shape(v) != self._shape:
            raise InvalidShape("v", f"shape {self._shape}", f"shape {np.shape(v)}")
        tick = self._tick
        self._tick = tick + 1
        max_length = self._max_length
        for channel, x in zip(self._joints, v.tolist(), strict=True):
            channel.update(x, tick, max_length)
        if in_contact != self._in_contact:
            self._in_contact = bool(in_contact)
            self._force.clear()
        if in_contact:
            self._force.level = max(self._force.level, 2.0 * force_noise_std)
            self._force.update(float(force_normal), tick, max_length)
        event = None
        if self._latched:
            self._count_quiet()
        else:
            event = self._oscillation_event(tick)
        if saturated and task_speed < self.settings.stall_speed_m_s:
            self._stall_ticks += 1
        else:
            self._stall_ticks = 0
            self._stall_reported = False
        stalled = self._stall_ticks >= self.settings.stall_ticks
        if event is None and stalled and not self._stall_reported:
            self._stall_reported = True
            still = f"task speed {task_speed:.3g} < {self.settings.stall_speed_m_s:g} m/s"
            reason = f"torque at the effort limits for {self._stall_ticks} ticks, {still}"
            event = InstabilityDetected(tick, STALL_CHANNEL, 0.0, reason)
        return event

    def _count_quiet(self) -> None:
        """A tick of the latch; after ``max_period_s`` of quiet, re-arm with fresh chains."""
        channels = self._all if self._in_contact else self._joints
        quiet = all(channel.quiet(self._max_length) for channel in channels)
        self._quiet_ticks = self._quiet_ticks + 1 if quiet else 0
        if self._quiet_ticks >= self._rearm_ticks:
            self._latched = False
            for channel in self._all:
                channel.count = 0

    def _oscillation_event(self, tick: int) -> InstabilityDetected | None:
        """The event of the fastest-growing channel whose chain is complete, or None."""
        best: tuple[_Channel, float, int] | None = None
        channels = self._all if self._in_contact else self._joints
        for channel in channels:
            found = channel.growing(self.settings.min_growth, self._max_length, tick)
            if found is not None and (best is None or found[0] / found[1] > best[1] / best[2]):
                best = (channel, *found)
        if best is None:
            return None
        channel, log_growth, span = best
        self._latched, self._quiet_ticks = True, 0
        unit = "N" if channel is self._force else "rad/s"
        size = self.settings.half_cycles
        reason = (
            f"{size} consecutive half-cycles each grew by at least {self.settings.min_growth:g}x "
            f"(x{math.exp(log_growth):.3g} in {span} ticks, period about "
            f"{2.0 * span / size:.3g} ticks) to an amplitude of {channel.swing / 2.0:.3g} "
            f"{unit}, above the floor {channel.floor_now():.3g} {unit}"
        )
        gate = 2.0 * CHAIN_GATE
        others = [
            other.name
            for other in channels
            if other is not channel and other.recent_swing() >= gate * other.floor_now()
        ]
        if others:
            reason += f"; also seen on the {', '.join(others)}"
        return InstabilityDetected(tick, channel.name, log_growth / span, reason)


__all__ = [
    "CHAIN_GATE",
    "FORCE_CHANNEL",
    "LEVEL_EXPONENT",
    "NOISE_FACTOR",
    "REACTIONS",
    "STALL_CHANNEL",
    "Watchdog",
    "WatchdogSettings",
]
