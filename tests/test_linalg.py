"""The small symmetric inverse used for W = (J M⁻¹ Jᵀ)⁻¹."""

import numpy as np
import pytest

from hic._linalg import inverse_symmetric

RTOL = 1e-12


@pytest.mark.parametrize("size", [1, 2, 3, 4, 6])
def test_inverse_of_random_spd_matrices(size):
    rng = np.random.default_rng(size)
    for _ in range(20):
        factor = rng.normal(size=(size, size))
        matrix = factor @ factor.T + 0.1 * np.eye(size)
        inverse = inverse_symmetric(matrix)
        np.testing.assert_allclose(inverse @ matrix, np.eye(size), atol=1e-9)
        np.testing.assert_array_equal(inverse, inverse.T)
        np.testing.assert_allclose(inverse, np.linalg.inv(matrix), rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("size", [2, 3, 6])
def test_singular_matrices_give_none(size):
    matrix = np.zeros((size, size))
    matrix[0, 0] = 1.0
    assert inverse_symmetric(matrix) is None
