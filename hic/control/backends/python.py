"""The readable control step: the reference implementation, one line per equation.

:class:`PythonStep` runs the paper's equations in the order of the data flow
with NumPy and Pinocchio's Python bindings. It is the reference the
compiled step (:mod:`hic.control.backends.native`) is tested against tick by
tick, and the backend of every controller the compiled step does not
support (a custom law or surface, for instance).

Rotating constraint frame: on a curved surface (or when ẋ_d turns) R
changes in time and Eq. (6) differentiates to ``r̈ = R ẍ + Ṙ ẋ``, i.e.
``J̇_c = R J̇ + Ṙ J`` in Eq. (8). The step therefore uses
``r̈_d = R ẍ_d + Ṙ ẋ_d`` and gives the laws the term ``Ṙ ẋ``, so that
``η_c = R η − W_c Ṙ ẋ`` in Eq. (14) (and ``−Ŵ_c Ṙ ẋ`` in f_ref of
Eq. (18), whose observer works in Σ^0). On a plane with a straight path Ṙ
is zero and the paper's equations hold as printed.
"""

from __future__ import annotations

import copy

import numpy as np
import numpy.typing as npt

from hic.control.constraint_frame import ConstraintFrame
from hic.control.contact import ContactDetector
from hic.control.force_hold import ForceHold
from hic.control.gain_schedule import schedule_rows
from hic.control.impedance import (
    compute_impedance_force,
    compute_position_error,
    compute_task_error,
)
from hic.control.laws import ControlLaw, LawInputs
from hic.control.output import ControlOutput
from hic.control.reference import TaskReference, validate_reference
from hic.control.saturation import compute_saturated_torque
from hic.control.selection import Selection, compute_selection
from hic.control.step import StepBackend, StepDescription, StepState, check_safe_mode
from hic.control.surface_estimate import (
    SurfaceEstimate,
    initial_estimate,
    normal_at,
    update_surface_estimate,
)
from hic.control.surface_gate import detector_distance
from hic.exceptions import NonFiniteResult


class PythonStep(StepBackend):
    """The readable step of :class:`~hic.HybridImpedanceController` (``backend="python"``).

    Args:
        description: The step's constants.
    """

    name = "python"

    def __init__(self, description: StepDescription) -> None:
        super().__init__(description)
        d = description
        m, k = d.task_dimension, d.force_dimension
        self.frame = ConstraintFrame(d.robot.task_axes, min_tangential_speed=d.min_tangential_speed)
        self.detector = ContactDetector(d.contact, d.control_period, k)
        prototype = d.law.prototype
        # A built-in law is stepped as a copy, so that the controller's law
        # object reads the same under either backend; a custom one as given.
        self.law: ControlLaw = copy.deepcopy(prototype) if d.law.kind != "custom" else prototype
        self.law.setup(m, d.control_period)
        self.hold = ForceHold(k, d.control_period, d.contact.max_force_hold_s)
        self._selection = {
            contact: _read_only(compute_selection(m, d.normal_row, contact))
            for contact in (False, True)
        }
        self._damping = {False: d.damping_free, True: d.damping_contact}
        self._zero_velocity = np.zeros(m)
        self._zero_velocity.setflags(write=False)  # shared by every step's LawInputs
        self._zero_torque = np.zeros(d.robot.nv)
        self.safe_mode = False
        self.estimate: SurfaceEstimate | None = None
        if d.surface_estimate is not None:
            self.estimate = initial_estimate(d.surface_estimate)

    def reset(self) -> None:
        """Forget the law's state, the held tangent, the detector's, the held force, safe mode."""
        self.safe_mode = False
        if self.description.surface_estimate is not None:
            self.estimate = initial_estimate(self.description.surface_estimate)
        self.law.reset()
        self.frame.reset()
        self.detector.reset()
        self.hold.reset()

    def tare(self, samples: np.ndarray) -> None:
        """Fix the force bias to the samples' mean (and σ̂ to their spread)."""
        self.detector.tare(samples)

    def enter_safe_mode(self) -> None:
        """Use the schedule's gains from the next step on (the watchdog's ``"safe"``)."""
        check_safe_mode(self.description)
        self.safe_mode = True

    @property
    def in_contact(self) -> bool:
        """σ at the last committed step."""
        return self.detector.in_contact

    @property
    def state(self) -> StepState:
        """The step's state (:class:`~hic.control.step.StepState`)."""
        tangent = self.frame.tangent
        return StepState(
            in_contact=self.detector.in_contact,
            force_bias=self.detector.bias,
            noise_std=self.detector.noise_std,
            tare_samples=self.detector.tare_samples,
            tared=self.detector.tared,
            tangent=None if tangent is None else tangent.copy(),
            disturbance_estimate=self.law.disturbance_estimate,
            force_held_ticks=self.hold.held_ticks,
            safe_mode=self.safe_mode,
            surface_estimate=self.estimate,
        )

    def step(
        self,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        force: npt.ArrayLike | None,
        reference: TaskReference,
    ) -> ControlOutput:
        """One control step (:meth:`hic.HybridImpedanceController.compute`), Eqs. (2)-(19)."""
        d = self.description
        robot, surface = d.robot, d.surface
        state = robot.validate_state(q, v)
        k, m, normal_row = d.force_dimension, d.task_dimension, d.normal_row
        force_measured, force_held = self.hold.sample(force)
        checked = validate_reference(reference, robot.task_axes)

        # Robot model, Eq. (9).
        dynamics = robot._compute_task_dynamics(state.q, state.v)
        # Constraint frame at x, Eqs. (2)-(5), and its rate Ṙ: the surface's
        # or, estimating it, the last tick's estimate's (surface_estimate).
        estimate, estimating = self.estimate, d.surface_estimate
        if estimate is None:
            normal_world = surface.normal(dynamics.position)
        else:
            normal_world = normal_at(estimate, dynamics.position)
        rotation, tangent = self.frame.propose(normal_world, checked.velocity[:k])
        acceleration_desired_c = rotation @ checked.acceleration
        # Ṙ = 0 exactly on a flat surface when ẋ_d does not turn (planar: never).
        if d.rotating_frame_terms and not (
            surface.flat and (k == 2 or not checked.acceleration[:k].any())
        ):
            rotation_rate = self.frame.rate(
                rotation,
                normal_world,
                (
                    surface.normal_rate(dynamics.position, _point_velocity(dynamics.velocity, k))
                    if estimate is None
                    else estimate.normal_rate
                ),
                checked.velocity[:k],
                checked.acceleration[:k],
            )
            acceleration_desired_c = acceleration_desired_c + rotation_rate @ checked.velocity
            frame_rate_velocity = rotation_rate @ dynamics.velocity
        else:
            rotation_rate = np.zeros((m, m))
            frame_rate_velocity = self._zero_velocity
        # σ(λ) of Eq. (11) from the tared force, the measured force in Σ^c
        # (Eq. 7) and the selection; estimating the surface, the gate takes
        # the band of plausible surfaces, and the estimate learns from this tick.
        if estimate is None or estimating is None:
            distance = surface.signed_distance(dynamics.position)
        else:
            distance = detector_distance(
                estimating, estimate, dynamics.position, d.contact.distance_gate_m
            )
        decision = self.detector.propose(force_measured, rotation[normal_row, :k], distance)
        in_contact = decision.in_contact
        force_loop = decision.force_world
        estimate_next = None
        if estimate is not None and estimating is not None:
            estimate_next = update_surface_estimate(
                estimating,
                estimate,
                dynamics.position,
                _point_velocity(dynamics.velocity, k),
                _point_velocity(checked.velocity, k),
                _point_velocity(decision.force_world, k),
                in_contact,
            )
        if d.normal_only_feedback:
            normal_k = rotation[normal_row, :k]
            force_loop = float(force_loop @ normal_k) * normal_k
        if m == k:
            force_world = force_loop
        else:
            force_world = np.zeros(m)
            force_world[:k] = force_loop
        force_c = rotation @ force_world
        force_normal = float(force_c[normal_row])
        selection = self._selection[in_contact]
        # The gains of this tick for the current W (hic.control.gain_schedule).
        damping = self._damping[in_contact]
        rows = None
        if d.schedule is not None:
            rows = schedule_rows(
                d.schedule,
                d.schedule.scheduled or self.safe_mode,
                dynamics.inertia,
                rotation,
                damping,
                d.stiffness,
                d.control_period,
                normal_row,
                in_contact,
            )
            damping = rows.damping
        # Impedance bracket of Eq. (12) with the error of Eq. (13).
        error_world = compute_task_error(
            robot.task_axes,
            dynamics.position,
            dynamics.rotation,
            checked.position,
            checked.rotation,
        )
        impedance_force_c = compute_impedance_force(
            damping,
            d.stiffness,
            d.alpha,
            selection,
            rotation @ checked.velocity,
            rotation @ dynamics.velocity,
            compute_position_error(rotation, error_world),
            checked.force_normal * d.desired_force_unit,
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
        if d.posture is not None:
            tau_null = d.posture.compute_torque(dynamics)
        else:
            tau_null = self._zero_torque
        tau_unsaturated = tau_task + tau_null
        if not np.isfinite(tau_unsaturated).all():
            raise NonFiniteResult("the joint torque")
        parts: tuple[np.ndarray, ...]
        if in_contact:
            # Path and orientation rows first, then the posture (it holds the
            # redundant joints against gravity), then the normal (force) row.
            tau_normal = (dynamics.jacobian.T @ rotation[normal_row]) * task_force_c[normal_row]
            parts = (tau_task - tau_normal, tau_null, tau_normal)
        else:
            parts = (tau_task, tau_null)
        limited = compute_saturated_torque(parts, d.effort_limit)
        # Commit the step: nothing above raised.
        self.frame.commit(tangent)
        self.detector.commit()
        self.hold.commit(force_measured, force_held, stacklevel=3)
        if estimate_next is not None:
            self.estimate = estimate_next
        if limited.saturated:
            self.law.record_applied(dynamics.task_force(limited.tau))
        else:
            self.law.record_applied(task_force_world)
        return ControlOutput(
            tau=limited.tau,
            tau_unsaturated=tau_unsaturated,
            tau_null=tau_null.copy(),
            saturated=limited.saturated if d.saturation_possible else None,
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
            gains=rows,
            unstable_rows=0 if rows is None else rows.unstable_rows,
            surface_estimate=estimate_next,
        )


def _read_only(selection: Selection) -> Selection:
    """The cached S and S̃, protected against writes through the laws' inputs."""
    for array in selection:
        array.setflags(write=False)
    return selection


def _point_velocity(vector: np.ndarray, k: int) -> np.ndarray:
    """The translation of a task vector (ẋ, a force) as a 3-D vector (planar: z = 0)."""
    return vector[:3] if k == 3 else np.array([vector[0], vector[1], 0.0])


__all__ = ["PythonStep"]
