"""The validate-once shell of the compiled step, and its lazily built output.

:func:`compute_fast` is what ``HybridImpedanceController.compute`` runs with
``fast=True``. It accepts the common case of every input in one cheap check
(float64 arrays of the right shapes, a finite force, a λ_d in range) and
sends anything else through the reference path's validation, so a bad input
raises exactly the reference path's error. The compiled kernel checks
finiteness and returns a status; a failed status is turned into the
reference path's exception before any state changes.

The step's results are one flat buffer (:func:`hic._kernel.out_layout`).
:class:`LazyControlOutput` keeps one copy of it and builds each array field
of :class:`~hic.controller.ControlOutput` (and the
:class:`~hic.task_space.TaskDynamics`) on first access, so a loop that reads
only ``tau`` pays for one copy instead of some twenty arrays and two
dataclasses.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from hic import _kernel as K
from hic._validation import (
    _FORCE_SQUARED_FAST,
    MAX_FORCE,
    ROTATION_ATOL,
    as_vector,
    warn_outside_joint_limits,
)
from hic.controller import ControlOutput
from hic.exceptions import InvalidInput, NonFiniteResult, SingularConfiguration
from hic.reference import TaskReference, validate_reference
from hic.selection import Selection
from hic.task_space import TaskDynamics

if TYPE_CHECKING:
    from hic._fast_step import FastStep
    from hic.controller import HybridImpedanceController


def _is_rotation(matrix: np.ndarray) -> bool:
    """R Rᵀ = I and row0 × row1 = row2 within ROTATION_ATOL, all finite (as check_rotation)."""
    if not (type(matrix) is np.ndarray and matrix.dtype == np.float64 and matrix.shape == (3, 3)):
        return False
    return bool(_rotation_ok(matrix)) if K.AVAILABLE else False


if K.AVAILABLE:
    import numba

    @numba.njit(cache=True, nogil=True)
    def _rotation_ok(r):  # type: ignore[no-untyped-def]
        for i in range(3):
            for j in range(3):
                if not math.isfinite(r[i, j]):
                    return False
        worst = 0.0
        for i in range(3):
            for j in range(3):
                gram = r[i, 0] * r[j, 0] + r[i, 1] * r[j, 1] + r[i, 2] * r[j, 2]
                worst = max(worst, abs(gram - (1.0 if i == j else 0.0)))
        worst = max(worst, abs(r[0, 1] * r[1, 2] - r[0, 2] * r[1, 1] - r[2, 0]))
        worst = max(worst, abs(r[0, 2] * r[1, 0] - r[0, 0] * r[1, 2] - r[2, 1]))
        worst = max(worst, abs(r[0, 0] * r[1, 1] - r[0, 1] * r[1, 0] - r[2, 2]))
        return worst <= ROTATION_ATOL


class LazyControlOutput(ControlOutput):
    """A :class:`~hic.controller.ControlOutput` whose arrays are built when first read.

    Holds one copy of the compiled step's flat result buffer and of the
    inputs the :class:`~hic.task_space.TaskDynamics` needs; each field is a
    view of that private copy, created on first access and then cached.
    Behaves as the eager dataclass for reading, ``dataclasses.replace`` and
    ``dataclasses.asdict``.
    """

    def __getattr__(self, name: str) -> Any:
        builder = _BUILDERS.get(name)
        if builder is None:
            raise AttributeError(name)
        value = builder(self.__dict__)
        self.__dict__[name] = value
        return value


def _view(name: str) -> Callable[[dict[str, Any]], np.ndarray]:
    def build(snapshot: dict[str, Any]) -> np.ndarray:
        offset, size = snapshot["_layout"][name]
        shape = snapshot["_shapes"].get(name, (size,))
        return snapshot["_flat"][offset : offset + size].reshape(shape)

    return build


def _dynamics(snapshot: dict[str, Any]) -> TaskDynamics:
    view = {name: _view(name)(snapshot) for name in _DYNAMICS_VIEWS}
    return TaskDynamics(
        q=view["q"],
        v=view["v"],
        position=view["position"],
        rotation=view["ee_rotation"],
        velocity=view["velocity"],
        jacobian=view["jacobian"],
        jacobian_dot_v=view["jacobian_dot_v"],
        mass_matrix=view["mass_matrix"],
        nonlinear_effects=view["nonlinear_effects"],
        inertia=view["inertia"],
        bias_force=view["bias_force"],
        mass_matrix_inv_jacobian_t=view["minv_jt"],
        inertia_regularized=snapshot["_regularized"],
    )


def _disturbance_estimate(snapshot: dict[str, Any]) -> np.ndarray | None:
    return _view("estimate")(snapshot) if snapshot["_dob"] else None


def _selection(snapshot: dict[str, Any]) -> Selection:
    selection: Selection = snapshot["_selection"]
    return Selection(selection.position.copy(), selection.force.copy())


_DYNAMICS_VIEWS = (
    "q",
    "v",
    "position",
    "ee_rotation",
    "velocity",
    "jacobian",
    "jacobian_dot_v",
    "mass_matrix",
    "nonlinear_effects",
    "inertia",
    "bias_force",
    "minv_jt",
)
_BUILDERS: dict[str, Callable[[dict[str, Any]], Any]] = {
    name: _view(name)
    for name in (
        "tau",
        "tau_unsaturated",
        "tau_null",
        "task_force_c",
        "rotation",
        "rotation_rate",
        "error_world",
    )
}
_BUILDERS["dynamics"] = _dynamics
_BUILDERS["selection"] = _selection
_BUILDERS["disturbance_estimate"] = _disturbance_estimate


def compute_fast(
    controller: HybridImpedanceController,
    q: Any,
    v: Any,
    force: Any,
    reference: TaskReference,
) -> ControlOutput:
    """``controller.compute`` through the compiled step: the same checks, the same result."""
    fast: FastStep = controller._fast  # type: ignore[assignment]
    robot = controller.robot
    if not (type(q) is np.ndarray and q.dtype == np.float64 and q.shape == (fast.nq,)):
        q = as_vector("q", q, robot.nq)
    if not (type(v) is np.ndarray and v.dtype == np.float64 and v.shape == (fast.nv,)):
        v = as_vector("v", v, robot.nv)
    if controller._first_compute:  # once: a StartStateWarning if q is outside the joint limits
        controller._first_compute = False
        warn_outside_joint_limits(robot.model, np.asarray(q), "the first compute", 3)
    k, m = fast.k, fast.m
    if (
        type(force) is np.ndarray
        and force.dtype == np.float64
        and force.shape == (k,)
        and force @ force <= _FORCE_SQUARED_FAST  # finite and within MAX_FORCE
    ):
        force_measured, force_held = force, False
    else:
        force_measured, force_held = controller._measured_force(force)
    if type(reference) is not TaskReference:
        raise InvalidInput("reference", "a hic.TaskReference", type(reference).__name__)
    position, velocity = reference.position, reference.velocity
    acceleration, force_normal = reference.acceleration, reference.force_normal
    if fast.pose:
        rotation_desired = reference.rotation
        rotation_ok = rotation_desired is not None and _is_rotation(rotation_desired)
    else:  # ignored by a task without orientation, as validate_reference does
        rotation_desired, rotation_ok = None, True
    if not (
        type(position) is np.ndarray
        and position.dtype == np.float64
        and position.shape == (k,)
        and type(velocity) is np.ndarray
        and velocity.dtype == np.float64
        and velocity.shape == (m,)
        and type(acceleration) is np.ndarray
        and acceleration.dtype == np.float64
        and acceleration.shape == (m,)
        and type(force_normal) is float
        and 0.0 <= force_normal <= MAX_FORCE
        and rotation_ok
    ):
        checked = validate_reference(reference, robot.task_axes)
        position, velocity = checked.position, checked.velocity
        acceleration, force_normal = checked.acceleration, checked.force_normal
        rotation_desired = checked.rotation
    status = fast.run(
        q, v, force_measured, position, velocity, acceleration, force_normal, rotation_desired
    )
    if status != K.STATUS_OK:
        _raise_failure(controller, status, q, v, reference)
    flags = fast.out["flags"]
    in_contact = bool(flags[0])
    if force_held:
        controller._commit_force_sample(force_measured, force_held)
    else:  # the common case, inlined
        controller._force_last_valid = force_measured.copy()
        controller._force_invalid_ticks = 0
    if (
        flags[4]
        and controller.environment_stiffness is not None
        and not controller._stability_checked_at_contact
    ):
        controller._stability_checked_at_contact = True
        from hic.stability import effective_normal_inertia

        normal = fast.out["rotation"][controller.normal_row, :k].copy()
        controller._check_contact_stability(
            effective_normal_inertia(fast.out["inertia"].copy(), normal),
            "at first contact",
            stacklevel=4,
        )
    output = LazyControlOutput.__new__(LazyControlOutput)
    output.__dict__.update(
        saturated=bool(flags[1]),
        in_contact=in_contact,
        force_normal=float(flags[5]),
        task_scale=float(flags[2]),
        force_held=force_held,
        contact_gated=bool(flags[3]),
        _flat=fast.flat.copy(),
        _layout=fast.layout,
        _shapes=fast.shapes,
        _dob=fast.dob,
        _regularized=bool(flags[6]),
        _selection=controller._selection[in_contact],
    )
    return output


def _raise_failure(
    controller: HybridImpedanceController,
    status: int,
    q: Any,
    v: Any,
    reference: TaskReference,
) -> None:
    """Raise the exception the reference path raises for a failed compiled step."""
    if status == K.STATUS_SINGULAR:
        raise SingularConfiguration(np.asarray(q).tolist(), "J M⁻¹ Jᵀ is not invertible")
    if status == K.STATUS_BAD_DISTURBANCE:
        raise NonFiniteResult("the disturbance f_dist of Eq. (16)")
    if status == K.STATUS_BAD_TORQUE:
        raise NonFiniteResult("the joint torque")
    # Bad input or a degenerate surface: the reference path's checks raise
    # before it changes any state.
    robot = controller.robot
    robot.validate_state(q, v)
    validate_reference(reference, robot.task_axes)
    fast = controller._fast
    position = fast.last_position if fast is not None else np.zeros(3)
    normal = controller.surface.normal(position)
    controller.frame.propose(normal, np.asarray(reference.velocity)[:3])
    raise NonFiniteResult("the compiled control step")


__all__ = ["LazyControlOutput", "compute_fast"]
