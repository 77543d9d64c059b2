"""The plant's compiled RK4 steps: Pinocchio calls around the kernels of :mod:`hic._plant_kernel`.

Used by :class:`hic.Plant` (``integrator="rk4"``) when numba is installed,
every joint is a vector space and the surface is a
:class:`~hic.surfaces.Plane`, :class:`~hic.surfaces.Sphere` or
:class:`~hic.surfaces.Cylinder` (:func:`supports`); the NumPy stage of
:func:`hic._integrators.rk4_steps` otherwise. Per stage: ``aba``, the
update kernel, the frame Jacobian (in contact) or the forward kinematics,
the frame placement (read through a live view of ``data``), the torque
kernel.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, cast

import numpy as np
import pinocchio as pin

from hic._integrators import Contact, is_vector_space
from hic._plant_kernel import (
    AVAILABLE,
    CYLINDER,
    K_AXIS,
    K_DAMPED,
    K_FRICTION,
    K_KIND,
    K_SCALAR,
    K_SLOPE,
    K_STIFFNESS,
    K_VECTOR,
    O_DEPTH,
    O_FORCE,
    O_NORMAL,
    PLANE,
    ROW_D,
    ROW_Q,
    ROW_QS,
    ROW_RESIST,
    ROW_TAU,
    ROW_TOTAL,
    ROW_V,
    ROW_VS,
    SPHERE,
    buffer_size,
    numba,
    row,
    stage_torque,
    stage_update,
)
from hic.environment import SpringEnvironment
from hic.surfaces import Cylinder, Plane, Sphere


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
