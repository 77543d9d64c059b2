"""Input normalisation shared by the public entry points.

Each helper turns an ``ArrayLike`` into a float array once, checks its shape
and finiteness, and raises the library's own error naming the argument.

One type policy holds for every number and array the public API takes:

* booleans, strings and bytes are not numbers (``True``, ``"0.8"`` and
  ``[True, 0.0]`` are refused, though Python would convert them);
* complex values are refused;
* a value beyond the float range (a Python int such as ``10**400``, for which
  ``float()`` raises ``OverflowError``) is bad input, not an overflow later;
* NaN and infinity are bad input (:class:`~hic.exceptions.NonFiniteInput`
  for arrays), except where a helper documents ``inf`` as "no limit".

Every violation raises a :class:`~hic.exceptions.InvalidInput` (or the
subclass the caller asks for) whose message starts with the argument's name.
"""

from __future__ import annotations

import math
import numbers

import numpy as np
import numpy.typing as npt

from hic.exceptions import (
    InvalidGains,
    InvalidInput,
    InvalidParameter,
    InvalidShape,
    NonFiniteInput,
)

MAX_FORCE = 1e6
"""Largest force magnitude accepted for a desired contact force λ_d or a
measured force [N].

A mega-newton is far beyond what any arm hic drives can exert or carry (the
shipped arm's actuators give tens of newtons, an industrial arm a few
kilonewtons); a larger value is a unit or typing error, and the controller
would only run every joint into saturation with it.
"""

_REPR_LIMIT = 60
"""Longest ``repr`` of a bad value quoted in an error message (``10**400`` has 401 digits)."""


def describe(value: object) -> str:
    """A short ``repr`` of ``value`` for an error message."""
    text = repr(value)
    return text if len(text) <= _REPR_LIMIT else f"{text[: _REPR_LIMIT - 3]}..."


def _is_bool_or_text(value: object) -> bool:
    return isinstance(value, (bool, np.bool_, str, bytes))


def _holds_bool_or_text(value: object) -> bool:
    """True if a (nested) list or tuple holds a boolean, a string or bytes."""
    if isinstance(value, (list, tuple)):
        return any(_is_bool_or_text(item) or _holds_bool_or_text(item) for item in value)
    return False


def as_real(
    name: str, value: object, expected: str, error: type[InvalidInput] = InvalidInput
) -> float:
    """``value`` as a float under the module's type policy; NaN and inf pass through.

    Args:
        name: Argument name used in the error message.
        value: A real number (Python or NumPy scalar, or a 0-d numeric array).
        expected: What was expected, in words, for the message.
        error: Exception class raised.

    Raises:
        InvalidInput: (or ``error``) If ``value`` is a boolean, a string, not
            a real number, or beyond the float range.
    """
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if _is_bool_or_text(value) or not isinstance(value, numbers.Real):
        raise error(name, expected, describe(value))
    try:
        return float(value)
    except (TypeError, ValueError, OverflowError) as err:
        raise error(name, expected, f"{describe(value)}, beyond the float range") from err


def _as_real_array(
    name: str, value: object, expected: str, error: type[InvalidInput] | None = None
) -> np.ndarray:
    """``value`` as a float array under the module's type policy.

    Ragged or non-numeric input (booleans and strings included, alone or
    mixed with numbers) raises :class:`InvalidShape`, complex values and
    values beyond the float range :class:`InvalidInput`; with ``error``
    given, that class is raised in every case.
    """
    try:
        raw = np.asarray(value)
    except (TypeError, ValueError, OverflowError) as err:  # ragged nested sequences
        raise (error or InvalidShape)(name, expected, describe(value)) from err
    if np.iscomplexobj(raw):
        raise (error or InvalidInput)(name, expected.replace("a ", "a real ", 1), "complex values")
    if raw.dtype.kind not in "iufO":  # strings, bytes, bools, dates are not numbers
        raise (error or InvalidShape)(name, expected, f"{raw.dtype} values")
    if _holds_bool_or_text(value) or (
        raw.dtype.kind == "O" and any(_is_bool_or_text(item) for item in raw.flat)
    ):
        raise (error or InvalidShape)(name, expected, f"booleans or strings in {describe(value)}")
    try:
        return raw.astype(float, copy=False)
    except OverflowError as err:  # Python ints such as 10**400
        raise (error or InvalidInput)(
            name, expected, f"a value beyond the float range in {describe(value)}"
        ) from err
    except (TypeError, ValueError) as err:
        raise (error or InvalidShape)(name, expected, describe(value)) from err


def as_vector(name: str, value: npt.ArrayLike, size: int) -> np.ndarray:
    """Return ``value`` as a finite float vector of length ``size``.

    Args:
        name: Argument name used in the error message.
        value: Input to convert.
        size: Expected length.

    Returns:
        A float array of shape ``(size,)``.

    Raises:
        InvalidShape: If the shape is not ``(size,)``, or ``value`` holds
            booleans or strings.
        InvalidInput: If ``value`` is complex or holds values beyond the
            float range.
        NonFiniteInput: If any entry is NaN or infinite.
    """
    if type(value) is np.ndarray and value.dtype == np.float64:
        # The control step's fast path: a finite v·v means every entry is
        # finite (an overflow to inf only sends large values to the full check;
        # vdot, unlike matmul, raises no overflow warning).
        if value.shape == (size,) and math.isfinite(np.vdot(value, value)):
            return value
        array = value
    else:
        array = _as_real_array(name, value, f"a float array of shape ({size},)")
    if array.shape != (size,):
        raise InvalidShape(name, f"shape ({size},)", f"shape {array.shape}")
    finite = np.isfinite(array)
    if np.count_nonzero(finite) != size:  # faster than finite.all(), no warnings
        raise NonFiniteInput(name, np.flatnonzero(~finite).tolist())
    return array


_FORCE_SQUARED_FAST = (MAX_FORCE * (1.0 - 1e-9)) ** 2
"""Forces with f·f below this are within :data:`MAX_FORCE` (with a margin for rounding)."""


def as_force_vector(name: str, value: npt.ArrayLike, size: int) -> np.ndarray:
    """Return a measured force as a finite vector whose norm is at most :data:`MAX_FORCE`.

    Args:
        name: Argument name used in the error message.
        value: Force, shape ``(size,)`` [N].
        size: Expected length.

    Raises:
        InvalidShape: If the shape is not ``(size,)``.
        NonFiniteInput: If any entry is NaN or infinite.
        InvalidParameter: If the norm exceeds :data:`MAX_FORCE`.
    """
    array = as_vector(name, value, size)
    if np.vdot(array, array) <= _FORCE_SQUARED_FAST:  # the control step's common case
        return array
    # The max test first: it cannot overflow, and it bounds the norm's argument.
    if size and (
        float(np.abs(array).max()) > MAX_FORCE or float(np.linalg.norm(array)) > MAX_FORCE
    ):
        raise InvalidParameter(
            name,
            f"a force of magnitude <= {MAX_FORCE:g} N (hic._validation.MAX_FORCE)",
            f"{array.tolist()}",
        )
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
        InvalidGains: If the type or shape is wrong, or an entry is not finite and > 0.
    """
    array = _as_real_array(name, value, f"a scalar or shape ({size},)", InvalidGains)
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
            when allowed), or breaks the type policy (booleans, strings).
    """
    expected = "a number > 0 (or inf)" if allow_inf else "a finite number > 0"
    number = as_real(name, value, expected, error)
    if math.isnan(number) or number <= 0.0 or (math.isinf(number) and not allow_inf):
        raise error(name, expected, describe(value))
    return number


def check_non_negative(
    name: str, value: float, error: type[InvalidParameter] = InvalidParameter, unit: str = ""
) -> float:
    """Return ``value`` as a float after checking it is finite and >= 0.

    Args:
        name: Argument name used in the error message.
        value: The number to check.
        error: Exception class raised.
        unit: Unit quoted in the message, e.g. ``"[N]"``.

    Raises:
        InvalidParameter: If ``value`` is not a finite number >= 0, or breaks
            the type policy.
    """
    expected = f"a finite number >= 0 {unit}".rstrip()
    number = as_real(name, value, expected, error)
    if not math.isfinite(number) or number < 0.0:
        raise error(name, expected, describe(value))
    return number


def check_force(name: str, value: float, error: type[InvalidParameter] = InvalidParameter) -> float:
    """Return a desired contact force λ_d [N] after checking 0 <= λ_d <= :data:`MAX_FORCE`.

    A unilateral contact can push but not pull, so λ_d < 0 is refused.

    Raises:
        InvalidParameter: (or ``error``) If ``value`` is not a finite number
            in ``[0, MAX_FORCE]``, or breaks the type policy.
    """
    if type(value) is float and 0.0 <= value <= MAX_FORCE:
        return value  # the control step's fast path
    expected = (
        f"a finite force in [0, {MAX_FORCE:g}] N (a contact pushes, it cannot pull; "
        "hic._validation.MAX_FORCE)"
    )
    number = as_real(name, value, expected, error)
    if not 0.0 <= number <= MAX_FORCE:  # False for NaN too
        raise error(name, expected, describe(value))
    return number


def check_count(name: str, value: object, minimum: int = 1) -> int:
    """Return ``value`` as an int after checking it is a whole number >= ``minimum``.

    Raises:
        InvalidInput: If ``value`` is not an integer (bools excluded) >= ``minimum``
            within the float range.
    """
    expected = f"an integer >= {minimum}"
    if isinstance(value, np.ndarray) and value.ndim == 0:
        value = value[()]
    if not isinstance(value, (int, np.integer, float, np.floating)):
        raise InvalidInput(name, expected, describe(value))
    number = as_real(name, value, expected)
    if not math.isfinite(number) or int(number) != value or number < minimum:
        raise InvalidInput(name, expected, describe(value))
    return int(value)


def check_finite(name: str, value: object, error: type[InvalidInput] = InvalidInput) -> float:
    """Return ``value`` as a finite float.

    Raises:
        InvalidInput: (or ``error``) If ``value`` is not a finite real number
            or breaks the type policy (booleans, strings).
    """
    number = as_real(name, value, "a finite number", error)
    if not math.isfinite(number):
        raise error(name, "a finite number", describe(value))
    return number


def as_effort_limit(value: float | npt.ArrayLike, size: int) -> np.ndarray:
    """Actuator torque limits as a vector of positive values [N m].

    Args:
        value: A scalar for every joint or ``size`` values; ``np.inf`` for none.
        size: Number of joints nv.

    Raises:
        InvalidParameter: On a wrong type or shape, NaN, or a limit ≤ 0.
    """
    array = _as_real_array(
        "effort_limit", value, f"a scalar or shape ({size},) [N m]", InvalidParameter
    ).copy()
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
    if type(value) is np.ndarray and value.dtype == np.float64 and value.shape == (3, 3):
        matrix = value.copy()  # the control step's fast path: no conversion
    else:
        matrix = _as_real_array(name, value, "a (3, 3) rotation matrix").copy()
        if matrix.shape != (3, 3):
            raise InvalidShape(name, "shape (3, 3)", f"shape {matrix.shape}")
    entries = matrix.ravel().tolist()
    if not all(map(math.isfinite, entries)):
        raise NonFiniteInput(name, [i for i, x in enumerate(entries) if not math.isfinite(x)])
    a0, a1, a2, b0, b1, b2, c0, c1, c2 = entries
    # The six distinct entries of R Rᵀ − I, in plain floats (this runs every step).
    gram_error = max(
        abs(a0 * a0 + a1 * a1 + a2 * a2 - 1.0),
        abs(b0 * b0 + b1 * b1 + b2 * b2 - 1.0),
        abs(c0 * c0 + c1 * c1 + c2 * c2 - 1.0),
        abs(a0 * b0 + a1 * b1 + a2 * b2),
        abs(a0 * c0 + a1 * c1 + a2 * c2),
        abs(b0 * c0 + b1 * c1 + b2 * c2),
    )
    handed_error = max(
        abs(a1 * b2 - a2 * b1 - c0), abs(a2 * b0 - a0 * b2 - c1), abs(a0 * b1 - a1 * b0 - c2)
    )
    if gram_error > ROTATION_ATOL or handed_error > ROTATION_ATOL:
        raise InvalidInput(name, "a rotation matrix (R Rᵀ = I, det R = +1)", str(matrix.tolist()))
    return matrix
