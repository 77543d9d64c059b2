"""The constraint frame's surface estimated online from force and motion, one tick at a time.

A controller given an :class:`~hic.model.estimated_surface.EstimatedSurface`
keeps a *local sphere* estimate: a unit normal n̂_e, a point p_e on the
surface near the contact and a curvature κ along the slip (0: a plane). The
step builds Σ^c of Eqs. (2)-(5) from the sphere's normal at x
(:func:`normal_at`) and Ṙ from its rate instead of the prior's, and gates
contact with the prior's band (:mod:`hic.control.surface_gate`).
:func:`update_surface_estimate` is the one update per tick; its C++ twin is
``hic::surface_estimate::update`` (``cpp/surface_estimate.cpp``).

Where the normal comes from. In contact the end effector slides along the
true surface, so its velocity ẋ is orthogonal to the true normal: this is
the signal of Karayiannidis and Doulgeri's on-line estimation of planar
surfaces (Automatica, 2009), whose adaptation drives n̂ towards the
orthogonal complement of the velocities met. The measured contact force
adds the rest: Coulomb friction lies along the slip, −μλ ẋ/|ẋ|, so the part
of f orthogonal to ẋ is the normal reaction alone::

    n̂_meas = (f − (f·v̂) v̂) / ‖f − (f·v̂) v̂‖,   v̂ = ẋ / ‖ẋ‖,

orthogonal to the slip (the velocity constraint) and along the reaction
(the force), with no friction coefficient to know. In a plane (m = 2) the
velocity alone fixes n̂ up to the sign, which the force gives. At rest the
static friction force is unknown and the normal is not observable from the
force: the estimate holds. What we took from Karayiannidis and Doulgeri is
the velocity constraint and the projection onto the unit sphere; what we
did not take is their adaptive law in the loop (its convergence needs
persistent excitation of the tangential velocity in 3-D, which one straight
slide does not give, and the force direction makes it unnecessary).

The tracker. n̂_meas is noisy (σ/λ rad for a sensor noise σ at force λ)
and, on a curved part, turns as the contact moves. The local sphere
predicts it, dn̂/dt = −κ (I − n̂n̂ᵀ) ẋ, and the sample corrects the
prediction with the gains of a fading-memory fit of order one in the
forgetting factor λ_f, with κ in the role of the rate along the slip::

    n⁺ = normalize(n̂ − κ T (I − n̂n̂ᵀ) ẋ),  e = (I − n⁺n⁺ᵀ) n̂_meas,
    n̂ ← normalize(n⁺ + a e),  κ ← κ − b (e·v̂) / (T max(|ẋ|, v_ref)),

a = max(1 − λ_f², 1/n) (the first samples, n of them, averaged with a
growing memory: the prior is usually worse than one sample) and
b = (2 (1 − λ_f))². κ waits for the normal to converge: after
1 / (1 − λ_f) samples, and only on innovations below
:data:`CURVATURE_INNOVATION_MAX` (a normal still turning to the truth is
no curvature). A sample is taken only while both the arm and the path slide
(an arm at rest jitters) and inside Coulomb's cone (``max_friction``: a
force along the motion larger than that is an impact). Without a sample n̂
holds. The offset comes from the contact points met: for the current normal
the least-squares plane with forgetting passes through their discounted
mean, which :func:`update_surface_estimate` keeps as p_e, moved along the
surface to the contact point each tick. In contact x lies λ / k_e behind
the surface, the bias of the offset (0.2 mm at 20 N on 1e5 N/m).

The estimate is rate-limited (``max_normal_rate_deg_s``), held inside the
band (the normal within θ of the prior's, the point within the band's
offset), and never flips: θ ≤ 80°.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from hic.model.estimated_surface import EstimatedSurface


@dataclass(frozen=True)
class SurfaceEstimateParams:
    """The estimator's constants at the control period (the C++ ``EstimateParams``).

    Attributes:
        prior_normal: n̂ of the prior, world, shape (3,).
        prior_point: A point of the prior (the anchor's foot, or the prior's
            closest point to the origin), shape (3,) [m].
        has_anchor: Whether the band widens with the tilt from ``prior_point``.
        cos_tilt: cos θ.
        tan_tilt: tan θ.
        offset_uncertainty: d [m].
        forgetting: λ_f per tick.
        alpha: The tracker's normal gain 1 − λ_f² (after the first 1/α
            samples, which it averages with a growing memory, 1/n).
        beta: Its curvature gain (2 (1 − λ_f))².
        burn_in: Samples before κ adapts, 1 / (1 − λ_f): the normal converges
            first (a normal still turning to the truth is no curvature).
        min_force: [N].
        max_friction: μ_max: a sample whose force along the slip exceeds
            μ_max times its normal part is refused.
        min_slip_speed: [m/s].
        max_step: The largest turn of n̂ in one tick [rad].
        max_rate: The largest |dn̂/dt| [rad/s].
        max_curvature: The largest |κ| [1/m].
        control_period: T [s].
    """

    prior_normal: np.ndarray
    prior_point: np.ndarray
    has_anchor: bool
    cos_tilt: float
    tan_tilt: float
    offset_uncertainty: float
    forgetting: float
    alpha: float
    beta: float
    burn_in: int
    min_force: float
    max_friction: float
    min_slip_speed: float
    max_step: float
    max_rate: float
    max_curvature: float
    control_period: float

    @classmethod
    def of(cls, surface: EstimatedSurface, control_period: float) -> SurfaceEstimateParams:
        """The constants of ``surface`` at the period ``control_period`` [s]."""
        prior = surface.prior
        normal = prior.unit_normal
        if surface.anchor is not None:
            point = surface.anchor.copy()
        else:
            point = -prior.signed_distance(np.zeros(3)) * normal
        tilt = math.radians(surface.tilt_uncertainty_deg)
        rate = math.radians(surface.max_normal_rate_deg_s)
        forgetting = surface.forgetting_factor
        for array in (normal, point):
            array.setflags(write=False)
        return cls(
            prior_normal=normal,
            prior_point=point,
            has_anchor=surface.anchor is not None,
            cos_tilt=math.cos(tilt),
            tan_tilt=math.tan(tilt),
            offset_uncertainty=surface.offset_uncertainty_m,
            forgetting=forgetting,
            alpha=1.0 - forgetting * forgetting,
            beta=(2.0 * (1.0 - forgetting)) ** 2,
            burn_in=math.ceil(1.0 / (1.0 - forgetting)),
            min_force=surface.min_force_n,
            max_friction=surface.max_friction,
            min_slip_speed=surface.min_slip_speed_m_s,
            max_step=rate * control_period,
            max_rate=rate,
            max_curvature=surface.max_curvature_1_m,
            control_period=control_period,
        )


class SurfaceEstimate(NamedTuple):
    """The local plane estimate after a tick (:attr:`ControlOutput.surface_estimate`).

    Attributes:
        normal: n̂_e, unit, world, shape (3,) (into the material).
        point: p_e, a point of the estimated surface near the contact,
            world, shape (3,) [m].
        normal_rate: dn̂_e/dt = −κ (I − n̂n̂ᵀ) ẋ at this tick's ẋ, world,
            shape (3,) [1/s] (the Ṙ terms of the next tick).
        curvature: κ, the local sphere's curvature along the slip [1/m]
            (> 0 convex, as a ball; 0 a plane).
        measurements: Force-and-slip samples used so far (0: the prior,
            nothing observed yet).
        measured: True if this tick's sample was used.
    """

    normal: np.ndarray
    point: np.ndarray
    normal_rate: np.ndarray
    curvature: float
    measurements: int
    measured: bool

    @property
    def observed(self) -> bool:
        """True once a sample has moved the normal off the prior."""
        return self.measurements > 0

    def signed_distance(self, point: np.ndarray) -> float:
        """δ of ``point`` to the estimated local plane [m] (> 0 inside)."""
        return float(self.normal @ (np.asarray(point, dtype=float) - self.point))


CURVATURE_REFERENCE_SPEED = 0.05
"""Below this slip speed the curvature's gain stops growing as 1 / speed [m/s]
(a slow slide carries little curvature information and much noise)."""


CURVATURE_INNOVATION_MAX = math.radians(6.0)
"""A larger innovation [rad] is the normal still converging (or an outlier),
not curvature: κ is not updated on it."""


def initial_estimate(params: SurfaceEstimateParams) -> SurfaceEstimate:
    """The estimate before any contact: the prior."""
    return SurfaceEstimate(
        params.prior_normal.copy(), params.prior_point.copy(), np.zeros(3), 0.0, 0, False
    )


def normal_at(state: SurfaceEstimate, point: np.ndarray) -> np.ndarray:
    """The local sphere's unit normal at ``point``: n̂_e − κ (I − n̂n̂ᵀ)(x − p_e), normalised.

    The estimate was made at the last tick's contact point p_e; the step
    needs the normal at this tick's x (on a curved part a tick's travel
    turns it by κ |ẋ| T).
    """
    offset = point - state.point
    offset = offset - float(offset @ state.normal) * state.normal
    return _unit(state.normal - state.curvature * offset)


def _unit(vector: np.ndarray) -> np.ndarray:
    return vector / math.sqrt(float(vector @ vector))


def _turn_towards(start: np.ndarray, target: np.ndarray, angle: float) -> np.ndarray:
    """The unit vector ``angle`` [rad] from unit ``start`` towards unit ``target``."""
    side = target - float(target @ start) * start
    norm = math.sqrt(float(side @ side))
    if norm == 0.0:
        return start.copy()
    return math.cos(angle) * start + math.sin(angle) * (side / norm)


def _limit_turn(start: np.ndarray, target: np.ndarray, max_angle: float) -> np.ndarray:
    """``target`` (unit), or the unit vector ``max_angle`` from ``start`` towards it."""
    cosine = float(start @ target)
    if cosine >= math.cos(max_angle):
        return target
    return _turn_towards(start, target, max_angle)


def _clamp_point(params: SurfaceEstimateParams, point: np.ndarray) -> np.ndarray:
    """``point`` moved along the prior's normal into the band's offset range."""
    n0 = params.prior_normal
    depth = float(n0 @ (point - params.prior_point))
    bound = params.offset_uncertainty
    if params.has_anchor:
        along = point - params.prior_point - depth * n0
        bound += math.sqrt(float(along @ along)) * params.tan_tilt
    if depth > bound:
        return point - (depth - bound) * n0
    if depth < -bound:
        return point - (depth + bound) * n0
    return point


def update_surface_estimate(
    params: SurfaceEstimateParams,
    state: SurfaceEstimate,
    position: np.ndarray,
    velocity: np.ndarray,
    velocity_desired: np.ndarray,
    force: np.ndarray,
    in_contact: bool,
) -> SurfaceEstimate:
    """One tick of the estimate (module docstring): the twin of ``surface_estimate::update``.

    Args:
        params: The constants.
        state: The estimate after the last tick.
        position: x, world, shape (3,) [m] (planar tasks: z = 0).
        velocity: ẋ, world, shape (3,) [m/s].
        velocity_desired: ẋ_d of the path, world, shape (3,) [m/s]: a sample
            is taken only while the path slides too (an arm at rest jitters,
            under static friction).
        force: The tared measured force on the environment, world, shape (3,) [N].
        in_contact: σ of this tick.

    Returns:
        The estimate after this tick (out of contact ``state`` held, its
        rate the local sphere's at this ẋ, ``measured`` False).
    """
    if not in_contact:  # held, its rate at this ẋ (the local sphere's, as normal_at)
        rate = _limited_rate(params, state.curvature, state.normal, velocity)
        return state._replace(normal_rate=rate, measured=False)
    lam, period = params.forgetting, params.control_period
    normal, curvature = state.normal, state.curvature
    measured = False
    speed = math.sqrt(float(velocity @ velocity))
    path_speed = math.sqrt(float(velocity_desired @ velocity_desired))
    if speed >= params.min_slip_speed and path_speed >= params.min_slip_speed:
        slip = velocity / speed
        along = float(force @ slip)
        reaction = force - along * slip
        magnitude = math.sqrt(float(reaction @ reaction))
        # A force along the motion beyond the friction cone is no slip (an
        # impact: x moves into the surface, along the reaction).
        if magnitude >= params.min_force and abs(along) <= params.max_friction * magnitude:
            measured = True
            sample = reaction / magnitude
            predicted = _unit(normal + period * _rate(curvature, normal, velocity))
            innovation = sample - float(sample @ predicted) * predicted
            # The first samples with a growing memory (1/n), then the forgetting factor's.
            gain_n = max(params.alpha, 1.0 / (state.measurements + 1))
            target = _unit(predicted + gain_n * innovation)
            if (
                state.measurements >= params.burn_in
                and float(innovation @ innovation) <= CURVATURE_INNOVATION_MAX**2
            ):
                gain = params.beta / (period * max(speed, CURVATURE_REFERENCE_SPEED))
                curvature = curvature - gain * float(innovation @ slip)
                curvature = min(max(curvature, -params.max_curvature), params.max_curvature)
    if not measured:
        target = normal
    target = _limit_turn(normal, target, params.max_step)
    target = _limit_turn(params.prior_normal, target, math.acos(params.cos_tilt))
    rate = _limited_rate(params, curvature, target, velocity)
    # The offset: the plane through the discounted mean of the contact points
    # met, its anchor moved to the contact point's foot.
    residual = float(target @ (position - state.point))
    point = _clamp_point(params, position - lam * residual * target)
    return SurfaceEstimate(
        target, point, rate, curvature, state.measurements + (1 if measured else 0), measured
    )


def _limited_rate(
    params: SurfaceEstimateParams, curvature: float, normal: np.ndarray, velocity: np.ndarray
) -> np.ndarray:
    """:func:`_rate`, scaled down to ``max_rate`` if faster."""
    rate = _rate(curvature, normal, velocity)
    rate_norm = math.sqrt(float(rate @ rate))
    if rate_norm > params.max_rate:
        rate = rate * (params.max_rate / rate_norm)
    return rate


def _rate(curvature: float, normal: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """dn̂/dt = −κ (I − n̂n̂ᵀ) ẋ of the local sphere of curvature κ [1/s]."""
    tangential = velocity - float(velocity @ normal) * normal
    return -curvature * tangential


__all__ = [
    "CURVATURE_INNOVATION_MAX",
    "CURVATURE_REFERENCE_SPEED",
    "SurfaceEstimate",
    "SurfaceEstimateParams",
    "initial_estimate",
    "normal_at",
    "update_surface_estimate",
]
