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

import warnings
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from hic._validation import as_effort_limit, as_vector, check_positive
from hic.constraint_frame import ConstraintFrame
from hic.exceptions import InvalidInput, NonFiniteResult, RedundancyWarning
from hic.gains import ImpedanceGains
from hic.impedance import (
    compute_damping,
    compute_impedance_force,
    compute_position_error,
    compute_task_error,
)
from hic.laws import ControlLaw, LawInputs, make_law
from hic.posture import NullSpacePosture
from hic.reference import TaskReference, validate_reference
from hic.robot import RobotModel
from hic.selection import Selection, compute_selection, contact_step, desired_force_vector
from hic.surfaces import Surface
from hic.task_space import TaskDynamics


@dataclass(frozen=True)
class ControlOutput:
    """Result of one control step.

    Attributes:
        tau: Joint torque to apply, saturated, shape (nv,) [N m].
        tau_unsaturated: τ = J_cᵀ f_c^c + τ_null before saturation, shape (nv,) [N m].
        tau_null: The null-space posture torque τ_null included above,
            shape (nv,) [N m] (zero without a posture).
        saturated: True if any joint hit its limit this step.
        task_force_c: Input force f_c^c in Σ^c, shape (m,) [N].
        rotation: R from Σ^0 to Σ^c, shape (m, m).
        rotation_rate: Ṙ, shape (m, m) [1/s] (zero when the rotating-frame
            terms are off).
        in_contact: σ(λ) of Eq. (11).
        force_normal: Measured λ along n̂ [N].
        selection: S and S̃.
        error_world: x_d − x in Σ^0, shape (m,) [m, rad].
        dynamics: Task dynamics of the controller's model at this step.
        disturbance_estimate: DOB estimate Q f_dist in Σ^0 [N], or None.
    """

    tau: np.ndarray
    tau_unsaturated: np.ndarray
    tau_null: np.ndarray
    saturated: bool
    task_force_c: np.ndarray
    rotation: np.ndarray
    rotation_rate: np.ndarray
    in_contact: bool
    force_normal: float
    selection: Selection
    error_world: np.ndarray
    dynamics: TaskDynamics
    disturbance_estimate: np.ndarray | None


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
            :class:`~hic.laws.ControlLaw` instance.
        control_period: Control sample period [s] (the paper: 1/500 s).
        effort_limit: Actuator limits [N m], scalar or shape (nv,); None uses
            the URDF effort limits. ``np.inf`` disables saturation.
        posture: Null-space posture for redundant arms (m < nv), see
            :mod:`hic.posture`; None leaves the null space uncontrolled (a
            :class:`~hic.exceptions.RedundancyWarning` says so).
        rotating_frame_terms: Include the Ṙ terms of a rotating constraint
            frame (module docstring); False gives the paper's equations as
            printed, exact only when R is constant.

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
        self._zero_velocity = np.zeros(m)
        self._zero_velocity.setflags(write=False)  # shared by every step's LawInputs
        self._zero_torque = np.zeros(robot.nv)
        if m < robot.nv and posture is None:
            warnings.warn(
                f"task dimension m = {m} < nv = {robot.nv}: the controller acts on the task "
                "space only; null-space motion of the redundant joints is not controlled "
                "(pass posture=hic.NullSpacePosture(...))",
                RedundancyWarning,
                stacklevel=2,
            )

    def reset(self) -> None:
        """Reset the law's state and the held constraint-frame tangent."""
        self.law.reset()
        self.frame.reset()

    def compute(
        self,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        force: npt.ArrayLike,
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

        Args:
            q: Measured joint configuration, shape (nq,).
            v: Measured joint velocity, shape (nv,) [rad/s].
            force: Measured contact force that the end effector exerts on the
                environment, world frame, shape (k,) [N] with k = 2 for planar
                tasks and 3 otherwise (point contact: no moment).
            reference: Desired motion and force.

        Returns:
            The control output; ``tau`` is saturated at ``effort_limit``.

        Raises:
            InvalidInput: On a wrong type (``reference``) or a bad rotation.
            InvalidShape: On a wrong shape.
            NonFiniteInput: On NaN or Inf in any input.
            DegenerateSurface: If the surface normal is undefined at x.
            SingularConfiguration: If W of Eq. (9) does not exist at q and the
                robot's singularity cap is off (``max_task_inertia = inf``).
            NonFiniteResult: If finite inputs still gave a non-finite torque.
        """
        state = self.robot.validate_state(q, v)
        k, m = self.translation_dimension, self.task_dimension
        force_translational = as_vector("force", force, k)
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
        # Measured force in Σ^c, Eq. (7), and the selection of Eq. (11).
        if m == k:
            force_world = force_translational
        else:
            force_world = np.zeros(m)
            force_world[:k] = force_translational
        force_c = rotation @ force_world
        force_normal = float(force_c[self.normal_row])
        in_contact = contact_step(force_normal, self.gains.contact_threshold)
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
        # Joint torque τ = J_cᵀ f = Jᵀ Rᵀ f (+ posture), then actuator saturation.
        task_force_world = rotation.T @ task_force_c
        tau_unsaturated = dynamics.jacobian.T @ task_force_world
        if self.posture is not None:
            tau_null = self.posture.compute_torque(dynamics)
            tau_unsaturated = tau_unsaturated + tau_null
        else:
            tau_null = self._zero_torque
        if not np.isfinite(tau_unsaturated).all():
            raise NonFiniteResult("the joint torque")
        self.frame.commit(tangent)
        limit = self.effort_limit
        saturated = bool((np.abs(tau_unsaturated) > limit).any())
        if saturated:
            tau = np.clip(tau_unsaturated, -limit, limit)
            self.law.record_applied(dynamics.task_force(tau))
        else:
            tau = tau_unsaturated
            self.law.record_applied(task_force_world)
        return ControlOutput(
            tau=tau,
            tau_unsaturated=tau_unsaturated,
            tau_null=tau_null.copy(),
            saturated=saturated,
            task_force_c=task_force_c,
            rotation=rotation,
            rotation_rate=rotation_rate,
            in_contact=in_contact,
            force_normal=force_normal,
            selection=Selection(selection.position.copy(), selection.force.copy()),
            error_world=error_world,
            dynamics=dynamics,
            disturbance_estimate=self.law.disturbance_estimate,
        )


def _read_only(selection: Selection) -> Selection:
    """The cached S and S̃, protected against writes through the laws' inputs."""
    for array in selection:
        array.setflags(write=False)
    return selection


def _planar_to_3d(velocity: np.ndarray) -> np.ndarray:
    """A planar task velocity (ẋ, ẏ) as a 3-D point velocity (ẋ, ẏ, 0) [m/s]."""
    return np.array([velocity[0], velocity[1], 0.0])


__all__ = ["ControlOutput", "HybridImpedanceController"]
