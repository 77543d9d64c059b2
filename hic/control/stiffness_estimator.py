"""An online estimate of the contact stiffness k_e, one control tick at a time.

:class:`OnlineStiffness` is the running counterpart of
:func:`hic.logs.stiffness.estimate_contact_stiffness`: every tick in contact
it adds the pair (δ, λ), δ the penetration along n̂ (the surface's signed
distance of the end effector, > 0 in the material) and λ the measured
normal force, to an exponentially weighted least-squares line
``λ = k δ + c``, and reports the slope k once it is well determined.

- *Recursive, with forgetting*: the line's sufficient statistics (weight,
  means, co-moments of δ and λ) are updated by West's weighted algorithm,
  every old sample's weight multiplied by ``forgetting`` per update; this is
  recursive least squares with exponential forgetting in closed form, so a
  stiffness that changes (another material) is followed with the memory
  ``1 / (1 − forgetting)`` samples (an old contact whose δ moved ten times
  more weighs for longer: :meth:`OnlineStiffness.reset` at lift-off starts
  each contact afresh). Only the slope counts: c takes up a surface that
  is a few mm off, or a model error that shifts the end effector.
- *Deming, not plain least squares*: noise on δ (the encoders, through the
  kinematics) would flatten a least-squares slope on a stiff wall, where δ
  is tens of µm. The slope is Deming's for the ratio σ_λ²/σ_δ² of the two
  signals' white noise, tracked as the running median of their squared third
  differences (a smooth response has small third differences, white noise
  does not).
- *Gated on excitation*: the estimate is reported (and replaces the last
  one) only once ``min_samples`` ticks in contact are in, and the slope's
  standard error ``√(s² / S)`` is below ``max_relative_uncertainty`` of it,
  where s² is the residual variance and S = Sxy / k the weighted spread of
  the true δ (the covariance, which independent noise does not inflate).
  When δ stops moving (the force loop has settled) the forgotten spread
  shrinks, the gate closes and the last good estimate is held.

Pure Python (no NumPy call on a plane), a few µs per tick. The standard
error assumes independent residuals: the offline estimate's (which
accounts for their correlation) is the one to quote.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from hic._validation import check_count, check_non_negative, check_positive
from hic.exceptions import InvalidParameter
from hic.model.surfaces import Plane, Surface

_MEDIAN_STEP = 0.05
"""Step of the running medians of the squared third differences, in log space."""


class OnlineStiffness:
    """Recursive estimate of k_e [N/m] from (δ, λ) pairs in contact.

    Args:
        surface: The contact surface (the controller's); its signed distance
            of the end effector is δ [m].
        forgetting: Weight kept by the past at each update in contact, in
            (0, 1]; 1: no forgetting. The memory is ``1 / (1 − forgetting)``
            ticks in contact (0.998: 500 ticks, 1 s at 500 Hz).
        force_threshold: A tick counts only if λ exceeds this [N], >= 0, as
            well as ``in_contact``.
        min_samples: Ticks in contact before any estimate, >= 3.
        max_relative_uncertainty: The gate: an estimate is reported when its
            standard error is below this fraction of it, > 0.

    Raises:
        InvalidInput: On a surface that is not a :class:`hic.Surface`.
        InvalidParameter: On a parameter out of range (naming it).

    Example::

        estimator = OnlineStiffness(surface)
        for ...:  # each control tick
            output = controller.compute(q, v, force, reference)
            stiffness = estimator.update(
                output.dynamics.position, output.force_normal, output.in_contact
            )  # None until the first contact has been excited enough
    """

    def __init__(
        self,
        surface: Surface,
        *,
        forgetting: float = 0.998,
        force_threshold: float = 0.5,
        min_samples: int = 10,
        max_relative_uncertainty: float = 0.05,
    ) -> None:
        if not isinstance(surface, Surface):
            raise InvalidParameter("surface", "a hic.Surface", type(surface).__name__)
        keep = check_positive("forgetting", forgetting)
        if keep > 1.0:
            raise InvalidParameter("forgetting", "a number in (0, 1]", repr(forgetting))
        self.surface = surface
        self.forgetting = keep
        self.force_threshold = check_non_negative("force_threshold", force_threshold, unit="[N]")
        self.min_samples = check_count("min_samples", min_samples, minimum=3)
        self.max_relative_uncertainty = check_positive(
            "max_relative_uncertainty", max_relative_uncertainty
        )
        self._plane: tuple[float, float, float, float] | None = None
        if isinstance(surface, Plane):
            a = surface.coefficients / surface.gradient_norm
            self._plane = (
                float(a[0]),
                float(a[1]),
                float(a[2]),
                surface.offset / surface.gradient_norm,
            )
        self.reset()

    def reset(self) -> None:
        """Forget every sample and the estimate."""
        self._weight = self._mean_x = self._mean_y = 0.0
        self._sxx = self._sxy = self._syy = 0.0
        self._count = 0
        self._history: list[tuple[float, float]] = []  # the last three pairs of this contact
        self._noise_x = self._noise_y = 0.0  # running medians of squared third differences
        self._stiffness: float | None = None
        self._error: float | None = None

    @property
    def stiffness(self) -> float | None:
        """The last estimate that passed the gate [N/m], or None."""
        return self._stiffness

    @property
    def standard_error(self) -> float | None:
        """Standard error of :attr:`stiffness` when it was accepted [N/m], or None."""
        return self._error

    @property
    def samples(self) -> int:
        """Ticks in contact used so far."""
        return self._count

    def penetration(self, position: Sequence[float] | np.ndarray) -> float:
        """δ of ``position`` (shape (3,) or (2,), [m]): the surface's signed distance [m]."""
        plane = self._plane
        if plane is not None:
            x, y = float(position[0]), float(position[1])
            z = float(position[2]) if len(position) > 2 else 0.0
            return plane[0] * x + plane[1] * y + plane[2] * z + plane[3]
        point = np.zeros(3)
        values = np.asarray(position, dtype=float)
        point[: len(values)] = values
        return float(self.surface.signed_distance(point))

    def update(
        self, position: Sequence[float] | np.ndarray, force_normal: float, in_contact: bool
    ) -> float | None:
        """Add one control tick; the current estimate [N/m], or None before the first.

        Args:
            position: End-effector position, world frame, shape (3,) (or
                (2,) for a planar task) [m]: the one the controller computed
                (``output.dynamics.position``).
            force_normal: Measured λ along n̂ [N] (``output.force_normal``).
            in_contact: σ of the tick (``output.in_contact``); a tick out of
                contact, below ``force_threshold`` or with a non-finite λ is
                skipped and ends the contact stretch.

        Returns:
            :attr:`stiffness`.
        """
        force = float(force_normal)
        if not in_contact or not force > self.force_threshold or force == math.inf:
            self._history.clear()
            return self._stiffness
        depth = self.penetration(position)
        self._track_noise(depth, force)
        keep = self.forgetting
        weight = keep * self._weight + 1.0
        dx, dy = depth - self._mean_x, force - self._mean_y
        self._mean_x += dx / weight
        self._mean_y += dy / weight
        self._sxx = keep * self._sxx + dx * (depth - self._mean_x)
        self._sxy = keep * self._sxy + dx * (force - self._mean_y)
        self._syy = keep * self._syy + dy * (force - self._mean_y)
        self._weight = weight
        self._count += 1
        if self._count >= self.min_samples:
            self._gate()
        return self._stiffness

    def _track_noise(self, depth: float, force: float) -> None:
        """Move the running medians of the squared third differences of δ and λ."""
        history = self._history
        if len(history) == 3:
            (x1, y1), (x2, y2), (x3, y3) = history
            third_x = depth - 3.0 * x3 + 3.0 * x2 - x1
            third_y = force - 3.0 * y3 + 3.0 * y2 - y1
            self._noise_x = _step_median(self._noise_x, third_x * third_x)
            self._noise_y = _step_median(self._noise_y, third_y * third_y)
            history.pop(0)
        history.append((depth, force))

    def _gate(self) -> None:
        """Compute the Deming slope and its standard error; accept it if it passes the gate."""
        sxx, sxy, syy = self._sxx, self._sxy, self._syy
        if sxx <= 0.0 or sxy <= 0.0:
            return
        slope = deming_slope(sxx, sxy, syy, self._noise_y, self._noise_x)
        residual = max(syy - 2.0 * slope * sxy + slope * slope * sxx, 0.0)
        if self._weight <= 2.0:
            return
        error = math.sqrt(residual / (self._weight - 2.0) / (sxy / slope))
        if error <= self.max_relative_uncertainty * slope:
            self._stiffness, self._error = slope, error


def deming_slope(sxx: float, sxy: float, syy: float, noise_y: float, noise_x: float) -> float:
    """Deming's slope of y on x from the co-moments, for white noises of variances noise_y, noise_x.

    ``k = (d + √(d² + 4 r Sxy²)) / (2 Sxy)``, d = Syy − r Sxx, r = σ_y²/σ_x²
    (any common scale of the two noise values cancels), written without
    cancellation for either sign of d; r → ∞ (x exact) is least squares of y
    on x, ``Sxy / Sxx``, and r = 0 (y exact) is ``Syy / Sxy``.
    """
    if not noise_x > 0.0 or noise_y >= 1e12 * noise_x * max(syy / sxx, 1e-300):
        return sxy / sxx
    ratio = noise_y / noise_x
    spread = syy - ratio * sxx
    root = math.sqrt(spread * spread + 4.0 * ratio * sxy * sxy)
    if spread >= 0.0:
        return (spread + root) / (2.0 * sxy)
    return 2.0 * ratio * sxy / (root - spread)


def _step_median(median: float, value: float) -> float:
    """One step of a running median in log space (the first value starts it)."""
    if median <= 0.0:
        return value
    return median * math.exp(_MEDIAN_STEP if value > median else -_MEDIAN_STEP)


__all__ = ["OnlineStiffness", "deming_slope"]
