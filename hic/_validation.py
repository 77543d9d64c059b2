"""Input normalisation shared by the public entry points.

Each helper turns an ``ArrayLike`` into a float array once, checks its shape
and finiteness, and raises the library's own error naming the argument.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from hic.exceptions import InvalidGains, InvalidShape, NonFiniteInput


def as_vector(name: str, value: npt.ArrayLike, size: int) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``size``.

    Args:
        name: Argument name used in the error message.
        value: Input to convert.
        size: Expected length.

    Returns:
        A float array of shape ``(size,)``.

    Raises:
        InvalidShape: If the shape is not ``(size,)``.
        NonFiniteInput: If any entry is NaN or infinite.
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidShape(name, f"a float array of shape ({size},)", repr(value)) from err
    if array.shape != (size,):
        raise InvalidShape(name, f"shape ({size},)", f"shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise NonFiniteInput(name, np.flatnonzero(~np.isfinite(array)).tolist())
    return array


def as_positive_diagonal(name: str, value: float | npt.ArrayLike, size: int) -> np.ndarray:
    """Return a gain given as a scalar or per-axis values as a positive vector.

    Args:
        name: Argument name used in the error message.
        value: A scalar (same gain on every axis) or ``size`` values.
        size: Task-space dimension m.

    Returns:
        A float array of shape ``(size,)`` with strictly positive entries.

    Raises:
        InvalidGains: If the shape is wrong, or an entry is not finite and > 0.
    """
    array = np.asarray(value, dtype=float)
    if array.ndim == 0:
        array = np.full(size, float(array))
    if array.shape != (size,):
        raise InvalidGains(name, f"a scalar or shape ({size},)", f"shape {array.shape}")
    if not np.all(np.isfinite(array)) or np.any(array <= 0.0):
        raise InvalidGains(name, "finite values > 0", f"{array.tolist()}")
    return array


def check_positive(name: str, value: float) -> float:
    """Return ``value`` as a float after checking it is finite and > 0.

    Raises:
        InvalidGains: If ``value`` is not a finite number > 0.
    """
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise InvalidGains(name, "a number > 0", repr(value)) from err
    if not np.isfinite(number) or number <= 0.0:
        raise InvalidGains(name, "a finite number > 0", repr(value))
    return number
