"""The contact surface fitted offline to a run's force and motion: :func:`fit_surface`.

The same two sources as the online estimate (:mod:`hic.control.surface_estimate`),
taken over a whole recording: each sample that slides under a contact force
gives a normal, the part of the force orthogonal to the slip (Coulomb
friction lies along it), and the plane is the one through those samples'
contact points with their mean normal. Use it to register a surface from a
logged touch-and-slide, or to check the online estimate.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hic._validation import check_positive
from hic.exceptions import InvalidShape, NonFiniteInput, SurfaceNotObservable
from hic.logs.log import SimulationLog
from hic.model.surfaces import Plane

MIN_SAMPLES = 10
"""The fewest usable samples :func:`fit_surface` accepts."""


def _as_rows(name: str, value: npt.ArrayLike, count: int | None) -> np.ndarray:
    array = np.asarray(value, dtype=float)
    if array.ndim != 2 or array.shape[1] not in (2, 3) or (count and array.shape[0] != count):
        shape = f"(N, 2) or (N, 3) with N = {count}" if count else "(N, 2) or (N, 3)"
        raise InvalidShape(name, f"an array of shape {shape}", str(array.shape))
    if not np.isfinite(array).all():
        raise NonFiniteInput(name, np.flatnonzero(~np.isfinite(array).all(axis=1)).tolist())
    if array.shape[1] == 2:
        array = np.hstack([array, np.zeros((array.shape[0], 1))])
    return array


def fit_surface(
    positions: npt.ArrayLike,
    forces: npt.ArrayLike,
    velocities: npt.ArrayLike,
    *,
    min_force_n: float = 2.0,
    min_slip_speed_m_s: float = 0.005,
) -> Plane:
    """The plane that a recording of sliding contact met.

    Args:
        positions: Contact points x, world, shape (N, 3) or (N, 2) [m].
        forces: The measured force on the environment at them, same shape [N].
        velocities: ẋ at them, same shape [m/s].
        min_force_n: A sample is used when its force orthogonal to the slip
            is at least this [N], > 0.
        min_slip_speed_m_s: ... and it slides at least this fast [m/s], > 0.

    Returns:
        The plane through the used points' mean with their mean normal
        (hic's sign: n̂ into the material), unit coefficients.

    Raises:
        InvalidShape: If the arrays do not have the same (N, 2) or (N, 3) shape.
        NonFiniteInput: On NaN or Inf.
        InvalidParameter: If a threshold is not > 0.
        SurfaceNotObservable: If fewer than :data:`MIN_SAMPLES` samples slide
            under enough force (no motion, or no force).
    """
    points = _as_rows("positions", positions, None)
    force = _as_rows("forces", forces, points.shape[0])
    velocity = _as_rows("velocities", velocities, points.shape[0])
    min_force = check_positive("min_force_n", min_force_n)
    min_speed = check_positive("min_slip_speed_m_s", min_slip_speed_m_s)
    speed = np.linalg.norm(velocity, axis=1)
    sliding = speed >= min_speed
    slip = np.zeros_like(velocity)
    slip[sliding] = velocity[sliding] / speed[sliding, None]
    reaction = force - np.sum(force * slip, axis=1)[:, None] * slip
    magnitude = np.linalg.norm(reaction, axis=1)
    usable = sliding & (magnitude >= min_force)
    count = int(usable.sum())
    if count < MIN_SAMPLES:
        if not sliding.any():
            reason = f"no sample slides at {min_speed} m/s or more"
        elif not (np.linalg.norm(force, axis=1) >= min_force).any():
            reason = f"no sample has a force of {min_force} N or more"
        else:
            reason = f"fewer than {MIN_SAMPLES} samples slide under {min_force} N or more"
        raise SurfaceNotObservable(points.shape[0], count, reason)
    normals = reaction[usable] / magnitude[usable, None]
    normal = normals.mean(axis=0)
    normal = normal / np.linalg.norm(normal)
    center = points[usable].mean(axis=0)
    return Plane(normal, -float(normal @ center))


def fit_surface_from_log(log: SimulationLog, **thresholds: float) -> Plane:
    """:func:`fit_surface` on the ticks of ``log`` in contact (σ = 1).

    The velocity is the log's position differenced over its sample period.
    ``thresholds`` are ``min_force_n`` and ``min_slip_speed_m_s``.
    """
    k = log.force.shape[1]
    positions = log.position[:, :k]
    velocities = np.gradient(positions, log.sample_period, axis=0)
    contact = np.asarray(log.in_contact, dtype=bool)
    return fit_surface(positions[contact], log.force[contact], velocities[contact], **thresholds)


__all__ = ["MIN_SAMPLES", "fit_surface", "fit_surface_from_log"]
