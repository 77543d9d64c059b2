"""The contact stiffness k_e measured from a log: :func:`estimate_contact_stiffness`.

Two methods (``method``):

- ``"fit"``, the default: a robust line ``λ = k δ + c`` through the measured
  normal force λ (``log.force_normal``: what a user's sensor gives) against
  the penetration δ along n̂ (``surface.signed_distance(log.position)``, > 0
  in the material, :mod:`hic.model.surfaces`), over the rows with λ above
  ``force_threshold`` in the ``window`` after touchdown: the loading and the
  first settling. Only the slope is the estimate: c takes up a constant
  error of δ (a surface a few mm off, a model whose kinematics or gravity
  sag shift the end effector; :attr:`StiffnessEstimate.contact_offset` =
  −c/k says how far). On a stiff wall δ is tens of µm and the encoders'
  noise on it flattens a least-squares slope (errors in variables: 8–89 %
  low at 1e6 N/m in docs/stiffness_estimate.json), so the line is Deming's
  regression for the noise of δ and λ read from the data (the medians of
  their squared third differences: white noise survives differencing, a
  smooth response does not), Huber-weighted against spikes. The standard
  error is the residual variance over the spread of the true δ (Sxy / k),
  inflated for the residuals' lag-1 correlation (AR(1)); the interval is ±
  t(0.975) of it, a statistical one (a systematic error, such as a contact
  damping the line does not model, is not in it).
- ``"ringing"``: the contact mode's ringing after touchdown. An AR(2) fit
  of λ over the first contact stretch gives the sampled poles; a complex
  pair z rings at ω_n = |ln z| / T, and Eq. (10) in contact,
  ``W_nn δ̈ + B_fd δ̇ + α k_e δ = α λ_d``, gives ``k_e = W_nn ω_n² / α``
  (``normal_inertia``: :func:`hic.control.stability.effective_normal_inertia`
  at the contact pose; ``alpha``: the controller's). It holds only where the
  loop realises Eq. (10) and is slow against the sampling: on the paper's
  arm the model-based law on an exact model within 10 % at ω_n T ≤ 0.1 and
  ζ = 0.3–0.5; the DOB reads 1.3–1.5 times high; a critically damped
  contact does not ring and ω_n T > :data:`MAX_RINGING_OMEGA_T` is refused
  (None). A cross-check, or the fallback when δ does not move beyond its
  noise (an encoder too coarse for a stiff wall).

``"auto"`` fits; given ``normal_inertia`` and ``alpha`` it adds the ringing
value (:attr:`StiffnessEstimate.ringing_stiffness`) and returns it alone
only when δ does not move.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from hic._validation import check_count, check_positive
from hic.control.stiffness_estimator import deming_slope
from hic.exceptions import HicError, InvalidInput
from hic.logs.log import SimulationLog
from hic.model.surfaces import Plane, Surface

DEFAULT_WINDOW_S = 0.3
"""Length of the first contact the fit reads, from touchdown [s]."""
DEFAULT_THRESHOLD_FRACTION = 0.1
"""Default ``force_threshold``: this fraction of the log's 99th-percentile λ."""
MIN_SAMPLES = 10
"""Fewest contact rows a fit takes."""
MAX_RINGING_OMEGA_T = 0.15
"""The ringing method needs ω_n T below this (a contact mode slow against the sampling)."""
_HUBER = 1.345  # Huber's constant, in robust standard deviations of the residuals
_IRLS_ITERATIONS = 30
_SCALE_FLOOR = 0.02  # least residual scale of the Huber weights, a fraction of λ's range
_MEDIAN_CHI2_1 = 0.4549  # the median of a squared standard normal variable
_CORRELATED = 0.5  # third differences of δ and λ correlated above this are motion
_OUTLIER = 5.0  # third differences above this many medians are a ramp or a spike
_MAX_CORRELATION = 0.95  # cap on the residuals' lag-1 correlation in the standard error
_T_975 = {1: 12.71, 2: 4.303, 3: 3.182, 4: 2.776, 5: 2.571, 6: 2.447, 8: 2.306, 10: 2.228}
_T_975.update({15: 2.131, 20: 2.086, 30: 2.042, 60: 2.000, 120: 1.980})  # Student's t(0.975)


class StiffnessEstimateFailed(HicError, ValueError):
    """The log cannot give a contact stiffness.

    Attributes:
        condition: ``"no_contact"``, ``"too_few_samples"``, ``"no_excitation"``
            or ``"negative_slope"``.
        reason: What was found, in words.
    """

    def __init__(self, condition: str, reason: str) -> None:
        self.condition = condition
        self.reason = reason
        super().__init__(f"cannot estimate the contact stiffness ({condition}): {reason}")


@dataclass(frozen=True)
class StiffnessEstimate:
    """A contact stiffness measured from a log (:func:`estimate_contact_stiffness`).

    Attributes:
        stiffness: k_e [N/m].
        low: Lower end of the 95 % interval [N/m] (NaN for the ringing).
        high: Upper end of the 95 % interval [N/m] (NaN for the ringing).
        method: ``"fit"`` or ``"ringing"`` (see :mod:`hic.logs.stiffness`).
        samples: Rows the estimate used.
        standard_error: Standard error of ``stiffness`` [N/m] (NaN for the ringing).
        offset: c of ``λ = k δ + c`` [N] (0 for the ringing).
        contact_offset: −c / k [m]: the δ at which the fitted force is zero,
            how far the true surface lies past ``surface`` along n̂
            (positive: the contact starts deeper than ``surface`` says).
        touchdown_time: Time of the first row above ``force_threshold`` [s].
        end_time: Time of the last row used [s].
        force_threshold: λ above which a row counts as in contact [N].
        force_range: (min, max) of λ over the rows used [N].
        penetration_range: (min, max) of δ over the rows used [m].
        penetration_noise: σ of the white noise on δ read from those rows [m].
        force_noise: σ of the white noise on λ read from those rows [N].
        ringing_stiffness: The ringing method's k_e [N/m] (a cross-check), or
            None: no ``normal_inertia`` and ``alpha``, no ringing (complex
            poles), or ω_n T above :data:`MAX_RINGING_OMEGA_T`.
        natural_frequency: ω_n of the contact mode [rad/s], or None.
    """

    stiffness: float
    low: float
    high: float
    method: str
    samples: int
    standard_error: float
    offset: float
    contact_offset: float
    touchdown_time: float
    end_time: float
    force_threshold: float
    force_range: tuple[float, float]
    penetration_range: tuple[float, float]
    penetration_noise: float = 0.0
    force_noise: float = 0.0
    ringing_stiffness: float | None = None
    natural_frequency: float | None = None

    @property
    def relative_uncertainty(self) -> float:
        """Half the 95 % interval over the estimate (NaN for the ringing)."""
        return 0.5 * (self.high - self.low) / self.stiffness


def compute_penetration(surface: Surface, position: np.ndarray) -> np.ndarray:
    """δ = ``surface.signed_distance`` of each row, shape (N,) [m]; > 0 in the material.

    Args:
        surface: The contact surface.
        position: End-effector positions, shape (N, 3) or (N, 2) [m] (planar: z = 0).

    Raises:
        InvalidInput: If ``position`` has another shape.
    """
    points = np.asarray(position, dtype=float)
    if points.ndim != 2 or points.shape[1] not in (2, 3):
        raise InvalidInput("log.position", "shape (N, 3) or (N, 2)", f"shape {points.shape}")
    if points.shape[1] == 2:
        points = np.column_stack([points, np.zeros(len(points))])
    if isinstance(surface, Plane):
        return (points @ surface.coefficients + surface.offset) / surface.gradient_norm
    return np.array([surface.signed_distance(point) for point in points])


def _t_quantile(dof: int) -> float:
    """Student's t 97.5 % quantile for ``dof`` degrees of freedom (rounded up)."""
    return _T_975[max(key for key in _T_975 if key <= max(dof, 1))]


def _noise_of(x: np.ndarray, y: np.ndarray) -> tuple[float, float, bool]:
    """(σ_x², σ_y², x exact): white noise, from the medians of the squared third differences.

    A third difference of white noise of variance σ² has variance 20σ², the
    median of a squared normal variable 0.455 times its mean; a smooth
    response's own third differences are small against that, and the median
    ignores a fast loading's few rows or a spike. If the third differences
    of x and y move together (correlated above :data:`_CORRELATED`, the
    outliers left out), what differencing leaves is motion along the line,
    not noise: x counts as exact (least squares, which force spikes do not
    tilt as Deming's slope for that ratio would).
    """
    if len(x) < 8:
        return 0.0, 0.0, True
    third_x = x[3:] - 3.0 * x[2:-1] + 3.0 * x[1:-2] - x[:-3]
    third_y = y[3:] - 3.0 * y[2:-1] + 3.0 * y[1:-2] - y[:-3]
    size_x, size_y = np.abs(third_x), np.abs(third_y)
    keep = (size_x <= _OUTLIER * np.median(size_x)) & (size_y <= _OUTLIER * np.median(size_y))
    kept_x, kept_y = third_x[keep], third_y[keep]
    power = math.sqrt(float(kept_x @ kept_x) * float(kept_y @ kept_y))
    correlated = power == 0.0 or float(kept_x @ kept_y) > _CORRELATED * power
    scale = 20.0 * _MEDIAN_CHI2_1
    return (
        float(np.median(third_x * third_x)) / scale,
        float(np.median(third_y * third_y)) / scale,
        correlated,
    )


def _deming_line(
    x: np.ndarray, y: np.ndarray, noise: tuple[float, float, bool]
) -> tuple[float, float, np.ndarray]:
    """Slope, intercept and weights of ``y = k x + c`` with noise on both, Huber IRLS.

    Deming's regression (:func:`hic.control.stiffness_estimator.deming_slope`)
    for ``noise`` (:func:`_noise_of`). The first pass is least squares of y
    on x, which force spikes tilt little; the residuals' scale is at least
    :data:`_SCALE_FLOOR` of the force range, so that on exact data the few
    rows of a fast loading (which carry the slope) are not taken for outliers.
    """
    weights = np.ones_like(x)
    floor = _SCALE_FLOOR * float(np.ptp(y))
    slope = intercept = 0.0
    for iteration in range(_IRLS_ITERATIONS):
        total = weights.sum()
        dx, dy = x - weights @ x / total, y - weights @ y / total
        sxx, sxy, syy = weights @ (dx * dx), weights @ (dx * dy), weights @ (dy * dy)
        if sxx <= 0.0 or sxy == 0.0:
            return math.nan, math.nan, weights
        if iteration:
            noise_x = 0.0 if noise[2] else noise[0]
            new_slope = deming_slope(float(sxx), float(sxy), float(syy), noise[1], noise_x)
        else:
            new_slope = float(sxy / sxx)
        intercept = float(weights @ y / total - new_slope * (weights @ x) / total)
        converged = iteration > 1 and abs(new_slope - slope) <= 1e-10 * abs(new_slope)
        slope = new_slope
        if converged:
            break
        residual = y - slope * x - intercept
        scale = max(1.4826 * float(np.median(np.abs(residual - np.median(residual)))), floor)
        size = np.abs(residual) / (_HUBER * scale)
        weights = np.where(size <= 1.0, 1.0, 1.0 / np.maximum(size, 1.0))
    return slope, intercept, weights


def _slope_error(
    x: np.ndarray, y: np.ndarray, line: tuple[float, float], weights: np.ndarray
) -> float:
    """Standard error of the slope: residual variance over the spread of the true δ.

    ``var k = s² / S × (1 + ρ) / (1 − ρ)``: s² the weighted residual variance
    (sensor noise, k² σ_δ², whatever the line does not explain); S = Sxy / k
    the spread of the true δ (the covariance, which independent noise does
    not inflate as it does Sxx); ρ the residuals' lag-1 correlation (the
    AR(1) inflation: rows 2 ms apart are not independent). Inf when S ≤ 0.
    """
    slope, intercept = line
    residual = y - slope * x - intercept
    total = weights.sum()
    dx, dy = x - weights @ x / total, y - weights @ y / total
    spread = float(weights @ (dx * dy)) / slope
    if spread <= 0.0 or total <= 2.0:
        return math.inf
    variance = float(weights @ (residual * residual)) / (total - 2.0)
    centred = residual - residual.mean()
    power = float(centred @ centred)
    rho = float(centred[1:] @ centred[:-1]) / power if power > 0.0 else 0.0
    rho = min(max(rho, 0.0), _MAX_CORRELATION)
    return math.sqrt(variance / spread * (1.0 + rho) / (1.0 - rho))


def _ringing(log: SimulationLog, force: np.ndarray, touchdown: int, window: float) -> float | None:
    """ω_n [rad/s] of λ ringing after touchdown (complex AR(2) poles), or None.

    The AR(2) with a constant is fitted over the stretch of λ > 0 around
    touchdown, from its start, for at most ``window``.
    """
    pressing = np.isfinite(force) & (force > 0.0)
    start = stop = touchdown
    while start > 0 and pressing[start - 1]:
        start -= 1
    while stop < len(force) and pressing[stop] and log.time[stop] <= log.time[start] + window:
        stop += 1
    stretch = force[start:stop]
    if len(stretch) < 8:
        return None
    design = np.column_stack([stretch[1:-1], stretch[:-2], np.ones(len(stretch) - 2)])
    coefficients, *_ = np.linalg.lstsq(design, stretch[2:], rcond=None)
    poles = np.roots([1.0, -float(coefficients[0]), -float(coefficients[1])])
    if np.all(np.isreal(poles)) or np.any(np.abs(poles) >= 1.0):
        return None  # no ringing (or a growing one)
    period = float(np.median(np.diff(log.time[start:stop])))
    return float(abs(np.log(poles[0])) / period)  # |s| = ω_n of the complex pair


def _contact_rows(
    log: SimulationLog, force: np.ndarray, depth: np.ndarray, threshold: float | None, window: float
) -> tuple[np.ndarray, float, int]:
    """Indices of the first contact's rows (λ > threshold within ``window`` of touchdown)."""
    finite = np.isfinite(force) & np.isfinite(depth)
    peak = float(np.percentile(force[finite], 99.0)) if np.any(finite) else 0.0
    if threshold is None:
        if peak <= 0.0:
            raise StiffnessEstimateFailed(
                "no_contact", "λ is above 0 N in fewer than 1 % of the rows of the log"
            )
        threshold = DEFAULT_THRESHOLD_FRACTION * peak
    above = finite & (force > threshold)
    if not np.any(above):
        raise StiffnessEstimateFailed("no_contact", f"λ is never above {threshold:.3g} N")
    touchdown = int(np.argmax(above))
    rows = np.flatnonzero(above & (log.time <= log.time[touchdown] + window))
    return rows, threshold, touchdown


def estimate_contact_stiffness(
    log: SimulationLog,
    surface: Surface,
    *,
    window: float = DEFAULT_WINDOW_S,
    method: str = "auto",
    force_threshold: float | None = None,
    normal_inertia: float | None = None,
    alpha: float | None = None,
    min_samples: int = MIN_SAMPLES,
) -> StiffnessEstimate:
    """The contact stiffness k_e [N/m] of a log's first contact, with its 95 % interval.

    The methods, and when each is used, are in :mod:`hic.logs.stiffness`:
    by default a robust line through the measured λ against δ from
    touchdown, of which only the slope counts (a surface a few mm off, a
    model error that shifts the end effector, do not bias it).

    Args:
        log: A run that touches the surface (:func:`hic.simulate`, or a
            :class:`hic.LogRecorder` of your own loop).
        surface: The surface touched; its signed distance gives δ along n̂
            (an offset of it does not matter).
        window: How long after touchdown to read [s], > 0.
        method: ``"auto"``, ``"fit"`` or ``"ringing"``.
        force_threshold: λ above which a row is in contact [N], > 0; None:
            10 % of the log's 99th-percentile λ.
        normal_inertia: W_nn of the contact mode [kg], for the ringing.
        alpha: α of Eq. (10) of the controller that ran, for the ringing.
        min_samples: Fewest rows the estimate takes, >= 3.

    Returns:
        The estimate.

    Raises:
        StiffnessEstimateFailed: No contact in the log (``"no_contact"``);
            fewer than ``min_samples`` rows in contact (``"too_few_samples"``);
            δ not moving beyond its noise, and no ringing to fall back on
            (``"no_excitation"``); a slope ≤ 0 (``"negative_slope"``: λ falls
            as δ grows; is n̂ the right way round? see :mod:`hic.model.surfaces`).
        InvalidInput: On a bad argument (naming it).
    """
    if not isinstance(log, SimulationLog):
        raise InvalidInput("log", "a hic.SimulationLog", type(log).__name__)
    if not isinstance(surface, Surface):
        raise InvalidInput("surface", "a hic.Surface", type(surface).__name__)
    if method not in ("auto", "fit", "ringing"):
        raise InvalidInput("method", "one of ['auto', 'fit', 'ringing']", repr(method))
    window = check_positive("window", window)
    minimum = check_count("min_samples", min_samples, minimum=3)
    if force_threshold is not None:
        force_threshold = check_positive("force_threshold", force_threshold)
    inertia = None if normal_inertia is None else check_positive("normal_inertia", normal_inertia)
    gain = None if alpha is None else check_positive("alpha", alpha)
    if method == "ringing" and (inertia is None or gain is None):
        raise InvalidInput("normal_inertia", "W_nn [kg] and alpha for method='ringing'", "None")
    period = float(np.median(np.diff(log.time))) if len(log.time) > 1 else log.sample_period

    force = np.asarray(log.force_normal, dtype=float)
    depth = compute_penetration(surface, log.position)
    rows, threshold, touchdown = _contact_rows(log, force, depth, force_threshold, window)
    if len(rows) < minimum:
        raise StiffnessEstimateFailed(
            "too_few_samples",
            f"{len(rows)} rows with λ > {threshold:.3g} N in the {window:g} s after touchdown "
            f"(t = {log.time[touchdown]:.4g} s), fewer than min_samples = {minimum}",
        )
    x, y = depth[rows], force[rows]
    ringing = natural = None
    if inertia is not None and gain is not None:
        natural = _ringing(log, force, touchdown, window)
        if natural is not None and natural * period <= MAX_RINGING_OMEGA_T:
            ringing = inertia * natural**2 / gain
        else:
            natural = None
    noise = _noise_of(x, y)
    still = float(np.ptp(x)) <= max(1e-12 * float(np.abs(x).max()), 3.0 * math.sqrt(noise[0]))
    if method == "ringing" or (method == "auto" and still and ringing is not None):
        if ringing is None:
            raise StiffnessEstimateFailed(
                "no_excitation",
                f"no ringing of λ after touchdown (complex poles) with ω_n T <= "
                f"{MAX_RINGING_OMEGA_T:g} (T = {period:.3g} s)",
            )
        name, stiffness, error, intercept = "ringing", ringing, math.nan, 0.0
        low = high = math.nan
    else:
        name, (stiffness, intercept, error) = "fit", _fit(x, y, noise, still)
        half = _t_quantile(len(rows) - 2) * error
        low, high = max(stiffness - half, 0.0), stiffness + half
    return StiffnessEstimate(
        stiffness=stiffness,
        low=low,
        high=high,
        method=name,
        samples=len(rows),
        standard_error=error,
        offset=intercept,
        contact_offset=-intercept / stiffness,
        touchdown_time=float(log.time[touchdown]),
        end_time=float(log.time[rows[-1]]),
        force_threshold=threshold,
        force_range=(float(y.min()), float(y.max())),
        penetration_range=(float(x.min()), float(x.max())),
        penetration_noise=math.sqrt(noise[0]),
        force_noise=math.sqrt(noise[1]),
        ringing_stiffness=ringing,
        natural_frequency=natural,
    )


def _fit(
    x: np.ndarray, y: np.ndarray, noise: tuple[float, float, bool], still: bool
) -> tuple[float, float, float]:
    """Slope, intercept and the slope's standard error of the fit, or the reason it fails."""
    if not still:
        slope, intercept, weights = _deming_line(x, y, noise)
        if slope <= 0.0:
            raise StiffnessEstimateFailed(
                "negative_slope",
                f"λ against δ has the slope {slope:.4g} N/m over {len(x)} rows: λ falls as "
                "the end effector goes deeper; is n̂ the right way round (see hic.model."
                f"surfaces), or does δ's noise (σ = {math.sqrt(noise[0]):.3g} m) swamp its "
                f"motion ({np.ptp(x):.3g} m)?",
            )
        if slope > 0.0:
            error = _slope_error(x, y, (slope, intercept), weights)
            if math.isfinite(error):
                return slope, intercept, error
    raise StiffnessEstimateFailed(
        "no_excitation",
        f"δ moves {np.ptp(x):.3g} m over the {len(x)} contact rows, no more than its noise "
        f"(σ = {math.sqrt(noise[0]):.3g} m); give normal_inertia and alpha for the "
        "ringing method",
    )


__all__ = [
    "DEFAULT_THRESHOLD_FRACTION",
    "DEFAULT_WINDOW_S",
    "MAX_RINGING_OMEGA_T",
    "MIN_SAMPLES",
    "StiffnessEstimate",
    "StiffnessEstimateFailed",
    "compute_penetration",
    "estimate_contact_stiffness",
]
