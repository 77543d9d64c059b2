"""Input normalisation shared by the public entry points.

Each helper turns an ``ArrayLike`` into a float array once, checks its shape
and finiteness, and raises the library's own error naming the argument.
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hic.exceptions import (
    InvalidGains,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)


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
    if type(value) is np.ndarray and value.dtype == np.float64:
        array = value  # the fast path of the control step: no conversion
    else:
        if np.iscomplexobj(value):
            raise InvalidInput(name, f"a real array of shape ({size},)", "complex values")
        try:
            array = np.asarray(value, dtype=float)
        except (TypeError, ValueError) as err:
            raise InvalidShape(name, f"a float array of shape ({size},)", repr(value)) from err
    if array.shape != (size,):
        raise InvalidShape(name, f"shape ({size},)", f"shape {array.shape}")
    # One dot product is NaN or Inf whenever an entry is; only then look closer
    # (it also overflows for entries above ~1e154, which the exact check clears).
    if not math.isfinite(array @ array):
        finite = np.isfinite(array)
        if not finite.all():
            raise NonFiniteInput(name, np.flatnonzero(~finite).tolist())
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


def check_positive(
    name: str, value: float, error: type[InvalidParameter] = InvalidParameter
) -> float:
    """Return ``value`` as a float after checking it is finite and > 0.

    Args:
        name: Argument name used in the error message.
        value: The number to check.
        error: Exception class raised (:class:`InvalidGains` for gains).

    Raises:
        InvalidParameter: If ``value`` is not a finite number > 0.
    """
    try:
        number = float(value)
    except (TypeError, ValueError) as err:
        raise error(name, "a number > 0", repr(value)) from err
    if not np.isfinite(number) or number <= 0.0:
        raise error(name, "a finite number > 0", repr(value))
    return number


def check_count(name: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as an int after checking it is a whole number >= ``minimum``.

    Raises:
        InvalidInput: If ``value`` is not an integer (bools excluded) >= ``minimum``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer, float)):
        raise InvalidInput(name, f"an integer >= {minimum}", repr(value))
    if value != value or int(value) != value or value < minimum:  # NaN, fractions, range
        raise InvalidInput(name, f"an integer >= {minimum}", repr(value))
    return int(value)


def check_finite(name: str, value: object) -> float:
    """Return ``value`` as a finite float.

    Raises:
        InvalidInput: If ``value`` is not a finite real number.
    """
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError) as err:
        raise InvalidInput(name, "a finite number", repr(value)) from err
    if not math.isfinite(number):
        raise InvalidInput(name, "a finite number", repr(value))
    return number


def as_effort_limit(value: float | npt.ArrayLike, size: int) -> np.ndarray:
    """Actuator torque limits as a vector of positive values [N m].

    Args:
        value: A scalar for every joint or ``size`` values; ``np.inf`` for none.
        size: Number of joints nv.

    Raises:
        InvalidParameter: On a wrong shape, NaN, or a limit ≤ 0.
    """
    try:
        array = np.array(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidParameter(
            "effort_limit", f"a scalar or shape ({size},) [N m]", repr(value)
        ) from err
    if array.ndim == 0:
        array = np.full(size, float(array))
    if array.shape != (size,):
        raise InvalidParameter(
            "effort_limit", f"a scalar or shape ({size},) [N m]", f"shape {array.shape}"
        )
    if np.any(np.isnan(array)) or np.any(array <= 0.0):
        raise InvalidParameter(
            "effort_limit",
            "values > 0 [N m] (np.inf for none); the URDF may lack effort limits",
            f"{array.tolist()}",
        )
    return array


ROTATION_ATOL = 1e-6
"""Tolerance on ‖RᵀR − I‖ and det R − 1 for a user-given rotation matrix."""


def check_rotation(name: str, value: npt.ArrayLike) -> np.ndarray:
    """Return ``value`` as a finite 3×3 rotation matrix (a copy).

    Raises:
        InvalidShape: If the shape is not (3, 3).
        NonFiniteInput: If an entry is NaN or infinite.
        InvalidInput: If the matrix is not orthonormal with determinant +1.
    """
    try:
        matrix = np.array(value, dtype=float)
    except (TypeError, ValueError) as err:
        raise InvalidShape(name, "a (3, 3) rotation matrix", repr(value)) from err
    if matrix.shape != (3, 3):
        raise InvalidShape(name, "shape (3, 3)", f"shape {matrix.shape}")
    finite = np.isfinite(matrix).ravel()
    if not finite.all():
        raise NonFiniteInput(name, np.flatnonzero(~finite).tolist())
    orthogonality = float(np.abs(matrix.T @ matrix - np.eye(3)).max())
    if orthogonality > ROTATION_ATOL or abs(np.linalg.det(matrix) - 1.0) > ROTATION_ATOL:
        raise InvalidInput(name, "a rotation matrix (RᵀR = I, det R = +1)", f"{matrix.tolist()}")
    return matrix
