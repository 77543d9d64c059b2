"""The C++ kernel's log3 against Pinocchio's, and its rotation check against hic's."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from hic import _core
from hic._validation import check_rotation
from hic.exceptions import InvalidInput

ATOL = 1e-15
"""The kernel's log3 and pin.log3 agree to this [rad]."""


def _rotations(rng: np.random.Generator, angles: np.ndarray) -> list[np.ndarray]:
    axes = rng.normal(size=(len(angles), 3))
    axes /= np.linalg.norm(axes, axis=1, keepdims=True)
    return [pin.exp3(angle * axis) for angle, axis in zip(angles, axes, strict=True)]


def _kernel_log3(rotation: np.ndarray) -> np.ndarray:
    return np.array(_core.log3(np.ascontiguousarray(rotation)))


def _cases() -> list[np.ndarray]:
    rng = np.random.default_rng(7)
    near_zero = np.concatenate([[0.0], np.logspace(-12, -1, 60)])
    near_pi = np.pi - np.concatenate([[0.0], np.logspace(-12, -1, 60)])
    uniform = rng.uniform(0.0, np.pi, 400)
    cases = _rotations(rng, np.concatenate([near_zero, near_pi, uniform]))
    cases += [np.eye(3), np.diag([1.0, -1.0, -1.0]), np.diag([-1.0, 1.0, -1.0])]
    cases += [np.diag([-1.0, -1.0, 1.0])]
    # Slightly non-orthonormal products, as R_d Rᵀ of two rounded rotations.
    noisy = [r + 1e-12 * rng.normal(size=(3, 3)) for r in _rotations(rng, uniform[:50])]
    return cases + noisy


@pytest.mark.parametrize("index", range(0, 580, 29))
def test_log3_equals_pinocchio(index):
    for rotation in _cases()[index : index + 29]:
        expected = pin.log3(rotation)
        np.testing.assert_allclose(_kernel_log3(rotation), expected, rtol=0, atol=ATOL)


def test_log3_near_pi_keeps_the_angle():
    """At π − 1e-9 the angle (the norm) is right even where the axis is ill-conditioned."""
    rotation = pin.exp3((np.pi - 1e-9) * np.array([0.0, 0.6, 0.8]))
    assert abs(np.linalg.norm(_kernel_log3(rotation)) - (np.pi - 1e-9)) < 1e-12


def test_rotation_check_equals_check_rotation():
    rng = np.random.default_rng(3)
    good = _rotations(rng, rng.uniform(0.0, np.pi, 20))
    bad = [2.0 * good[0], -good[1], good[2] + 1e-5, good[3].T @ np.diag([1, 1, -1.0])]
    bad.append(np.full((3, 3), np.nan))
    for matrix in good + [g + 1e-8 for g in good]:
        assert _core.is_rotation(np.ascontiguousarray(matrix))
        check_rotation("R", matrix)
    for matrix in bad:
        assert not _core.is_rotation(np.ascontiguousarray(matrix))
        with pytest.raises((InvalidInput, ValueError)):
            check_rotation("R", matrix)
