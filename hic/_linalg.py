"""Small dense linear algebra for the control step, without NumPy's call overhead."""

from __future__ import annotations

import numpy as np


def inverse_symmetric(matrix: np.ndarray) -> np.ndarray | None:
    """Inverse of a small symmetric matrix, or None if it is singular.

    2×2 and 3×3 use the adjugate in Python floats (a few hundred ns instead
    of the ~10 µs of ``np.linalg.inv``'s dispatch); larger sizes use
    ``np.linalg.inv``. The result is exactly symmetric. Singular means a zero
    (or, for a matrix that should be positive definite, a negative)
    determinant; a finite but huge inverse is returned as is.

    Args:
        matrix: Symmetric matrix, shape (m, m).

    Returns:
        The inverse, shape (m, m), or None.
    """
    size = matrix.shape[0]
    if size == 2:
        a, b, d = float(matrix[0, 0]), 0.5 * float(matrix[0, 1] + matrix[1, 0]), float(matrix[1, 1])
        determinant = a * d - b * b
        if not determinant > 0.0:
            return None
        return np.array([[d, -b], [-b, a]]) / determinant
    if size == 3:
        (a, b, c), (_, d, e), (_, _, f) = matrix.tolist()
        b, c, e = 0.5 * (b + matrix[1, 0]), 0.5 * (c + matrix[2, 0]), 0.5 * (e + matrix[2, 1])
        cofactor_a = d * f - e * e
        cofactor_b = c * e - b * f
        cofactor_c = b * e - c * d
        determinant = a * cofactor_a + b * cofactor_b + c * cofactor_c
        if not determinant > 0.0:
            return None
        return (
            np.array(
                [
                    [cofactor_a, cofactor_b, cofactor_c],
                    [cofactor_b, a * f - c * c, b * c - a * e],
                    [cofactor_c, b * c - a * e, a * d - b * b],
                ]
            )
            / determinant
        )
    try:
        inverse = np.linalg.inv(matrix)
    except np.linalg.LinAlgError:
        return None
    return 0.5 * (inverse + inverse.T)


__all__ = ["inverse_symmetric"]
