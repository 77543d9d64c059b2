"""Small dense linear algebra for the control step, without NumPy's call overhead."""

from __future__ import annotations

import numpy as np


def inverse_symmetric(matrix: np.ndarray) -> np.ndarray | None:
    """Inverse of a small symmetric positive-definite matrix, or None.

    2×2 and 3×3 use a closed-form LDLᵀ factorisation in Python floats
    (backward stable for positive-definite input, like Cholesky, and a
    fraction of ``np.linalg.inv``'s ~10 µs dispatch cost); larger sizes use
    a Cholesky factorisation, ``A⁻¹ = L⁻ᵀ L⁻¹``. The symmetric part of
    ``matrix`` is inverted and the result is exactly symmetric.

    Args:
        matrix: Symmetric matrix, shape (m, m).

    Returns:
        The inverse, shape (m, m), or None when a pivot of LDLᵀ is not
        positive (m ≤ 3: singular or indefinite, independent of scale) or
        the Cholesky factorisation fails (m > 3: not positive definite).
    """
    size = matrix.shape[0]
    if size == 2:
        (a, b), (b_lower, d) = matrix.tolist()
        b = 0.5 * (b + b_lower)
        if not a > 0.0:
            return None
        l21 = b / a
        d2 = d - l21 * b
        if not d2 > 0.0:
            return None
        return np.array([[1.0 / a + l21 * l21 / d2, -l21 / d2], [-l21 / d2, 1.0 / d2]])
    if size == 3:
        (a, b, c), (b_lower, d, e), (c_lower, e_lower, f) = matrix.tolist()
        b, c, e = 0.5 * (b + b_lower), 0.5 * (c + c_lower), 0.5 * (e + e_lower)
        # A = L D Lᵀ with unit lower-triangular L and pivots d1, d2, d3.
        d1 = a
        if not d1 > 0.0:
            return None
        l21, l31 = b / d1, c / d1
        d2 = d - l21 * b
        if not d2 > 0.0:
            return None
        l32 = (e - l31 * b) / d2
        d3 = f - l31 * c - l32 * l32 * d2
        if not d3 > 0.0:
            return None
        # A⁻¹ = L⁻ᵀ D⁻¹ L⁻¹; rows of L⁻¹: (1, 0, 0), (m1, 1, 0), (m2, m3, 1).
        m1, m2, m3 = -l21, l21 * l32 - l31, -l32
        i1, i2, i3 = 1.0 / d1, 1.0 / d2, 1.0 / d3
        x01 = m1 * i2 + m2 * m3 * i3
        x02 = m2 * i3
        x12 = m3 * i3
        return np.array(
            [
                [i1 + m1 * m1 * i2 + m2 * m2 * i3, x01, x02],
                [x01, i2 + m3 * m3 * i3, x12],
                [x02, x12, i3],
            ]
        )
    try:
        # Cholesky fails on anything not positive definite, including input
        # made slightly indefinite by rounding at a singular pose.
        factor_inv = np.linalg.inv(np.linalg.cholesky(0.5 * (matrix + matrix.T)))
    except np.linalg.LinAlgError:
        return None
    inverse = factor_inv.T @ factor_inv
    if not np.isfinite(inverse).all():
        return None
    return 0.5 * (inverse + inverse.T)


def inverse_symmetric_clamped(matrix: np.ndarray, max_eigenvalue: float) -> tuple[np.ndarray, bool]:
    """Inverse of a symmetric positive semi-definite matrix with its eigenvalues capped.

    The singular-value-clamped inverse: with ``A = V diag(μ) Vᵀ``, returns
    ``V diag(1 / max(μ_i, 1 / max_eigenvalue)) Vᵀ``, so every eigenvalue of the
    result is at most ``max_eigenvalue`` and the result is finite for any
    finite ``A`` (even singular or slightly indefinite from rounding). Where
    no eigenvalue needs the cap it equals ``A⁻¹``. The cheap exact path
    :func:`inverse_symmetric` is tried first: if it succeeds and the trace of
    the inverse (≥ its largest eigenvalue) is within the cap, no
    eigendecomposition is needed.

    Args:
        matrix: Symmetric matrix, shape (m, m), finite.
        max_eigenvalue: The cap, > 0.

    Returns:
        The inverse and True if the cap changed it (some ``μ_i < 1/max_eigenvalue``).
    """
    inverse = inverse_symmetric(matrix)
    if inverse is not None and inverse.trace() <= max_eigenvalue:
        return inverse, False
    eigenvalues, eigenvectors = np.linalg.eigh(0.5 * (matrix + matrix.T))
    floor = 1.0 / max_eigenvalue
    clamped = eigenvalues < floor
    inverse = (eigenvectors / np.maximum(eigenvalues, floor)) @ eigenvectors.T
    return 0.5 * (inverse + inverse.T), bool(clamped.any())


__all__ = ["inverse_symmetric", "inverse_symmetric_clamped"]
