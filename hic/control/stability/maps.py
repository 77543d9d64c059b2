"""Stability maps: the spectral radius and damping ratio over a grid of two loop parameters."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import numpy.typing as npt

from hic.control.stability.loop import ContactLoop, _spectrum
from hic.exceptions import InvalidParameter

_SCANNABLE = ("environment_stiffness", "alpha", "damping_force", "normal_inertia")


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


__all__ = ["StabilityMap", "stability_map"]
