"""Discrete-time stability of the contact mode: Eq. (14) and Eqs. (15)-(19) at T.

In contact the normal row of Eq. (10) is a mass–spring–damper,
``W_nn δ̈ + B_fd δ̇ + α k_e δ = α λ_d``, but only in continuous time. The
controller samples δ̇ and λ every control period T and holds its force
(zero-order hold), while the wall ``λ = k_e δ`` acts continuously. Along n̂
(S = 0 on the normal row, deviations from the equilibrium δ* = λ_d / k_e):

* plant between ticks: ``W δ̈(t) = u_k − k_e δ(t)``, discretised exactly
  (closed-form matrix exponential of the undamped oscillator, ω = √(k_e/W));
* model-based law, Eq. (14): ``u_k = −B_fd v_k + (1 − α) λ_m,k`` (the
  held ``(1 − α) λ_m`` against the continuous spring is what T changes);
* DOB law, Eqs. (15)-(19) as :class:`~hic.control.laws.DisturbanceObserverLaw`
  computes them: ``a_k = (v_k − v_{k−1})/T``,
  ``f_dist,k = f_in,k−1 − Ŵ a_k − λ_m,k``, ``est_k = Q(z) f_dist`` (the
  :class:`~hic.control.qfilter.QFilter` recursion), ``f_in,k = f_ref,k + est_k`` with
  ``f_ref,k = −B_fd v_k + (1 − α) λ_m,k`` and ``Ŵ = nominal_inertia_ratio · W``;
* force sensor delayed by d ticks: ``λ_m,k = k_e δ_{k−d}``.

The closed loop is one linear map ``X_{k+1} = A X_k`` over the state
``X = (δ, v[, v_{k−1}, f_in,k−1, z1, z2], δ_{k−1}, …, δ_{k−d})`` (the bracket for
the DOB only; z1, z2 are the Q-filter's transposed-direct-form-II states).
Constant terms (λ_d, gravity, an η mismatch) shift the equilibrium, not A.
The model is exact for this scalar loop (checked against the recurrence in
the tests) and matches the real closed loop of hic on a point-mass robot in
239 of 240 random cells (``docs/make_stability_figures.py``). On a
multi-axis arm, W_c couples n̂ to the tangential axes, which are soft (K_d,
B_pd) on the contact's time scale: the wall then meets the inertia
``1 / (n̂ᵀ W⁻¹ n̂)`` (:func:`effective_normal_inertia`), smaller than
``n̂ᵀ W n̂``; with it the analysis predicts the paper's 2-link arm and the
Kinova, with ``n̂ᵀ W n̂`` it does not. Not modelled: the unilateral contact
(linear only while λ > 0), the tangential damping B_pd seen by the contact
mode, and actuator saturation.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field, replace
from typing import TYPE_CHECKING, NamedTuple

import numpy as np
import numpy.typing as npt

from hic._validation import check_positive
from hic.control.qfilter import QFilter
from hic.exceptions import (
    ContactStabilityWarning,
    InvalidGains,
    InvalidParameter,
    InvalidShape,
    UnstableContact,
)

if TYPE_CHECKING:
    from hic.control.controller import HybridImpedanceController

LAWS = ("model_based", "dob")
"""Laws the analysis covers (the names of :func:`hic.control.laws.make_law`)."""

_GRID_PER_DECADE = 24
"""Log-grid density of the scans over B_fd and k_e (a step of 10 %)."""
_SEARCH_PER_DECADE = 6
"""Log-grid density of the B_fd search of the design (a step of 47 %)."""
_BISECTIONS = 20
"""Bisection (and golden-section) steps that refine a value found on a grid."""
_RATIO_ATOL = 1e-9
"""Tolerance on an achieved damping ratio."""
_STIFFNESS_TOP = 1e13
"""Stiffest environment scanned by :func:`max_stable_stiffness` [N/m]."""

_SCANNABLE = ("environment_stiffness", "alpha", "damping_force", "normal_inertia")


@dataclass(frozen=True)
class ContactLoop:
    """The sampled contact loop along n̂: plant, law and timing.

    Attributes:
        control_period: T [s], > 0.
        environment_stiffness: k_e [N/m], > 0.
        alpha: α of Eq. (10), > 0.
        damping_force: B_fd [N s/m], > 0.
        normal_inertia: W_nn, the *true* inertia of the contact mode along n̂
            [kg], > 0: for a multi-axis arm ``1 / (n̂ᵀ W⁻¹ n̂)``
            (:func:`effective_normal_inertia`), not ``n̂ᵀ W n̂``.
        law: ``"model_based"`` (Eq. (14)) or ``"dob"`` (Eqs. (15)-(19)).
        nominal_inertia_ratio: Ŵ / W of the DOB's nominal model (the
            ``mass_scale`` of the nominal robot), > 0; unused by Eq. (14),
            whose normal row does not contain W.
        q_cutoff_hz: −3 dB frequency of the Q-filter of Eq. (19) [Hz]; below
            the Nyquist frequency for the DOB.
        prewarp: Pre-warp the Q-filter's bilinear transform.
        delay_ticks: d, whole control periods by which the force sample is
            late (0: λ measured at the tick), ≥ 0.

    Raises:
        InvalidParameter: On a bad period, stiffness, inertia, law, ratio,
            prewarp or delay (naming the field).
        InvalidGains: On a bad α, B_fd or Q-filter cut-off.
    """

    control_period: float
    environment_stiffness: float
    alpha: float
    damping_force: float
    normal_inertia: float
    law: str = "model_based"
    nominal_inertia_ratio: float = 1.0
    q_cutoff_hz: float = 60.0
    prewarp: bool = True
    delay_ticks: int = 0
    _q: tuple[float, ...] = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        checks = (
            ("control_period", InvalidParameter),
            ("environment_stiffness", InvalidParameter),
            ("alpha", InvalidGains),
            ("damping_force", InvalidGains),
            ("normal_inertia", InvalidParameter),
            ("nominal_inertia_ratio", InvalidParameter),
            ("q_cutoff_hz", InvalidGains),
        )
        for name, error in checks:
            object.__setattr__(self, name, check_positive(name, getattr(self, name), error))
        if self.law not in LAWS:
            raise InvalidParameter("law", f"one of {list(LAWS)}", repr(self.law))
        if not isinstance(self.prewarp, bool):
            raise InvalidParameter("prewarp", "True or False", repr(self.prewarp))
        delay = self.delay_ticks
        if isinstance(delay, bool) or not isinstance(delay, (int, np.integer)) or delay < 0:
            raise InvalidParameter("delay_ticks", "an integer >= 0 [ticks]", repr(delay))
        object.__setattr__(self, "delay_ticks", int(delay))
        q = (0.0,) * 5
        if self.law == "dob":
            nyquist = 0.5 / self.control_period
            if self.q_cutoff_hz >= nyquist:
                raise InvalidGains(
                    "q_cutoff_hz",
                    f"a Q-filter cut-off below the Nyquist frequency {nyquist:g} Hz",
                    repr(self.q_cutoff_hz),
                )
            qfilter = QFilter(self.q_cutoff_hz, self.control_period, 1, prewarp=self.prewarp)
            (b0, b1, b2), (_, a1, a2) = qfilter.numerator, qfilter.denominator
            q = (float(b0), float(b1), float(b2), float(a1), float(a2))
        object.__setattr__(self, "_q", q)

    @property
    def state_names(self) -> tuple[str, ...]:
        """Names of the entries of the closed-loop state X, in order."""
        dob = ("v_prev", "f_in_prev", "z1", "z2") if self.law == "dob" else ()
        delayed = tuple(f"delta_k-{i}" for i in range(1, self.delay_ticks + 1))
        return ("delta", "v", *dob, *delayed)

    def with_(self, **changes: float | int | str | bool) -> ContactLoop:
        """A copy with some fields changed (validated again)."""
        return replace(self, **changes)  # type: ignore[arg-type]


@dataclass(frozen=True)
class ContactStability:
    """Eigen-analysis of :func:`closed_loop_matrix`.

    Attributes:
        loop: The loop analysed.
        eigenvalues: Eigenvalues z of the closed-loop matrix, complex.
        spectral_radius: max |z|.
        damping_ratio: Smallest discrete damping ratio ``ζ = −Re(s)/|s|``,
            ``s = ln(z)/T``, over the modes (< 0 for an unstable mode, 1 for a
            real positive z; a real negative z, the oscillation at Nyquist,
            has ζ < 1).
        margin: 1 − spectral_radius (> 0: stable).
        stable: spectral_radius < 1.
    """

    loop: ContactLoop
    eigenvalues: np.ndarray
    spectral_radius: float
    damping_ratio: float
    margin: float
    stable: bool


@dataclass(frozen=True)
class ForceDampingDesign:
    """Result of :func:`design_force_damping`.

    Attributes:
        damping_force: B_fd [N s/m].
        damping_ratio: Achieved ζ, worst case over the k_e and W_nn ranges.
        requested_ratio: The ζ asked for.
        margin: 1 − spectral radius, worst case over the ranges.
        achieved: True if ``damping_ratio`` reaches ``requested_ratio``.
    """

    damping_force: float
    damping_ratio: float
    requested_ratio: float
    margin: float
    achieved: bool


class StabilityMap(NamedTuple):
    """Stability over a grid of two loop parameters (:func:`stability_map`)."""

    x_name: str
    """Field of :class:`ContactLoop` along the columns."""
    x: np.ndarray
    """Its values, shape (nx,)."""
    y_name: str
    """Field along the rows."""
    y: np.ndarray
    """Its values, shape (ny,)."""
    spectral_radius: np.ndarray
    """Shape (ny, nx); < 1 is stable."""
    damping_ratio: np.ndarray
    """Smallest discrete ζ over the modes, shape (ny, nx)."""


# ------------------------------------------------------------------ the model
def _matrices(
    loop: ContactLoop,
    stiffness: npt.ArrayLike,
    alpha: npt.ArrayLike,
    damping: npt.ArrayLike,
    inertia: npt.ArrayLike,
) -> np.ndarray:
    """Closed-loop matrices for broadcast arrays of k_e, α, B_fd, W: shape (..., n, n)."""
    k, a, b, w = np.broadcast_arrays(
        *(np.asarray(x, dtype=float) for x in (stiffness, alpha, damping, inertia))
    )
    shape = k.shape
    k, a, b, w = (x.ravel() for x in (k, a, b, w))
    period, delay, dob = loop.control_period, loop.delay_ticks, loop.law == "dob"
    count, n = k.size, len(loop.state_names)
    # Exact ZOH of W δ̈ = u − k_e δ: Φ = exp(A_c T), Γ = ∫₀ᵀ exp(A_c t) dt B_c.
    omega = np.sqrt(k / w)
    theta = omega * period
    cos, sin = np.cos(theta), np.sin(theta)
    phi = ((cos, sin / omega), (-omega * sin, cos))
    gamma = (2.0 * np.sin(0.5 * theta) ** 2 / k, sin / (omega * w))
    eye = np.eye(n)

    def unit(index: int) -> np.ndarray:
        return np.broadcast_to(eye[index], (count, n))

    first_delayed = 6 if dob else 2
    force = k[:, None] * unit(first_delayed + delay - 1 if delay else 0)  # λ_m,k
    command = -b[:, None] * unit(1) + (1.0 - a)[:, None] * force
    matrix = np.zeros((count, n, n))
    if dob:
        b0, b1, b2, a1, a2 = loop._q
        nominal = loop.nominal_inertia_ratio * w / period
        disturbance = unit(3) - nominal[:, None] * (unit(1) - unit(2)) - force  # Eq. (16)
        estimate = b0 * disturbance + unit(4)  # Q f_dist, Eq. (19)
        command = command + estimate
        matrix[:, 2] = unit(1)
        matrix[:, 3] = command
        matrix[:, 4] = b1 * disturbance - a1 * estimate + unit(5)
        matrix[:, 5] = b2 * disturbance - a2 * estimate
    for row in (0, 1):
        matrix[:, row] = (
            phi[row][0][:, None] * unit(0)
            + phi[row][1][:, None] * unit(1)
            + gamma[row][:, None] * command
        )
    if delay:
        matrix[:, first_delayed, 0] = 1.0
        for i in range(1, delay):
            matrix[:, first_delayed + i, first_delayed + i - 1] = 1.0
    return matrix.reshape((*shape, n, n))


def _damping_ratios(eigenvalues: np.ndarray, period: float) -> np.ndarray:
    """ζ = −Re(s)/|s| with s = ln(z)/T, elementwise (1 at z = 0, 0 at z = 1)."""
    magnitude = np.abs(eigenvalues)
    with np.errstate(divide="ignore", invalid="ignore"):
        real = np.log(magnitude) / period
        modulus = np.hypot(real, np.angle(eigenvalues) / period)
        ratio = -real / modulus
    ratio = np.where(magnitude < 1e-300, 1.0, ratio)
    return np.where(modulus == 0.0, 0.0, ratio)


def _spectrum(loop: ContactLoop, *args: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
    """Spectral radius and smallest ζ for broadcast (k_e, α, B_fd, W) arrays."""
    eigenvalues = np.linalg.eigvals(_matrices(loop, *args))
    radius = np.abs(eigenvalues).max(axis=-1)
    return radius, _damping_ratios(eigenvalues, loop.control_period).min(axis=-1)


def closed_loop_matrix(loop: ContactLoop) -> np.ndarray:
    """The closed-loop matrix A of ``X_{k+1} = A X_k`` (module docstring).

    Args:
        loop: The contact loop; the state is ``loop.state_names``.

    Returns:
        A, shape (n, n) with n = 2 (+ 4 for the DOB) + d.
    """
    return _matrices(
        loop, loop.environment_stiffness, loop.alpha, loop.damping_force, loop.normal_inertia
    )


def contact_stability(loop: ContactLoop) -> ContactStability:
    """Eigenvalues, spectral radius, damping ratio and margin of the sampled contact loop.

    Args:
        loop: The contact loop.

    Returns:
        The analysis; ``stable`` means the contact mode of Eq. (10) decays
        at the control period (as long as the contact holds).
    """
    eigenvalues = np.linalg.eigvals(closed_loop_matrix(loop))
    radius = float(np.abs(eigenvalues).max())
    ratio = float(_damping_ratios(eigenvalues, loop.control_period).min())
    return ContactStability(loop, eigenvalues, radius, ratio, 1.0 - radius, radius < 1.0)


def stability_map(
    loop: ContactLoop,
    x_name: str,
    x: npt.ArrayLike,
    y_name: str,
    y: npt.ArrayLike,
) -> StabilityMap:
    """Spectral radius and damping ratio over a grid of two parameters of ``loop``.

    Args:
        loop: The other parameters.
        x_name: One of ``environment_stiffness``, ``damping_force``, ``alpha``,
            ``normal_inertia``, along the columns.
        x: Its values, shape (nx,).
        y_name: Another of those, along the rows.
        y: Its values, shape (ny,).

    Raises:
        InvalidParameter: On an unknown or repeated name, or values not > 0.
    """
    for name in (x_name, y_name):
        if name not in _SCANNABLE:
            raise InvalidParameter("x_name/y_name", f"one of {list(_SCANNABLE)}", repr(name))
    if x_name == y_name:
        raise InvalidParameter("y_name", f"a field other than {x_name!r}", repr(y_name))
    columns, rows = (np.atleast_1d(np.asarray(v, dtype=float)) for v in (x, y))
    for name, axis in ((x_name, columns), (y_name, rows)):
        if axis.ndim != 1 or not (np.isfinite(axis).all() and (axis > 0.0).all()):
            raise InvalidParameter(name, "a 1-D sequence of finite values > 0", repr(axis))
    values = {name: np.asarray(getattr(loop, name)) for name in _SCANNABLE}
    values[x_name], values[y_name] = columns[None, :], rows[:, None]
    radius, ratio = _spectrum(loop, *(values[name] for name in _SCANNABLE))
    return StabilityMap(x_name, columns, y_name, rows, radius, ratio)


def effective_normal_inertia(inertia: npt.ArrayLike, normal: npt.ArrayLike) -> float:
    """Inertia of the contact mode along n̂ of a multi-axis arm: ``1 / (n̂ᵀ W⁻¹ n̂)`` [kg].

    The ``normal_inertia`` to give this module for a real arm. With
    ``M_d = W_c`` the closed loop is inertially coupled (Section 3.1): the
    tangential axes are soft (K_d, B_pd) on the time scale of the stiff
    contact mode, so the wall meets the apparent inertia ``1 / (n̂ᵀ W⁻¹ n̂)``,
    which is at most ``n̂ᵀ W n̂`` (:meth:`hic.model.TaskDynamics.inertia_along`),
    equal only when n̂ is an eigenvector of W (the point mass of
    ``robots/point_mass_xy``). Using ``n̂ᵀ W n̂`` over-estimates the inertia,
    hence the stable B_fd (e.g. 0.53 kg instead of 0.38 kg on the Kinova
    pressing on a table: the continuous-time B_fd is then wrongly predicted
    stable and loses contact).

    Args:
        inertia: Task inertia W of Eq. (9), shape (m, m) [kg, kg m, kg m²].
        normal: Unit normal n̂ in task coordinates, shape (k,) (the
            translational rows) or (m,).

    Returns:
        The effective inertia [kg].

    Raises:
        InvalidShape: On mismatched shapes.
        InvalidParameter: If W is not symmetric positive definite.
    """
    matrix = np.asarray(inertia, dtype=float)
    direction = np.asarray(normal, dtype=float).ravel()
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1] or direction.size > matrix.shape[0]:
        raise InvalidShape(
            "normal",
            "W of shape (m, m) and n̂ of at most m components",
            f"W {matrix.shape}, n̂ {direction.shape}",
        )
    padded = np.zeros(matrix.shape[0])
    padded[: direction.size] = direction
    try:
        value = float(padded @ np.linalg.solve(matrix, padded))
    except np.linalg.LinAlgError as err:
        raise InvalidParameter(
            "inertia", "an invertible task inertia W", "a singular matrix"
        ) from err
    if not (math.isfinite(value) and value > 0.0):
        raise InvalidParameter("inertia", "a positive definite W", f"n̂ᵀ W⁻¹ n̂ = {value}")
    return float(padded @ padded) / value


# -------------------------------------------------------------- scans and design
def _boundary(test: Callable[[float], bool], good: float, bad: float) -> float:
    """Bisect (log scale) between ``test(good)`` True and ``test(bad)`` False; the good end."""
    for _ in range(_BISECTIONS):
        middle = math.sqrt(good * bad)
        if test(middle):
            good = middle
        else:
            bad = middle
    return good


def _damping_scale(loop: ContactLoop, stiffness: float, inertia: float) -> float:
    """A B_fd of the order of the stability limits [N s/m]: √(k_e W) or Ŵ/T."""
    nominal = max(1.0, loop.nominal_inertia_ratio) if loop.law == "dob" else 1.0
    return max(math.sqrt(stiffness * inertia), nominal * inertia / loop.control_period)


def _stable_intervals(loop: ContactLoop) -> list[tuple[float, float, float]]:
    """Stable B_fd intervals ``(low, high, smallest radius)`` of the scan, ends refined."""
    scale = _damping_scale(loop, loop.environment_stiffness, loop.normal_inertia)
    grid = scale * np.logspace(-6.0, 3.0, 9 * _GRID_PER_DECADE + 1)
    radius, _ = _spectrum(loop, loop.environment_stiffness, loop.alpha, grid, loop.normal_inertia)
    stable = radius < 1.0

    def test(damping: float) -> bool:
        return contact_stability(replace(loop, damping_force=damping)).stable

    intervals = []
    for start in np.flatnonzero(stable & ~np.r_[False, stable[:-1]]):
        end = start
        while end + 1 < grid.size and stable[end + 1]:
            end += 1
        low = 0.0 if start == 0 else _boundary(test, grid[start], grid[start - 1])
        last = end == grid.size - 1
        high = math.inf if last else _boundary(test, grid[end], grid[end + 1])
        intervals.append((low, high, float(radius[start : end + 1].min())))
    return intervals


def stable_damping_interval(loop: ContactLoop) -> tuple[float, float] | None:
    """The range of B_fd that keeps the sampled contact stable, other parameters fixed.

    ``loop.damping_force`` is ignored. B_fd is scanned on a log grid (10 %
    steps from 10⁻⁶ to 10³ times max(√(k_e W), Ŵ/T)) and the ends are
    refined by bisection. If the scan finds several stable intervals (it can
    near aliasing, ω T ≈ nπ), the one holding the most stable point is
    returned; intervals narrower than a grid step can be missed.

    Args:
        loop: The contact loop.

    Returns:
        ``(low, high)`` [N s/m], an open interval; ``low = 0`` when the loop
        is stable down to the bottom of the scan (any small B_fd > 0 then
        is); None if no B_fd is stable.
    """
    intervals = _stable_intervals(loop)
    if not intervals:
        return None
    low, high, _ = min(intervals, key=lambda interval: interval[2])
    return low, high


def max_stable_stiffness(loop: ContactLoop) -> float:
    """Largest k_e for which the loop's gains stay stable [N/m].

    From ``loop.environment_stiffness``, k_e is scanned on a log grid (10 %
    steps) up to 10¹³ N/m when the loop is stable there, or down to 10⁻⁹ of
    it when it is not, and the first change is refined by bisection (log
    scale). Narrow stable bands past the first instability (aliasing,
    ω T ≈ nπ) are not counted.

    Args:
        loop: The contact loop.

    Returns:
        The limit [N/m]; ``inf`` if stable up to 10¹³ N/m; 0 if no k_e down
        to 10⁻⁹ of the loop's is stable.
    """
    start = loop.environment_stiffness

    def test(stiffness: float) -> bool:
        return contact_stability(replace(loop, environment_stiffness=stiffness)).stable

    stable_here = test(start)
    if stable_here:
        top = max(_STIFFNESS_TOP, 10.0 * start)
        grid = np.geomspace(start, top, int(_GRID_PER_DECADE * math.log10(top / start)) + 2)
    else:
        grid = start * np.logspace(0.0, -9.0, 9 * _GRID_PER_DECADE + 1)
    radius, _ = _spectrum(loop, grid, loop.alpha, loop.damping_force, loop.normal_inertia)
    changes = np.flatnonzero((radius < 1.0) != stable_here)
    if not changes.size:
        return math.inf if stable_here else 0.0
    index = int(changes[0])
    if stable_here:
        return _boundary(test, float(grid[index - 1]), float(grid[index]))
    return _boundary(test, float(grid[index]), float(grid[index - 1]))


class _WorstCase:
    """ζ and margin of one law and period, worst case over samples of k_e and W_nn."""

    def __init__(self, loop: ContactLoop, stiffness: np.ndarray, inertia: np.ndarray) -> None:
        self.loop = loop
        self.stiffness, self.inertia = stiffness, inertia

    def add(self, stiffness: float, inertia: float) -> None:
        self.stiffness = np.append(self.stiffness, stiffness)
        self.inertia = np.append(self.inertia, inertia)

    def __call__(self, damping: npt.ArrayLike) -> tuple[np.ndarray, np.ndarray]:
        """Worst ζ and worst margin for each B_fd of ``damping``, shape (M,)."""
        values = np.atleast_1d(np.asarray(damping, dtype=float))[:, None]
        radius, ratio = _spectrum(
            self.loop, self.stiffness[None, :], self.loop.alpha, values, self.inertia[None, :]
        )
        return ratio.min(axis=1), 1.0 - radius.max(axis=1)

    def ratio(self, damping: float) -> float:
        return float(self(damping)[0][0])


def _range_samples(
    name: str, value: float | tuple[float, float], per_decade: float, most: int
) -> np.ndarray:
    """A value, or log-spaced samples of a ``(low, high)`` range (ends included, ≤ ``most``)."""
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise InvalidGains(name, "a number > 0 or a (low, high) range", repr(value))
        low, high = (check_positive(name, v, InvalidGains) for v in value)
        if low > high:
            raise InvalidGains(name, "a range (low, high) with low <= high", repr(value))
        count = 1 if low == high else 2 + int(per_decade * math.log10(high / low))
        return np.geomspace(low, high, min(count, most))
    return np.array([check_positive(name, value, InvalidGains)])


def _maximise(function: Callable[[float], float], low: float, high: float) -> float:
    """Golden-section search (log scale) for the maximum of a unimodal function."""
    ratio = (math.sqrt(5.0) - 1.0) / 2.0
    a, b = math.log(low), math.log(high)
    c, d = b - ratio * (b - a), a + ratio * (b - a)
    fc, fd = function(math.exp(c)), function(math.exp(d))
    for _ in range(_BISECTIONS):
        if fc >= fd:
            b, d, fd = d, c, fc
            c = b - ratio * (b - a)
            fc = function(math.exp(c))
        else:
            a, c, fc = c, d, fd
            d = a + ratio * (b - a)
            fd = function(math.exp(d))
    return math.exp(c if fc >= fd else d)


def _best_damping(worst: _WorstCase, grid: np.ndarray, ratios: np.ndarray) -> float:
    """The B_fd maximising the worst-case ζ: the best grid point, refined."""
    index = int(np.argmax(ratios))
    low, high = grid[max(index - 1, 0)], grid[min(index + 1, grid.size - 1)]
    best = _maximise(worst.ratio, float(low), float(high))
    return best if worst.ratio(best) >= ratios[index] else float(grid[index])


def _period_text(period: float) -> str:
    return f"{period * 1e3:.3g} ms"


def _spec_text(value: float | tuple[float, float]) -> str:
    """A value or a ``(low, high)`` range, 3 significant digits."""
    if isinstance(value, (tuple, list)):
        return "–".join(f"{float(v):.3g}" for v in value)
    return f"{float(value):.3g}"


def _alternatives(loop: ContactLoop, worst: _WorstCase) -> str:
    """What would be stable when no B_fd is: the nearest α, or the longest shorter T."""
    scale = _damping_scale(loop, float(worst.stiffness.max()), float(worst.inertia.max()))
    grid = scale * np.logspace(-6.0, 3.0, 9 * _SEARCH_PER_DECADE + 1)
    options = []
    alphas = np.geomspace(0.01, 4.0, 53)
    radius, _ = _spectrum(
        loop,
        worst.stiffness[None, None, :],
        alphas[:, None, None],
        grid[None, :, None],
        worst.inertia[None, None, :],
    )
    stable_alphas = alphas[(radius.max(axis=2) < 1.0).any(axis=1)]
    if stable_alphas.size:
        nearest = stable_alphas[np.argmin(np.abs(np.log(stable_alphas / loop.alpha)))]
        options.append(f"α = {nearest:.2g}")
    for step in range(1, 21):
        period = loop.control_period * 2.0 ** (-step / 2.0)
        shorter = _WorstCase(replace(loop, control_period=period), worst.stiffness, worst.inertia)
        if (shorter(grid)[1] > 0.0).any():
            options.append(f"T = {_period_text(period)} ({1.0 / period:.4g} Hz)")
            break
    if not options:
        return "no α in [0.01, 4] and no T down to T/1000 would be stable either"
    return " or ".join(options) + " would be stable"


def _loop_text(loop: ContactLoop) -> str:
    """``k_e = …, α = …, W_nn = … at T = …`` plus the DOB and delay settings."""
    text = (
        f"k_e = {loop.environment_stiffness:.3g} N/m, α = {loop.alpha:.3g}, "
        f"W_nn = {loop.normal_inertia:.3g} kg at T = {_period_text(loop.control_period)}"
    )
    if loop.law == "dob":
        text += f" (DOB, Ŵ/W = {loop.nominal_inertia_ratio:.3g}, Q {loop.q_cutoff_hz:.3g} Hz)"
    if loop.delay_ticks:
        text += f" with the force {loop.delay_ticks} tick(s) late"
    return text


def _design(
    damping_ratio: float,
    alpha: float,
    environment_stiffness: float | tuple[float, float],
    normal_inertia: float | tuple[float, float],
    control_period: float,
    law: str,
    nominal_inertia_ratio: float,
    q_cutoff_hz: float,
    delay_ticks: int,
    prewarp: bool,
    stacklevel: int,
) -> ForceDampingDesign:
    """:func:`design_force_damping`, warning at ``stacklevel``."""
    requested = check_positive("damping_ratio", damping_ratio, InvalidGains)
    if requested > 1.0:
        raise InvalidGains(
            "damping_ratio",
            "a number in (0, 1] (the discrete ζ of the least damped mode; over-damped is 1)",
            repr(damping_ratio),
        )
    scale_alpha = check_positive("alpha", alpha, InvalidGains)
    stiffness = _range_samples("environment_stiffness", environment_stiffness, 3.0, 7)
    inertia = _range_samples("normal_inertia", normal_inertia, 3.0, 5)
    loop = ContactLoop(
        control_period,
        float(stiffness[0]),
        scale_alpha,
        1.0,
        float(inertia[0]),
        law,
        nominal_inertia_ratio,
        q_cutoff_hz,
        prewarp,
        delay_ticks,
    )
    worst = _WorstCase(loop, np.repeat(stiffness, inertia.size), np.tile(inertia, stiffness.size))
    dense_k = _range_samples("environment_stiffness", environment_stiffness, 12.0, 25)
    dense_w = _range_samples("normal_inertia", normal_inertia, 8.0, 9)
    dense = _WorstCase(loop, np.repeat(dense_k, dense_w.size), np.tile(dense_w, dense_k.size))
    scale = _damping_scale(loop, float(stiffness.max()), float(inertia.max()))
    grid = scale * np.logspace(-6.0, 3.0, 9 * _SEARCH_PER_DECADE + 1)
    for _ in range(4):  # design on the samples, verify on the dense ones
        ratios, _ = worst(grid)
        reach = np.flatnonzero(ratios >= requested - _RATIO_ATOL)
        if reach.size and reach[0] > 0:
            damping = _boundary(
                lambda b: worst.ratio(b) >= requested - _RATIO_ATOL,
                float(grid[reach[0]]),
                float(grid[reach[0] - 1]),
            )
        elif reach.size:
            damping = float(grid[0])
        else:
            damping = _best_damping(worst, grid, ratios)
        coarse_ratio, coarse_margin = (float(x[0]) for x in worst(damping))
        dense_ratio, dense_margin = (float(x[0]) for x in dense(damping))
        ratio, margin = min(coarse_ratio, dense_ratio), min(coarse_margin, dense_margin)
        if dense_ratio >= coarse_ratio - _RATIO_ATOL:
            break
        _, dense_ratios = _spectrum(loop, dense.stiffness, scale_alpha, damping, dense.inertia)
        index = int(np.argmin(dense_ratios))  # design again with the worst dense sample too
        worst.add(float(dense.stiffness[index]), float(dense.inertia[index]))
    if ratio <= 0.0:
        best = replace(loop, damping_force=damping, environment_stiffness=float(worst.stiffness[0]))
        raise UnstableContact(
            "damping_force",
            f"a B_fd with a stable contact at {_loop_text(best)}; none exists (the best, "
            f"{damping:.3g} N s/m, has margin {margin:.3g}); {_alternatives(loop, worst)}",
            f"k_e = {_spec_text(environment_stiffness)} N/m, "
            f"W_nn = {_spec_text(normal_inertia)} kg",
        )
    achieved = ratio >= requested - _RATIO_ATOL
    if not achieved:
        warnings.warn(
            f"damping ratio ζ = {requested:g} is not reachable at T = "
            f"{_period_text(control_period)} for k_e = {_spec_text(environment_stiffness)} N/m, "
            f"W_nn = {_spec_text(normal_inertia)} kg, α = {scale_alpha:g} ({law}): the best is "
            f"ζ = {ratio:.3g} at B_fd = {damping:.4g} N s/m (margin {margin:.3g})",
            ContactStabilityWarning,
            stacklevel=stacklevel,
        )
    return ForceDampingDesign(damping, ratio, requested, margin, achieved)


def design_force_damping(
    damping_ratio: float,
    alpha: float,
    environment_stiffness: float | tuple[float, float],
    normal_inertia: float | tuple[float, float],
    control_period: float,
    *,
    law: str = "model_based",
    nominal_inertia_ratio: float = 1.0,
    q_cutoff_hz: float = 60.0,
    delay_ticks: int = 0,
    prewarp: bool = True,
) -> ForceDampingDesign:
    """B_fd that gives the sampled contact mode a damping ratio ζ, worst case over ranges.

    The discrete counterpart of ``B_fd = 2 ζ √(α k_e W_nn)`` (the T → 0
    limit): the smallest B_fd whose least damped mode of
    :func:`closed_loop_matrix` has ``ζ ≥ damping_ratio`` at every sampled
    k_e and W_nn (ranges are sampled log-spaced, ends included, and the
    result is checked on a denser sampling). When no B_fd reaches ζ, the
    one that maximises the worst-case ζ, with a
    :class:`~hic.exceptions.ContactStabilityWarning`. The gain returned is
    always stable on the samples.

    Args:
        damping_ratio: ζ in (0, 1] (1: critical; the discrete ζ of a real
            positive eigenvalue is 1).
        alpha: α of Eq. (10), > 0.
        environment_stiffness: k_e [N/m], or a ``(low, high)`` range.
        normal_inertia: W_nn of the true robot [kg], or a ``(low, high)`` range.
        control_period: T [s].
        law: ``"model_based"`` or ``"dob"``.
        nominal_inertia_ratio: Ŵ/W of the DOB's nominal model.
        q_cutoff_hz: Q-filter cut-off of the DOB [Hz].
        delay_ticks: Force-sample delay [ticks].
        prewarp: Pre-warp the Q-filter.

    Returns:
        The design.

    Raises:
        InvalidGains: On a bad ζ, α, k_e or W_nn (naming it).
        InvalidParameter: On a bad period, law, ratio or delay.
        UnstableContact: If no B_fd is stable; the message says which α or
            T would be.
    """
    return _design(
        damping_ratio,
        alpha,
        environment_stiffness,
        normal_inertia,
        control_period,
        law,
        nominal_inertia_ratio,
        q_cutoff_hz,
        delay_ticks,
        prewarp,
        stacklevel=3,
    )


def describe_instability(stability: ContactStability) -> str:
    """One sentence on a loop's stability, for warnings and errors.

    Says which limit is broken and what would be stable: the stable B_fd
    interval and a good value in it, or, when no B_fd is stable at this α
    and k_e, an α or a shorter T that would be.

    Args:
        stability: A result of :func:`contact_stability`.

    Returns:
        The sentence (for a stable loop, its margin and damping ratio).
    """
    loop = stability.loop
    where = f"damping_force = {loop.damping_force:.3g} N s/m with {_loop_text(loop)}"
    numbers = f"spectral radius {stability.spectral_radius:.3g}, margin {stability.margin:.3g}"
    if stability.stable:
        return f"{where} is stable ({numbers}, ζ = {stability.damping_ratio:.3g})"
    interval = stable_damping_interval(loop)
    worst = _WorstCase(
        loop, np.array([loop.environment_stiffness]), np.array([loop.normal_inertia])
    )
    if interval is None:
        return (
            f"{where} is unstable ({numbers}); no B_fd is stable at α = {loop.alpha:.3g} and "
            f"k_e = {loop.environment_stiffness:.3g} N/m; {_alternatives(loop, worst)}"
        )
    low, high = interval
    grid = np.geomspace(max(low, high * 1e-6), min(high, low * 1e6 if low else high), 60)
    example = _best_damping(worst, grid, worst(grid)[0])
    if low == 0.0:
        span = f"below {high:.3g} N s/m"
    elif math.isinf(high):
        span = f"above {low:.3g} N s/m"
    else:
        span = f"{low:.3g}–{high:.3g} N s/m"
    return f"{where} is unstable ({numbers}); stable B_fd: {span}, e.g. {example:.3g}"


def check_controller_contact(
    controller: HybridImpedanceController, normal_inertia: float
) -> str | None:
    """Why a controller's contact would be unstable at W_nn = ``normal_inertia``, or None.

    Analyses the controller's law (``"model_based"`` or ``"dob"``; other laws
    are not checked), control period, α and the B_fd of its normal row over
    its ``environment_stiffness`` estimate (a range is sampled log-spaced,
    up to 25 points), with Ŵ/W = 1 (the controller knows no other W) and
    no sensor delay.

    Args:
        controller: The controller; its ``environment_stiffness`` must be set.
        normal_inertia: W_nn at the contact pose [kg].

    Returns:
        :func:`describe_instability` of the least stable sample, or None if
        every sample is stable (or the law or k_e is unknown).
    """
    law = getattr(controller.law, "name", None)
    estimate = getattr(controller, "environment_stiffness", None)
    if law not in LAWS or estimate is None:
        return None
    params = getattr(controller.law, "params", None)  # ObserverParams of the DOB
    damping = controller.gains.diagonals(controller.task_dimension).damping_force
    values = np.ravel(np.asarray(estimate, dtype=float))
    stiffness = _range_samples(
        "environment_stiffness", (float(values.min()), float(values.max())), 12.0, 25
    )
    loop = ContactLoop(
        controller.control_period,
        float(stiffness[0]),
        controller.gains.alpha,
        float(damping[controller.normal_row]),
        check_positive("normal_inertia", normal_inertia),
        law=law,
        q_cutoff_hz=params.cutoff_hz if law == "dob" and params is not None else 60.0,
        prewarp=params.prewarp if law == "dob" and params is not None else True,
    )
    radius, _ = _spectrum(loop, stiffness, loop.alpha, loop.damping_force, loop.normal_inertia)
    worst = int(np.argmax(radius))
    if radius[worst] < 1.0:
        return None
    return describe_instability(
        contact_stability(replace(loop, environment_stiffness=float(stiffness[worst])))
    )


MIN_IMPACT_TICKS = 2.0
"""Control periods an elastic first impact must last for the controller to catch it."""


def impact_duration(environment_stiffness: float, normal_inertia: float) -> float:
    """How long a free elastic impact on the wall lasts: half its period, π √(W_nn / k_e) [s].

    The linear analysis above holds while the end effector stays in contact.
    A first impact under position control is an elastic bounce that lasts
    this long; if that is under :data:`MIN_IMPACT_TICKS` control periods the
    controller sees the contact at most once before the arm has left the
    wall, and no gain at that rate can stop the rebound (e.g. the paper's arm,
    W_nn = 0.37 kg, on k_e = 1e6 N/m: 1.9 ms, under one 2 ms period). A faster
    loop, a softer wall or a heavier contact inertia can.

    Args:
        environment_stiffness: k_e [N/m], > 0.
        normal_inertia: W_nn of the contact mode [kg], > 0.

    Returns:
        The impact's duration [s].
    """
    stiffness = check_positive("environment_stiffness", environment_stiffness, InvalidParameter)
    inertia = check_positive("normal_inertia", normal_inertia, InvalidParameter)
    return math.pi * math.sqrt(inertia / stiffness)


def describe_impact_limit(
    environment_stiffness: float, normal_inertia: float, control_period: float
) -> str | None:
    """Why the first impact would rebound faster than the loop can act, or None.

    Args:
        environment_stiffness: k_e [N/m].
        normal_inertia: W_nn of the contact mode [kg] (the smallest met).
        control_period: T [s].

    Returns:
        A sentence naming the limit and what would meet it, or None when the
        impact lasts at least :data:`MIN_IMPACT_TICKS` periods.
    """
    duration = impact_duration(environment_stiffness, normal_inertia)
    if duration >= MIN_IMPACT_TICKS * control_period:
        return None
    rate = MIN_IMPACT_TICKS / duration
    softest = environment_stiffness * (duration / (MIN_IMPACT_TICKS * control_period)) ** 2
    return (
        f"a first impact on k_e = {environment_stiffness:.3g} N/m with W_nn = "
        f"{normal_inertia:.3g} kg lasts π√(W_nn/k_e) = {duration * 1e3:.2f} ms, under "
        f"{MIN_IMPACT_TICKS:g} control periods of {control_period * 1e3:.3g} ms: the arm "
        f"rebounds before the loop can act; a control rate of at least {rate:.0f} Hz or "
        f"k_e <= {softest:.3g} N/m would catch it"
    )


__all__ = [
    "LAWS",
    "MIN_IMPACT_TICKS",
    "ContactLoop",
    "ContactStability",
    "ForceDampingDesign",
    "StabilityMap",
    "check_controller_contact",
    "closed_loop_matrix",
    "contact_stability",
    "describe_impact_limit",
    "describe_instability",
    "design_force_damping",
    "effective_normal_inertia",
    "impact_duration",
    "max_stable_stiffness",
    "stability_map",
    "stable_damping_interval",
]
