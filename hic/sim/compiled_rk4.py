"""The plant's compiled RK4 steps: ``hic._core.PlantRk4`` (C++, ``cpp/plant.cpp``).

Used by :class:`hic.Plant` (``integrator="rk4"``) when every joint is a
vector space of a kind ``hic._core`` rebuilds and the surface is a
:class:`~hic.model.surfaces.Plane`, :class:`~hic.model.surfaces.Sphere` or
:class:`~hic.model.surfaces.Cylinder` (:func:`supports`); the NumPy stage of
:func:`hic.sim.integrators.rk4_steps` otherwise. ``PlantRk4`` holds its own
copy of the robot's model (rebuilt joint by joint from
:func:`hic.control.backends.native.model_description`, as the compiled control step's)
and runs whole steps in C++, per stage: ``aba``, the RK4 update, the frame
Jacobian (in contact) or the forward kinematics, the frame placement, the
contact force (spring, friction) and the stage torque ``τ − J[:3]ᵀ f − D v``,
with the NumPy stage's arithmetic (the two agree to round-off,
``tests/test_plant_kernel.py``).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from hic.control.backends.native import _JOINT_KINDS, model_description, native_surface
from hic.control.backends.native_available import AVAILABLE
from hic.model.surfaces import Cylinder, Plane, Sphere
from hic.sim.environment import SpringEnvironment
from hic.sim.integrators import Contact, is_vector_space


class CompiledRk4:
    """The plant's RK4 steps in C++ (vector-space joints, closed-form surfaces).

    Args:
        model: The true robot's model (:func:`supports` it).
        frame_id: The end-effector frame.
        environment: A :class:`~hic.sim.environment.SpringEnvironment` on a
            :class:`~hic.model.surfaces.Plane`, :class:`~hic.model.surfaces.Sphere` or
            :class:`~hic.model.surfaces.Cylinder` (:func:`supports`), or None.
        damping: Joint viscous friction D, shape (nv,) [N m s/rad], or None.
    """

    def __init__(
        self,
        model: pin.Model,
        frame_id: int,
        environment: SpringEnvironment | None,
        damping: np.ndarray | None,
    ) -> None:
        from hic import _core

        self.environment = environment
        surface = native_surface(None if environment is None else environment.surface)
        stiffness = friction = slope = 0.0
        if environment is not None:
            stiffness = environment.stiffness
            friction, slope = environment.friction, environment.friction_slope
        self._native = native = _core.PlantRk4(
            *model_description(model, frame_id),
            surface,
            stiffness,
            friction,
            slope,
            [] if damping is None else [float(d) for d in damping],
        )
        self._degenerate = _core.PLANT_STATUS_DEGENERATE
        # Read-only live views of the C++ state and contact (copied when kept).
        self._q, self._v = native.q, native.v
        self._force, self._position = native.force, native.position
        self._jacobian = native.jacobian
        self._degenerate_position = native.degenerate_position

    def load(self, q: np.ndarray, v: np.ndarray) -> Contact:
        """Set the state to (q, v); returns the contact there."""
        self._check(self._native.load(q, v))
        return self._contact()

    def steps(
        self, tau: np.ndarray, dt: float, steps: int
    ) -> tuple[np.ndarray, np.ndarray, Contact]:
        """``steps`` RK4 steps of ``dt`` with ``tau`` held; returns (q, v, contact at the end).

        Raises:
            DegenerateSurface: If a stage reached a point where the surface
                has no normal (a sphere's centre, a cylinder's axis), as the
                NumPy stage does.
        """
        self._check(self._native.steps(tau, dt, steps))
        return self._q.copy(), self._v.copy(), self._contact()

    def _check(self, status: int) -> None:
        """A NaN δ at a finite point: the surface's own error there (e.g. a sphere's centre)."""
        if status == self._degenerate and self.environment is not None:
            self.environment.surface.normal(self._degenerate_position.copy())

    def _contact(self) -> Contact:
        native = self._native
        return Contact(
            native.force_normal,
            self._force.copy(),
            native.depth,
            self._position.copy(),
            self._jacobian.copy() if native.in_contact else None,
        )


def unsupported_reason(model: pin.Model, environment: SpringEnvironment | None) -> str | None:
    """Why :class:`CompiledRk4` cannot run this model against this environment, or None.

    It needs ``hic._core`` built, every joint a vector space of a kind the
    extension rebuilds (:data:`hic.control.backends.native._JOINT_KINDS`) and no surface
    or a :class:`~hic.model.surfaces.Plane`, :class:`~hic.model.surfaces.Sphere` or
    :class:`~hic.model.surfaces.Cylinder`.
    """
    if not AVAILABLE:
        return "hic._core, the compiled extension, is not built in this install"
    if not is_vector_space(model):
        return "joints whose configuration is not a vector space (only revolute or prismatic)"
    if environment is not None and type(environment.surface) not in (Plane, Sphere, Cylinder):
        return (
            f"surface {type(environment.surface).__name__} (only no surface or a Plane, "
            "Sphere or Cylinder)"
        )
    if any(model.joints[i].shortname() not in _JOINT_KINDS for i in range(1, model.njoints)):
        return "joints of a kind hic._core does not rebuild (only 1-dof revolute or prismatic)"
    return None


def supports(model: pin.Model, environment: SpringEnvironment | None) -> bool:
    """True if :class:`CompiledRk4` can run this model against this environment."""
    return unsupported_reason(model, environment) is None
