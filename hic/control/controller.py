"""The hybrid impedance controller: the glue of one control step.

Data flows one way (see ``STYLE.md``):

    (q, v, force) -> robot model (Eq. 9) -> constraint frame (Eqs. 2-5) and Ṙ
      -> selection (Eq. 11) -> impedance bracket (Eqs. 12-13)
      -> law (Eq. 14 or Eqs. 15-19) -> joint torque τ = J_cᵀ f (+ null-space
      posture), saturation

Rotating constraint frame: on a curved surface (or when ẋ_d turns) R
changes in time and Eq. (6) differentiates to ``r̈ = R ẍ + Ṙ ẋ``, i.e.
``J̇_c = R J̇ + Ṙ J`` in Eq. (8). The controller therefore uses
``r̈_d = R ẍ_d + Ṙ ẋ_d`` and gives the laws the term ``Ṙ ẋ``, so that
``η_c = R η − W_c Ṙ ẋ`` in Eq. (14) (and ``−Ŵ_c Ṙ ẋ`` in f_ref of
Eq. (18), whose observer works in Σ^0). On a plane with a straight path Ṙ
is zero and the paper's equations hold as printed. Without these terms the
centripetal acceleration along n̂ has to come from a force deficit of about
W_nn v²/(α ρ) on a sphere of radius ρ; ``rotating_frame_terms=False``
drops them to show that.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from typing import TYPE_CHECKING

import numpy as np
import numpy.typing as npt

from hic._validation import (
    as_effort_limit,
    as_force_vector,
    check_positive,
    warn_outside_joint_limits,
)
from hic.control.constraint_frame import ConstraintFrame
from hic.control.contact import ContactDetection, ContactDetector
from hic.control.gains import ImpedanceGains
from hic.control.impedance import (
    compute_damping,
    compute_impedance_force,
    compute_position_error,
    compute_task_error,
)
from hic.control.laws import ControlLaw, LawInputs, make_law
from hic.control.output import ControlOutput
from hic.control.posture import NullSpacePosture
from hic.control.reference import TaskReference, validate_reference
from hic.control.saturation import compute_saturated_torque
from hic.control.selection import Selection, compute_selection, desired_force_vector
from hic.exceptions import (
    ContactStabilityWarning,
    InvalidInput,
    InvalidParameter,
    NonFiniteInput,
    NonFiniteResult,
    RedundancyWarning,
    SensorFault,
    SensorFaultWarning,
)
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface

if TYPE_CHECKING:
    from hic.control.backends.native import FastStep

TANGENTIAL_FORCE_FEEDBACK = ("measured", "normal_only")
"""What force the tangential rows feed back: the measured one (the paper) or
its normal component only (see :class:`HybridImpedanceController`)."""


class HybridImpedanceController:
    """Hybrid impedance control in the constraint frame, any task dimension m.

    One class serves planar (m = 2), translational (m = 3) and pose (m = 6)
    tasks and both laws of the paper: the model-based Eq. (14) and the
    disturbance-observer Eqs. (15)-(19).

    Args:
        robot: The controller's model of the robot (the *nominal* model; it
            may differ from the real robot).
        surface: Contact surface whose normal defines Σ^c, Eq. (2).
        gains: Target impedance of Eq. (10).
        law: ``"model_based"`` (Eq. (14)), ``"dob"`` (Eq. (18)) or a
            :class:`~hic.control.laws.ControlLaw` instance.
        control_period: Control sample period [s] (the paper: 1/500 s).
        effort_limit: Actuator limits [N m], scalar or shape (nv,); None uses
            the URDF effort limits. ``np.inf`` disables saturation.
        posture: Null-space posture for redundant arms (m < nv), see
            :mod:`hic.control.posture`; None leaves the null space uncontrolled (a
            :class:`~hic.exceptions.RedundancyWarning` says so).
        rotating_frame_terms: Include the Ṙ terms of a rotating constraint
            frame (module docstring); False gives the paper's equations as
            printed, exact only when R is constant.
        contact_detection: How σ(λ) of Eq. (11) is decided, how the force
            sensor is tared and how sensor outages are bridged
            (:class:`~hic.control.contact.ContactDetection`); None uses its robust
            defaults with the floor ``gains.contact_threshold``.
            ``ContactDetection.paper()`` is the paper's bare sign test.
        environment_stiffness: An estimate of k_e [N/m], or a range
            ``(low, high)``, for the discrete-time contact-stability check
            (:mod:`hic.control.stability`): a :class:`ContactStabilityWarning` at
            construction (when ``normal_inertia`` is given) and at first
            contact with the W_nn actually met. None: no check.
        normal_inertia: The expected W_nn at contact [kg] for the check at
            construction; None checks at first contact only.
        fast: Run :meth:`compute` through the compiled step
            (``hic._core``, C++ built with hic: Pinocchio's calls and the
            law in one call, about 1-1.5x the cost of the bare Pinocchio
            calls): the same arithmetic as the readable reference path,
            tested against it tick by tick to 1e-12. While it is on, the step's state (held tangent,
            contact detector, DOB) lives in the compiled step, not in
            ``frame``, ``detector`` and ``law``, and :meth:`compute`
            returns a :class:`~hic.control.backends.native_shell.LazyControlOutput`: the same
            fields, each array built from one snapshot of the step when it
            is first read (a loop that reads only ``tau`` pays for one copy).
        tangential_force_feedback: What force f^c the laws and the bracket
            of Eq. (12) use on the tangential rows (any friction the sensor
            measures): ``"measured"`` (default, the paper) feeds back the
            full measured force, so the target impedance yields to friction
            by α f_t / K_d; ``"normal_only"`` feeds back only its component
            along n̂, λ n̂, on every row (f^c of Eqs. (14), (16) and (18)),
            so friction is an unmodelled force: the DOB estimates and
            rejects it, the model-based law yields to all of it (f_t / K_d).
            Without friction both are the same.

    Raises:
        InvalidGains: On bad gains.
        InvalidParameter: On a bad control period or effort limit.
        InvalidInput: On an unknown law.
    """

    def __init__(
        self,
        robot: RobotModel,
        surface: Surface,
        gains: ImpedanceGains | None = None,
        law: ControlLaw | str = "model_based",
        *,
        control_period: float = 1.0 / 500.0,
        effort_limit: float | npt.ArrayLike | None = None,
        posture: NullSpacePosture | None = None,
        rotating_frame_terms: bool = True,
        contact_detection: ContactDetection | None = None,
        environment_stiffness: float | tuple[float, float] | None = None,
        normal_inertia: float | None = None,
        fast: bool = False,
        tangential_force_feedback: str = "measured",
    ) -> None:
        if not isinstance(robot, RobotModel):
            raise InvalidInput("robot", "a hic.RobotModel", type(robot).__name__)
        if not isinstance(surface, Surface):
            raise InvalidInput("surface", "a hic.Surface", type(surface).__name__)
        if gains is not None and not isinstance(gains, ImpedanceGains):
            raise InvalidInput("gains", "a hic.ImpedanceGains or None", type(gains).__name__)
        if posture is not None:
            if not isinstance(posture, NullSpacePosture):
                raise InvalidInput(
                    "posture", "a hic.NullSpacePosture or None", type(posture).__name__
                )
            if (posture.nq, posture.nv) != (robot.nq, robot.nv):
                raise InvalidInput(
                    "posture",
                    f"a posture of this robot (nq = {robot.nq}, nv = {robot.nv})",
                    f"one with nq = {posture.nq}, nv = {posture.nv}",
                )
        if not isinstance(rotating_frame_terms, bool):
            raise InvalidInput("rotating_frame_terms", "True or False", repr(rotating_frame_terms))
        if tangential_force_feedback not in TANGENTIAL_FORCE_FEEDBACK:
            raise InvalidInput(
                "tangential_force_feedback",
                f"one of {list(TANGENTIAL_FORCE_FEEDBACK)}",
                repr(tangential_force_feedback),
            )
        self.tangential_force_feedback = tangential_force_feedback
        self.posture = posture
        self.rotating_frame_terms = rotating_frame_terms
        self.robot = robot
        self.surface = surface
        self.gains = gains or ImpedanceGains()
        self.control_period = check_positive("control_period", control_period)
        self.law = make_law(law) if isinstance(law, str) else law
        if not isinstance(self.law, ControlLaw):
            raise InvalidInput("law", "'model_based', 'dob' or a ControlLaw", repr(law))
        m = robot.task_dimension
        self.task_dimension = m
        self.translation_dimension = robot.task_axes.translation_dimension
        self.normal_row = self.translation_dimension - 1
        damping_position, damping_force, stiffness = self.gains.diagonals(m)
        self._stiffness = stiffness
        self._selection = {
            contact: _read_only(compute_selection(m, self.normal_row, contact))
            for contact in (False, True)
        }
        self._damping = {
            contact: compute_damping(damping_position, damping_force, self._selection[contact])
            for contact in (False, True)
        }
        self._normal_unit = desired_force_vector(m, self.normal_row, 1.0)
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        self.frame = ConstraintFrame(robot.task_axes)
        self.law.setup(m, self.control_period)
        if contact_detection is None:
            floor = self.gains.contact_threshold
            contact_detection = ContactDetection(on_threshold=floor, off_threshold=floor)
        elif not isinstance(contact_detection, ContactDetection):
            raise InvalidInput(
                "contact_detection",
                "a hic.ContactDetection or None",
                type(contact_detection).__name__,
            )
        self.contact_detection = contact_detection
        self.detector = ContactDetector(
            contact_detection, self.control_period, self.translation_dimension
        )
        self._force_last_valid: np.ndarray | None = None
        self._force_invalid_ticks = 0
        self.environment_stiffness = _check_stiffness_estimate(environment_stiffness)
        self._stability_checked_at_contact = False
        self._first_compute = True  # the first compute checks q against the joint limits
        if normal_inertia is not None:
            inertia = check_positive("normal_inertia", normal_inertia)
            if self.environment_stiffness is not None:
                self._check_contact_stability(inertia, "at construction", stacklevel=3)
        self._zero_velocity = np.zeros(m)
        self._zero_velocity.setflags(write=False)  # shared by every step's LawInputs
        self._zero_torque = np.zeros(robot.nv)
        self._fast: FastStep | None = None
        self._compute_fast: Callable[..., ControlOutput] | None = None
        if not isinstance(fast, bool):
            raise InvalidInput("fast", "True or False", repr(fast))
        if fast:
            from hic.control.backends.native import FastStep, unsupported_reason
            from hic.control.backends.native_shell import compute_fast

            reason = unsupported_reason(self)
            if reason is not None:
                raise InvalidInput("fast", "a controller the compiled step supports", reason)
            self._fast = FastStep(self)
            self._compute_fast = compute_fast
        if m < robot.nv and posture is None:
            warnings.warn(
                f"task dimension m = {m} < nv = {robot.nv}: the controller acts on the task "
                "space only; null-space motion of the redundant joints is not controlled "
                "(pass posture=hic.NullSpacePosture(...))",
                RedundancyWarning,
                stacklevel=2,
            )

    def reset(self) -> None:
        """Reset the law's state, the held tangent, the contact detector and the tare."""
        self.law.reset()
        self.frame.reset()
        self.detector.reset()
        self._force_last_valid = None
        self._force_invalid_ticks = 0
        self._stability_checked_at_contact = False
        if self._fast is not None:
            self._fast.reset()

    def tare(self, force_samples: npt.ArrayLike) -> None:
        """Remove the force sensor's bias: the mean of samples taken off contact.

        Fixes the bias b̂ subtracted from every later force (and the noise σ̂
        that scales the contact thresholds, from the samples' spread); it
        replaces the automatic tare until :meth:`reset`.

        Args:
            force_samples: Forces measured with the end effector free, world
                frame, shape (N, k) or (k,) [N].

        Raises:
            InvalidShape: If the samples do not have k columns.
            NonFiniteInput: If a sample is NaN or Inf.
        """
        k = self.translation_dimension
        samples = np.asarray(force_samples, dtype=float)
        if samples.ndim == 1:
            samples = samples[None, :]
        if samples.ndim != 2 or samples.shape[1] != k or samples.shape[0] == 0:
            from hic.exceptions import InvalidShape

            raise InvalidShape("force_samples", f"shape (N, {k}) with N >= 1", f"{samples.shape}")
        if not np.isfinite(samples).all():
            raise NonFiniteInput("force_samples", np.flatnonzero(~np.isfinite(samples)).tolist())
        self.detector.tare(samples)
        if self._fast is not None:
            state = self.detector._state
            self._fast.tare(samples.mean(axis=0), state.variance, state.samples)

    @property
    def force_bias(self) -> np.ndarray:
        """The force bias b̂ being removed, world frame, shape (k,) [N]."""
        if self._fast is not None:
            return self._fast.bias
        return self.detector.bias

    def _check_contact_stability(self, normal_inertia: float, when: str, stacklevel: int) -> None:
        """Warn if the contact mode is predicted unstable for W_nn = ``normal_inertia``."""
        from hic.control.stability import check_controller_contact

        message = check_controller_contact(self, normal_inertia)
        if message is not None:
            warnings.warn(
                f"{when} (W_nn = {normal_inertia:.3g} kg): {message}",
                ContactStabilityWarning,
                stacklevel=stacklevel,
            )

    def _commit_force_sample(self, force: np.ndarray, held: bool) -> None:
        """Count a bridged sample (and warn), or keep a valid one for the next outage."""
        if held:
            self._force_invalid_ticks += 1
            warnings.warn(
                "force: invalid sample replaced by the last valid one "
                "(ContactDetection.max_force_hold_s)",
                SensorFaultWarning,
                stacklevel=4,
            )
        else:
            self._force_last_valid = force.copy()
            self._force_invalid_ticks = 0

    def _measured_force(self, force: npt.ArrayLike | None) -> tuple[np.ndarray, bool]:
        """The force sample to use and whether it bridges an outage (the last valid one)."""
        k = self.translation_dimension
        last = self._force_last_valid
        if force is not None:
            try:
                return as_force_vector("force", force, k), False
            except NonFiniteInput:
                if last is None:  # nothing to hold: the sample itself is the error
                    raise
        elif last is None:
            raise InvalidInput("force", f"a force sample of shape ({k},)", "None before any")
        limit = self.contact_detection.max_force_hold_s
        outage = (self._force_invalid_ticks + 1) * self.control_period
        if outage > limit * (1.0 + 1e-9):
            raise SensorFault("force", outage, limit)
        return last, True

    def compute(
        self,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        force: npt.ArrayLike | None,
        reference: TaskReference,
    ) -> ControlOutput:
        """Run one control step and return the joint torque.

        Implements, in order: the task dynamics of Eq. (9); R of Eqs. (2)-(5)
        at the measured x and its rate Ṙ; ṙ = R ẋ (Eq. 6) and f^c = R f
        (Eq. 7); S and S̃ of Eq. (11) from σ(λ); the error of Eq. (13) and the
        bracket of Eq. (12); the law, Eq. (14) or Eqs. (15)-(18), with
        ``r̈_d = R ẍ_d + Ṙ ẋ_d``; τ = J_cᵀ f_c^c = Jᵀ Rᵀ f_c^c, plus the
        null-space posture torque, and actuator saturation. Every input is
        validated before any of this, and the torque is checked finite
        before the law's state is committed. A
        step that raises changes nothing; the DOB's next backward difference
        then spans two periods while dividing by one, a small one-step error
        (call :meth:`reset` after a long outage).
        The first call warns once (:class:`~hic.exceptions.StartStateWarning`)
        if q is outside the model's joint limits.

        Args:
            q: Measured joint configuration, shape (nq,).
            v: Measured joint velocity, shape (nv,) [rad/s].
            force: Measured contact force that the end effector exerts on the
                environment, world frame, shape (k,) [N] with k = 2 for planar
                tasks and 3 otherwise (point contact: no moment). A missing
                (None) or non-finite sample is replaced by the last valid one
                for up to ``contact_detection.max_force_hold_s``
                (``output.force_held``; a :class:`SensorFaultWarning`).
            reference: Desired motion and force.

        Returns:
            The control output; ``tau`` is saturated at ``effort_limit``.

        Raises:
            InvalidInput: On a wrong type (``reference``) or a bad rotation.
            InvalidShape: On a wrong shape.
            NonFiniteInput: On NaN or Inf in q, v or the reference, or in the
                force before any valid force sample.
            SensorFault: If the force has been invalid for longer than
                ``contact_detection.max_force_hold_s``.
            DegenerateSurface: If the surface normal is undefined at x.
            SingularConfiguration: If W of Eq. (9) does not exist at q and the
                robot's singularity cap is off (``max_task_inertia = inf``).
            NonFiniteResult: If finite inputs still gave a non-finite torque.
        """
        if self._compute_fast is not None:
            return self._compute_fast(self, q, v, force, reference)
        return self._step_reference(q, v, force, reference)

    def _step_reference(
        self,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        force: npt.ArrayLike | None,
        reference: TaskReference,
    ) -> ControlOutput:
        """The readable control step (see :meth:`compute`): the reference implementation."""
        state = self.robot.validate_state(q, v)
        if self._first_compute:  # once: a StartStateWarning if q is outside the joint limits
            self._first_compute = False
            warn_outside_joint_limits(self.robot.model, state.q, "the first compute", 2)
        k, m = self.translation_dimension, self.task_dimension
        force_measured, force_held = self._measured_force(force)
        checked = validate_reference(reference, self.robot.task_axes)

        # Robot model, Eq. (9).
        dynamics = self.robot._compute_task_dynamics(state.q, state.v)
        # Constraint frame at x, Eqs. (2)-(5), and its rate Ṙ.
        normal_world = self.surface.normal(dynamics.position)
        rotation, tangent = self.frame.propose(normal_world, checked.velocity[:k])
        acceleration_desired_c = rotation @ checked.acceleration
        # Ṙ = 0 exactly on a flat surface when ẋ_d does not turn (planar: never).
        if self.rotating_frame_terms and not (
            self.surface.flat and (k == 2 or not checked.acceleration[:k].any())
        ):
            velocity_point = dynamics.velocity[:3] if k == 3 else _planar_to_3d(dynamics.velocity)
            rotation_rate = self.frame.rate(
                rotation,
                normal_world,
                self.surface.normal_rate(dynamics.position, velocity_point),
                checked.velocity[:k],
                checked.acceleration[:k],
            )
            acceleration_desired_c = acceleration_desired_c + rotation_rate @ checked.velocity
            frame_rate_velocity = rotation_rate @ dynamics.velocity
        else:
            rotation_rate = np.zeros((m, m))
            frame_rate_velocity = self._zero_velocity
        # σ(λ) of Eq. (11) from the tared force, the measured force in Σ^c
        # (Eq. 7) and the selection.
        decision = self.detector.propose(
            force_measured,
            rotation[self.normal_row, :k],
            self.surface.signed_distance(dynamics.position),
        )
        in_contact = decision.in_contact
        force_loop = decision.force_world
        if self.tangential_force_feedback == "normal_only":
            normal_k = rotation[self.normal_row, :k]
            force_loop = float(force_loop @ normal_k) * normal_k
        if m == k:
            force_world = force_loop
        else:
            force_world = np.zeros(m)
            force_world[:k] = force_loop
        force_c = rotation @ force_world
        force_normal = float(force_c[self.normal_row])
        selection = self._selection[in_contact]
        # Impedance bracket of Eq. (12) with the error of Eq. (13).
        error_world = compute_task_error(
            self.robot.task_axes,
            dynamics.position,
            dynamics.rotation,
            checked.position,
            checked.rotation,
        )
        impedance_force_c = compute_impedance_force(
            self._damping[in_contact],
            self._stiffness,
            self.gains.alpha,
            selection,
            rotation @ checked.velocity,
            rotation @ dynamics.velocity,
            compute_position_error(rotation, error_world),
            checked.force_normal * self._normal_unit,
            force_c,
        )
        inputs = LawInputs(
            dynamics=dynamics,
            rotation=rotation,
            selection=selection,
            acceleration_desired_c=acceleration_desired_c,
            impedance_force_c=impedance_force_c,
            force_c=force_c,
            force_world=force_world,
            frame_rate_velocity=frame_rate_velocity,
        )
        task_force_c = self.law.compute_task_force(inputs)
        # Joint torque τ = J_cᵀ f = Jᵀ Rᵀ f (+ posture), then actuator
        # saturation by priority (hic.control.saturation).
        task_force_world = rotation.T @ task_force_c
        tau_task = dynamics.jacobian.T @ task_force_world
        if self.posture is not None:
            tau_null = self.posture.compute_torque(dynamics)
        else:
            tau_null = self._zero_torque
        tau_unsaturated = tau_task + tau_null
        if not np.isfinite(tau_unsaturated).all():
            raise NonFiniteResult("the joint torque")
        parts: tuple[np.ndarray, ...]
        if in_contact:
            # Path and orientation rows first, then the posture (it holds the
            # redundant joints against gravity), then the normal (force) row.
            tau_normal = (dynamics.jacobian.T @ rotation[self.normal_row]) * task_force_c[
                self.normal_row
            ]
            parts = (tau_task - tau_normal, tau_null, tau_normal)
        else:
            parts = (tau_task, tau_null)
        limited = compute_saturated_torque(parts, self.effort_limit)
        tau = limited.tau
        # Commit the step: nothing above raised.
        self.frame.commit(tangent)
        first_contact = in_contact and not self.detector.in_contact
        self.detector.commit()
        self._commit_force_sample(force_measured, force_held)
        if limited.saturated:
            self.law.record_applied(dynamics.task_force(tau))
        else:
            self.law.record_applied(task_force_world)
        if (
            first_contact
            and self.environment_stiffness is not None
            and not self._stability_checked_at_contact
        ):
            self._stability_checked_at_contact = True
            from hic.control.stability import effective_normal_inertia

            self._check_contact_stability(
                effective_normal_inertia(dynamics.inertia, rotation[self.normal_row, :k]),
                "at first contact",
                stacklevel=3,
            )
        return ControlOutput(
            tau=tau,
            tau_unsaturated=tau_unsaturated,
            tau_null=tau_null.copy(),
            saturated=limited.saturated,
            task_force_c=task_force_c,
            rotation=rotation,
            rotation_rate=rotation_rate,
            in_contact=in_contact,
            force_normal=force_normal,
            selection=Selection(selection.position.copy(), selection.force.copy()),
            error_world=error_world,
            dynamics=dynamics,
            disturbance_estimate=self.law.disturbance_estimate,
            task_scale=limited.scales[2] if in_contact else limited.scales[0],
            force_held=force_held,
            contact_gated=decision.gated,
        )


def _check_stiffness_estimate(
    value: float | tuple[float, float] | None,
) -> tuple[float, float] | None:
    """``environment_stiffness`` as a range (low, high) [N/m], or None."""
    if value is None:
        return None
    if isinstance(value, (tuple, list)):
        if len(value) != 2:
            raise InvalidParameter(
                "environment_stiffness", "k_e [N/m] or a range (low, high)", repr(value)
            )
        low = check_positive("environment_stiffness", value[0])
        high = check_positive("environment_stiffness", value[1])
        if low > high or not math.isfinite(high):
            raise InvalidParameter(
                "environment_stiffness", "a finite range (low, high) with low <= high", repr(value)
            )
        return (low, high)
    stiffness = check_positive("environment_stiffness", value)
    return (stiffness, stiffness)


def _read_only(selection: Selection) -> Selection:
    """The cached S and S̃, protected against writes through the laws' inputs."""
    for array in selection:
        array.setflags(write=False)
    return selection


def _planar_to_3d(velocity: np.ndarray) -> np.ndarray:
    """A planar task velocity (ẋ, ẏ) as a 3-D point velocity (ẋ, ẏ, 0) [m/s]."""
    return np.array([velocity[0], velocity[1], 0.0])


__all__ = ["TANGENTIAL_FORCE_FEEDBACK", "ControlOutput", "HybridImpedanceController"]
