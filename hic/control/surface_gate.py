"""The contact gate and the tare on an estimated surface: the band of plausible surfaces.

The contact detector (:mod:`hic.control.contact`) reads one signed distance
for its gate and for its threshold behind the surface. A controller on an
:class:`~hic.model.estimated_surface.EstimatedSurface` gives it
:func:`detector_distance`: the band of plausible surfaces for the gate
(:func:`band_distance`), the estimate (:mod:`hic.control.surface_estimate`)
for the threshold. The C++ twins are ``hic::surface_estimate::band_distance``
and ``detector_distance`` (``cpp/surface_estimate.cpp``).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from hic.control.contact import ContactDetection
from hic.control.surface_estimate import SurfaceEstimate, SurfaceEstimateParams
from hic.exceptions import SurfaceBandWarning
from hic.model.estimated_surface import EstimatedSurface


def band_distance(params: SurfaceEstimateParams, point: np.ndarray) -> float:
    """:meth:`EstimatedSurface.band_distance` from the constants [m] (the gate's δ)."""
    n0 = params.prior_normal
    depth = float(n0 @ (point - params.prior_point))
    widening = 0.0
    if params.has_anchor:
        along = point - params.prior_point
        along = along - float(along @ n0) * n0
        widening = math.sqrt(float(along @ along)) * params.tan_tilt
    return depth + params.offset_uncertainty + widening


def detector_distance(
    params: SurfaceEstimateParams,
    state: SurfaceEstimate,
    point: np.ndarray,
    distance_gate: float | None,
) -> float:
    """The signed distance the contact detector is given when the surface is estimated [m].

    The detector reads one distance for two things
    (:meth:`~hic.control.contact.ContactDetector.propose`): the gate (a
    force farther than ``distance_gate`` from the surface is refused, and
    the tare runs there) and the lower on-threshold behind the surface. The
    gate must admit the whole band of plausible surfaces
    (:func:`band_distance`), the threshold must follow the estimate: a
    point inside the band but in front of the estimate keeps the front
    threshold. So the detector gets the band's distance where it is clear
    of the band, and the estimate's, no farther out than the gate, inside it.
    Before the estimate has observed anything, being behind the prior is no
    sign of contact: inside the band the detector then gets the gate's edge
    (−``distance_gate``, the front threshold, not clear).

    Args:
        params: The constants.
        state: The estimate of the last tick.
        point: x, world, shape (3,) [m].
        distance_gate: ``ContactDetection.distance_gate_m`` [m], or None (no gate).
    """
    estimate = float(state.normal @ (point - state.point))
    if distance_gate is None:
        return estimate
    band = band_distance(params, point)
    if band < -distance_gate:
        return band
    if state.measurements == 0:
        return -distance_gate
    return max(estimate, -distance_gate)


def warn_if_tare_blocked(
    surface: EstimatedSurface,
    detection: ContactDetection,
    position: np.ndarray,
    tared: bool,
    stacklevel: int,
) -> None:
    """Warn when the arm starts inside the band and nothing gives the sensor's noise.

    The detector tares, and estimates the noise its thresholds scale with,
    only clear of the surface (``distance_gate_m``); with an estimated
    surface that is clear of the whole band. Starting inside it with
    ``noise_std`` unknown, ``on_threshold`` 0 and no :meth:`tare`, the
    thresholds stay at 0 N and sensor noise alone switches contact on.

    Args:
        surface: The controller's surface.
        detection: Its contact detection.
        position: x at the first compute, world, shape (3,) [m].
        tared: Whether the controller was tared before it.
        stacklevel: For the warning.
    """
    gate = detection.distance_gate_m
    if tared or detection.noise_std is not None or detection.on_threshold > 0.0:
        return
    if gate is not None and surface.band_distance(position) < -gate:
        return
    depth_mm = surface.band_distance(position) * 1e3
    warnings.warn(
        f"the arm starts inside the band of plausible surfaces ({depth_mm:.1f} mm "
        "into it), where the force tare and the noise estimate cannot run: with no known noise the "
        "contact thresholds stay at 0 N and sensor noise switches contact on; give "
        "ContactDetection(noise_std=...) or an on_threshold, or call tare() first",
        SurfaceBandWarning,
        stacklevel=stacklevel + 1,
    )


__all__ = ["band_distance", "detector_distance", "warn_if_tare_blocked"]
