"""The validate-once shell of the compiled step, and its lazily built output.

:meth:`hic.control.backends.native.NativeStep.step` is ``hic._core.Shell.step``
(``cpp/step_shell.hpp``, made by :func:`make_shell`), one C++ call. It
accepts the common case of every input in one cheap check (float64 numpy
arrays of the right shapes, a TaskReference with a float λ_d in range),
runs the compiled step on their memory and builds the output as
:func:`_output` does; it sends anything else, and any failed status,
through :func:`_step_checked`: the readable step's validation
(:mod:`hic._validation`, :func:`~hic.control.reference.validate_reference`,
``RobotModel.validate_state``, :class:`~hic.control.force_hold.ForceHold`),
so that a bad input raises exactly the readable step's error. The compiled
kernel checks finiteness, the force's magnitude and the reference rotation
and returns a status; a failed status is turned into the readable step's
exception before any state changes.

The step's results are one flat buffer (``hic._core.Output.buffer``, its
fields at the offsets of ``Output.fields``).
:class:`LazyControlOutput` keeps one copy of it and builds each array field
of :class:`~hic.control.output.ControlOutput` (and the
:class:`~hic.model.task_space.TaskDynamics`) on first access, so a loop that reads
only ``tau`` pays for one copy instead of some twenty arrays and two
dataclasses.
"""

from __future__ import annotations

import functools
import math
import weakref
from collections.abc import Callable
from typing import TYPE_CHECKING, Any, Protocol

import numpy as np

from hic._validation import MAX_FORCE
from hic.control.constraint_frame import ConstraintFrame
from hic.control.gain_schedule import ScheduledRows
from hic.control.output import ControlOutput
from hic.control.reference import TaskReference, validate_reference
from hic.control.selection import Selection
from hic.control.surface_estimate import SurfaceEstimate, normal_at
from hic.exceptions import InvalidInput, NonFiniteResult, SingularConfiguration
from hic.model.task_space import TaskDynamics

if TYPE_CHECKING:
    from hic.control.force_hold import ForceHold
    from hic.control.step import StepDescription


class NativeStep(Protocol):
    """What the shell reads of :class:`hic.control.backends.native.NativeStep`.

    (A protocol, so that the shell, which the backend builds on, does not
    import it.)
    """

    description: StepDescription
    force_hold: ForceHold
    pose: bool
    flat: Any
    force_last: np.ndarray
    saturation_possible: bool
    output_constants: dict[str, Any]
    selections: dict[bool, Selection]
    _native: Any
    _shell: Any

    def run_trusted(
        self,
        q: np.ndarray,
        v: np.ndarray,
        force: np.ndarray,
        position_desired: np.ndarray,
        velocity_desired: np.ndarray,
        acceleration_desired: np.ndarray,
        force_desired: float,
        rotation_desired: np.ndarray | None,
    ) -> tuple[int, bool, bool, float, bool, float, bool]:
        """Pinocchio, then the step, on validated inputs."""

    def position_at(self, q: np.ndarray) -> np.ndarray:
        """The end effector's position at ``q`` [m]."""

    def surface_estimate(self) -> SurfaceEstimate | None:
        """The compiled state's surface estimate, or None with a known surface."""


class LazyControlOutput(ControlOutput):
    """A :class:`~hic.control.output.ControlOutput` whose arrays are built when first read.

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
        offset, shape = snapshot["_layout"][name]
        return snapshot["_flat"][offset : offset + math.prod(shape)].reshape(shape)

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


def _gains(snapshot: dict[str, Any]) -> ScheduledRows | None:
    if not snapshot["_schedule"]:
        return None
    view = {name: _view(name)(snapshot) for name in _GAIN_VIEWS}
    return ScheduledRows(
        view["damping"],
        view["row_inertia"],
        view["damping_low"],
        view["damping_high"],
        snapshot["unstable_rows"],
        float(view["coupling"][0]),
    )


_GAIN_VIEWS = ("damping", "row_inertia", "damping_low", "damping_high", "coupling")
_BUILDERS["gains"] = _gains


def _surface_estimate(snapshot: dict[str, Any]) -> SurfaceEstimate | None:
    if not snapshot["_surface_estimate"]:
        return None
    counts = _view("surface_counts")(snapshot)
    return SurfaceEstimate(
        _view("surface_normal")(snapshot),
        _view("surface_point")(snapshot),
        _view("surface_rate")(snapshot),
        float(_view("surface_curvature")(snapshot)[0]),
        int(counts[0]),
        bool(counts[1]),
    )


_BUILDERS["surface_estimate"] = _surface_estimate


def make_shell(backend: NativeStep) -> Any:
    """The ``hic._core.Shell`` of a backend: its fast path, and :func:`_step_checked` as fallback.

    The shell holds the backend only weakly (a proxy in the fallback), so
    that the backend, which owns the shell, is freed with its controller.
    """
    from hic import _core

    probe = np.arange(6.0).reshape(2, 3)  # checks numpy's array layout (cpp/step_shell.cpp)
    free, contact = backend.selections[False], backend.selections[True]
    return _core.Shell(
        step=backend._native,
        reference_type=TaskReference,
        output_type=LazyControlOutput,
        constants=backend.output_constants,
        force_hold=backend.force_hold,
        selection_free=free,
        selection_contact=contact,
        buffer=backend.flat,
        force_last=backend.force_last,
        fallback=functools.partial(_step_checked, weakref.proxy(backend)),
        max_force=MAX_FORCE,
        ndarray_type=np.ndarray,
        float64=np.dtype(np.float64),
        probe=probe,
        probe_address=probe.ctypes.data,
        saturation_possible=backend.saturation_possible,
    )


def step(
    backend: NativeStep,
    q: Any,
    v: Any,
    force: Any,
    reference: TaskReference,
) -> ControlOutput:
    """One compiled step: the same checks and the same result as the readable step.

    The shell's fast path (``hic._core.Shell.step``) takes float64
    C-contiguous numpy arrays only and checks their shapes, their
    finiteness, the force's magnitude and the reference rotation through
    the kernel's status before it changes any state. Anything it does not
    accept goes through :func:`_step_checked`, the readable step's
    validation in the readable step's order, so that a bad input raises
    the readable step's error.
    """
    result: ControlOutput = backend._shell.step(q, v, force, reference)
    return result


_HOLD_STACKLEVEL = 3
"""The force-hold warning's level from :func:`_step_checked`: the caller of ``compute``
(``ForceHold.commit`` adds one: ``_step_checked`` < ``compute`` < its caller; the
shell's ``Shell.step`` that calls the fallback is C++, not a Python frame)."""


def _step_checked(
    backend: NativeStep,
    q: Any,
    v: Any,
    force: Any,
    reference: TaskReference,
    stacklevel: int = _HOLD_STACKLEVEL,
) -> ControlOutput:
    """The step with every input validated as the readable step does, errors included."""
    robot = backend.description.robot
    state = robot.validate_state(q, v)
    q, v = state.q, state.v
    force_measured, force_held = backend.force_hold.sample(force)
    if type(reference) is not TaskReference:
        raise InvalidInput("reference", "a hic.TaskReference", type(reference).__name__)
    checked = validate_reference(reference, robot.task_axes)
    result = backend.run_trusted(  # force and rotation are validated: the step skips them
        q,
        v,
        force_measured,
        checked.position,
        checked.velocity,
        checked.acceleration,
        checked.force_normal,
        checked.rotation if backend.pose else None,
    )
    if result[0]:  # not Status.OK
        _raise_failure(backend, result[0], q, v, reference)
    if force_held:
        backend.force_hold.commit(force_measured, True, stacklevel)
    else:
        backend.force_hold.accept(backend.force_last)  # the kernel's copy of this force
    return _output(backend, result, force_held)


def _output(
    backend: NativeStep,
    result: tuple[int, bool, bool, float, bool, float, bool],
    force_held: bool,
) -> ControlOutput:
    """The lazily built output of a successful step."""
    _, in_contact, saturated, task_scale, gated, force_normal, regularized = result
    output = _new_output(LazyControlOutput)
    fields = output.__dict__
    fields.update(backend.output_constants)
    fields["saturated"] = saturated if backend.saturation_possible else None
    fields["in_contact"] = in_contact
    fields["force_normal"] = force_normal
    fields["task_scale"] = task_scale
    fields["force_held"] = force_held
    fields["contact_gated"] = gated
    fields["_flat"] = backend.flat.copy()
    fields["_regularized"] = regularized
    fields["_selection"] = backend.selections[in_contact]
    fields["unstable_rows"] = backend._native.output.unstable_rows
    return output


_new_output = object.__new__


def _raise_failure(
    backend: NativeStep,
    status: int,
    q: Any,
    v: Any,
    reference: TaskReference,
) -> None:
    """Raise the exception the readable step raises for a failed compiled step."""
    from hic._core import Status

    code = Status(status)  # the kernel returns an int; Status is not an IntEnum
    if code == Status.SINGULAR:
        raise SingularConfiguration(np.asarray(q).tolist(), "J M⁻¹ Jᵀ is not invertible")
    if code == Status.BAD_DISTURBANCE:
        raise NonFiniteResult("the disturbance f_dist of Eq. (16)")
    if code == Status.BAD_TORQUE:
        raise NonFiniteResult("the joint torque")
    # Bad input or a degenerate surface: the readable step's checks raise
    # before it changes any state.
    d = backend.description
    d.robot.validate_state(q, v)
    validate_reference(reference, d.robot.task_axes)
    position = backend.position_at(np.asarray(q))
    estimate = backend.surface_estimate()
    if estimate is not None:  # the frame's normal is the estimate's
        normal = normal_at(estimate, position)
    else:
        normal = d.surface.normal(position)
    frame = ConstraintFrame(d.robot.task_axes, d.min_tangential_speed)
    frame.propose(normal, np.asarray(reference.velocity)[:3])
    raise NonFiniteResult("the compiled control step")


__all__ = ["LazyControlOutput", "make_shell", "step"]
