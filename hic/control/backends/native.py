"""The fast control step: Pinocchio's fastest route and the kernel, in one C++ call.

:class:`FastStep` is built once per controller (``fast=True``). It owns the
kernel's one preallocated buffer (constants, the controller's state while
the fast path is in use, the results and the scratch, :mod:`hic.control.backends.native_layout`)
and a ``hic._core.Step``, which holds its own copy of the robot's model and
runs, in C++,

    forwardKinematics(q, v, 0) + computeJointJacobians + getFrameJacobian
    + getFrameClassicalAcceleration + computeMinverse + nonLinearEffects
    (+ crba for a null-space posture)

then everything else, log3 of a pose task included (``cpp/kernel.cpp``).
It is the trusted core: it checks the inputs' dtypes, shapes and
finiteness, the force and the reference rotation and returns a status that
the controller's shell (:mod:`hic.control.backends.native_shell`) turns into the reference
path's exception.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pinocchio as pin

from hic.control.backends import native_layout as K
from hic.control.contact import BEHIND_SURFACE_FACTOR, OFF_FACTOR
from hic.control.laws import DisturbanceObserverLaw, ModelBasedLaw
from hic.model.description_checks import CONTINUOUS_JOINTS, PRISMATIC_JOINTS, REVOLUTE_JOINTS
from hic.model.surfaces import Cylinder, Plane, Sphere
from hic.model.task_space import TaskAxes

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


def unsupported_reason(controller: object) -> str | None:
    """Why the compiled step cannot run this controller, or None if it can."""
    if not K.AVAILABLE:
        return "hic._core, the compiled extension, is not built in this install"
    c = controller
    if type(c.law) not in (ModelBasedLaw, DisturbanceObserverLaw):  # type: ignore[attr-defined]
        return f"law {type(c.law).__name__} (only ModelBasedLaw and DisturbanceObserverLaw)"  # type: ignore[attr-defined]
    if type(c.surface) not in (Plane, Sphere, Cylinder):  # type: ignore[attr-defined]
        return f"surface {type(c.surface).__name__} (only Plane, Sphere, Cylinder)"  # type: ignore[attr-defined]
    robot = c.robot  # type: ignore[attr-defined]
    if robot.nv > K.NV_MAX:
        return f"nv = {robot.nv} > {K.NV_MAX}"
    kinds = {joint.shortname() for joint in robot.model.joints[1:]}
    if not kinds <= _JOINT_KINDS:
        return f"joints {', '.join(sorted(kinds - _JOINT_KINDS))} (only 1-dof joints)"
    posture = c.posture  # type: ignore[attr-defined]
    if posture is not None and not posture._vector_space:
        return "a posture on joints whose configuration is not a vector"
    if BEHIND_SURFACE_FACTOR != 0.4 or OFF_FACTOR != 0.2:  # constants of the kernel
        return "contact constants changed"
    return None


class FastStep:
    """Buffers, constants and state of the compiled step of one controller."""

    def __init__(self, controller: object) -> None:
        c = controller
        robot = c.robot  # type: ignore[attr-defined]
        self.model, self.data = robot.model, robot.model.createData()
        self.frame_id = robot.frame_id
        self.nq, self.nv = robot.nq, robot.nv
        m, k, nv = c.task_dimension, c.translation_dimension, robot.nv  # type: ignore[attr-defined]
        self.m, self.k = m, k
        self.pose = robot.task_axes is TaskAxes.POSE
        self.rotation_dummy = np.eye(3)  # the kernel's R_d argument for a task without orientation
        out_start, work_start, total = K.mem_layout(m, nv, robot.nq)
        # params, state, out and the kernel's scratch: one buffer, one argument.
        self.mem = np.zeros(total)
        p = self.mem[: K.P_SIZE]
        p[K.P_M], p[K.P_K], p[K.P_NV], p[K.P_NQ] = m, k, nv, robot.nq
        p[K.P_NORMAL_ROW] = c.normal_row  # type: ignore[attr-defined]
        p[K.P_POSE] = float(self.pose)
        p[K.P_ROTATING] = float(c.rotating_frame_terms)  # type: ignore[attr-defined]
        surface = c.surface  # type: ignore[attr-defined]
        p[K.P_FLAT] = float(surface.flat)
        sp = p[K.P_SURF : K.P_SURF + 12]
        if isinstance(surface, Plane):
            p[K.P_SURFACE] = K.SURFACE_PLANE
            sp[0:3], sp[3], sp[4] = surface.coefficients, surface.offset, surface._norm
            sp[6:9] = surface._unit_normal
        elif isinstance(surface, Sphere):
            p[K.P_SURFACE] = K.SURFACE_SPHERE
            sp[0:3], sp[6] = surface.center, surface.radius
        else:
            p[K.P_SURFACE] = K.SURFACE_CYLINDER
            sp[0:3], sp[3:6], sp[6] = surface.point, surface.axis, surface.radius
        law = c.law  # type: ignore[attr-defined]
        p[K.P_LAW] = K.LAW_DOB if isinstance(law, DisturbanceObserverLaw) else K.LAW_MODEL_BASED
        if isinstance(law, DisturbanceObserverLaw):
            qf = law.qfilter
            p[K.P_PERIOD] = law._period
            p[K.P_B0], p[K.P_B1], p[K.P_B2] = qf.numerator  # type: ignore[union-attr]
            p[K.P_A1], p[K.P_A2] = qf.denominator[1:]  # type: ignore[union-attr]
        p[K.P_MAX_INERTIA] = robot.max_task_inertia
        p[K.P_ALPHA] = c.gains.alpha  # type: ignore[attr-defined]
        p[K.P_MIN_SPEED] = c.frame.min_tangential_speed  # type: ignore[attr-defined]
        params = c.contact_detection  # type: ignore[attr-defined]
        detector = c.detector  # type: ignore[attr-defined]
        p[K.P_ON], p[K.P_OFF], p[K.P_NOISE_FACTOR] = (
            params.on_threshold,
            params.off_threshold,
            params.noise_factor,
        )
        p[K.P_HAS_NOISE_STD] = float(params.noise_std is not None)
        p[K.P_NOISE_STD] = params.noise_std or 0.0
        p[K.P_DWELL] = detector._dwell_ticks
        p[K.P_SMOOTHING] = detector._smoothing
        p[K.P_HAS_GATE] = float(params.distance_gate_m is not None)
        p[K.P_GATE] = params.distance_gate_m or 0.0
        p[K.P_AUTO_TARE] = float(params.auto_tare)
        p[K.P_MAX_SAMPLES] = detector._max_samples
        p[K.P_FREE_FORCE] = float(params.force_in_free_motion)
        p[K.P_DAMP0 : K.P_DAMP0 + m] = c._damping[False]  # type: ignore[attr-defined]
        p[K.P_DAMP1 : K.P_DAMP1 + m] = c._damping[True]  # type: ignore[attr-defined]
        p[K.P_STIFF : K.P_STIFF + m] = c._stiffness  # type: ignore[attr-defined]
        p[K.P_LIMIT : K.P_LIMIT + nv] = c.effort_limit  # type: ignore[attr-defined]
        posture = c.posture  # type: ignore[attr-defined]
        p[K.P_POSTURE] = float(posture is not None)
        if posture is not None:
            p[K.P_Q0 : K.P_Q0 + nv] = posture.configuration
            p[K.P_KQ : K.P_KQ + nv] = posture._stiffness
            p[K.P_DQ : K.P_DQ + nv] = posture._damping
        p[K.P_NORMAL_ONLY] = float(c.tangential_force_feedback == "normal_only")  # type: ignore[attr-defined]
        self.layout = K.out_layout(m, nv, robot.nq)
        p[K.P_OUT], p[K.P_WORK] = out_start, work_start
        p[K.P_FLAGS] = out_start + self.layout["flags"][0]
        self.dob = isinstance(law, DisturbanceObserverLaw)
        self.shapes = {
            "rotation": (m, m),
            "rotation_rate": (m, m),
            "inertia": (m, m),
            "minv_jt": (nv, m),
            "jacobian": (m, nv),
            "mass_matrix": (nv, nv),
            "ee_rotation": (3, 3),
        }
        self.posture = posture is not None
        self.shape_q, self.shape_v = (robot.nq,), (nv,)
        self.shape_k, self.shape_m = (k,), (m,)
        # The entries of every LazyControlOutput that do not change from step to step.
        self.output_constants = {"_layout": self.layout, "_shapes": self.shapes, "_dob": self.dob}
        self._bind()

    def _bind(self) -> None:
        """The views of ``mem`` and the step closure (again after a copy or unpickling)."""
        mem, k = self.mem, self.k
        self.params = mem[: K.P_SIZE]
        self.state = mem[K.P_SIZE : K.P_SIZE + K.S_SIZE]
        self.force_last = self.state[K.S_FORCE_LAST : K.S_FORCE_LAST + k]
        # Every result lives in one flat buffer (``K.out_layout``): one copy
        # snapshots a step for the lazily built ControlOutput.
        self.flat = mem[int(self.params[K.P_OUT]) : int(self.params[K.P_WORK])]
        self.out = {
            name: self.flat[offset : offset + size].reshape(self.shapes.get(name, (size,)))
            for name, (offset, size) in self.layout.items()
            if name != "size"
        }
        self.call = self._make_call()

    def __getstate__(self) -> dict[str, object]:
        """The state without the views of ``mem`` and the closure (rebuilt by ``_bind``)."""
        state = dict(self.__dict__)
        for name in ("params", "state", "force_last", "flat", "out", "call", "_native"):
            del state[name]
        return state

    def __setstate__(self, state: dict[str, object]) -> None:
        self.__dict__.update(state)
        self._bind()

    # ------------------------------------------------------------------ state
    def reset(self) -> None:
        """Forget every state (like the controller's reset)."""
        self.state[:] = 0.0
        self.mem[K.P_TRUSTED] = 0.0

    def tare(self, bias: np.ndarray, variance: float, samples: int) -> None:
        """Fix the force bias (the detector's tare)."""
        st = self.state
        st[K.S_FIXED_BIAS : K.S_FIXED_BIAS + self.k] = bias
        st[K.S_HAS_FIXED_BIAS] = 1.0
        st[K.S_VARIANCE] = variance
        st[K.S_SAMPLES] = samples

    @property
    def bias(self) -> np.ndarray:
        """The force bias being removed, shape (k,) [N]."""
        st, k = self.state, self.k
        if st[K.S_HAS_FIXED_BIAS]:
            return st[K.S_FIXED_BIAS : K.S_FIXED_BIAS + k].copy()
        return st[K.S_BIAS : K.S_BIAS + k].copy()

    @property
    def in_contact(self) -> bool:
        """σ at the last committed step."""
        return bool(self.state[K.S_IN_CONTACT])

    @property
    def disturbance_estimate(self) -> np.ndarray | None:
        """The DOB's Q f_dist [N] (None for the model-based law)."""
        if self.params[K.P_LAW] != K.LAW_DOB:
            return None
        return self.state[K.S_ESTIMATE : K.S_ESTIMATE + self.m].copy()

    # ------------------------------------------------------------------- step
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
        """Pinocchio, then the kernel; results in ``self.out``.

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

    def _make_call(self) -> Callable[..., tuple[int, bool, bool, float, bool, bool, float, bool]]:
        """:meth:`run` as the compiled ``hic._core.Step.call`` on this step's ``mem``.

        The C++ step holds its own copy of the model, rebuilt joint by joint
        from :func:`model_description`, and writes into ``mem`` in place.
        """
        from hic import _core

        self._native = _core.Step(
            self.mem, *model_description(self.model, self.frame_id), self.posture
        )
        return self._native.call

    def position_at(self, q: np.ndarray) -> np.ndarray:
        """The end effector's position at configuration ``q``, shape (3,) [m] (Python Pinocchio)."""
        pin.framesForwardKinematics(self.model, self.data, q)
        return np.array(self.data.oMf[self.frame_id].translation)


__all__ = ["FastStep", "unsupported_reason"]
