"""The RK4 plant's arithmetic between Pinocchio calls, in two small numba kernels.

:func:`hic._integrators.rk4_steps` is the readable NumPy reference; this is
its fast twin (tested against it in ``tests/test_plant_kernel.py``). Per
RK4 stage the plant makes three Pinocchio calls (the frame Jacobian or the
forward kinematics, the frame placement, ``aba``) and two kernel calls:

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
from typing import Any, cast

import numpy as np
import pinocchio as pin

from hic._integrators import Contact, is_vector_space
from hic.environment import SpringEnvironment
from hic.surfaces import Cylinder, Plane, Sphere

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


class CompiledRk4:
    """The plant's RK4 steps through the kernels (vector-space joints, closed-form surfaces).

    Args:
        model: The true robot's model (all joints vector spaces).
        data: Its workspace (overwritten).
        frame_id: The end-effector frame.
        environment: A :class:`~hic.environment.SpringEnvironment` on a
            :class:`~hic.surfaces.Plane`, :class:`~hic.surfaces.Sphere` or
            :class:`~hic.surfaces.Cylinder` (:func:`supports`), or None.
        damping: Joint viscous friction D, shape (nv,), or None.
    """

    def __init__(
        self,
        model: pin.Model,
        data: pin.Data,
        frame_id: int,
        environment: SpringEnvironment | None,
        damping: np.ndarray | None,
    ) -> None:
        nv = model.nv
        self.model, self.data, self.frame_id, self.nv = model, data, frame_id, nv
        self.environment = environment
        self.buffer = b = np.zeros(buffer_size(nv))
        self.q, self.v, self.qs, self.vs = (row(b, r, nv) for r in (ROW_Q, ROW_V, ROW_QS, ROW_VS))
        self.tau, self.total, self.resist = (
            row(b, r, nv) for r in (ROW_TAU, ROW_TOTAL, ROW_RESIST)
        )
        if damping is not None:
            row(b, ROW_D, nv)[:] = damping
            b[K_DAMPED] = 1.0
        if environment is not None:
            _load_surface(b, environment)
        self.no_jacobian = np.zeros((6, 0))
        self.jacobian = self.no_jacobian
        # A live view of the frame's position in ``data``: each updateFramePlacement
        # refreshes it, so a stage reads no SE3 (0.2 µs).
        self.position = data.oMf[frame_id].translation
        # The kernels' compiled entry points for the types Pinocchio hands over
        # (the dispatcher's type check skipped, 0.13 µs per call), if those never vary.
        q, zero = pin.neutral(model), np.zeros(nv)
        jacobian = pin.computeFrameJacobian(model, data, q, frame_id, pin.LOCAL_WORLD_ALIGNED)
        pin.updateFramePlacement(model, data, frame_id)
        position = self.position
        acceleration = pin.aba(model, data, q, zero, zero)
        scratch = np.zeros(buffer_size(nv))
        self._torque: Callable[..., float] = stage_torque
        if AVAILABLE and numba.typeof(jacobian) == numba.typeof(self.no_jacobian):
            self._torque = _entry_point(stage_torque, (scratch, jacobian, position, nv))
        self._update: Callable[..., None] = _entry_point(
            stage_update, (scratch, acceleration, 1, 1.0, nv)
        )

    def load(self, q: np.ndarray, v: np.ndarray) -> Contact:
        """Set the state to (q, v); returns the contact there."""
        self.q[:] = q
        self.v[:] = v
        self.qs[:] = q
        self.vs[:] = v
        self.tau[:] = 0.0
        self.jacobian = self.no_jacobian
        self._evaluate()
        return self._contact()

    def _evaluate(self) -> None:
        """Kinematics and stage torque at (q_s, v_s), the Jacobian only in contact."""
        model, data, frame_id = self.model, self.data, self.frame_id
        pin.forwardKinematics(model, data, self.qs)
        pin.updateFramePlacement(model, data, frame_id)
        depth = stage_torque(self.buffer, self.no_jacobian, self.position, self.nv)
        self.jacobian = self.no_jacobian
        if depth > 0.0:
            self.jacobian = pin.computeFrameJacobian(
                model, data, self.qs, frame_id, pin.LOCAL_WORLD_ALIGNED
            )
            stage_torque(self.buffer, self.jacobian, self.position, self.nv)
        elif depth != depth:
            self._not_a_number()

    def _not_a_number(self) -> None:
        """A NaN δ: the surface's own error at a finite point (e.g. a sphere's centre)."""
        if np.isfinite(self.position).all() and self.environment is not None:
            self.environment.surface.normal(self.position)  # raises DegenerateSurface

    def _contact(self) -> Contact:
        b = self.buffer
        in_contact = self.jacobian.shape[1] == self.nv
        return Contact(
            float(b[O_NORMAL]),
            b[O_FORCE : O_FORCE + 3].copy(),
            float(b[O_DEPTH]),
            self.position.copy(),  # a snapshot of the live view
            self.jacobian if in_contact else None,
        )

    def steps(
        self, tau: np.ndarray, dt: float, steps: int
    ) -> tuple[np.ndarray, np.ndarray, Contact]:
        """``steps`` RK4 steps of ``dt`` with ``tau`` held; returns (q, v, contact at the end)."""
        b, nv = self.buffer, self.nv
        model, data, frame_id = self.model, self.data, self.frame_id
        self.tau[:] = tau
        np.subtract(self.tau, self.resist, out=self.total)
        qs, vs, total, none = self.qs, self.vs, self.total, self.no_jacobian
        aba, frame_jacobian = pin.aba, pin.computeFrameJacobian
        kinematics, placement = pin.forwardKinematics, pin.updateFramePlacement
        aligned = pin.LOCAL_WORLD_ALIGNED
        torque, update = self._torque, self._update
        jacobian = self.jacobian
        contact = jacobian.shape[1] == nv
        position = self.position
        for _ in range(steps):
            for stage in (1, 2, 3, 4):
                update(b, aba(model, data, qs, vs, total), stage, dt, nv)
                if contact:
                    jacobian = frame_jacobian(model, data, qs, frame_id, aligned)
                else:
                    kinematics(model, data, qs)
                    jacobian = none
                placement(model, data, frame_id)  # refreshes ``position``, a live view
                depth = torque(b, jacobian, position, nv)
                if depth > 0.0:
                    if not contact:
                        jacobian = frame_jacobian(model, data, qs, frame_id, aligned)
                        torque(b, jacobian, position, nv)
                        contact = True
                else:
                    contact = False
                    jacobian = none
                    if depth != depth:
                        self._not_a_number()
        self.jacobian = jacobian
        return self.q.copy(), self.v.copy(), self._contact()


def _entry_point(kernel: Callable[..., Any], example: tuple[Any, ...]) -> Callable[..., Any]:
    """``kernel``'s compiled entry point for the types of ``example`` (the kernel if none).

    Calls the kernel on ``example`` first (compiling or loading it from the
    cache); falls back to the dispatcher where numba does not expose it.
    """
    kernel(*example)
    if not AVAILABLE:  # pragma: no cover - the pure-Python functions
        return kernel
    try:
        signature = tuple(numba.typeof(value) for value in example)
        entry = kernel.overloads[signature].entry_point  # type: ignore[attr-defined]
    except (AttributeError, KeyError, TypeError):  # another numba: the dispatcher
        return kernel
    return cast(Callable[..., Any], entry)


def supports(model: pin.Model, environment: SpringEnvironment | None) -> bool:
    """True if :class:`CompiledRk4` can run this model against this environment."""
    if not AVAILABLE or not is_vector_space(model):
        return False
    return environment is None or type(environment.surface) in (Plane, Sphere, Cylinder)


def _load_surface(b: np.ndarray, environment: SpringEnvironment) -> None:
    surface = environment.surface
    b[K_STIFFNESS] = environment.stiffness
    b[K_FRICTION] = environment.friction
    b[K_SLOPE] = environment.friction_slope
    if type(surface) is Plane:
        b[K_KIND] = PLANE
        b[K_VECTOR : K_VECTOR + 3] = surface.coefficients / surface._norm
        b[K_SCALAR] = surface.offset / surface._norm
    elif type(surface) is Sphere:
        b[K_KIND] = SPHERE
        b[K_VECTOR : K_VECTOR + 3] = surface.center
        b[K_SCALAR] = surface.radius
    elif type(surface) is Cylinder:
        b[K_KIND] = CYLINDER
        b[K_VECTOR : K_VECTOR + 3] = surface.point
        b[K_SCALAR] = surface.radius
        b[K_AXIS : K_AXIS + 3] = surface.axis
