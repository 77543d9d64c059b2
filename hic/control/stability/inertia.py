"""The inertia the wall meets: the contact mode of a multi-axis arm along n̂."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from hic.exceptions import InvalidParameter, InvalidShape


def effective_normal_inertia(inertia: npt.ArrayLike, normal: npt.ArrayLike) -> float:
    """Inertia of the contact mode along n̂ of a multi-axis arm: ``1 / (n̂ᵀ W⁻¹ n̂)`` [kg].

    The ``normal_inertia`` to give this module for a real arm. With
    ``M_d = W_c`` the closed loop is inertially coupled (Section 3.1): the
    tangential axes are soft (K_d, B_pd) on the time scale of the stiff
    contact mode, so the wall meets the apparent inertia ``1 / (n̂ᵀ W⁻¹ n̂)``,
    which is at most ``n̂ᵀ W n̂`` (:meth:`hic.model.TaskDynamics.inertia_along`),
    equal only when n̂ is an eigenvector of W (the point mass of
    ``robots/point_mass_xy``). Using ``n̂ᵀ W n̂`` over-estimates the inertia,
    hence the stable B_fd (e.g. 0.53 kg instead of 0.38 kg on the Kinova
    pressing on a table: the continuous-time B_fd is then wrongly predicted
    stable and loses contact).

    Args:
        inertia: Task inertia W of Eq. (9), shape (m, m) [kg, kg m, kg m²].
        normal: Unit normal n̂ in task coordinates, shape (k,) (the
            translational rows) or (m,).

    Returns:
        The effective inertia [kg].

    Raises:
        InvalidShape: On mismatched shapes.
        InvalidParameter: If W is not symmetric positive definite.
    """
    matrix = np.asarray(inertia, dtype=float)
    direction = np.asarray(normal, dtype=float).ravel()
    if matrix.ndim != 2 or matrix.shape[0] != matrix.shape[1] or direction.size > matrix.shape[0]:
        raise InvalidShape(
            "normal",
            "W of shape (m, m) and n̂ of at most m components",
            f"W {matrix.shape}, n̂ {direction.shape}",
        )
    padded = np.zeros(matrix.shape[0])
    padded[: direction.size] = direction
    try:
        value = float(padded @ np.linalg.solve(matrix, padded))
    except np.linalg.LinAlgError as err:
        raise InvalidParameter(
            "inertia", "an invertible task inertia W", "a singular matrix"
        ) from err
    if not (math.isfinite(value) and value > 0.0):
        raise InvalidParameter("inertia", "a positive definite W", f"n̂ᵀ W⁻¹ n̂ = {value}")
    return float(padded @ padded) / value


__all__ = ["effective_normal_inertia"]
