"""The validate-once shell of the compiled step, and its lazily built output.

:func:`compute_fast` is what ``HybridImpedanceController.compute`` runs with
``fast=True``. It accepts the common case of every input in one cheap check
(float64 arrays of the right shapes, a finite force, a λ_d in range) and
sends anything else through the reference path's validation, so a bad input
raises exactly the reference path's error. The compiled kernel checks
finiteness and returns a status; a failed status is turned into the
reference path's exception before any state changes.

The step's results are one flat buffer (:func:`hic.control.backends.native_layout.out_layout`).
:class:`LazyControlOutput` keeps one copy of it and builds each array field
of :class:`~hic.control.controller.ControlOutput` (and the
:class:`~hic.model.task_space.TaskDynamics`) on first access, so a loop that reads
only ``tau`` pays for one copy instead of some twenty arrays and two
dataclasses.
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING, Any

import numpy as np

from hic._validation import MAX_FORCE, warn_outside_joint_limits
from hic.control.backends import native_layout as K
from hic.control.output import ControlOutput
from hic.control.reference import TaskReference, validate_reference
from hic.control.selection import Selection
from hic.exceptions import (
    InvalidInput,
    NonFiniteResult,
    SensorFaultWarning,
    SingularConfiguration,
)
from hic.model.task_space import TaskDynamics

if TYPE_CHECKING:
    from hic.control.backends.native import FastStep
    from hic.control.controller import HybridImpedanceController


class LazyControlOutput(ControlOutput):
    """A :class:`~hic.control.controller.ControlOutput` whose arrays are built when first read.

    Holds one copy of the compiled step's flat result buffer and of the
    inputs the :class:`~hic.model.task_space.TaskDynamics` needs; each field is a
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
    """``controller.compute`` through the compiled step: the same checks, the same result.

    The compiled step (``hic._core``) takes float64 C-contiguous arrays only
    (anything else is a ``TypeError`` there) and checks their shapes, their
    finiteness, the force's magnitude and the reference rotation, returning
    a status before it changes any state. Anything it does not accept goes
    through :func:`_compute_checked`, the reference path's validation in the
    reference path's order, so a bad input raises the reference path's error.
    """
    fast: FastStep = controller._fast  # type: ignore[assignment]
    if controller._first_compute:  # once: a StartStateWarning if q is outside the joint limits
        controller._first_compute = False
        warn_outside_joint_limits(controller.robot.model, np.asarray(q), "the first compute", 3)
    if type(reference) is TaskReference:
        force_normal = reference.force_normal
        if type(force_normal) is float and 0.0 <= force_normal <= MAX_FORCE:
            try:
                result = fast.call(
                    q,
                    v,
                    force,
                    reference.position,
                    reference.velocity,
                    reference.acceleration,
                    force_normal,
                    reference.rotation if fast.pose else fast.rotation_dummy,
                )
            except TypeError:  # not float64 C-contiguous arrays: converted or refused below
                pass
            else:
                if not result[0]:  # STATUS_OK
                    controller._force_last_valid = fast.force_last  # the kernel's copy
                    controller._force_invalid_ticks = 0
                    return _output(controller, fast, result, False, 6)
    return _compute_checked(controller, q, v, force, reference)


def _compute_checked(
    controller: HybridImpedanceController,
    q: Any,
    v: Any,
    force: Any,
    reference: TaskReference,
) -> ControlOutput:
    """The step with every input validated as the reference path does, errors included."""
    fast: FastStep = controller._fast  # type: ignore[assignment]
    state = controller.robot.validate_state(q, v)
    q, v = state.q, state.v
    force_measured, force_held = controller._measured_force(force)
    if type(reference) is not TaskReference:
        raise InvalidInput("reference", "a hic.TaskReference", type(reference).__name__)
    checked = validate_reference(reference, controller.robot.task_axes)
    fast.mem[K.P_TRUSTED] = 1.0  # force and rotation are validated: the kernel skips them
    try:
        result = fast.run(
            q,
            v,
            force_measured,
            checked.position,
            checked.velocity,
            checked.acceleration,
            checked.force_normal,
            checked.rotation if fast.pose else None,
        )
    finally:
        fast.mem[K.P_TRUSTED] = 0.0
    if result[0] != K.STATUS_OK:
        _raise_failure(controller, result[0], q, v, reference)
    if force_held:  # as controller._commit_force_sample
        controller._force_invalid_ticks += 1
        warnings.warn(
            "force: invalid sample replaced by the last valid one "
            "(ContactDetection.max_force_hold_s)",
            SensorFaultWarning,
            stacklevel=4,
        )
    else:
        controller._force_last_valid = fast.force_last  # the kernel's copy of this force
        controller._force_invalid_ticks = 0
    return _output(controller, fast, result, force_held, 7)


def _output(
    controller: HybridImpedanceController,
    fast: FastStep,
    result: tuple[int, bool, bool, float, bool, bool, float, bool],
    force_held: bool,
    stacklevel: int,
) -> ControlOutput:
    """The lazily built output of a successful step (and the first-contact stability check).

    ``stacklevel`` points the first-contact warning at the caller of ``compute``.
    """
    _, in_contact, saturated, task_scale, gated, first_contact, force_normal, regularized = result
    if first_contact and controller.environment_stiffness is not None:
        _check_stability_at_contact(controller, fast, stacklevel)
    output = _new_output(LazyControlOutput)
    fields = output.__dict__
    fields.update(fast.output_constants)
    fields["saturated"] = saturated
    fields["in_contact"] = in_contact
    fields["force_normal"] = force_normal
    fields["task_scale"] = task_scale
    fields["force_held"] = force_held
    fields["contact_gated"] = gated
    fields["_flat"] = fast.flat.copy()
    fields["_regularized"] = regularized
    fields["_selection"] = controller._selection[in_contact]
    return output


def _check_stability_at_contact(
    controller: HybridImpedanceController, fast: FastStep, stacklevel: int
) -> None:
    """The controller's stability check at the first contact (once), as the reference path.

    ``stacklevel`` is the warning's, counted from ``_check_contact_stability``.
    """
    if controller._stability_checked_at_contact:
        return
    controller._stability_checked_at_contact = True
    from hic.control.stability import effective_normal_inertia

    normal = fast.out["rotation"][controller.normal_row, : fast.k].copy()
    controller._check_contact_stability(
        effective_normal_inertia(fast.out["inertia"].copy(), normal),
        "at first contact",
        stacklevel=stacklevel,
    )


_new_output = object.__new__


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
    position = fast.position_at(np.asarray(q)) if fast is not None else np.zeros(3)
    normal = controller.surface.normal(position)
    controller.frame.propose(normal, np.asarray(reference.velocity)[:3])
    raise NonFiniteResult("the compiled control step")


__all__ = ["LazyControlOutput", "compute_fast"]
