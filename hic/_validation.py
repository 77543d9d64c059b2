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


def _as_real_array(name: str, value: object, expected: str) -> np.ndarray:
    """``value`` as a float array; complex, ragged or non-numeric input is an error."""
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError) as err:  # ragged nested sequences
        raise InvalidShape(name, expected, repr(value)) from err
    if np.iscomplexobj(raw):
        raise InvalidInput(name, expected.replace("a ", "a real ", 1), "complex values")
    if raw.dtype.kind not in "iufO":  # strings, bytes, bools, dates are not numbers
        raise InvalidShape(name, expected, f"{raw.dtype} values")
    try:
        return raw.astype(float, copy=False)
    except (TypeError, ValueError) as err:
        raise InvalidShape(name, expected, repr(value)) from err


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
        array = _as_real_array(name, value, f"a float array of shape ({size},)")
    if array.shape != (size,):
        raise InvalidShape(name, f"shape ({size},)", f"shape {array.shape}")
    finite = np.isfinite(array)
    if np.count_nonzero(finite) != size:  # faster than finite.all(), no warnings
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
    name: str,
    value: float,
    error: type[InvalidParameter] = InvalidParameter,
    *,
    allow_inf: bool = False,
) -> float:
    """Return ``value`` as a float after checking it is finite and > 0.

    Args:
        name: Argument name used in the error message.
        value: The number to check.
        error: Exception class raised (:class:`InvalidGains` for gains).
        allow_inf: Accept ``+inf`` too (a limit that is off).

    Raises:
        InvalidParameter: If ``value`` is not a finite number > 0 (or +inf
            when allowed).
    """
    expected = "a number > 0 (or inf)" if allow_inf else "a finite number > 0"
    if isinstance(value, (bool, np.bool_)):
        raise error(name, expected, repr(value))
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError) as err:
        raise error(name, expected, repr(value)) from err
    if np.isnan(number) or number <= 0.0 or (np.isinf(number) and not allow_inf):
        raise error(name, expected, repr(value))
    return number


def check_count(name: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as an int after checking it is a whole number >= ``minimum``.

    Raises:
        InvalidInput: If ``value`` is not an integer (bools excluded) >= ``minimum``.
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer, float)):
        raise InvalidInput(name, f"an integer >= {minimum}", repr(value))
    if not math.isfinite(value) or int(value) != value or value < minimum:
        raise InvalidInput(name, f"an integer >= {minimum}", repr(value))
    return int(value)


def check_finite(name: str, value: object) -> float:
    """Return ``value`` as a finite float.

    Raises:
        InvalidInput: If ``value`` is not a finite real number.
    """
    try:
        number = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError, OverflowError) as err:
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
    """Return ``value`` as a finite 3×3 rotation matrix.

    Orthonormality is checked through R Rᵀ = I and the handedness through
    row0 × row1 = row2 (det R = +1), without a determinant routine: this
    also runs in the control step for pose references.

    Raises:
        InvalidInput: If ``value`` is complex or not a rotation matrix.
        InvalidShape: If it is not numeric with shape (3, 3).
        NonFiniteInput: If an entry is NaN or infinite.
    """
    matrix = _as_real_array(name, value, "a (3, 3) rotation matrix").copy()
    if matrix.shape != (3, 3):
        raise InvalidShape(name, "shape (3, 3)", f"shape {matrix.shape}")
    finite = np.isfinite(matrix).ravel()
    if np.count_nonzero(finite) != 9:
        raise NonFiniteInput(name, np.flatnonzero(~finite).tolist())
    gram_error = float(np.abs(matrix @ matrix.T - np.eye(3)).max())
    (a0, a1, a2), (b0, b1, b2), (c0, c1, c2) = matrix.tolist()
    handed_error = max(
        abs(a1 * b2 - a2 * b1 - c0), abs(a2 * b0 - a0 * b2 - c1), abs(a0 * b1 - a1 * b0 - c2)
    )
    if gram_error > ROTATION_ATOL or handed_error > ROTATION_ATOL:
        raise InvalidInput(name, "a rotation matrix (R Rᵀ = I, det R = +1)", str(matrix.tolist()))
    return matrix
