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
``1 / (n̂ᵀ W⁻¹ n̂)`` (:func:`~hic.control.stability.inertia.effective_normal_inertia`),
smaller than ``n̂ᵀ W n̂``; with it the analysis predicts the paper's 2-link arm and the
Kinova, with ``n̂ᵀ W n̂`` it does not. Not modelled: the unilateral contact
(linear only while λ > 0), the tangential damping B_pd seen by the contact
mode, and actuator saturation.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np
import numpy.typing as npt

from hic._validation import check_positive
from hic.control.qfilter import QFilter
from hic.exceptions import InvalidGains, InvalidParameter

LAWS = ("model_based", "dob")
"""Laws the analysis covers (the names of :func:`hic.control.laws.make_law`)."""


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
            (:func:`~hic.control.stability.effective_normal_inertia`), not ``n̂ᵀ W n̂``.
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


__all__ = ["LAWS", "ContactLoop", "ContactStability", "closed_loop_matrix", "contact_stability"]
