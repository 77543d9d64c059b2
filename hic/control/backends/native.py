"""The compiled control step (``backend="native"``): Pinocchio's fastest route and the law in C++.

:class:`NativeStep` implements :class:`~hic.control.step.StepBackend` on a
:class:`~hic.control.step.StepDescription` and reads nothing else. It fills a
``hic._core.Params`` once from the description and owns a
``hic._core.Step``, which holds its own copy of the robot's model, the
step's typed state (``hic._core.State``) and results (``hic._core.Output``)
and runs, in C++,

    forwardKinematics(q, v, 0) + computeJointJacobians + getFrameJacobian
    + getFrameClassicalAcceleration + computeMinverse + nonLinearEffects
    (+ crba for a null-space posture)

then everything else, one function per concept (``cpp/step.hpp``).
It is the trusted core: it checks the inputs' dtypes, shapes and
finiteness, the force and the reference rotation and returns a status that
the validate-once shell (:mod:`hic.control.backends.native_shell`) turns into
the readable step's exception.
"""

from __future__ import annotations

import copy
import math
from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import pinocchio as pin

from hic.control.backends import native_shell
from hic.control.backends.native_available import AVAILABLE
from hic.control.backends.native_structs import (
    UnfilledNativeField,
    fill,
    native_params,
    native_surface,
    native_surface_estimate,
)
from hic.control.contact import BEHIND_SURFACE_FACTOR, OFF_FACTOR
from hic.control.force_hold import ForceHold
from hic.control.selection import Selection, compute_selection
from hic.control.step import StepBackend, StepDescription, StepState, check_safe_mode
from hic.control.surface_estimate import SurfaceEstimate
from hic.model.description_checks import CONTINUOUS_JOINTS, PRISMATIC_JOINTS, REVOLUTE_JOINTS
from hic.model.estimated_surface import EstimatedSurface
from hic.model.surfaces import Cylinder, Plane, Sphere
from hic.model.task_space import TaskAxes

if TYPE_CHECKING:
    from hic.control.output import ControlOutput
    from hic.control.reference import TaskReference

_JOINT_KINDS = (REVOLUTE_JOINTS | CONTINUOUS_JOINTS | PRISMATIC_JOINTS) - {
    "JointModelRevoluteUnboundedUnaligned"  # its axis is not readable from Python
}
"""The joints ``hic._core`` rebuilds (cpp/module.cpp): every kind a RobotModel accepts but one."""


ModelDescription = tuple[
    list[str],
    list[int],
    list[float],
    list[float],
    list[float],
    list[float],
    list[float],
    list[float],
    list[float],
    int,
    list[float],
]
"""What :func:`model_description` returns (``hic._core.Step``'s model arguments)."""


def model_description(model: pin.Model, frame_id: int) -> ModelDescription:
    """The model as ``hic._core.Step`` takes it: joint by joint, then armature, gravity, frame.

    Returns:
        (kinds, parents, axes, placements, masses, levers, rotational
        inertias, armature, gravity, frame's parent joint, frame's
        placement), flat lists in Pinocchio's joint order (row-major 4x4
        placements, 3x3 inertias about the centre of mass).
    """
    kinds: list[str] = []
    parents: list[int] = []
    axes: list[float] = []
    placements: list[float] = []
    masses: list[float] = []
    levers: list[float] = []
    inertias: list[float] = []
    for index in range(1, model.njoints):
        joint = model.joints[index]
        kind = joint.shortname()
        kinds.append(kind)
        parents.append(int(model.parents[index]))
        axes.extend(joint.extract().axis if "Unaligned" in kind else (0.0, 0.0, 0.0))
        placements.extend(model.jointPlacements[index].homogeneous.ravel())
        inertia = model.inertias[index]
        masses.append(float(inertia.mass))
        levers.extend(inertia.lever)
        inertias.extend(inertia.inertia.ravel())
    frame = model.frames[frame_id]
    return (
        kinds,
        parents,
        axes,
        placements,
        masses,
        levers,
        inertias,
        list(model.armature),
        list(model.gravity.vector),
        int(frame.parentJoint),
        list(frame.placement.homogeneous.ravel()),
    )


def unsupported_reason(description: StepDescription) -> str | None:
    """Why the compiled step cannot run the step of ``description``, or None if it can."""
    if not AVAILABLE:
        return "hic._core, the compiled extension, is not built in this install"
    d = description
    if d.law.kind not in ("model_based", "dob"):
        return (
            f"law {type(d.law.prototype).__name__} (only ModelBasedLaw and DisturbanceObserverLaw)"
        )
    if type(d.surface) not in (Plane, Sphere, Cylinder, EstimatedSurface):
        return (
            f"surface {type(d.surface).__name__} (only Plane, Sphere, Cylinder, EstimatedSurface)"
        )
    robot = d.robot
    from hic import _core

    if robot.nv > _core.NV_MAX:
        return f"nv = {robot.nv} > {_core.NV_MAX}"
    kinds = {joint.shortname() for joint in robot.model.joints[1:]}
    if not kinds <= _JOINT_KINDS:
        return f"joints {', '.join(sorted(kinds - _JOINT_KINDS))} (only 1-dof joints)"
    if d.posture is not None and not d.posture.vector_space:
        return "a posture on joints whose configuration is not a vector"
    if (BEHIND_SURFACE_FACTOR, OFF_FACTOR) != (_core.BEHIND_SURFACE_FACTOR, _core.OFF_FACTOR):
        return "contact constants changed"
    return None


def _read_only_selection(m: int, normal_row: int, in_contact: bool) -> Selection:
    selection = compute_selection(m, normal_row, in_contact)
    for diagonal in selection:
        diagonal.setflags(write=False)
    return selection


class NativeStep(StepBackend):
    """The compiled step of one :class:`~hic.control.step.StepDescription`.

    Args:
        description: Every constant of the step (:func:`unsupported_reason`
            must be None for it).
    """

    name: ClassVar[str] = "native"

    def __init__(self, description: StepDescription) -> None:
        super().__init__(description)
        d = description
        self.m, self.k = d.task_dimension, d.force_dimension
        self.pose = d.robot.task_axes is TaskAxes.POSE
        self.rotation_dummy = np.eye(3)  # the R_d argument of a task without orientation
        self.dob = d.law.kind == "dob"
        self.saturation_possible = d.saturation_possible
        self.force_hold = ForceHold(self.k, d.control_period, d.contact.max_force_hold_s)
        self.selections = {c: _read_only_selection(self.m, d.normal_row, c) for c in (False, True)}
        self._bind()

    def _bind(self) -> None:
        """The compiled step, its shell, the views of its state and output (again on unpickling)."""
        from hic import _core

        d = self.description
        robot = d.robot
        # The C++ step holds its own copy of the model, rebuilt joint by joint
        # from model_description, its state and its output.
        self._native = native = _core.Step(
            native_params(d), *model_description(robot.model, robot.frame_id)
        )
        self.call: Callable[..., tuple[int, bool, bool, float, bool, float, bool]]
        self.call_trusted: Callable[..., tuple[int, bool, bool, float, bool, float, bool]]
        self.call, self.call_trusted = native.call, native.call_trusted
        self.kernel_state = native.state
        self.force_last = native.state.force_last[: self.k]
        output = native.output
        # Every array result lives in one buffer: one copy snapshots a step
        # for the lazily built ControlOutput.
        self.flat = output.buffer
        layout = output.fields
        self.out = {
            name: self.flat[offset : offset + math.prod(shape)].reshape(shape)
            for name, (offset, shape) in layout.items()
        }
        # The entries of every LazyControlOutput that do not change from step to step.
        self.output_constants = {
            "_layout": layout,
            "_dob": self.dob,
            "_schedule": d.schedule is not None,
            "_surface_estimate": d.surface_estimate is not None,
        }
        self._shell = native_shell.make_shell(self)
        # step() is the shell's one C++ call (no Python frame between
        # controller.compute and the compiled step); the method below documents it.
        vars(self)["step"] = self._shell.step

    def __getstate__(self) -> dict[str, object]:
        """The Python state and the compiled state's bytes (the rest is rebuilt by ``_bind``)."""
        state = dict(self.__dict__)
        for name in ("call", "call_trusted", "kernel_state", "force_last", "flat", "out"):
            del state[name]
        del state["_shell"], state["step"]
        del state["output_constants"]
        state["_native"] = self._native.state.snapshot()
        if self.force_hold.last is not None:  # a view of the compiled state: copied
            state["force_hold"] = copy.copy(self.force_hold)
            state["force_hold"].last = self.force_hold.last.copy()
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        compiled = bytes(state.pop("_native"))  # type: ignore[call-overload]
        self.__dict__.update(state)
        self._bind()
        self._native.state.restore(compiled)

    # ------------------------------------------------------------------- step
    def step(
        self,
        q: object,
        v: object,
        force: object,
        reference: TaskReference,
    ) -> ControlOutput:
        """One control step (:meth:`hic.HybridImpedanceController.compute`), validated once.

        Each instance replaces this method by ``hic._core.Shell.step``, the
        same call without this Python frame (:func:`native_shell.make_shell`).
        """
        return native_shell.step(self, q, v, force, reference)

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
        """Pinocchio, then the step, on validated inputs; results in ``self.out``.

        Returns:
            (status, in_contact, saturated, task_scale, contact_gated,
            force_normal, inertia_regularized).
        """
        contiguous = np.ascontiguousarray  # validated arrays, as the compiled step takes them
        return self.call_trusted(
            contiguous(q, dtype=float),
            contiguous(v, dtype=float),
            contiguous(force, dtype=float),
            contiguous(position_desired, dtype=float),
            contiguous(velocity_desired, dtype=float),
            contiguous(acceleration_desired, dtype=float),
            float(force_desired),
            self.rotation_dummy
            if rotation_desired is None
            else contiguous(rotation_desired, dtype=float),
        )

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget every state: the law's, the held tangent, the detector's, the tare.

        An estimated surface starts again at its prior.
        """
        self._native.reset()
        self.force_hold.reset()

    def tare(self, samples: np.ndarray) -> None:
        """Fix the bias to the mean of ``samples``, shape (N, k) [N], checked finite.

        The noise estimate becomes their spread, as
        :meth:`hic.control.contact.ContactDetector.tare`.
        """
        detector = self.kernel_state.detector
        detector.fixed_bias[: self.k] = samples.mean(axis=0)
        detector.tared = True
        detector.variance = float(np.mean(samples.var(axis=0))) if len(samples) > 1 else 0.0
        detector.samples = len(samples)

    def enter_safe_mode(self) -> None:
        """Use the schedule's gains from the next step on (the watchdog's ``"safe"``)."""
        check_safe_mode(self.description)
        self.kernel_state.safe_mode = True

    @property
    def in_contact(self) -> bool:
        """σ at the last committed step."""
        return bool(self.kernel_state.detector.in_contact)

    @property
    def state(self) -> StepState:
        """A snapshot of the step's state."""
        st, k = self.kernel_state, self.k
        detector = st.detector
        noise = self.description.contact.noise_std
        bias = detector.fixed_bias if detector.tared else detector.bias
        return StepState(
            in_contact=bool(detector.in_contact),
            force_bias=bias[:k].copy(),
            noise_std=float(noise if noise is not None else math.sqrt(max(detector.variance, 0.0))),
            tare_samples=int(detector.samples),
            tared=bool(detector.tared),
            tangent=st.tangent[:k].copy() if st.has_tangent else None,
            disturbance_estimate=st.estimate[: self.m].copy() if self.dob else None,
            force_held_ticks=self.force_hold.held_ticks,
            safe_mode=bool(st.safe_mode),
            surface_estimate=self.surface_estimate(),
        )

    def surface_estimate(self) -> SurfaceEstimate | None:
        """The compiled state's surface estimate, copied, or None with a known surface."""
        if self.description.surface_estimate is None:
            return None
        estimate = self.kernel_state.surface_estimate
        return SurfaceEstimate(
            estimate.normal.copy(),
            estimate.point.copy(),
            estimate.normal_rate.copy(),
            float(estimate.curvature),
            int(estimate.measurements),
            bool(estimate.measured),
        )

    def position_at(self, q: np.ndarray) -> np.ndarray:
        """The end effector's position at configuration ``q``, shape (3,) [m] (Python Pinocchio)."""
        robot = self.description.robot
        data = robot.model.createData()
        pin.framesForwardKinematics(robot.model, data, q)
        return np.array(data.oMf[robot.frame_id].translation)


__all__ = [
    "NativeStep",
    "UnfilledNativeField",
    "fill",
    "model_description",
    "native_params",
    "native_surface",
    "native_surface_estimate",
    "unsupported_reason",
]
