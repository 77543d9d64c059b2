"""A run measured against the true surface: what a controller that did not know it got wrong.

:func:`~hic.logs.metrics.compute_metrics` reads the normal the controller
used (the log's constraint frame). A controller given a rough prior
(:class:`~hic.model.estimated_surface.EstimatedSurface`, or a wrong plane)
must be judged against the surface the plant really had:
:func:`surface_metrics` gives the error of the normal it used, the
tangential tracking error along the *true* surface and the impact speed
along the true normal.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from hic.exceptions import InvalidInput
from hic.logs.log import SimulationLog
from hic.model.surfaces import Surface

SETTLE_AFTER_SLIDE_S = 0.5
"""The normal is judged from this long after the slide begins [s]."""
SLIDE_SPEED_M_S = 0.005
"""The slide begins at the first tick in true contact where the path moves
this fast along the true surface [m/s]."""


@dataclass(frozen=True)
class SurfaceMetrics:
    """A run against the true surface.

    Attributes:
        normal_error_deg: Angle between the controller's n̂ and the true
            normal at x, every row [deg].
        slide_start_s: When the slide begins (:data:`SLIDE_SPEED_M_S`) [s],
            or None if it never slides.
        normal_error_after_deg: The normal error's largest value in true
            contact from :data:`SETTLE_AFTER_SLIDE_S` after the slide began
            to the end of the window [deg], or None.
        tangential_error_m: Largest ‖(I − n nᵀ)(x_d − x)‖ with the true n
            over the window in true contact [m], or None.
        impact_speed_m_s: Speed along the true normal at the first true
            contact [m/s], or None.
    """

    normal_error_deg: np.ndarray
    slide_start_s: float | None
    normal_error_after_deg: float | None
    tangential_error_m: float | None
    impact_speed_m_s: float | None

    def summary(self) -> dict[str, float | None]:
        """The scalars, for a table or JSON."""
        return {
            "slide_start_s": self.slide_start_s,
            "normal_error_after_deg": self.normal_error_after_deg,
            "tangential_error_m": self.tangential_error_m,
            "impact_speed_m_s": self.impact_speed_m_s,
        }


def true_normals(log: SimulationLog, surface: Surface) -> np.ndarray:
    """The true surface's unit normal at each logged x, k components, shape (N, k)."""
    k = log.normal.shape[1]
    normals = np.array([surface.normal(point)[:k] for point in log.position])
    return normals / np.linalg.norm(normals, axis=1)[:, None]


def surface_metrics(
    log: SimulationLog,
    true_surface: Surface,
    window_s: tuple[float, float] | None = None,
) -> SurfaceMetrics:
    """Measure ``log`` against ``true_surface``.

    Args:
        log: A simulated run (with the true force, ``force_normal_true``).
        true_surface: The plant's surface.
        window_s: ``(start, end)`` [s] of the sliding window; None: the whole run.

    Raises:
        InvalidInput: If the log has no true force (not a simulation).
    """
    if log.force_normal_true is None:
        raise InvalidInput("log", "a simulated run's log (with force_normal_true)", "a log without")
    if not isinstance(true_surface, Surface):
        raise InvalidInput("true_surface", "a hic.Surface", type(true_surface).__name__)
    k = log.normal.shape[1]
    truth = true_normals(log, true_surface)
    used = log.normal / np.linalg.norm(log.normal, axis=1)[:, None]
    cosine = np.clip(np.sum(used * truth, axis=1), -1.0, 1.0)
    error_deg = np.degrees(np.arccos(cosine))
    contact = log.force_normal_true > 0.0
    if not contact.any():
        return SurfaceMetrics(error_deg, None, None, None, None)
    first = int(np.argmax(contact))
    start, end = (log.time[0], log.time[-1]) if window_s is None else window_s
    window = (log.time >= start) & (log.time <= end) & contact
    velocity = np.gradient(log.position_desired[:, :k], log.sample_period, axis=0)
    slip = velocity - np.sum(velocity * truth, axis=1)[:, None] * truth
    sliding = contact & (np.linalg.norm(slip, axis=1) >= SLIDE_SPEED_M_S)
    slide_start = float(log.time[int(np.argmax(sliding))]) if sliding.any() else None
    if slide_start is None:
        settled = np.zeros_like(window)
    else:
        settled = window & (log.time >= slide_start + SETTLE_AFTER_SLIDE_S)
    error = log.error_world[:, :k]
    tangential = error - np.sum(error * truth, axis=1)[:, None] * truth
    tangential_norm = np.linalg.norm(tangential, axis=1)
    impact = None
    if first > 0:
        step = log.position[first, :k] - log.position[first - 1, :k]
        impact = float(step @ truth[first]) / log.sample_period
    return SurfaceMetrics(
        normal_error_deg=error_deg,
        slide_start_s=slide_start,
        normal_error_after_deg=float(error_deg[settled].max()) if settled.any() else None,
        tangential_error_m=float(tangential_norm[window].max()) if window.any() else None,
        impact_speed_m_s=impact,
    )


__all__ = [
    "SETTLE_AFTER_SLIDE_S",
    "SLIDE_SPEED_M_S",
    "SurfaceMetrics",
    "surface_metrics",
    "true_normals",
]
