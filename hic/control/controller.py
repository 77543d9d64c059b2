"""The hybrid impedance controller: the glue around one control step.

Data flows one way:

    (q, v, force) -> robot model (Eq. 9) -> constraint frame (Eqs. 2-5) and Ṙ
      -> selection (Eq. 11) -> impedance bracket (Eqs. 12-13)
      -> law (Eq. 14 or Eqs. 15-19) -> joint torque τ = J_cᵀ f (+ null-space
      posture), saturation

The controller checks its arguments, describes the step once
(:class:`~hic.control.step.StepDescription`) and hands it to a backend
(:mod:`hic.control.backends`): the compiled step (``"native"``, C++) by
default wherever it supports the controller, the readable reference
(``"python"``) otherwise. Both run the same arithmetic, tested tick by tick.
The controller itself only adds what is not arithmetic of a step: the
warnings at construction, at the first compute and at first contact.
"""

from __future__ import annotations

import warnings

import numpy as np
import numpy.typing as npt

from hic._validation import as_effort_limit, check_positive
from hic.control.approach import ApproachGuard, GuardedApproach
from hic.control.backends.choice import backend_argument, choose_backend, make_backend
from hic.control.backends.python import PythonStep
from hic.control.constraint_frame import ConstraintFrame
from hic.control.contact import ContactDetection, ContactDetector
from hic.control.controller_checks import (
    TANGENTIAL_FORCE_FEEDBACK,
    check_arguments,
    contact_stability_messages,
    resolve_observer_hold,
)
from hic.control.gain_monitor import GainMonitor, warn_schedule_table
from hic.control.gain_schedule import make_gain_schedule
from hic.control.gains import ImpedanceGains
from hic.control.laws import ControlLaw, make_law
from hic.control.output import ControlOutput
from hic.control.posture import NullSpacePosture
from hic.control.reference import TaskReference
from hic.control.scheduled_gains import ScheduledGains
from hic.control.stability import (
    effective_normal_inertia,
    stiffness_estimate,
)
from hic.control.step import LawDescription, StepBackend, StepState, describe_step
from hic.control.stiffness_estimator import OnlineStiffness
from hic.control.supervisor import StepSupervisor
from hic.control.surface_gate import warn_if_tare_blocked
from hic.control.watchdog import WatchdogSettings
from hic.exceptions import (
    BackendStateUnavailable,
    ContactStabilityWarning,
    InstabilityDetected,
    InvalidInput,
    InvalidShape,
    NonFiniteInput,
    RedundancyWarning,
    UnlimitedEffortWarning,
)
from hic.model.estimated_surface import EstimatedSurface
from hic.model.joint_limits import warn_outside_joint_limits
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface

_DEFAULT_APPROACH = GuardedApproach()
"""The controller's guarded approach by default (on, with its defaults)."""


class HybridImpedanceController:
    """Hybrid impedance control in the constraint frame, any task dimension m.

    One class serves planar (m = 2), translational (m = 3) and pose (m = 6)
    tasks and both laws of the paper: the model-based Eq. (14) and the
    disturbance-observer Eqs. (15)-(19).

    Args:
        robot: The controller's model of the robot (the *nominal* model; it
            may differ from the real robot).
        surface: Contact surface whose normal defines Σ^c, Eq. (2).
        gains: Target impedance of Eq. (10): fixed gains
            (:class:`~hic.control.gains.ImpedanceGains`, the paper's, the
            default) or gains scheduled on the current W(q) every tick
            (:class:`~hic.control.scheduled_gains.ScheduledGains`).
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
        tangential_force_feedback: What force f^c the laws and the bracket
            of Eq. (12) use on the tangential rows (any friction the sensor
            measures): ``"measured"`` (default, the paper) feeds back the
            full measured force, so the target impedance yields to friction
            by α f_t / K_d; ``"normal_only"`` feeds back only its component
            along n̂, λ n̂, on every row (f^c of Eqs. (14), (16) and (18)),
            so friction is an unmodelled force: the DOB estimates and
            rejects it, the model-based law yields to all of it (f_t / K_d).
            Without friction both are the same.
        stability_check: Check every tick that each row's damping is inside
            its stable interval at the current W(q)
            (:mod:`hic.control.gain_schedule`; the force row in contact when
            ``environment_stiffness`` is known), warning once per excursion
            (:class:`ContactStabilityWarning`, :mod:`hic.control.gain_monitor`).
            It changes no torque.
        watchdog: Watch the closed loop for what the linear check cannot
            see (a growing oscillation of a joint velocity or of λ, torque
            stuck at the limits while the end effector is still;
            :class:`~hic.control.watchdog.Watchdog`, about 10 µs a tick in
            Python) and react as ``watchdog.reaction`` says: ``"warn"`` an
            :class:`~hic.exceptions.InstabilityDetected` warning,
            ``"raise"`` it (no torque is returned), ``"safe"`` warn and
            switch the step to gains scheduled on the current W(q) for
            ζ_f = ζ_p = 1 over ``environment_stiffness`` (which it then
            needs). Events are kept in :attr:`instability_events`. None
            (default): no watchdog.
        approach: The guarded approach (:mod:`hic.control.approach`): when
            the path lies inside the surface, there is no contact and the
            end effector has stopped approaching, the reference moves on along
            n̂ until contact. None: off, and a
            :class:`~hic.exceptions.NoContactWarning` once the reference has
            been inside the surface for a while without contact.
        stiffness_estimator: An online estimate of the contact stiffness k_e
            from λ against the penetration in contact
            (:class:`~hic.control.stiffness_estimator.OnlineStiffness`, pure
            Python after the step, a few µs a tick); its value is
            ``output.stiffness_estimate`` (None until it has one). None: no
            estimate.
        backend: Which implementation runs the step: ``"auto"`` (default)
            the compiled one (``hic._core``, C++: Pinocchio's calls and the
            law in one call, about 1-1.5x the cost of the bare Pinocchio
            calls) wherever it supports this controller, the readable one
            otherwise; ``"native"`` or ``"python"`` force one (``"native"``
            raises if it cannot run this controller). Both give the same
            torques to 1e-12, tested tick by tick; :attr:`backend` and
            :attr:`backend_reason` say which runs and why. The compiled
            step returns a :class:`ControlOutput` whose arrays are built
            from one snapshot of the step when first read.
        fast: Deprecated (0.2): ``True`` is ``backend="native"``,
            ``False`` is ``backend="python"``.

    Attributes:
        backend: ``"native"`` or ``"python"``: the backend that runs the step.
        backend_reason: Why that backend (for ``"auto"``: why not the
            compiled one, when it is the readable one).
        description: The step's constants (:class:`~hic.control.step.StepDescription`).

    Raises:
        InvalidGains: On bad gains.
        InvalidParameter: On a bad control period or effort limit.
        InvalidInput: On an unknown law.
    """

    def __init__(
        self,
        robot: RobotModel,
        surface: Surface,
        gains: ImpedanceGains | ScheduledGains | None = None,
        law: ControlLaw | str = "model_based",
        *,
        control_period: float = 1.0 / 500.0,
        effort_limit: float | npt.ArrayLike | None = None,
        posture: NullSpacePosture | None = None,
        rotating_frame_terms: bool = True,
        contact_detection: ContactDetection | None = None,
        environment_stiffness: float | tuple[float, float] | None = None,
        normal_inertia: float | None = None,
        tangential_force_feedback: str = "measured",
        stability_check: bool = True,
        watchdog: WatchdogSettings | None = None,
        approach: GuardedApproach | None = _DEFAULT_APPROACH,
        stiffness_estimator: OnlineStiffness | None = None,
        backend: str = "auto",
        fast: bool | None = None,
    ) -> None:
        check_arguments(
            robot=robot,
            surface=surface,
            gains=gains,
            stability_check=stability_check,
            stiffness_estimator=stiffness_estimator,
            approach=approach,
            watchdog=watchdog,
            posture=posture,
            rotating_frame_terms=rotating_frame_terms,
            tangential_force_feedback=tangential_force_feedback,
        )
        self.stiffness_estimator = stiffness_estimator
        self.tangential_force_feedback = tangential_force_feedback
        self.posture = posture
        self.rotating_frame_terms = rotating_frame_terms
        self.robot = robot
        self.surface = surface
        self.gains = gains or ImpedanceGains()
        scheduled = self.gains if isinstance(self.gains, ScheduledGains) else None
        fixed = scheduled.fixed_part() if scheduled is not None else self.gains
        assert isinstance(fixed, ImpedanceGains)
        self.control_period = check_positive("control_period", control_period)
        self.law = make_law(law) if isinstance(law, str) else law
        if not isinstance(self.law, ControlLaw):
            raise InvalidInput("law", "'model_based', 'dob' or a ControlLaw", repr(law))
        self.law = resolve_observer_hold(self.law, scheduled is not None)
        # self.law holds the law's parameters; the step runs its own copy of a
        # built-in law (read its state from self.state), a custom law as given.
        m = robot.task_dimension
        self.task_dimension = m
        self.translation_dimension = robot.task_axes.translation_dimension
        self.normal_row = self.translation_dimension - 1
        self.effort_limit = as_effort_limit(
            robot.effort_limit if effort_limit is None else effort_limit, robot.nv
        )
        if effort_limit is None and not np.isfinite(self.effort_limit).any():
            warnings.warn(
                f"robot {robot.name!r} has no finite effort limit (an MJCF keeps them on its "
                "actuators, some URDFs omit them): no torque will be saturated, and "
                "output.saturated is None; pass effort_limit=[...] [N m] (or np.inf to "
                "say so and silence this)",
                UnlimitedEffortWarning,
                stacklevel=2,
            )
        if contact_detection is None:
            floor = fixed.contact_threshold
            contact_detection = ContactDetection(on_threshold=floor, off_threshold=floor)
        elif not isinstance(contact_detection, ContactDetection):
            raise InvalidInput(
                "contact_detection",
                "a hic.ContactDetection or None",
                type(contact_detection).__name__,
            )
        self.contact_detection = contact_detection
        self.environment_stiffness = stiffness_estimate(environment_stiffness)
        law_description = LawDescription.of(self.law, m, self.control_period)
        observer = getattr(self.law, "params", None) if law_description.kind == "dob" else None
        schedule = make_gain_schedule(
            scheduled=scheduled,
            check=stability_check,
            safe_mode=watchdog is not None and watchdog.reaction == "safe",
            law_kind=law_description.kind,
            q_cutoff_hz=observer.cutoff_hz if observer is not None else 60.0,
            prewarp=observer.prewarp if observer is not None else True,
            control_period=self.control_period,
            alpha=fixed.alpha,
            environment_stiffness=self.environment_stiffness,
        )
        if scheduled is not None:
            assert schedule is not None and schedule.force_table is not None
            warn_schedule_table(schedule.force_table, law_description.kind)
        self.description = describe_step(
            robot,
            surface,
            fixed,
            self.law,
            control_period=self.control_period,
            effort_limit=self.effort_limit,
            contact_detection=contact_detection,
            posture=posture,
            rotating_frame_terms=rotating_frame_terms,
            normal_only_feedback=tangential_force_feedback == "normal_only",
            schedule=schedule,
        )
        table = None if schedule is None else schedule.force_table
        monitor = GainMonitor(
            m,
            self.translation_dimension,
            self.normal_row,
            law_description.kind,
            None if table is None else table.environment_stiffness,
        )
        self.watchdog = watchdog
        self.approach = approach
        self._guard = ApproachGuard(
            approach, surface, self.translation_dimension, self.control_period
        )
        self._last_output: ControlOutput | None = None
        self._supervisor = StepSupervisor(
            monitor, watchdog, robot.nv, self.control_period, self.translation_dimension
        )
        self.backend, self.backend_reason = choose_backend(
            backend_argument(backend, fast), self.description
        )
        self._step: StepBackend = make_backend(self.backend, self.description)
        self._stability_checked_at_contact = False
        self._first_compute = True  # the first compute checks q against the joint limits
        if normal_inertia is not None:
            inertia = check_positive("normal_inertia", normal_inertia)
            if self.environment_stiffness is not None:
                self._check_contact_stability(inertia, "at construction", stacklevel=3)
        if m < robot.nv and posture is None:
            warnings.warn(
                f"task dimension m = {m} < nv = {robot.nv}: the controller acts on the task "
                "space only; null-space motion of the redundant joints is not controlled "
                "(pass posture=hic.NullSpacePosture(...))",
                RedundancyWarning,
                stacklevel=2,
            )

    @property
    def state(self) -> StepState:
        """The step's state: contact, tare, held tangent, DOB estimate, held force.

        A snapshot (:class:`~hic.control.step.StepState`), the same under either backend.
        """
        return self._step.state

    def _approach_speed(self) -> float | None:
        """The end effector's speed along n̂ at the last step [m/s] (the guard's stall test)."""
        last = self._last_output
        if last is None:
            return None
        k = self.translation_dimension
        return float(last.rotation[self.normal_row, :k] @ last.dynamics.velocity[:k])

    @property
    def approach_extra_m(self) -> float:
        """The guarded approach's travel beyond the path so far [m]."""
        return self._guard.extra_m

    @property
    def instability_events(self) -> list[InstabilityDetected]:
        """The watchdog's events since construction (:meth:`reset` keeps them)."""
        return self._supervisor.events

    @property
    def force_bias(self) -> np.ndarray:
        """The force bias b̂ being removed, world frame, shape (k,) [N]."""
        return self._step.state.force_bias

    @property
    def detector(self) -> ContactDetector:
        """Deprecated (0.2): the readable step's contact detector; use :attr:`state`."""
        return self._readable_step("detector").detector

    @property
    def frame(self) -> ConstraintFrame:
        """Deprecated (0.2): the readable step's constraint frame; use :attr:`state`."""
        return self._readable_step("frame").frame

    def _readable_step(self, part: str) -> PythonStep:
        """The readable backend, for a deprecated attribute ``part`` that only it has."""
        warnings.warn(
            f"HybridImpedanceController.{part} is deprecated: read controller.state, the same "
            "under either backend",
            DeprecationWarning,
            stacklevel=3,
        )
        if not isinstance(self._step, PythonStep):
            raise BackendStateUnavailable(part, self.backend)
        return self._step

    def reset(self) -> None:
        """Forget the step's state: the law's, the held tangent, the detector's, the held force."""
        self._step.reset()
        self._stability_checked_at_contact = False
        self._supervisor.reset()
        self._guard.reset()
        if self.stiffness_estimator is not None:
            self.stiffness_estimator.reset()
        self._last_output = None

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
            raise InvalidShape("force_samples", f"shape (N, {k}) with N >= 1", f"{samples.shape}")
        if not np.isfinite(samples).all():
            raise NonFiniteInput("force_samples", np.flatnonzero(~np.isfinite(samples)).tolist())
        self._step.tare(samples)

    def _check_contact_stability(self, normal_inertia: float, when: str, stacklevel: int) -> None:
        """Warn if the contact mode is predicted unstable for W_nn = ``normal_inertia``.

        (:func:`~hic.control.controller_checks.contact_stability_messages`.)
        """
        for message in contact_stability_messages(
            self.gains,
            self.law,
            self.environment_stiffness,
            self.description,
            normal_inertia,
            self.control_period,
        ):
            warnings.warn(
                f"{when} (W_nn = {normal_inertia:.3g} kg): {message}",
                ContactStabilityWarning,
                stacklevel=stacklevel,
            )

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
        null-space posture torque, and actuator saturation
        (:class:`~hic.control.backends.python.PythonStep` is the readable
        text of it). Every input is validated before any of this, and the
        torque is checked finite before the step's state is committed. A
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
        if self._first_compute:  # once: a StartStateWarning if q is outside the joint limits
            state = self.robot.validate_state(q, v)
            self._first_compute = False
            warn_outside_joint_limits(self.robot.model, state.q, "the first compute", 2)
            if isinstance(self.surface, EstimatedSurface):
                position = self.robot.frame_position(state.q)
                tared = self._step.state.tared
                warn_if_tare_blocked(self.surface, self.contact_detection, position, tared, 2)
        step, guard, supervisor = self._step, self._guard, self._supervisor
        in_contact = step.in_contact
        if guard.extra_m or guard.inside_ticks or not in_contact:  # else nothing to guard
            reference = guard.apply(reference, in_contact, self._approach_speed, stacklevel=2)
        output = step.step(q, v, force, reference)
        self._last_output = output
        if self.stiffness_estimator is not None:
            estimate = self.stiffness_estimator.update(
                output.dynamics.position, output.force_normal, output.in_contact
            )
            object.__setattr__(output, "stiffness_estimate", estimate)  # a fresh output
        if output.unstable_rows or supervisor.busy:
            supervisor.observe(output, q, v, step, stacklevel=2)
        else:
            supervisor.tick += 1
        if output.in_contact and not self._stability_checked_at_contact:
            self._stability_checked_at_contact = True
            if self.environment_stiffness is not None or isinstance(self.gains, ScheduledGains):
                k = self.translation_dimension
                self._check_contact_stability(
                    effective_normal_inertia(
                        output.dynamics.inertia, output.rotation[self.normal_row, :k]
                    ),
                    "at first contact",
                    stacklevel=3,
                )
        return output


__all__ = ["TANGENTIAL_FORCE_FEEDBACK", "ControlOutput", "HybridImpedanceController"]
