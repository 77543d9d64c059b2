"""Time profiles s(t) of a path: minimum jerk, trapezoid (constant speed) and S-curve.

A path (a line, a circle) is a curve p(s), s in [0, 1]; its time profile
says how s runs from 0 to 1 over the ``duration`` T, through the phase
τ = (t − start_time)/T. Three profiles, all at rest at both ends:

* ``"min_jerk"``: the quintic s = 10τ³ − 15τ⁴ + 6τ⁵ of
  :func:`~hic.trajectory.base.quintic_time_scaling`, smooth to the jerk;
  its peak speed is 1.875× the average. The default (the paper's study runs
  on it).
* ``"trapezoid"``: constant acceleration for the ramp time t_a, constant
  speed, constant deceleration for t_a (:func:`trapezoid_time_scaling`). Its
  peak speed is T/(T − t_a) times the average (1.25× for t_a = T/5), but the
  acceleration steps at the four corners: the jerk is unbounded, and a
  controller's feed-forward W ẍ_d steps with it.
* ``"s_curve"``: the trapezoid with each ramp of the speed smoothed
  into 3u² − 2u³ (:func:`s_curve_time_scaling`): the same peak speed, a
  continuous acceleration (1.5× the trapezoid's peak) and a bounded jerk.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from hic._validation import as_real, check_positive, describe
from hic.exceptions import InvalidParameter
from hic.trajectory.base import TimeScaling, _check_time, quintic_time_scaling, scaling_at

PROFILES = ("min_jerk", "trapezoid", "s_curve")
"""Names of the time profiles, the first the default."""

DEFAULT_BLEND = 0.2
"""Fraction of the duration each speed ramp of a trapezoid or S-curve takes by default.

With it the peak speed is 1.25× the average and the trapezoid's peak
acceleration 6.25 L/T², about the minimum-jerk profile's 5.77 L/T² (L the
path length, T the duration).
"""

MIN_BLEND = 1e-6
"""Shortest ramp, as a fraction of the duration (a shorter one is a step in speed)."""

_REST_START = TimeScaling(0.0, 0.0, 0.0)
_REST_END = TimeScaling(1.0, 0.0, 0.0)


def trapezoid_time_scaling(phase: float, blend: float) -> TimeScaling:
    """Trapezoidal speed: constant acceleration, cruise, constant deceleration.

    With b = ``blend`` the peak rate is v = 1/(1 − b) and the acceleration
    a = v/b: s = aτ²/2 for τ < b, s = v(τ − b/2) up to 1 − b, then
    s = 1 − a(1 − τ)²/2. The acceleration steps between ±a and 0 at τ = 0,
    b, 1 − b and 1 (unbounded jerk); the intervals are closed on the left.

    Args:
        phase: τ; at rest outside [0, 1) (s = 0 before, 1 from τ = 1 on).
        blend: b, the fraction of the duration each ramp takes, in (0, 0.5];
            0.5 makes a triangle (no cruise). Not checked here.

    Returns:
        ``(s, ds/dτ, d²s/dτ²)``.
    """
    if phase < 0.0:
        return _REST_START
    if phase >= 1.0:
        return _REST_END
    rate = 1.0 / (1.0 - blend)
    acceleration = rate / blend
    if phase < blend:
        return TimeScaling(0.5 * acceleration * phase * phase, acceleration * phase, acceleration)
    if phase < 1.0 - blend:
        return TimeScaling(rate * (phase - 0.5 * blend), rate, 0.0)
    left = 1.0 - phase
    return TimeScaling(1.0 - 0.5 * acceleration * left * left, acceleration * left, -acceleration)


def s_curve_time_scaling(phase: float, blend: float) -> TimeScaling:
    """The trapezoid with each speed ramp smoothed: bounded jerk.

    Over a ramp u = τ/b (or (1 − τ)/b at the end) the rate is
    v(3u² − 2u³) with v = 1/(1 − b), so s = v b (u³ − u⁴/2) and
    d²s/dτ² = 6 v u (1 − u)/b: the acceleration is continuous (zero at
    every corner, at most 1.5 v/b) and the jerk bounded by 6 v/b² (it steps
    at the corners). The cruise is the trapezoid's, s = v(τ − b/2).

    Args:
        phase: τ; at rest outside [0, 1).
        blend: b, the fraction of the duration each ramp takes, in (0, 0.5].
            Not checked here.

    Returns:
        ``(s, ds/dτ, d²s/dτ²)``.
    """
    if phase < 0.0:
        return _REST_START
    if phase >= 1.0:
        return _REST_END
    rate = 1.0 / (1.0 - blend)
    if blend <= phase < 1.0 - blend:
        return TimeScaling(rate * (phase - 0.5 * blend), rate, 0.0)
    ending = phase >= 1.0 - blend
    u = (1.0 - phase if ending else phase) / blend
    u2 = u * u
    s = rate * blend * u2 * u * (1.0 - 0.5 * u)
    ds = rate * u2 * (3.0 - 2.0 * u)
    dds = 6.0 * rate * u * (1.0 - u) / blend
    if ending:
        return TimeScaling(1.0 - s, ds, -dds)
    return TimeScaling(s, ds, dds)


@dataclass(frozen=True)
class TimeProfile:
    """How the path parameter s runs from 0 to 1 over a duration.

    Attributes:
        kind: ``"min_jerk"``, ``"trapezoid"`` or ``"s_curve"`` (see the module).
        blend: Fraction of the duration each speed ramp takes, in
            [1e-6, 0.5] (:data:`MIN_BLEND`), for a trapezoid or S-curve;
            None for minimum jerk.

    Raises:
        InvalidParameter: Naming ``profile`` for an unknown kind, or
            ``blend`` if it is given for minimum jerk or out of [1e-6, 0.5].
    """

    kind: str = "min_jerk"
    blend: float | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.kind, str) or self.kind not in PROFILES:
            raise InvalidParameter("profile", f"one of {list(PROFILES)}", describe(self.kind))
        if self.kind == "min_jerk":
            if self.blend is not None:
                raise InvalidParameter("blend", "None for a min_jerk profile", describe(self.blend))
            return
        expected = f"a fraction of the duration in [{MIN_BLEND:g}, 0.5]"
        blend = as_real("blend", self.blend, expected, InvalidParameter)
        if not MIN_BLEND <= blend <= 0.5:  # False for NaN too
            raise InvalidParameter("blend", expected, describe(self.blend))
        object.__setattr__(self, "blend", blend)

    @classmethod
    def make(
        cls, profile: str | TimeProfile, acceleration_time: float | None, duration: float
    ) -> TimeProfile:
        """The profile a trajectory's ``profile`` and ``acceleration_time`` arguments name.

        Args:
            profile: A :class:`TimeProfile`, or the name of one of :data:`PROFILES`.
            acceleration_time: Time of each speed ramp t_a [s],
                1e-6 duration ≤ t_a ≤ duration/2, for a trapezoid or S-curve named by ``profile``;
                None for the default ``DEFAULT_BLEND × duration``. Must be
                None for minimum jerk and with a :class:`TimeProfile`.
            duration: Travel time [s], already checked > 0.

        Raises:
            InvalidParameter: Naming ``profile`` or ``acceleration_time``.
        """
        if isinstance(profile, TimeProfile):
            if acceleration_time is not None:
                raise InvalidParameter(
                    "acceleration_time",
                    "None with a TimeProfile (its blend sets the ramps)",
                    describe(acceleration_time),
                )
            return profile
        if not isinstance(profile, str) or profile not in PROFILES:
            raise InvalidParameter(
                "profile", f"one of {list(PROFILES)} or a TimeProfile", describe(profile)
            )
        if profile == "min_jerk":
            if acceleration_time is not None:
                raise InvalidParameter(
                    "acceleration_time",
                    "None for profile 'min_jerk' (ramps belong to 'trapezoid' and 's_curve')",
                    describe(acceleration_time),
                )
            return cls()
        if acceleration_time is None:
            return cls(profile, DEFAULT_BLEND)
        ramp = check_positive("acceleration_time", acceleration_time)
        if not MIN_BLEND * duration <= ramp <= 0.5 * duration:
            raise InvalidParameter(
                "acceleration_time",
                f"a ramp time in [{MIN_BLEND:g} duration, duration/2 = {0.5 * duration:g}] [s]",
                describe(acceleration_time),
            )
        return cls(profile, min(max(ramp / duration, MIN_BLEND), 0.5))

    def scaling(self, phase: float) -> TimeScaling:
        """``(s, ds/dτ, d²s/dτ²)`` at the phase τ (at rest outside [0, 1])."""
        if self.blend is None:
            return quintic_time_scaling(phase)
        if self.kind == "trapezoid":
            return trapezoid_time_scaling(phase, self.blend)
        return s_curve_time_scaling(phase, self.blend)

    def at(self, time: float, start_time: float, duration: float) -> TimeScaling:
        """``(s, ds/dt [1/s], d²s/dt² [1/s²])`` at ``time`` [s]; at rest outside the motion.

        Minimum jerk gives exactly :func:`~hic.trajectory.base.scaling_at`.

        Raises:
            InvalidInput: If ``time`` is not finite.
        """
        if self.blend is None:
            return scaling_at(time, start_time, duration)
        phase = (_check_time(time) - start_time) / duration
        s, ds, dds = self.scaling(phase)
        return TimeScaling(s, ds / duration, dds / duration**2)

    @property
    def peak_rate(self) -> float:
        """Largest ds/dτ: the peak speed over the average speed (1.875 for minimum jerk)."""
        return 1.875 if self.blend is None else 1.0 / (1.0 - self.blend)

    @property
    def peak_acceleration(self) -> float:
        """Largest |d²s/dτ²| (10/√3 for minimum jerk, 1/(b(1 − b)) for a trapezoid)."""
        if self.blend is None:
            return 10.0 / math.sqrt(3.0)
        trapezoid = 1.0 / (self.blend * (1.0 - self.blend))
        return trapezoid if self.kind == "trapezoid" else 1.5 * trapezoid


__all__ = [
    "DEFAULT_BLEND",
    "MIN_BLEND",
    "PROFILES",
    "TimeProfile",
    "s_curve_time_scaling",
    "trapezoid_time_scaling",
]
