"""One control step, described once: the description, the state, and the backend interface.

The controller builds a :class:`StepDescription` once, at construction:
every constant a step needs (the model, the surface, the gains as the
diagonals the step uses, the contact detection in ticks, the law and its
Q-filter, the posture, the limits). Two backends implement
:class:`StepBackend` on it:

- ``"python"`` (:mod:`hic.control.backends.python`): the readable step,
  one line per equation of the paper, the reference;
- ``"native"`` (:mod:`hic.control.backends.native`): the same arithmetic
  in C++ (``hic._core``), Pinocchio's calls included, in one call.

Neither reads anything of the controller: each gets the description and
keeps its own state, which :attr:`StepBackend.state` reports the same way
under both (:class:`StepState`). The tests run both in lockstep.
"""

from __future__ import annotations

import abc
from dataclasses import dataclass
from typing import TYPE_CHECKING, ClassVar

import numpy as np
import numpy.typing as npt

from hic.control.constraint_frame import DEFAULT_MIN_TANGENTIAL_SPEED
from hic.control.contact import ContactDetection, DetectorTiming
from hic.control.gain_schedule import GainSchedule
from hic.control.gains import ImpedanceGains
from hic.control.impedance import compute_damping
from hic.control.laws import ControlLaw, DisturbanceObserverLaw, ModelBasedLaw
from hic.control.posture import NullSpacePosture
from hic.control.qfilter import QFilter
from hic.control.selection import compute_selection, desired_force_vector
from hic.control.surface_estimate import SurfaceEstimate, SurfaceEstimateParams
from hic.exceptions import NotSetUp
from hic.model.estimated_surface import EstimatedSurface
from hic.model.robot import RobotModel
from hic.model.surfaces import Surface

if TYPE_CHECKING:
    from hic.control.output import ControlOutput
    from hic.control.reference import TaskReference

BACKENDS = ("auto", "native", "python")
"""The values of ``backend=``: the compiled step where it supports the
controller and the readable one otherwise, or one of them forced."""


@dataclass(frozen=True)
class LawDescription:
    """The law of a step: which one, and the DOB's discrete Q-filter of Eq. (19).

    Attributes:
        kind: ``"model_based"`` (Eq. (14)), ``"dob"`` (Eqs. (15)-(19)) or
            ``"custom"`` (a user's :class:`~hic.control.laws.ControlLaw`,
            which only the readable backend runs).
        prototype: The law object the controller was given (or made by
            name): its parameters; a backend steps a copy of a built-in law.
        q_numerator: (b0, b1, b2) of the Tustin-discretised Q-filter (DOB).
        q_denominator: (1, a1, a2) of the same (DOB).
        hold_at_switch: The DOB holds Q f_dist on a tick where σ changes
            (:attr:`~hic.control.gains.ObserverParams.hold_at_switch`).
    """

    kind: str
    prototype: ControlLaw
    q_numerator: tuple[float, float, float] = (0.0, 0.0, 0.0)
    q_denominator: tuple[float, float, float] = (1.0, 0.0, 0.0)
    hold_at_switch: bool = False

    @classmethod
    def of(cls, law: ControlLaw, task_dimension: int, control_period: float) -> LawDescription:
        """The description of ``law`` at the period ``control_period`` [s]."""
        if type(law) is ModelBasedLaw:
            return cls("model_based", law)
        if type(law) is DisturbanceObserverLaw:
            params = law.params
            qfilter = QFilter(
                params.cutoff_hz, control_period, task_dimension, prewarp=params.prewarp
            )
            b0, b1, b2 = (float(x) for x in qfilter.numerator)
            a0, a1, a2 = (float(x) for x in qfilter.denominator)
            return cls("dob", law, (b0, b1, b2), (a0, a1, a2), bool(params.hold_at_switch))
        return cls("custom", law)


@dataclass(frozen=True)
class StepDescription:
    """Every constant of one controller's step, built once (arrays read-only).

    Attributes:
        robot: The controller's (nominal) model.
        surface: The contact surface, Eqs. (1)-(2).
        task_dimension: m.
        force_dimension: k, the size of the measured force (2 planar, 3 else).
        normal_row: The row of n̂ in Σ^c (k − 1).
        control_period: T [s].
        alpha: α of Eq. (10).
        damping_free: Diagonal of B_d out of contact, shape (m,) [N s/m].
        damping_contact: Diagonal of B_d in contact (B_fd on the normal
            row), shape (m,) [N s/m].
        stiffness: Diagonal of K_d, shape (m,) [N/m, N m/rad].
        desired_force_unit: f_d^c of Eq. (11) for λ_d = 1 N, shape (m,).
        effort_limit: Actuator limits, shape (nv,) [N m].
        law: The law and its Q-filter.
        contact: The contact detection's parameters.
        contact_timing: The same in control ticks at T.
        posture: The null-space posture, or None.
        rotating_frame_terms: Whether the Ṙ terms are on.
        normal_only_feedback: True for ``tangential_force_feedback="normal_only"``.
        min_tangential_speed: Below this |ẋ_d| the constraint frame holds
            its tangent [m/s] (:class:`~hic.control.constraint_frame.ConstraintFrame`).
        schedule: The gains of each tick for the current W(q), scheduled or
            checked (:mod:`hic.control.gain_schedule`), or None (the fixed
            B_d, unchecked).
        surface_estimate: The estimator's constants when ``surface`` is an
            :class:`~hic.model.estimated_surface.EstimatedSurface`
            (:mod:`hic.control.surface_estimate`), else None.
    """

    robot: RobotModel
    surface: Surface
    task_dimension: int
    force_dimension: int
    normal_row: int
    control_period: float
    alpha: float
    damping_free: np.ndarray
    damping_contact: np.ndarray
    stiffness: np.ndarray
    desired_force_unit: np.ndarray
    effort_limit: np.ndarray
    law: LawDescription
    contact: ContactDetection
    contact_timing: DetectorTiming
    posture: NullSpacePosture | None
    rotating_frame_terms: bool
    normal_only_feedback: bool
    min_tangential_speed: float
    schedule: GainSchedule | None = None
    surface_estimate: SurfaceEstimateParams | None = None

    @property
    def saturation_possible(self) -> bool:
        """True if some joint has a finite effort limit (else no torque is ever saturated)."""
        return bool(np.isfinite(self.effort_limit).any())

    def __post_init__(self) -> None:
        for name in (
            "damping_free",
            "damping_contact",
            "stiffness",
            "desired_force_unit",
            "effort_limit",
        ):
            array = np.array(getattr(self, name), dtype=float)
            array.setflags(write=False)
            object.__setattr__(self, name, array)


@dataclass(frozen=True)
class StepState:
    """What a step remembers between ticks, read the same way under either backend.

    Attributes:
        in_contact: σ of Eq. (11) at the last committed step.
        force_bias: The bias b̂ being removed from the force, world, shape (k,) [N].
        noise_std: The sensor noise σ̂ the thresholds use [N].
        tare_samples: Samples behind the bias and noise estimates.
        tared: True if :meth:`~hic.HybridImpedanceController.tare` fixed the bias.
        tangent: The tangent the constraint frame holds (t̂2 in 3-D, t̂ in
            2-D), shape (k,), or None before the first step.
        disturbance_estimate: The DOB's Q f_dist in Σ^0 [N], shape (m,), or
            None for another law.
        force_held_ticks: Consecutive ticks the last valid force has been
            held in place of a missing or non-finite one.
        safe_mode: True once :meth:`StepBackend.enter_safe_mode` switched
            fixed gains to the scheduled ones.
        surface_estimate: The estimated local surface
            (:mod:`hic.control.surface_estimate`), or None with a known surface.
    """

    in_contact: bool
    force_bias: np.ndarray
    noise_std: float
    tare_samples: int
    tared: bool
    tangent: np.ndarray | None
    disturbance_estimate: np.ndarray | None
    force_held_ticks: int
    safe_mode: bool = False
    surface_estimate: SurfaceEstimate | None = None


class StepBackend(abc.ABC):
    """One implementation of the control step (the interface of both backends).

    A backend is built from a :class:`StepDescription` and owns the step's
    state. :meth:`step` is transactional: when it raises, the state is as
    before the call.
    """

    name: ClassVar[str]
    """``"python"`` or ``"native"``."""

    def __init__(self, description: StepDescription) -> None:
        self.description = description

    @abc.abstractmethod
    def step(
        self,
        q: npt.ArrayLike,
        v: npt.ArrayLike,
        force: npt.ArrayLike | None,
        reference: TaskReference,
    ) -> ControlOutput:
        """One control step (:meth:`hic.HybridImpedanceController.compute`)."""

    @abc.abstractmethod
    def reset(self) -> None:
        """Forget every state: the law's, the held tangent, the detector's, the tare."""

    @abc.abstractmethod
    def tare(self, samples: np.ndarray) -> None:
        """Fix the bias to the mean of ``samples``, shape (N, k) [N], checked finite."""

    @abc.abstractmethod
    def enter_safe_mode(self) -> None:
        """Use the schedule's gains from the next step on, until :meth:`reset`.

        Raises:
            NotSetUp: If the description has no designed schedule.
        """

    @property
    @abc.abstractmethod
    def in_contact(self) -> bool:
        """σ at the last committed step (cheap: the controller reads it every tick)."""

    @property
    @abc.abstractmethod
    def state(self) -> StepState:
        """A snapshot of the step's state (:class:`StepState`)."""


def check_safe_mode(description: StepDescription) -> None:
    """Raise unless the description's schedule has designed gains to fall back to."""
    schedule = description.schedule
    table = None if schedule is None else schedule.force_table
    if table is None or table.damping_ratio is None:
        raise NotSetUp(
            "the safe mode of fixed gains",
            "a controller with the watchdog's reaction 'safe' (and environment_stiffness)",
        )


def describe_step(
    robot: RobotModel,
    surface: Surface,
    gains: ImpedanceGains,
    law: ControlLaw,
    *,
    control_period: float,
    effort_limit: np.ndarray,
    contact_detection: ContactDetection,
    posture: NullSpacePosture | None,
    rotating_frame_terms: bool,
    normal_only_feedback: bool,
    schedule: GainSchedule | None = None,
) -> StepDescription:
    """The description of a step from a controller's checked arguments.

    The gains become the diagonals of Eq. (10) in Σ^c: B_d with B_pd on every
    row out of contact and B_fd on the normal row in contact (S of Eq. (11)),
    K_d, and f_d^c of Eq. (11) for λ_d = 1 N.
    """
    m = robot.task_dimension
    normal_row = robot.task_axes.translation_dimension - 1
    damping_position, damping_force, stiffness = gains.diagonals(m)
    return StepDescription(
        robot=robot,
        surface=surface,
        task_dimension=m,
        force_dimension=robot.task_axes.translation_dimension,
        normal_row=normal_row,
        control_period=control_period,
        alpha=gains.alpha,
        damping_free=compute_damping(
            damping_position, damping_force, compute_selection(m, normal_row, False)
        ),
        damping_contact=compute_damping(
            damping_position, damping_force, compute_selection(m, normal_row, True)
        ),
        stiffness=stiffness,
        desired_force_unit=desired_force_vector(m, normal_row, 1.0),
        effort_limit=effort_limit,
        law=LawDescription.of(law, m, control_period),
        contact=contact_detection,
        contact_timing=contact_detection.timing(control_period),
        posture=posture,
        rotating_frame_terms=rotating_frame_terms,
        normal_only_feedback=normal_only_feedback,
        min_tangential_speed=DEFAULT_MIN_TANGENTIAL_SPEED,
        schedule=schedule,
        surface_estimate=(
            SurfaceEstimateParams.of(surface, control_period)
            if isinstance(surface, EstimatedSurface)
            else None
        ),
    )


__all__ = [
    "BACKENDS",
    "LawDescription",
    "StepBackend",
    "StepDescription",
    "StepState",
    "check_safe_mode",
    "describe_step",
]
