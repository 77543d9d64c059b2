"""The RK4 plant's arithmetic between Pinocchio calls, in two small numba kernels.

:func:`hic._integrators.rk4_steps` is the readable NumPy reference; this is
its fast twin (tested against it in ``tests/test_plant_kernel.py``). Per
RK4 stage the plant (:class:`hic._compiled_rk4.CompiledRk4`) makes three
Pinocchio calls (the frame Jacobian or the forward kinematics, the frame
placement, ``aba``) and two kernel calls:

* :func:`stage_torque`: the contact force at the stage (the surface's
  signed distance and normal, λ = k_e δ, the regularised Coulomb friction at
  J[:3] v) and the torque ``τ − J[:3]ᵀ f − D v`` handed to ``aba``;
* :func:`stage_update`: the stage's slope into the RK4 sums and the next
  stage state ``(q + c dt v_s, v + c dt a_s)`` (vector-space joints only),
  or the step's end ``q + dt/6 Σ w k``.

Every number lives in one flat float64 buffer (layout below) so that a
kernel call passes few arguments. numba is optional (``pip install
hic[fast]``): :data:`AVAILABLE` is False without it and the plant runs the
NumPy path. Kernels are compiled on first use with ``cache=True``.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import cast

import numpy as np

try:  # the optional compiled path
    import numba

    AVAILABLE = True
except ImportError:  # pragma: no cover - exercised in a core-only install
    numba = None  # type: ignore[assignment]
    AVAILABLE = False

# Surface kinds of the parameter block.
NO_SURFACE, PLANE, SPHERE, CYLINDER = 0, 1, 2, 3

# Parameter block (written once): kind, k_e, μ, c, damping flag, then the
# surface: plane (unit normal 3, offset / ‖a‖, ‖a‖ unused), sphere (centre 3,
# radius), cylinder (point 3, radius, axis 3).
K_KIND, K_STIFFNESS, K_FRICTION, K_SLOPE, K_DAMPED = 0, 1, 2, 3, 4
K_VECTOR, K_SCALAR, K_AXIS = 5, 8, 9
PARAMS = 12
# Output block (per stage): λ, δ, force on the environment (3).
O_NORMAL, O_DEPTH, O_FORCE = PARAMS, PARAMS + 1, PARAMS + 2
HEAD = PARAMS + 5
# Then nv-long rows: q, v (step start), q_s, v_s (stage), the two RK4 sums,
# τ, τ − resistance, resistance (Jᵀ f + D v), D.
ROWS = 10
ROW_Q, ROW_V, ROW_QS, ROW_VS, ROW_SUM_Q, ROW_SUM_V, ROW_TAU, ROW_TOTAL, ROW_RESIST, ROW_D = range(
    ROWS
)

_GRADIENT_EPS = 1e-12


def buffer_size(nv: int) -> int:
    """Length of the flat buffer for ``nv`` joint velocities."""
    return HEAD + ROWS * nv


def row(buffer: np.ndarray, index: int, nv: int) -> np.ndarray:
    """View of row ``index`` (``ROW_*``) of ``buffer``."""
    start = HEAD + index * nv
    return buffer[start : start + nv]


def _stage_torque(b: np.ndarray, jacobian: np.ndarray, position: np.ndarray, nv: int) -> float:
    """Contact force and ``τ − J[:3]ᵀ f − D v_s`` at the stage; returns δ (NaN if undefined).

    ``jacobian`` (shape (6, nv)) is only read in contact; one of shape (6, 0)
    means "not computed": a δ > 0 then writes nothing and is the caller's cue
    to compute it and call again.
    """
    kind = int(b[K_KIND])
    px, py, pz = position[0], position[1], position[2]
    depth = -1.0
    nx = ny = nz = 0.0
    if kind == PLANE:
        nx, ny, nz = b[K_VECTOR], b[K_VECTOR + 1], b[K_VECTOR + 2]
        depth = nx * px + ny * py + nz * pz + b[K_SCALAR]
    elif kind == SPHERE:
        ox, oy, oz = px - b[K_VECTOR], py - b[K_VECTOR + 1], pz - b[K_VECTOR + 2]
        distance = math.sqrt(ox * ox + oy * oy + oz * oz)
        depth = b[K_SCALAR] - distance
        if depth > 0.0:
            if distance < _GRADIENT_EPS:
                return math.nan
            nx, ny, nz = -ox / distance, -oy / distance, -oz / distance
    elif kind == CYLINDER:
        ox, oy, oz = px - b[K_VECTOR], py - b[K_VECTOR + 1], pz - b[K_VECTOR + 2]
        ax, ay, az = b[K_AXIS], b[K_AXIS + 1], b[K_AXIS + 2]
        along = ox * ax + oy * ay + oz * az
        rx, ry, rz = ox - along * ax, oy - along * ay, oz - along * az
        distance = math.sqrt(rx * rx + ry * ry + rz * rz)
        depth = b[K_SCALAR] - distance
        if depth > 0.0:
            if distance < _GRADIENT_EPS:
                return math.nan
            nx, ny, nz = -rx / distance, -ry / distance, -rz / distance
    vs = HEAD + ROW_VS * nv
    tau, total = HEAD + ROW_TAU * nv, HEAD + ROW_TOTAL * nv
    resist, damping = HEAD + ROW_RESIST * nv, HEAD + ROW_D * nv
    damped = b[K_DAMPED] > 0.0
    if not depth > 0.0:
        b[O_NORMAL] = 0.0
        b[O_DEPTH] = depth if depth != depth else 0.0
        b[O_FORCE] = b[O_FORCE + 1] = b[O_FORCE + 2] = 0.0
        for j in range(nv):
            r = b[damping + j] * b[vs + j] if damped else 0.0
            b[resist + j] = r
            b[total + j] = b[tau + j] - r
        return depth
    if jacobian.shape[1] != nv:  # the caller passed no Jacobian: it computes one, calls again
        return depth
    force_normal = b[K_STIFFNESS] * depth
    fx, fy, fz = force_normal * nx, force_normal * ny, force_normal * nz
    friction = b[K_FRICTION]
    if friction > 0.0:
        wx = wy = wz = 0.0
        for j in range(nv):
            vj = b[vs + j]
            wx += jacobian[0, j] * vj
            wy += jacobian[1, j] * vj
            wz += jacobian[2, j] * vj
        along = wx * nx + wy * ny + wz * nz
        tx, ty, tz = wx - along * nx, wy - along * ny, wz - along * nz
        speed = math.sqrt(tx * tx + ty * ty + tz * tz)
        bound = friction * force_normal
        if speed != 0.0 and bound > 0.0:
            scale = min(bound, b[K_SLOPE] * speed) / speed
            fx, fy, fz = fx + scale * tx, fy + scale * ty, fz + scale * tz
    b[O_NORMAL] = force_normal
    b[O_DEPTH] = depth
    b[O_FORCE], b[O_FORCE + 1], b[O_FORCE + 2] = fx, fy, fz
    for j in range(nv):
        r = jacobian[0, j] * fx + jacobian[1, j] * fy + jacobian[2, j] * fz
        if damped:
            r += b[damping + j] * b[vs + j]
        b[resist + j] = r
        b[total + j] = b[tau + j] - r
    return depth


def _stage_update(b: np.ndarray, acceleration: np.ndarray, stage: int, dt: float, nv: int) -> None:
    """Add stage ``stage`` (1-4) to the RK4 sums; set the next stage state or the step's end."""
    q, v = HEAD + ROW_Q * nv, HEAD + ROW_V * nv
    qs, vs = HEAD + ROW_QS * nv, HEAD + ROW_VS * nv
    sum_q, sum_v = HEAD + ROW_SUM_Q * nv, HEAD + ROW_SUM_V * nv
    if stage == 4:
        sixth = dt / 6.0
        for j in range(nv):
            b[q + j] += sixth * (b[sum_q + j] + b[vs + j])
            b[v + j] += sixth * (b[sum_v + j] + acceleration[j])
            b[qs + j] = b[q + j]
            b[vs + j] = b[v + j]
        return
    weight = 1.0 if stage == 1 else 2.0
    step = 0.5 * dt if stage < 3 else dt
    for j in range(nv):
        slope_q, slope_v = b[vs + j], acceleration[j]
        if stage == 1:
            b[sum_q + j] = slope_q
            b[sum_v + j] = slope_v
        else:
            b[sum_q + j] += weight * slope_q
            b[sum_v + j] += weight * slope_v
        b[qs + j] = b[q + j] + step * slope_q
        b[vs + j] = b[v + j] + step * slope_v


stage_torque: Callable[[np.ndarray, np.ndarray, np.ndarray, int], float] = _stage_torque
"""The compiled :func:`_stage_torque` (the Python function without numba)."""
stage_update: Callable[[np.ndarray, np.ndarray, int, float, int], None] = _stage_update
"""The compiled :func:`_stage_update` (the Python function without numba)."""
if AVAILABLE:
    _jit = numba.njit(cache=True, fastmath=False, nogil=True, error_model="numpy")
    stage_torque = cast(
        Callable[[np.ndarray, np.ndarray, np.ndarray, int], float], _jit(_stage_torque)
    )
    stage_update = cast(
        Callable[[np.ndarray, np.ndarray, int, float, int], None], _jit(_stage_update)
    )
