"""The small symmetric inverse used for W = (J M⁻¹ Jᵀ)⁻¹."""

import numpy as np
import pytest

from hic.model._linalg import inverse_symmetric


def _spd(rng, size, condition):
    basis, _ = np.linalg.qr(rng.normal(size=(size, size)))
    eigenvalues = np.geomspace(1.0, 1.0 / condition, size)
    return (basis * eigenvalues) @ basis.T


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


@pytest.mark.parametrize("size", [2, 3])
@pytest.mark.parametrize("condition", [1e6, 1e9, 1e12])
def test_ill_conditioned_matrices_are_as_accurate_as_numpy(size, condition):
    rng = np.random.default_rng(int(np.log10(condition)) + size)
    for _ in range(50):
        matrix = _spd(rng, size, condition)
        inverse = inverse_symmetric(matrix)
        assert inverse is not None
        reference = np.linalg.inv(matrix)
        residual_ours = np.abs(inverse @ matrix - np.eye(size)).max()
        residual_numpy = np.abs(reference @ matrix - np.eye(size)).max()
        assert residual_ours <= 100 * residual_numpy + 1e-14


@pytest.mark.parametrize("size", [2, 3])
def test_scale_does_not_matter(size):
    for scale in (1e-110, 1.0, 1e110):
        np.testing.assert_allclose(
            inverse_symmetric(scale * np.eye(size)), np.eye(size) / scale, rtol=1e-14
        )


@pytest.mark.parametrize("size", [2, 3, 6])
def test_singular_matrices_give_none(size):
    matrix = np.zeros((size, size))
    matrix[0, 0] = 1.0
    assert inverse_symmetric(matrix) is None


@pytest.mark.parametrize("size", [2, 3])
def test_indefinite_matrices_give_none(size):
    assert inverse_symmetric(-np.diag(np.arange(1.0, size + 1))) is None
    assert inverse_symmetric(np.diag([-1.0] * (size - 1) + [2.0])) is None
