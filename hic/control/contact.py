"""Contact detection for the selection of Eq. (11), robust to sensor noise and bias.

The paper's σ(λ) is a bare sign test of the measured normal force. With a
real force sensor that test fails: white noise of σ = 0.5 N crosses zero in
free motion every few ticks, and a bias of a few newtons holds it high, so
the normal axis switches to force control far from the surface. The
:class:`ContactDetector` here decides σ from the same λ, but:

- **Tare.** The bias b̂ of the sensor is estimated and subtracted, from
  samples given to :meth:`HybridImpedanceController.tare` or, by default,
  automatically while the end effector is clearly off the surface (farther
  than the distance gate). The estimate is a running mean whose memory is
  capped at ``tare_time_constant_s``; the same pass estimates the noise σ̂.
  The controller's force loop (Eqs. (12), (14), (16)-(18)) uses the tared
  force f − b̂, raw otherwise: no filter enters the force loop, so the
  contact dynamics and :mod:`hic.control.stability` are unchanged. While σ = 0 the
  force loop gets zero instead of the reading (``force_in_free_motion``):
  the detector has decided there is no contact force, so what the sensor
  reads is noise, which would otherwise push the arm off its free-space path.
- **Hysteresis.** Contact starts when λ exceeds the on-threshold and ends
  when it falls below the off-threshold. Both are the larger of a fixed
  floor [N] and a multiple of the estimated noise σ̂, so an ideal sensor
  keeps the paper's test and a noisy one gets thresholds that its noise
  does not cross: on at ``noise_factor`` σ̂ (5σ̂) while the model puts the
  end effector in front of the surface, at 0.4 ``noise_factor`` σ̂ (2σ̂) once
  it is at or behind it (where contact is expected: a first touch under
  position control is caught before the arm bounces off), and off at
  0.2 ``noise_factor`` σ̂ (σ̂).
- **Dwell** (optional). A new state must hold for ``dwell_s`` before S
  switches.
- **Release** (optional, :meth:`ContactDetection.touchdown`). Contact starts
  at once but ends only after λ has stayed below the off-threshold for
  ``release_s``, or once the end effector is clear of the surface (farther
  than the gate): :func:`compute_switch`. On a soft pad touched at many
  points, each switch to the force row's damping B_fd brakes the arm and
  zeroes the reading for a tick; the symmetric test hands the normal back
  to position control, which pushes in again: S chatters (13–17 switches in
  40 ms, docs/touchdown_switch.png). A dwell, or a blend of S over a few
  ticks, delays the switch on and raises the impact peak (and a blend
  leaves σ chattering); the release keeps the plain test's first switch and
  holds force control, which brings the arm back at about λ_d / B_fd.
- **Low-pass** (optional). The decision may use λ filtered by a first-order
  low-pass at ``filter_cutoff_hz``; the force loop never does.
- **Distance gate.** hic knows φ(x): a "contact" farther than
  ``distance_gate_m`` from the surface is a sensor fault, not a contact,
  and σ stays 0 there. The tolerance covers the model's kinematic error and
  the surface's placement error.

Bridging sensor outages (a NaN or missing sample) is the controller's job
and uses ``max_force_hold_s`` of the same parameters.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic._validation import check_non_negative, check_positive
from hic.exceptions import InvalidParameter

DEFAULT_DISTANCE_GATE_M = 0.005
"""Default distance gate [m]: contact is impossible farther than this from the surface."""

BEHIND_SURFACE_FACTOR = 0.4
"""On-threshold behind the surface (signed distance >= 0), as a fraction of the one in front."""

OFF_FACTOR = 0.2
"""Off-threshold as a fraction of the on-threshold in front of the surface."""

TOUCHDOWN_RELEASE_S = 0.05
"""Release time of :meth:`ContactDetection.touchdown` [s]: about twice the longest
drop-out of λ under it in docs/make_touchdown_figures.py (26 ms, bouncing off a
stiff table on hic's plant; 18 ms on MuJoCo's soft pad); 20 ms still switched
three times on the bounce."""


class DetectorTiming(NamedTuple):
    """:class:`ContactDetection`'s time parameters in control ticks, at one period T."""

    dwell_ticks: int
    """Ticks a new state must hold before S switches: round(dwell_s / T)."""
    smoothing: float
    """The low-pass's gain per tick, 1 − exp(−2π f_c T) (1: no filter)."""
    tare_max_samples: int
    """Samples of the running mean's memory: max(1, round(tare_time_constant_s / T))."""
    control_period: float
    """T [s]: the compiled detector turns ``release_s`` into :func:`release_ticks` with it."""


@dataclass(frozen=True)
class ContactDetection:
    """Parameters of the contact decision σ(λ) of Eq. (11) and of the force tare.

    The defaults are robust: for an ideal sensor they give the paper's sign
    test (σ̂ = 0, floors of 0 N), and for a noisy or biased one the tare and
    the noise-scaled hysteresis keep σ = 0 in free motion.
    :meth:`paper` gives the bare sign test with nothing else.

    Attributes:
        on_threshold: Floor of the threshold λ must exceed to start contact [N].
        off_threshold: Floor of the threshold below which contact ends [N];
            at most ``on_threshold``.
        noise_factor: The on-threshold is at least ``noise_factor`` σ̂ in front
            of the surface (0.4 times that behind it) and the off-threshold
            0.2 ``noise_factor`` σ̂, σ̂ the estimated sensor noise [1]. 5 keeps
            a white-noise false trigger in front of the surface below about
            3e-7 per tick.
        noise_std: Known sensor noise σ per axis [N]; None estimates it in
            free motion with the tare.
        dwell_s: A new contact state must persist this long before S
            switches [s]; 0 switches at once.
        release_s: Contact ends only once λ has stayed below the
            off-threshold this long (at least ``dwell_s``), or, farther than
            the gate from the surface, after ``dwell_s`` [s]; 0 (default)
            ends contact like it starts (:meth:`touchdown`).
        filter_cutoff_hz: Cut-off of a first-order low-pass of λ used for the
            decision only [Hz]; None decides on the raw (tared) λ.
        distance_gate_m: σ = 1 only where the signed distance to the surface
            is at least −``distance_gate_m`` [m]; None disables the gate
            (and the automatic tare, which needs it).
        auto_tare: Estimate the sensor bias while the end effector is
            farther from the surface than the gate.
        tare_time_constant_s: Memory of the bias and noise estimates [s]: a
            running mean of all samples up to this length, then exponential.
        force_in_free_motion: Feed the measured force to the force loop also
            while σ = 0 (the paper); False (default) feeds zero then, so that
            noise below the threshold does not move the arm.
        max_force_hold_s: A non-finite or missing force sample is replaced by
            the last valid one for at most this long [s]; longer outages raise
            :class:`~hic.exceptions.SensorFault`. 0 refuses every bad sample.
    """

    on_threshold: float = 0.0
    off_threshold: float = 0.0
    noise_factor: float = 5.0
    noise_std: float | None = None
    dwell_s: float = 0.0
    release_s: float = 0.0
    filter_cutoff_hz: float | None = None
    distance_gate_m: float | None = DEFAULT_DISTANCE_GATE_M
    auto_tare: bool = True
    tare_time_constant_s: float = 1.0
    force_in_free_motion: bool = False
    max_force_hold_s: float = 0.01

    def __post_init__(self) -> None:
        for name in ("on_threshold", "off_threshold", "noise_factor", "dwell_s", "release_s"):
            object.__setattr__(self, name, check_non_negative(name, getattr(self, name)))
        object.__setattr__(
            self, "max_force_hold_s", check_non_negative("max_force_hold_s", self.max_force_hold_s)
        )
        if self.off_threshold > self.on_threshold:
            raise InvalidParameter(
                "off_threshold",
                f"a value <= on_threshold = {self.on_threshold} N (hysteresis)",
                repr(self.off_threshold),
            )
        if self.noise_std is not None:
            object.__setattr__(self, "noise_std", check_non_negative("noise_std", self.noise_std))
        if self.filter_cutoff_hz is not None:
            object.__setattr__(
                self, "filter_cutoff_hz", check_positive("filter_cutoff_hz", self.filter_cutoff_hz)
            )
        if self.distance_gate_m is not None:
            object.__setattr__(
                self,
                "distance_gate_m",
                check_non_negative("distance_gate_m", self.distance_gate_m),
            )
        for name in ("auto_tare", "force_in_free_motion"):
            if not isinstance(getattr(self, name), bool):
                raise InvalidParameter(name, "True or False", repr(getattr(self, name)))
        object.__setattr__(
            self,
            "tare_time_constant_s",
            check_positive("tare_time_constant_s", self.tare_time_constant_s),
        )

    def timing(self, control_period: float) -> DetectorTiming:
        """The parameters in control ticks at the period ``control_period`` [s]."""
        if self.filter_cutoff_hz is None:
            smoothing = 1.0
        else:
            smoothing = 1.0 - math.exp(-2.0 * math.pi * self.filter_cutoff_hz * control_period)
        return DetectorTiming(
            dwell_ticks=round(self.dwell_s / control_period),
            smoothing=smoothing,
            tare_max_samples=max(1, round(self.tare_time_constant_s / control_period)),
            control_period=control_period,
        )

    @classmethod
    def touchdown(
        cls, release_s: float = TOUCHDOWN_RELEASE_S, **overrides: object
    ) -> ContactDetection:
        """The robust defaults with a release: one clean switch on soft multi-point contact.

        σ switches on at the first tick above the on-threshold (no dwell: the
        impact peak is the plain test's) and holds through drop-outs of λ
        shorter than ``release_s`` [s] (module docstring, "Release"). A real
        loss of contact stays force-controlled ``release_s`` longer, unless
        the end effector is clear of the surface (farther than the gate).
        Use it on a stable contact mode (:mod:`hic.control.stability`): on an
        unstable one the symmetric test's fall-back to position control at
        each loss is what bounds the chatter, and the release, which keeps
        the force row engaged through the losses, lets it grow (the paper's
        arm with B_fd outside its stable interval diverges under it).
        ``overrides`` are other :class:`ContactDetection` fields.
        """
        return cls(release_s=release_s, **overrides)  # type: ignore[arg-type]

    @classmethod
    def paper(cls, threshold: float = 0.0) -> ContactDetection:
        """The paper's bare unit step σ(λ > ``threshold``) of Eq. (11): no tare, gate or filter."""
        return cls(
            on_threshold=threshold,
            off_threshold=threshold,
            noise_factor=0.0,
            distance_gate_m=None,
            auto_tare=False,
            force_in_free_motion=True,
        )


def release_ticks(release_s: float, control_period: float) -> int:
    """The release in ticks, round(release_s / T), half to even (as ``std::nearbyint``)."""
    return round(release_s / control_period)


class ContactSwitch(NamedTuple):
    """σ after one tick and the switch rule's counter (:func:`compute_switch`)."""

    in_contact: bool
    """σ after this tick."""
    candidate_ticks: int
    """Ticks in a row the wanted state has differed from σ (0 after a switch)."""


def compute_switch(
    in_contact: bool,
    wanted: bool,
    candidate_ticks: int,
    dwell_ticks: int,
    release_ticks: int,
    clear_of_surface: bool,
) -> ContactSwitch:
    """The switch rule of S: a dwell both ways, a longer wait (the release) on the way out.

    σ takes the ``wanted`` state (what the thresholds and the gate say this
    tick) once it has differed from σ = ``in_contact`` for more than
    ``dwell_ticks`` ticks in a row (``candidate_ticks`` at the last tick);
    σ = 1 ends only after more than max(``dwell_ticks``, ``release_ticks``),
    unless the end effector is ``clear_of_surface`` (farther than the
    distance gate), where the dwell alone applies.
    """
    if wanted == in_contact:
        return ContactSwitch(in_contact, 0)
    candidate = candidate_ticks + 1
    wait = dwell_ticks
    if in_contact and not clear_of_surface:  # the release waits longer
        wait = max(wait, release_ticks)
    if candidate > wait:
        return ContactSwitch(wanted, 0)
    return ContactSwitch(in_contact, candidate)


def _thresholds(
    params: ContactDetection, noise_std: float, behind_surface: bool
) -> tuple[float, float]:
    """On- and off-thresholds [N] for the noise σ̂ = ``noise_std`` [N]."""
    scaled = params.noise_factor * noise_std
    on = scaled * BEHIND_SURFACE_FACTOR if behind_surface else scaled
    return max(params.on_threshold, on), max(params.off_threshold, OFF_FACTOR * scaled)


class ContactDecision(NamedTuple):
    """What :meth:`ContactDetector.propose` decides for one control step."""

    in_contact: bool
    """σ(λ) of Eq. (11) for this step."""
    force_world: np.ndarray
    """The force for the force loop, world frame, shape (k,) [N]: the tared
    f − b̂, or zero while σ = 0 (see ``ContactDetection.force_in_free_motion``)."""
    gated: bool
    """True if the distance gate held σ at 0 although λ was above the threshold."""


class _DetectorState(NamedTuple):
    in_contact: bool
    candidate_ticks: int
    filtered: float
    bias: np.ndarray
    variance: float
    samples: int


class ContactDetector:
    """σ(λ) of Eq. (11) with tare, hysteresis, dwell, release, low-pass and distance gate.

    Transactional like the rest of a control step: :meth:`propose` computes
    the decision without changing the detector, :meth:`commit` keeps it.

    Args:
        params: The detection parameters.
        control_period: Control period T [s].
        force_dimension: k, the size of the measured force (2 or 3).
    """

    def __init__(self, params: ContactDetection, control_period: float, force_dimension: int):
        self.params = params
        self.control_period = control_period
        self.force_dimension = force_dimension
        timing = params.timing(control_period)
        self._dwell_ticks = timing.dwell_ticks
        self._release_ticks = release_ticks(params.release_s, control_period)
        self._smoothing, self._max_samples = timing.smoothing, timing.tare_max_samples
        self._state = self._initial_state()
        self._pending: _DetectorState | None = None
        self._fixed_bias: np.ndarray | None = None

    def _initial_state(self) -> _DetectorState:
        return _DetectorState(False, 0, 0.0, np.zeros(self.force_dimension), 0.0, 0)

    def reset(self) -> None:
        """Forget contact, bias and noise estimates (and a tare)."""
        self._state = self._initial_state()
        self._pending = None
        self._fixed_bias = None

    @property
    def in_contact(self) -> bool:
        """σ at the last committed step."""
        return self._state.in_contact

    @property
    def bias(self) -> np.ndarray:
        """The bias b̂ subtracted from the measured force, world frame, shape (k,) [N]."""
        return (self._state.bias if self._fixed_bias is None else self._fixed_bias).copy()

    @property
    def tare_samples(self) -> int:
        """Samples behind the bias and noise estimates (of a tare, or of the automatic one)."""
        return self._state.samples

    @property
    def tared(self) -> bool:
        """True if :meth:`tare` fixed the bias (until :meth:`reset`)."""
        return self._fixed_bias is not None

    @property
    def noise_std(self) -> float:
        """The noise σ̂ the thresholds use [N]: the given one or the estimate."""
        if self.params.noise_std is not None:
            return self.params.noise_std
        return math.sqrt(max(self._state.variance, 0.0))

    def thresholds(self, behind_surface: bool = False) -> tuple[float, float]:
        """The on- and off-thresholds in force now [N], in front of or behind the surface."""
        return _thresholds(self.params, self.noise_std, behind_surface)

    def tare(self, samples: np.ndarray) -> None:
        """Fix the bias to the mean of ``samples`` (shape (N, k)) and σ̂ to their spread."""
        self._fixed_bias = samples.mean(axis=0)
        spread = float(np.mean(samples.var(axis=0))) if len(samples) > 1 else 0.0
        self._state = self._state._replace(variance=spread, samples=len(samples))

    def propose(
        self, force_world: np.ndarray, normal_world: np.ndarray, signed_distance: float
    ) -> ContactDecision:
        """Decide σ for one step from the measured force and the distance to the surface.

        Args:
            force_world: Measured force on the environment, world, shape (k,) [N].
            normal_world: Surface normal n̂ at x, world, shape (k,).
            signed_distance: Signed distance of x to the surface [m] (< 0 in
                free space).

        Returns:
            The decision; the detector is unchanged until :meth:`commit`.
        """
        params, state = self.params, self._state
        gate = params.distance_gate_m
        clear_of_surface = gate is not None and signed_distance < -gate
        bias, variance, samples = state.bias, state.variance, state.samples
        if params.auto_tare and clear_of_surface and self._fixed_bias is None:
            # Running mean (memory capped at tare_time_constant_s) of bias and noise.
            samples = min(samples + 1, self._max_samples)
            weight = 1.0 / samples
            deviation = force_world - bias
            bias = bias + weight * deviation
            variance = (1.0 - weight) * (variance + weight * float(np.mean(deviation**2)))
        tared = force_world - (bias if self._fixed_bias is None else self._fixed_bias)
        force_normal = float(tared @ normal_world)
        filtered = state.filtered + self._smoothing * (force_normal - state.filtered)
        noise = params.noise_std if params.noise_std is not None else math.sqrt(max(variance, 0.0))
        on, off = _thresholds(params, noise, signed_distance >= 0.0)
        wanted = filtered > (off if state.in_contact else on)
        gated = False
        if wanted and gate is not None and signed_distance < -gate:
            wanted, gated = False, True
        in_contact, candidate = compute_switch(
            state.in_contact,
            wanted,
            state.candidate_ticks,
            self._dwell_ticks,
            self._release_ticks,
            clear_of_surface,
        )
        self._pending = _DetectorState(in_contact, candidate, filtered, bias, variance, samples)
        if not (in_contact or params.force_in_free_motion) or clear_of_surface:
            # σ = 0 says there is no contact force (and farther than the gate
            # there cannot be one): the reading is noise, and the force loop
            # gets none of it.
            tared = np.zeros_like(tared)
        return ContactDecision(in_contact, tared, gated)

    def commit(self) -> None:
        """Keep the state of the last :meth:`propose`."""
        if self._pending is not None:
            self._state = self._pending
            self._pending = None


__all__ = [
    "DEFAULT_DISTANCE_GATE_M",
    "TOUCHDOWN_RELEASE_S",
    "ContactDecision",
    "ContactDetection",
    "ContactDetector",
    "ContactSwitch",
    "DetectorTiming",
    "compute_switch",
    "release_ticks",
]
