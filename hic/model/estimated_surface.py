"""A surface known only roughly: a prior plane, its uncertainty and how to learn the rest.

The paper, and :class:`~hic.model.surfaces.Plane`, assume φ(x) is known
exactly. :class:`EstimatedSurface` describes what a user usually has instead:
a prior plane (a table registered to a centimetre and a degree or two, a
curved part that is "roughly a plane") and a band of plausible surfaces
around it. A :class:`~hic.HybridImpedanceController` given one estimates the
local surface online from the measured force and the motion
(:mod:`hic.control.surface_estimate`) and builds Σ^c of Eqs. (2)-(5) from
the estimate instead of the prior.

As a :class:`~hic.model.surfaces.Surface` it *is* the prior (``phi``,
``normal``, ``signed_distance`` are the prior's), so that everything that
plans with the surface before contact (an approach, a reach check) plans
with what the user knows. The band is what the contact gate admits:
:meth:`EstimatedSurface.band_distance`.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hic._validation import as_real, as_vector, check_non_negative, check_positive, describe
from hic.exceptions import InvalidInput, InvalidParameter
from hic.model.surfaces import Plane, Surface

MAX_TILT_UNCERTAINTY_DEG = 80.0
"""The largest tilt uncertainty accepted [deg]: the band's cone must stay on
the prior's side (the estimate never flips the normal)."""


class EstimatedSurface(Surface):
    """A prior plane, the band of plausible surfaces around it, and the estimator's settings.

    The plausible surfaces are the planes whose normal is within
    ``tilt_uncertainty_deg`` of the prior's and which pass within
    ``offset_uncertainty_m`` of the prior at ``anchor``; away from the anchor
    a tilted plane departs from the prior by ``ρ tan θ`` more (ρ the distance
    along the prior from the anchor). A curved part given as a tangent plane
    is covered when θ is at least the largest angle between its normals and
    the prior's over the path.

    Args:
        prior: The plane the user believes in (hic's sign: n̂ into the material).
        tilt_uncertainty_deg: θ, the largest angle between the true normal and
            the prior's [deg], in (0, 80].
        offset_uncertainty_m: The largest distance between the true surface
            and the prior at ``anchor`` [m], >= 0.
        anchor: Where the prior was registered (where ``offset_uncertainty_m``
            holds), world, shape (3,) or (2,) [m]; its foot on the prior is
            used. None: the band does not widen with the tilt (the offset
            alone bounds it).
        forgetting_factor: λ of the estimator, per control tick, in (0, 1):
            the memory is about T / (1 − λ) (0.97 at 500 Hz: 67 ms). It
            weights the contact points of the offset fit and the normal
            tracker (gains 1 − λ², (1 − λ)²; :mod:`hic.control.surface_estimate`).
        min_force_n: A force sample is used for the normal when its part
            orthogonal to the slip is at least this [N], > 0.
        min_slip_speed_m_s: The normal is only learned while the end effector
            and the path both slide at least this fast [m/s], > 0: at rest,
            static friction hides the normal in the force (and an arm that
            holds still jitters in every direction).
        max_friction: μ_max, the largest friction coefficient to expect, > 0:
            a sample whose force along the motion is more than μ_max times
            its part across it is not sliding friction (an impact, moving
            into the surface) and is not used.
        max_normal_rate_deg_s: The estimate's normal turns at most this fast
            [deg/s], > 0 (the rate limit: 720 lets a 40° error go in 0.06 s).
        max_curvature_1_m: The largest curvature the local model takes
            [1/m], > 0 (100: a radius of 1 cm).

    Raises:
        InvalidInput: If ``prior`` is not a :class:`~hic.model.surfaces.Plane`
            or ``anchor`` is not a finite 2- or 3-vector.
        InvalidParameter: If a number is out of the range above.
    """

    flat = False

    def __init__(
        self,
        prior: Plane,
        tilt_uncertainty_deg: float = 5.0,
        offset_uncertainty_m: float = 0.01,
        *,
        anchor: npt.ArrayLike | None = None,
        forgetting_factor: float = 0.98,
        min_force_n: float = 2.0,
        min_slip_speed_m_s: float = 0.01,
        max_friction: float = 1.0,
        max_normal_rate_deg_s: float = 720.0,
        max_curvature_1_m: float = 100.0,
    ) -> None:
        if not isinstance(prior, Plane):
            raise InvalidInput("prior", "a hic.Plane (the prior surface)", type(prior).__name__)
        self.prior = prior
        self.tilt_uncertainty_deg = check_positive("tilt_uncertainty_deg", tilt_uncertainty_deg)
        if self.tilt_uncertainty_deg > MAX_TILT_UNCERTAINTY_DEG:
            raise InvalidParameter(
                "tilt_uncertainty_deg",
                f"an angle in (0, {MAX_TILT_UNCERTAINTY_DEG:g}] deg",
                describe(tilt_uncertainty_deg),
            )
        self.offset_uncertainty_m = check_non_negative(
            "offset_uncertainty_m", offset_uncertainty_m, unit="[m]"
        )
        self.anchor: np.ndarray | None = None
        if anchor is not None:
            point = np.asarray(anchor, dtype=float)
            if point.shape == (2,):
                point = np.append(point, 0.0)
            point = as_vector("anchor", point, 3)
            self.anchor = point - prior.signed_distance(point) * prior.unit_normal
        expected = "a number in (0, 1) (per control tick)"
        factor = as_real("forgetting_factor", forgetting_factor, expected, InvalidParameter)
        if not 0.0 < factor < 1.0:
            raise InvalidParameter("forgetting_factor", expected, describe(forgetting_factor))
        self.forgetting_factor = factor
        self.min_force_n = check_positive("min_force_n", min_force_n)
        self.min_slip_speed_m_s = check_positive("min_slip_speed_m_s", min_slip_speed_m_s)
        self.max_friction = check_positive("max_friction", max_friction)
        self.max_normal_rate_deg_s = check_positive("max_normal_rate_deg_s", max_normal_rate_deg_s)
        self.max_curvature_1_m = check_positive("max_curvature_1_m", max_curvature_1_m)

    @property
    def tan_tilt(self) -> float:
        """The tangent of θ, the tilt uncertainty."""
        return math.tan(math.radians(self.tilt_uncertainty_deg))

    def band_distance(self, point: npt.ArrayLike) -> float:
        """The signed distance to the most penetrated plausible surface [m].

        ``δ_prior(x) + d + ρ tan θ`` (ρ = 0 without an anchor): > 0 where some
        plausible surface has x inside it. The contact gate
        (:class:`~hic.control.contact.ContactDetection` ``distance_gate_m``)
        admits a force within the gate of this, and refuses it farther out,
        away from every plausible surface.

        Args:
            point: World position, shape (3,) [m].
        """
        x = np.asarray(point, dtype=float)
        depth = self.prior.signed_distance(x)
        widening = 0.0
        if self.anchor is not None:
            along = x - self.anchor
            along = along - float(along @ self.prior.unit_normal) * self.prior.unit_normal
            widening = float(np.linalg.norm(along)) * self.tan_tilt
        return depth + self.offset_uncertainty_m + widening

    def phi(self, point: np.ndarray) -> float:
        """φ of the prior, Eq. (1)."""
        return self.prior.phi(point)

    def gradient(self, point: np.ndarray) -> np.ndarray:
        """∇φ of the prior."""
        return self.prior.gradient(point)

    def signed_distance(self, point: np.ndarray) -> float:
        """The prior's signed distance [m]."""
        return self.prior.signed_distance(point)

    def normal(self, point: np.ndarray) -> np.ndarray:
        """The prior's unit normal of Eq. (2)."""
        return self.prior.normal(point)

    def normal_rate(self, point: np.ndarray, velocity: np.ndarray) -> np.ndarray:
        """Zero: the prior is a plane (the estimate's rate is the controller's)."""
        return np.zeros(3)

    def __repr__(self) -> str:
        anchor = None if self.anchor is None else self.anchor.tolist()
        return (
            f"EstimatedSurface({self.prior!r}, tilt_uncertainty_deg={self.tilt_uncertainty_deg}, "
            f"offset_uncertainty_m={self.offset_uncertainty_m}, anchor={anchor}, "
            f"forgetting_factor={self.forgetting_factor})"
        )


__all__ = ["MAX_TILT_UNCERTAINTY_DEG", "EstimatedSurface"]
