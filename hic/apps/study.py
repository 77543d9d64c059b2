"""The paper's Section 4 study: the 2-link arm pressing on φ = 5x + y − 2.

Three cases (the paper's two, plus the one it calls unacceptable):

1. ``ideal-model-based``: perfect model, the model-based law Eq. (14);
2. ``dob-model-error``: nominal masses scaled by ``mass_scale``, the DOB law
   Eqs. (15)-(19);
3. ``model-based-model-error``: the same model error with Eq. (14).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from hic._validation import as_vector, check_count, check_positive
from hic.control.contact import ContactDetection
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ImpedanceGains, ObserverParams, force_damping_for_ratio
from hic.control.laws import LAW_NAMES, make_law
from hic.control.stability import (
    ContactLoop,
    contact_stability,
    describe_impact_limit,
    describe_instability,
    effective_normal_inertia,
)
from hic.exceptions import InvalidInput
from hic.logs.metrics import RunMetrics, compute_metrics
from hic.model.inverse_kinematics import solve_position_ik
from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.model.surfaces import Plane
from hic.sim.environment import DEFAULT_FRICTION_SLOPE, SpringEnvironment
from hic.sim.factory import PLANTS, make_plant
from hic.sim.integrators import check_integrator
from hic.sim.loop import SimulationLog, TickCallback, simulate
from hic.sim.sensing import FaultySensor, SensorFaults
from hic.trajectory import LineTrajectory

ELBOW_GUESSES = {"down": (0.0, 1.5), "up": (0.5, -1.7)}
"""IK guesses [rad] of the two branches of the 2-link arm at the path's start:
elbow below the shoulder (the default, q = (−0.63, 1.69) rad) or above it
(q = (0.47, −1.69) rad)."""

PAPER_SURFACE = Plane(normal=(5.0, 1.0, 0.0), offset=-2.0)
"""The environment of the paper's Fig. 4, φ(x) = 5x + y − 2 (x, y in m)."""


@dataclass(frozen=True)
class StudyConfig:
    """Parameters of the paper's study; the defaults are the paper's.

    Attributes:
        alpha: α of Eq. (10).
        damping_position: B_pd [N s/m].
        damping_force: B_fd [N s/m].
        impedance_stiffness: K_d [N/m].
        environment_stiffness: k_e [N/m] (100 N/mm = 1e5 N/m).
        force_desired: λ_d [N].
        control_rate_hz: Control rate [Hz].
        substeps: Plant integration steps per control period; None
            (default) for the integrator's (:class:`hic.Plant`: RK4 4, more
            for a stiff wall or friction; Euler the paper's 100).
        integrator: The plant's integrator, ``"rk4"`` (default) or
            ``"euler"`` (the paper's semi-implicit Euler; :class:`hic.Plant`).
        q_cutoff_hz: −3 dB frequency of the Q-filter, Eq. (19) [Hz].
        mass_scale: Nominal-model masses and inertias as a multiple of the
            true ones, for the model-error cases.
        start: Start of the straight-line path, shape (2,) [m] (free space).
        end: End of the path, shape (2,) [m] (past the surface).
        move_start_s: Time the motion starts [s].
        move_duration_s: Travel time along the line [s].
        duration_s: Simulated time [s].
        elbow_guess: Initial guess for the inverse kinematics of ``start``
            [rad], which selects the elbow branch: the default (0, 1.5) gives
            the paper's figure, the elbow below the shoulder ("down"; see
            :data:`ELBOW_GUESSES`).
        sensor_faults: Faults of the simulated sensors (none by default:
            the paper's ideal sensor).
        contact_detection: The controller's contact detection; None uses
            hic's robust default (:class:`~hic.control.contact.ContactDetection`).
        damping_ratio: If given, B_fd is designed per case in discrete time
            for this damping ratio ζ of the contact mode
            (:func:`hic.control.gains.force_damping_for_ratio`, with the case's law
            and model error and W_nn at the first contact point) instead of
            ``damping_force``.
        plant: The simulated plant, ``"hic"`` or ``"mujoco"``
            (:func:`hic.sim.factory.make_plant`).
        friction: Coulomb coefficient μ of the surface (0: frictionless, the
            paper); both plants apply it (:class:`~hic.sim.environment.SpringEnvironment`).
        friction_slope: Slope c of hic's regularised Coulomb law [N s/m].
        tangential_force_feedback: What the controller's tangential rows feed
            back: ``"measured"`` (the paper) or ``"normal_only"``
            (:class:`~hic.control.controller.HybridImpedanceController`).
    """

    alpha: float = 0.8
    damping_position: float = 40.0
    damping_force: float = 100.0
    impedance_stiffness: float = 400.0
    environment_stiffness: float = 1.0e5
    force_desired: float = 20.0
    control_rate_hz: float = 500.0
    substeps: int | None = None
    integrator: str = "rk4"
    q_cutoff_hz: float = 60.0
    mass_scale: float = 0.5
    start: tuple[float, float] = (0.38, -0.03)
    end: tuple[float, float] = (0.37, 0.23)
    move_start_s: float = 0.2
    move_duration_s: float = 2.0
    duration_s: float = 3.0
    elbow_guess: tuple[float, float] = field(default=(0.0, 1.5))
    sensor_faults: SensorFaults = field(default_factory=SensorFaults)
    contact_detection: ContactDetection | None = None
    damping_ratio: float | None = None
    plant: str = "hic"
    friction: float = 0.0
    friction_slope: float = DEFAULT_FRICTION_SLOPE
    tangential_force_feedback: str = "measured"

    def __post_init__(self) -> None:
        for name in ("control_rate_hz", "q_cutoff_hz", "mass_scale", "move_duration_s"):
            check_positive(name, getattr(self, name))
        check_positive("duration_s", self.duration_s)
        if self.substeps is not None:
            object.__setattr__(self, "substeps", check_count("substeps", self.substeps))
        check_integrator(self.integrator)
        if self.move_start_s < 0.0 or not np.isfinite(self.move_start_s):
            raise InvalidInput("move_start_s", "a finite time >= 0 [s]", repr(self.move_start_s))
        object.__setattr__(self, "start", tuple(as_vector("start", self.start, 2).tolist()))
        object.__setattr__(self, "end", tuple(as_vector("end", self.end, 2).tolist()))
        if not isinstance(self.sensor_faults, SensorFaults):
            raise InvalidInput(
                "sensor_faults", "a hic.sim.SensorFaults", type(self.sensor_faults).__name__
            )
        if self.contact_detection is not None and not isinstance(
            self.contact_detection, ContactDetection
        ):
            raise InvalidInput(
                "contact_detection",
                "a hic.ContactDetection or None",
                type(self.contact_detection).__name__,
            )
        if self.damping_ratio is not None:
            check_positive("damping_ratio", self.damping_ratio)
        if self.plant not in PLANTS:
            raise InvalidInput("plant", f"one of {list(PLANTS)}", repr(self.plant))
        # Gains and friction are validated by the objects they build.
        self.gains()
        self.environment()

    @property
    def control_period(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate_hz

    def trajectory(self) -> LineTrajectory:
        """The straight path from ``start`` to ``end`` with λ_d, minimum-jerk timing."""
        return LineTrajectory(
            self.start,
            self.end,
            self.move_duration_s,
            start_time=self.move_start_s,
            force_normal=self.force_desired,
        )

    def environment(self) -> SpringEnvironment:
        """The spring environment behind the paper's plane, with the friction."""
        return SpringEnvironment(
            PAPER_SURFACE,
            self.environment_stiffness,
            friction=self.friction,
            friction_slope=self.friction_slope,
        )

    def gains(self) -> ImpedanceGains:
        """The target impedance of Eq. (10)."""
        return ImpedanceGains(
            alpha=self.alpha,
            damping_position=self.damping_position,
            damping_force=self.damping_force,
            stiffness=self.impedance_stiffness,
        )


@dataclass(frozen=True)
class Case:
    """One run of the study.

    Attributes:
        name: Identifier used in tables and JSON.
        law: ``"model_based"`` or ``"dob"``.
        mass_scale: Nominal-model mass scale (1 = perfect model).
        description: One line for the table.
    """

    name: str
    law: str
    mass_scale: float
    description: str = ""

    def __post_init__(self) -> None:
        if self.law not in LAW_NAMES:
            raise InvalidInput("law", f"one of {list(LAW_NAMES)}", repr(self.law))
        check_positive("mass_scale", self.mass_scale)


@dataclass(frozen=True)
class CaseResult:
    """A case, its metrics and its log."""

    case: Case
    metrics: RunMetrics
    log: SimulationLog

    def to_dict(self) -> dict[str, object]:
        """JSON form: ``name``, ``law``, ``mass_scale`` and the metrics."""
        return {
            "name": self.case.name,
            "law": self.case.law,
            "mass_scale": self.case.mass_scale,
            "description": self.case.description,
            **self.metrics.to_dict(),
        }


def paper_cases(mass_scale: float = 0.5) -> list[Case]:
    """The three cases of the study (see the module docstring)."""
    return [
        Case("ideal-model-based", "model_based", 1.0, "perfect model, Eq. (14)"),
        Case("dob-model-error", "dob", mass_scale, f"mass x{mass_scale:g}, DOB Eq. (18)"),
        Case(
            "model-based-model-error",
            "model_based",
            mass_scale,
            f"mass x{mass_scale:g}, Eq. (14)",
        ),
    ]


def single_case(law: str, mass_scale: float = 1.0) -> Case:
    """A single case with the given law and nominal mass scale."""
    label = "Eq. (14)" if law == "model_based" else "DOB Eq. (18)"
    return Case(f"{law}-mass-{mass_scale:g}", law, mass_scale, f"mass x{mass_scale:g}, {label}")


def first_contact_inertia(config: StudyConfig) -> float:
    """W_nn of the contact mode where the path first meets the surface [kg].

    The effective inertia ``1 / (n̂ᵀ W⁻¹ n̂)`` of the true arm
    (:func:`hic.control.stability.effective_normal_inertia`) at the point where the
    straight path crosses φ = 0 (the path's end if it does not).
    """
    robot = load_robot("planar_2link")
    start, end = np.array([*config.start, 0.0]), np.array([*config.end, 0.0])
    phi_start, phi_end = PAPER_SURFACE.phi(start), PAPER_SURFACE.phi(end)
    fraction = phi_start / (phi_start - phi_end) if phi_start < 0.0 < phi_end else 1.0
    point = start + fraction * (end - start)
    q0 = solve_position_ik(robot, config.start, config.elbow_guess)
    q = solve_position_ik(robot, point[:2], q0)
    dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
    return effective_normal_inertia(dynamics.inertia, PAPER_SURFACE.normal(point)[:2])


def case_gains(
    config: StudyConfig, case: Case, normal_inertia: float | None = None
) -> ImpedanceGains:
    """The gains of one case: ``config.gains()``, or B_fd designed for ``damping_ratio``.

    Args:
        config: The study's parameters.
        case: Law and nominal mass scale (the design depends on both).
        normal_inertia: W_nn at first contact [kg]; computed if None.

    Raises:
        UnstableContact: If no B_fd is stable for the case (``damping_ratio`` set).
    """
    gains = config.gains()
    if config.damping_ratio is None:
        return gains
    inertia = first_contact_inertia(config) if normal_inertia is None else normal_inertia
    damping = force_damping_for_ratio(
        config.damping_ratio,
        config.alpha,
        config.environment_stiffness,
        inertia,
        control_period=config.control_period,
        law=case.law,
        nominal_inertia_ratio=case.mass_scale,
        q_cutoff_hz=config.q_cutoff_hz,
        delay_ticks=config.sensor_faults.force_delay_ticks,
    )
    return dataclasses.replace(gains, damping_force=damping)


def check_case_contact(
    config: StudyConfig, case: Case, normal_inertia: float | None = None
) -> str | None:
    """Why the case's contact would be unstable at the control period, or None.

    The discrete-time analysis of :mod:`hic.control.stability` with the case's law,
    gains, model error, sensor delay and W_nn at first contact, and the
    impact limit (:func:`hic.control.stability.describe_impact_limit`).
    """
    inertia = first_contact_inertia(config) if normal_inertia is None else normal_inertia
    impact = describe_impact_limit(config.environment_stiffness, inertia, config.control_period)
    if impact is not None:
        return impact
    gains = case_gains(config, case, inertia)
    stability = contact_stability(
        ContactLoop(
            config.control_period,
            config.environment_stiffness,
            gains.alpha,
            float(np.max(gains.damping_force)),
            inertia,
            law=case.law,
            nominal_inertia_ratio=case.mass_scale,
            q_cutoff_hz=config.q_cutoff_hz,
            delay_ticks=config.sensor_faults.force_delay_ticks,
        )
    )
    return None if stability.stable else describe_instability(stability)


def case_controller(
    config: StudyConfig, case: Case, nominal: RobotModel | None = None, *, fast: bool = True
) -> HybridImpedanceController:
    """The controller :func:`run_case` runs for ``case``: nominal model, gains and law.

    Args:
        config: The study's parameters.
        case: Law and nominal mass scale.
        nominal: The controller's model; the paper's arm with the case's
            mass scale if None.
        fast: As in :func:`run_case`.
    """
    if nominal is None:
        robot = load_robot("planar_2link")
        nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    return HybridImpedanceController(
        nominal,
        PAPER_SURFACE,
        case_gains(config, case),
        make_law(case.law, ObserverParams(cutoff_hz=config.q_cutoff_hz)),
        control_period=config.control_period,
        contact_detection=config.contact_detection,
        tangential_force_feedback=config.tangential_force_feedback,
        fast=fast,
    )


def run_case(
    config: StudyConfig,
    case: Case,
    *,
    on_tick: TickCallback | None = None,
    fast: bool = True,
) -> CaseResult:
    """Simulate one case of the study.

    Args:
        config: The study's parameters.
        case: Law and nominal mass scale.
        on_tick: Per-tick callback of :func:`hic.sim.loop.simulate` (e.g.
            a live viewer).
        fast: Run the controller through the compiled step
            (``HybridImpedanceController(fast=True)``, the default) or,
            False, through the readable reference step; the same torques
            to 1e-12.

    Raises:
        InverseKinematicsFailed: If the path's start or end is out of reach.
    """
    true_robot = load_robot("planar_2link")
    nominal = true_robot if case.mass_scale == 1.0 else true_robot.with_mass_scale(case.mass_scale)
    q0 = solve_position_ik(true_robot, config.start, config.elbow_guess)
    solve_position_ik(true_robot, config.end, q0)  # the end must be reachable too
    controller = case_controller(config, case, nominal, fast=fast)
    plant = make_plant(
        config.plant,
        true_robot,
        config.environment(),
        q0,
        control_period=config.control_period,
        substeps=config.substeps,
        integrator=config.integrator,
    )
    sensor = FaultySensor(config.sensor_faults, 2, config.control_period)
    log = simulate(
        controller, plant, config.trajectory(), config.duration_s, sensor, on_tick=on_tick
    )
    return CaseResult(case=case, metrics=compute_metrics(log), log=log)


def run_study(
    config: StudyConfig, cases: list[Case] | None = None, *, fast: bool = True
) -> list[CaseResult]:
    """Run the given cases (the paper's three by default); ``fast`` as in :func:`run_case`."""
    return [run_case(config, case, fast=fast) for case in (cases or paper_cases(config.mass_scale))]


def format_table(results: list[CaseResult]) -> str:
    """The metrics as a Markdown table, one row per case."""
    header = (
        "| case | law | mass scale | first contact [s] | peak λ [N] | steady force error [N] "
        "| impact speed [m/s] | contact losses | max tangential error [mm] "
        "| RMS free error [mm] | peak torque [N m] | saturated |"
    )
    rule = "|" + "---|" * 12
    rows = [header, rule]
    for result in results:
        metric = result.metrics

        def fmt(value: float | None, scale: float = 1.0, digits: int = 3) -> str:
            return "—" if value is None else f"{value * scale:.{digits}f}"

        rows.append(
            f"| {result.case.name} | {result.case.law} | {result.case.mass_scale:g} "
            f"| {fmt(metric.first_contact_time_s)} | {fmt(metric.peak_force_n, digits=2)} "
            f"| {fmt(metric.steady_force_error_n, digits=4)} "
            f"| {fmt(metric.impact_speed_m_s, digits=3)} | {metric.contact_losses} "
            f"| {fmt(metric.max_tangential_error_contact_m, 1e3, 3)} "
            f"| {fmt(metric.rms_tracking_error_free_m, 1e3, 3)} "
            f"| {', '.join(f'{t:.2f}' for t in metric.peak_torque_nm)} "
            f"| {'yes' if metric.saturated else 'no'} |"
        )
    return "\n".join(rows)


__all__ = [
    "ELBOW_GUESSES",
    "PAPER_SURFACE",
    "Case",
    "CaseResult",
    "StudyConfig",
    "case_controller",
    "case_gains",
    "check_case_contact",
    "first_contact_inertia",
    "format_table",
    "paper_cases",
    "run_case",
    "run_study",
    "single_case",
]
