"""The compiled control step (``backend="native"``): Pinocchio's fastest route and the law in C++.

:class:`NativeStep` implements :class:`~hic.control.step.StepBackend` on a
:class:`~hic.control.step.StepDescription` and reads nothing else. It owns
the kernel's one preallocated buffer (constants, the step's state, the
results and the scratch, :mod:`hic.control.backends.native_layout`) and a
``hic._core.Step``, which holds its own copy of the robot's model and runs,
in C++,

    forwardKinematics(q, v, 0) + computeJointJacobians + getFrameJacobian
    + getFrameClassicalAcceleration + computeMinverse + nonLinearEffects
    (+ crba for a null-space posture)

then everything else, log3 of a pose task included (``cpp/kernel.cpp``).
It is the trusted core: it checks the inputs' dtypes, shapes and
finiteness, the force and the reference rotation and returns a status that
the validate-once shell (:mod:`hic.control.backends.native_shell`) turns into
the readable step's exception.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import pinocchio as pin

from hic.control.backends import native_layout as K
from hic.control.backends import native_shell
from hic.control.contact import BEHIND_SURFACE_FACTOR, OFF_FACTOR
from hic.control.force_hold import ForceHold
from hic.control.selection import Selection, compute_selection
from hic.control.step import StepBackend, StepDescription, StepState
from hic.model.description_checks import CONTINUOUS_JOINTS, PRISMATIC_JOINTS, REVOLUTE_JOINTS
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
    if not K.AVAILABLE:
        return "hic._core, the compiled extension, is not built in this install"
    d = description
    if d.law.kind not in ("model_based", "dob"):
        return (
            f"law {type(d.law.prototype).__name__} (only ModelBasedLaw and DisturbanceObserverLaw)"
        )
    if type(d.surface) not in (Plane, Sphere, Cylinder):
        return f"surface {type(d.surface).__name__} (only Plane, Sphere, Cylinder)"
    robot = d.robot
    if robot.nv > K.NV_MAX:
        return f"nv = {robot.nv} > {K.NV_MAX}"
    kinds = {joint.shortname() for joint in robot.model.joints[1:]}
    if not kinds <= _JOINT_KINDS:
        return f"joints {', '.join(sorted(kinds - _JOINT_KINDS))} (only 1-dof joints)"
    if d.posture is not None and not d.posture.vector_space:
        return "a posture on joints whose configuration is not a vector"
    if BEHIND_SURFACE_FACTOR != 0.4 or OFF_FACTOR != 0.2:  # constants of the kernel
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
        robot = d.robot
        self.model = robot.model
        self.frame_id = robot.frame_id
        m, k, nv = d.task_dimension, d.force_dimension, robot.nv
        self.m, self.k = m, k
        self.pose = robot.task_axes is TaskAxes.POSE
        self.rotation_dummy = np.eye(3)  # the kernel's R_d argument for a task without orientation
        self.dob = d.law.kind == "dob"
        self.has_posture = d.posture is not None
        self.force_hold = ForceHold(k, d.control_period, d.contact.max_force_hold_s)
        self.selections = {c: _read_only_selection(m, d.normal_row, c) for c in (False, True)}
        out_start, work_start, total = K.mem_layout(m, nv, robot.nq)
        # params, state, out and the kernel's scratch: one buffer, one argument.
        self.mem = np.zeros(total)
        _write_params(self.mem[: K.P_SIZE], d, self.pose)
        self.layout = K.out_layout(m, nv, robot.nq)
        self.mem[K.P_OUT], self.mem[K.P_WORK] = out_start, work_start
        self.mem[K.P_FLAGS] = out_start + self.layout["flags"][0]
        self.shapes = {
            "rotation": (m, m),
            "rotation_rate": (m, m),
            "inertia": (m, m),
            "minv_jt": (nv, m),
            "jacobian": (m, nv),
            "mass_matrix": (nv, nv),
            "ee_rotation": (3, 3),
        }
        # The entries of every LazyControlOutput that do not change from step to step.
        self.output_constants = {"_layout": self.layout, "_shapes": self.shapes, "_dob": self.dob}
        self._bind()

    def _bind(self) -> None:
        """The views of ``mem`` and the compiled step (again after a copy or unpickling)."""
        from hic import _core

        mem, k = self.mem, self.k
        self.params = mem[: K.P_SIZE]
        self.kernel_state = mem[K.P_SIZE : K.P_SIZE + K.S_SIZE]
        self.force_last = self.kernel_state[K.S_FORCE_LAST : K.S_FORCE_LAST + k]
        # Every result lives in one flat buffer (``K.out_layout``): one copy
        # snapshots a step for the lazily built ControlOutput.
        self.flat = mem[int(self.params[K.P_OUT]) : int(self.params[K.P_WORK])]
        self.out = {
            name: self.flat[offset : offset + size].reshape(self.shapes.get(name, (size,)))
            for name, (offset, size) in self.layout.items()
            if name != "size"
        }
        # The C++ step holds its own copy of the model, rebuilt joint by joint
        # from model_description, and writes into ``mem`` in place.
        self._native = _core.Step(
            self.mem, *model_description(self.model, self.frame_id), self.has_posture
        )
        self.call: Callable[..., tuple[int, bool, bool, float, bool, bool, float, bool]] = (
            self._native.call
        )

    def __getstate__(self) -> dict[str, object]:
        """The state without the views of ``mem`` and the compiled step (rebuilt by ``_bind``)."""
        state = dict(self.__dict__)
        for name in ("params", "kernel_state", "force_last", "flat", "out", "call", "_native"):
            del state[name]
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    # ------------------------------------------------------------------- step
    def step(
        self,
        q: object,
        v: object,
        force: object,
        reference: TaskReference,
    ) -> ControlOutput:
        """One control step (:meth:`hic.HybridImpedanceController.compute`), validated once."""
        return native_shell.step(self, q, v, force, reference)

    def run(
        self,
        q: np.ndarray,
        v: np.ndarray,
        force: np.ndarray,
        position_desired: np.ndarray,
        velocity_desired: np.ndarray,
        acceleration_desired: np.ndarray,
        force_desired: float,
        rotation_desired: np.ndarray | None,
    ) -> tuple[int, bool, bool, float, bool, bool, float, bool]:
        """Pinocchio, then the kernel, on validated inputs; results in ``self.out``.

        Returns:
            The kernel's (status, in_contact, saturated, task_scale,
            contact_gated, first_contact, force_normal, regularized).
        """
        contiguous = np.ascontiguousarray  # validated arrays, as the compiled step takes them
        return self.call(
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
        """Forget every state: the law's, the held tangent, the detector's, the tare."""
        self.kernel_state[:] = 0.0
        self.mem[K.P_TRUSTED] = 0.0
        self.force_hold.reset()

    def tare(self, samples: np.ndarray) -> None:
        """Fix the bias to the mean of ``samples``, shape (N, k) [N], checked finite.

        The noise estimate becomes their spread, as
        :meth:`hic.control.contact.ContactDetector.tare`.
        """
        spread = float(np.mean(samples.var(axis=0))) if len(samples) > 1 else 0.0
        self.set_tare(samples.mean(axis=0), spread, len(samples))

    def set_tare(self, bias: np.ndarray, variance: float, samples: int) -> None:
        """Fix the bias [N], the noise variance [N²] and the sample count directly."""
        st = self.kernel_state
        st[K.S_FIXED_BIAS : K.S_FIXED_BIAS + self.k] = bias
        st[K.S_HAS_FIXED_BIAS] = 1.0
        st[K.S_VARIANCE] = variance
        st[K.S_SAMPLES] = samples

    @property
    def in_contact(self) -> bool:
        """σ at the last committed step."""
        return bool(self.kernel_state[K.S_IN_CONTACT])

    @property
    def bias(self) -> np.ndarray:
        """The force bias being removed, shape (k,) [N]."""
        st, k = self.kernel_state, self.k
        if st[K.S_HAS_FIXED_BIAS]:
            return st[K.S_FIXED_BIAS : K.S_FIXED_BIAS + k].copy()
        return st[K.S_BIAS : K.S_BIAS + k].copy()

    @property
    def state(self) -> StepState:
        """A snapshot of the step's state."""
        st, k, m = self.kernel_state, self.k, self.m
        noise = self.description.contact.noise_std
        return StepState(
            in_contact=bool(st[K.S_IN_CONTACT]),
            force_bias=self.bias,
            noise_std=float(
                noise if noise is not None else math.sqrt(max(float(st[K.S_VARIANCE]), 0.0))
            ),
            tare_samples=int(st[K.S_SAMPLES]),
            tared=bool(st[K.S_HAS_FIXED_BIAS]),
            tangent=st[K.S_TANGENT : K.S_TANGENT + k].copy() if st[K.S_HAS_TANGENT] else None,
            disturbance_estimate=st[K.S_ESTIMATE : K.S_ESTIMATE + m].copy() if self.dob else None,
            force_held_ticks=self.force_hold.held_ticks,
        )

    @property
    def disturbance_estimate(self) -> np.ndarray | None:
        """The DOB's Q f_dist [N] (None for the model-based law)."""
        if not self.dob:
            return None
        return self.kernel_state[K.S_ESTIMATE : K.S_ESTIMATE + self.m].copy()

    def position_at(self, q: np.ndarray) -> np.ndarray:
        """The end effector's position at configuration ``q``, shape (3,) [m] (Python Pinocchio)."""
        data = self.model.createData()
        pin.framesForwardKinematics(self.model, data, q)
        return np.array(data.oMf[self.frame_id].translation)


def _write_params(p: np.ndarray, d: StepDescription, pose: bool) -> None:
    """The kernel's constants (``params``) from the description."""
    robot = d.robot
    m, nv = d.task_dimension, robot.nv
    p[K.P_M], p[K.P_K], p[K.P_NV], p[K.P_NQ] = m, d.force_dimension, nv, robot.nq
    p[K.P_NORMAL_ROW] = d.normal_row
    p[K.P_POSE] = float(pose)
    p[K.P_ROTATING] = float(d.rotating_frame_terms)
    surface = d.surface
    p[K.P_FLAT] = float(surface.flat)
    sp = p[K.P_SURF : K.P_SURF + 12]
    if isinstance(surface, Plane):
        p[K.P_SURFACE] = K.SURFACE_PLANE
        sp[0:3], sp[3], sp[4] = surface.coefficients, surface.offset, surface.gradient_norm
        sp[6:9] = surface.unit_normal
    elif isinstance(surface, Sphere):
        p[K.P_SURFACE] = K.SURFACE_SPHERE
        sp[0:3], sp[6] = surface.center, surface.radius
    elif isinstance(surface, Cylinder):
        p[K.P_SURFACE] = K.SURFACE_CYLINDER
        sp[0:3], sp[3:6], sp[6] = surface.point, surface.axis, surface.radius
    law = d.law
    p[K.P_LAW] = K.LAW_DOB if law.kind == "dob" else K.LAW_MODEL_BASED
    if law.kind == "dob":
        p[K.P_PERIOD] = d.control_period
        p[K.P_B0], p[K.P_B1], p[K.P_B2] = law.q_numerator
        p[K.P_A1], p[K.P_A2] = law.q_denominator[1:]
    p[K.P_MAX_INERTIA] = robot.max_task_inertia
    p[K.P_ALPHA] = d.alpha
    p[K.P_MIN_SPEED] = d.min_tangential_speed
    params, timing = d.contact, d.contact_timing
    p[K.P_ON], p[K.P_OFF] = params.on_threshold, params.off_threshold
    p[K.P_NOISE_FACTOR] = params.noise_factor
    p[K.P_HAS_NOISE_STD] = float(params.noise_std is not None)
    p[K.P_NOISE_STD] = params.noise_std or 0.0
    p[K.P_DWELL] = timing.dwell_ticks
    p[K.P_SMOOTHING] = timing.smoothing
    p[K.P_HAS_GATE] = float(params.distance_gate_m is not None)
    p[K.P_GATE] = params.distance_gate_m or 0.0
    p[K.P_AUTO_TARE] = float(params.auto_tare)
    p[K.P_MAX_SAMPLES] = timing.tare_max_samples
    p[K.P_FREE_FORCE] = float(params.force_in_free_motion)
    p[K.P_DAMP0 : K.P_DAMP0 + m] = d.damping_free
    p[K.P_DAMP1 : K.P_DAMP1 + m] = d.damping_contact
    p[K.P_STIFF : K.P_STIFF + m] = d.stiffness
    p[K.P_LIMIT : K.P_LIMIT + nv] = d.effort_limit
    posture = d.posture
    p[K.P_POSTURE] = float(posture is not None)
    if posture is not None:
        p[K.P_Q0 : K.P_Q0 + nv] = posture.configuration
        p[K.P_KQ : K.P_KQ + nv] = posture.stiffness
        p[K.P_DQ : K.P_DQ + nv] = posture.damping
    p[K.P_NORMAL_ONLY] = float(d.normal_only_feedback)


__all__ = ["NativeStep", "model_description", "unsupported_reason"]
