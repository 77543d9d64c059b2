"""Spatial-arm scenarios: the paper's controller on the UR5 and the Panda.

Each :class:`Scenario` is a robot from example-robot-data, a surface, a
contact path on it and the gains that suit that arm. A run approaches the
path's first point along the surface normal (slowly: under 0.08 m/s at
impact, so that the arm does not rebound at λ_d = 20 N), then slides along
the path while pressing λ_d, then holds. ``hic run <name>`` runs both laws,
the model-based Eq. (14) on a perfect model and the DOB of Eqs. (15)-(19)
on a model whose masses are scaled by 0.7, and prints the metrics table of
``hic paper``; ``hic list`` lists the scenarios.

Gains per scenario, not the paper's: with ``M_d = W_c`` the closed loop of
Eq. (10) has bandwidth √(K/W) and damping rate B/W on each axis, so the
paper's gains tuned for its ≈ 1 kg arm do not carry over. The force-direction
damping comes from a damping ratio, ``B_fd = 2ζ√(α k_e W_nn)``
(:func:`hic.control.gains.force_damping_for_ratio`) with W_nn at the first contact
point. W_nn changes along a path (on the sphere it falls to about 1 kg),
so the damping ratio there differs; the runs stay calm.
Redundant tasks (m < nv) get the inertia-weighted null-space posture of
:mod:`hic.control.posture`, holding the start configuration.

Before a run, :func:`prepare_scenario` checks the task: the approach must
start in free space, the path must meet the surface, and every sampled
path point must be reachable within the joint limits, with the desired
orientation for pose tasks (:class:`~hic.exceptions.WorkspaceError`
otherwise).
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from hic._validation import check_count, check_positive
from hic.apps.study import Case, CaseResult
from hic.control.contact import ContactDetection
from hic.control.controller import HybridImpedanceController
from hic.control.gains import Gain, ImpedanceGains, ObserverParams
from hic.control.laws import make_law
from hic.control.posture import NullSpacePosture, PostureGains
from hic.control.stability import (
    ForceDampingDesign,
    describe_impact_limit,
    design_force_damping,
    effective_normal_inertia,
)
from hic.exceptions import (
    ContactStabilityWarning,
    InvalidInput,
    InvalidParameter,
    InverseKinematicsFailed,
    OutsideJointLimits,
    ScenarioNotFound,
    WorkspaceError,
)
from hic.logs.metrics import compute_metrics
from hic.model.inverse_kinematics import solve_pose_ik, solve_position_ik
from hic.model.loading import load_robot
from hic.model.robot import RobotModel
from hic.model.surfaces import Cylinder, Plane, Sphere, Surface
from hic.model.task_space import TaskAxes
from hic.sim.environment import DEFAULT_FRICTION_SLOPE, SpringEnvironment
from hic.sim.factory import make_plant
from hic.sim.loop import TickCallback, simulate
from hic.sim.sensing import FaultySensor, SensorFaults
from hic.trajectory import CircleTrajectory, LineTrajectory, Trajectory, approach_then

PathFactory = Callable[[np.ndarray | None], Trajectory]
"""Builds a scenario's contact path, given the desired orientation (pose tasks) or None."""

PATH_SURFACE_TOLERANCE_M = 0.02
"""How far a path point may be from the surface [m] before the path is said to miss it."""

PATH_SAMPLES = 24
"""Path points checked for reachability before a run."""

CONTROL_PERIOD_S = 1.0 / 500.0
"""Default control period of the scenarios [s] (``Scenario.control_rate_hz``)."""

MIN_DESIGN_DAMPING_RATIO = 0.15
"""A scenario whose best B_fd leaves the contact mode less damped than this is refused.

The linear analysis says such a loop is stable, but a first impact excites
it and the one-sided contact then chatters (the Panda on the sphere at
k_e = 1e6 N/m, α = 1: ζ = 0.09, three contact losses)."""


@dataclass(frozen=True)
class Scenario:
    """A spatial-arm task: robot, surface, contact path and gains.

    Attributes:
        name: Identifier used by ``hic run``.
        description: One line for ``hic list``.
        robot: Robot name for :func:`hic.model.loading.load_robot`.
        task_axes: ``"xyz"`` (m = 3) or ``"pose"`` (m = 6).
        surface: The contact surface (also the plant's spring environment).
        make_path: The contact path, given the desired orientation (the start
            pose's, for pose tasks) or None. It must start at or after
            ``approach_start_s + approach_duration_s``.
        q_guess: Initial guess of the inverse kinematics, shape (nq,) [rad];
            it selects the arm's branch.
        approach_distance_m: The run starts this far from the path's first
            point, along −n̂ (in free space) [m].
        approach_duration_s: Time of the approach [s].
        approach_start_s: Time the approach begins [s].
        alpha: α of Eq. (10).
        damping_position: B_pd, scalar or per Σ^c row [N s/m, N m s/rad].
        stiffness: K_d, scalar or per Σ^c row [N/m, N m/rad].
        force_damping_ratio: ζ of the contact mode, which sets B_fd.
        posture: Gains of the null-space posture (m < nv).
        environment_stiffness: k_e [N/m].
        settle_s: The steady (sliding) window starts this long after the
            path starts [s]; it ends when the path ends.
        hold_s: Simulated time after the path ends [s].
        dob_mass_scale: Mass scale of the DOB case's nominal model.
        q_cutoff_hz: Q-filter −3 dB frequency [Hz].
        substeps: Plant integration steps per control period; None
            (default) for the plant integrator's (:class:`hic.Plant`: RK4 4,
            more for a stiff wall or friction; Euler 100).
        control_rate_hz: Control rate [Hz]; B_fd is designed for it.
    """

    name: str
    description: str
    robot: str
    task_axes: str
    surface: Surface
    make_path: PathFactory
    q_guess: tuple[float, ...]
    approach_distance_m: float = 0.04
    approach_duration_s: float = 1.5
    approach_start_s: float = 0.2
    alpha: float = 0.8
    damping_position: Gain = 80.0
    stiffness: Gain = 1600.0
    force_damping_ratio: float = 1.0
    posture: PostureGains = field(default_factory=PostureGains)
    environment_stiffness: float = 1.0e5
    settle_s: float = 0.3
    hold_s: float = 0.5
    dob_mass_scale: float = 0.7
    q_cutoff_hz: float = 60.0
    substeps: int | None = None
    control_rate_hz: float = 1.0 / CONTROL_PERIOD_S

    @property
    def control_period(self) -> float:
        """Control period [s]."""
        return 1.0 / self.control_rate_hz

    def __post_init__(self) -> None:
        if not isinstance(self.surface, Surface):
            raise InvalidInput("surface", "a hic.Surface", type(self.surface).__name__)
        if not callable(self.make_path):
            raise InvalidInput(
                "make_path", "a callable rotation -> Trajectory", repr(self.make_path)
            )
        axes = TaskAxes.parse(self.task_axes)
        if axes is TaskAxes.XY:
            raise InvalidInput("task_axes", "'xyz' or 'pose' (a spatial arm)", repr(self.task_axes))
        guess = np.asarray(self.q_guess, dtype=float)
        if guess.ndim != 1 or not np.isfinite(guess).all():
            raise InvalidInput("q_guess", "finite joint angles [rad]", repr(self.q_guess))
        for name in (
            "approach_distance_m",
            "approach_duration_s",
            "alpha",
            "force_damping_ratio",
            "environment_stiffness",
            "dob_mass_scale",
            "q_cutoff_hz",
            "control_rate_hz",
        ):
            check_positive(name, getattr(self, name))
        for name in ("approach_start_s", "settle_s", "hold_s"):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0.0:
                raise InvalidParameter(name, "a finite time >= 0 [s]", repr(value))
        if self.substeps is not None:
            check_count("substeps", self.substeps)
        if not isinstance(self.posture, PostureGains):
            raise InvalidInput("posture", "a hic.PostureGains", type(self.posture).__name__)


@dataclass(frozen=True)
class PreparedScenario:
    """A scenario checked against its robot and ready to run.

    Attributes:
        scenario: The scenario.
        robot: The true robot (task axes set).
        q_start: Start configuration, shape (nq,) [rad].
        trajectory: Approach, then the contact path.
        path: The contact path alone.
        gains: Target impedance, with B_fd from the damping ratio.
        normal_inertia: W_nn at the first contact point [kg], the contact
            mode's inertia 1 / (n̂ᵀ W⁻¹ n̂) (:func:`hic.control.stability.effective_normal_inertia`).
        normal_inertia_range: The smallest and largest W_nn along the path
            [kg]; B_fd is designed over this range (:mod:`hic.control.stability`).
        contact_limit: Why contact cannot be held at the control period
            (the first impact rebounds faster than the loop, or the best
            B_fd leaves the contact mode with ζ below
            :data:`MIN_DESIGN_DAMPING_RATIO`), or None. ``hic run`` refuses
            such a scenario; :func:`prepare_scenario` warns.
        damping_ratios: The worst discrete ζ of the contact mode that each
            law's designed B_fd reaches over the W_nn range (the DOB's is
            often below the requested ζ: its best, which is what it gets).
        steady_interval_s: The sliding window ``(start, end)`` [s].
        duration_s: Simulated time [s].
    """

    scenario: Scenario
    robot: RobotModel
    q_start: np.ndarray
    trajectory: Trajectory
    path: Trajectory
    gains: ImpedanceGains
    normal_inertia: float
    normal_inertia_range: tuple[float, float]
    contact_limit: str | None
    damping_ratios: dict[str, float]
    steady_interval_s: tuple[float, float]
    duration_s: float


def _path_times(path: Trajectory) -> tuple[float, float]:
    start = float(getattr(path, "start_time", 0.0))
    return start, float(getattr(path, "end_time", start))


def prepare_scenario(scenario: Scenario) -> PreparedScenario:
    """Check a scenario against its robot and build its trajectory and gains.

    Raises:
        RobotNotFound: If the robot is unknown.
        WorkspaceError: If the path misses the surface, or a path point is out
            of reach or needs a configuration outside the joint limits.
    """
    robot = load_robot(scenario.robot, scenario.task_axes)
    surface = scenario.surface
    first_path = scenario.make_path(None)
    start_time, end_time = _path_times(first_path)
    contact_point = first_path.sample(start_time).position
    normal = surface.normal(contact_point)
    approach_from = contact_point - scenario.approach_distance_m * normal
    if surface.signed_distance(approach_from) >= 0.0:
        raise WorkspaceError(
            f"start {np.round(approach_from, 4).tolist()} m",
            "inside the environment: the approach must start in free space (φ < 0)",
        )
    q_start = _reach(robot, approach_from, np.asarray(scenario.q_guess, dtype=float), "start")
    rotation = robot.frame_placement(q_start).rotation if scenario.task_axes == "pose" else None
    path = scenario.make_path(rotation)
    inertias = _check_path(robot, surface, path, q_start, start_time, end_time)
    trajectory = approach_then(
        path, approach_from, scenario.approach_duration_s, start_time=scenario.approach_start_s
    )
    q_contact = _reach(robot, contact_point, q_start, "first contact point")
    normal_inertia = effective_normal_inertia(
        robot.compute_task_dynamics(q_contact, np.zeros(robot.nv)).inertia, normal
    )
    inertia_range = (min(*inertias, normal_inertia), max(*inertias, normal_inertia))
    gains, design = _scenario_gains(scenario, inertia_range, "model_based", 1.0)
    _, dob_design = _scenario_gains(scenario, inertia_range, "dob", scenario.dob_mass_scale)
    contact_limit = scenario_contact_limit(
        scenario, inertia_range, "model_based", design
    ) or scenario_contact_limit(scenario, inertia_range, "dob", dob_design)
    if contact_limit is not None:
        warnings.warn(contact_limit, ContactStabilityWarning, stacklevel=2)
    return PreparedScenario(
        scenario=scenario,
        robot=robot,
        q_start=q_start,
        trajectory=trajectory,
        path=path,
        gains=gains,
        normal_inertia=normal_inertia,
        normal_inertia_range=inertia_range,
        contact_limit=contact_limit,
        damping_ratios={"model_based": design.damping_ratio, "dob": dob_design.damping_ratio},
        steady_interval_s=(start_time + scenario.settle_s, end_time),
        duration_s=end_time + scenario.hold_s,
    )


def scenario_contact_limit(
    scenario: Scenario,
    inertia_range: tuple[float, float],
    law: str,
    design: ForceDampingDesign,
) -> str | None:
    """Why a scenario's contact cannot be held with a law's designed B_fd, or None.

    Either the first impact is shorter than two control periods
    (:func:`hic.control.stability.describe_impact_limit`, at the smallest W_nn), or
    the best B_fd leaves the contact mode with ζ below
    :data:`MIN_DESIGN_DAMPING_RATIO`.

    Args:
        scenario: The scenario (k_e, α, control rate).
        inertia_range: The smallest and largest W_nn along the path [kg].
        law: The law the design is for (named in the message).
        design: The law's design (:func:`hic.control.stability.design_force_damping`).
    """
    limit = describe_impact_limit(
        scenario.environment_stiffness, inertia_range[0], scenario.control_period
    )
    if limit is None and design.damping_ratio < MIN_DESIGN_DAMPING_RATIO:
        limit = (
            f"the best B_fd for the {law} law, {design.damping_force:.4g} N s/m, leaves the "
            f"contact mode with ζ = {design.damping_ratio:.3g} < {MIN_DESIGN_DAMPING_RATIO} "
            f"at k_e = {scenario.environment_stiffness:g} N/m, α = {scenario.alpha:g}, "
            f"W_nn = {inertia_range[0]:.3g}–{inertia_range[1]:.3g} kg"
        )
    return limit


def _scenario_gains(
    scenario: Scenario, inertia_range: tuple[float, float], law: str, mass_scale: float
) -> tuple[ImpedanceGains, ForceDampingDesign]:
    """The scenario's gains, B_fd designed in discrete time for the law over the W_nn range.

    Raises:
        UnstableContact: If no B_fd is stable (:func:`hic.control.stability.design_force_damping`).
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)  # reported by the caller
        design = design_force_damping(
            scenario.force_damping_ratio,
            scenario.alpha,
            scenario.environment_stiffness,
            inertia_range,
            scenario.control_period,
            law=law,
            nominal_inertia_ratio=mass_scale,
            q_cutoff_hz=scenario.q_cutoff_hz,
        )
    gains = ImpedanceGains(
        alpha=scenario.alpha,
        damping_position=scenario.damping_position,
        damping_force=design.damping_force,
        stiffness=scenario.stiffness,
    )
    return gains, design


def _reach(
    robot: RobotModel,
    point: np.ndarray,
    q_guess: np.ndarray,
    what: str,
    rotation: np.ndarray | None = None,
) -> np.ndarray:
    """IK to ``point`` (and ``rotation``, for pose tasks) within the joint limits.

    Raises:
        WorkspaceError: Naming ``what``, if the IK fails or leaves the limits.
    """
    try:
        if rotation is None:
            q = solve_position_ik(robot, point, q_guess, tolerance=1e-7)
        else:
            q = solve_pose_ik(robot, point, rotation, q_guess, tolerance=1e-7)
    except OutsideJointLimits as err:
        raise WorkspaceError(
            f"{what} {np.round(point, 4).tolist()} m",
            f"reachable only outside the joint limits of {', '.join(err.joints)}",
        ) from err
    except InverseKinematicsFailed as err:
        unit = "mm" if rotation is None else "mm and mrad"
        raise WorkspaceError(
            f"{what} {np.round(point, 4).tolist()} m",
            f"out of the {robot.name}'s reach "
            f"{'' if rotation is None else 'with the desired orientation '}"
            f"(IK residual {err.residual * 1e3:.1f} {unit})",
        ) from err
    model = robot.model
    outside = (q < model.lowerPositionLimit) | (q > model.upperPositionLimit)
    if outside.any():
        joints = [str(model.names[int(index) + 1]) for index in np.flatnonzero(outside)]
        raise WorkspaceError(
            f"{what} {np.round(point, 4).tolist()} m",
            f"reachable only outside the joint limits of {', '.join(joints)}",
        )
    return q


def _check_path(
    robot: RobotModel,
    surface: Surface,
    path: Trajectory,
    q_start: np.ndarray,
    start_time: float,
    end_time: float,
) -> list[float]:
    """Every sampled path point lies on the surface and is reachable; W_nn at each."""
    q = q_start
    inertias = []
    for time in np.linspace(start_time, end_time, PATH_SAMPLES):
        sample = path.sample(float(time))
        point = sample.position
        distance = surface.signed_distance(point)
        if abs(distance) > PATH_SURFACE_TOLERANCE_M:
            raise WorkspaceError(
                f"path point at t = {time:.2f} s",
                f"{abs(distance) * 1e3:.0f} mm {'inside' if distance > 0 else 'away from'} "
                f"the surface (at most {PATH_SURFACE_TOLERANCE_M * 1e3:.0f} mm): the path "
                "does not follow the surface it is to press on",
            )
        q = _reach(robot, point, q, f"path point at t = {time:.2f} s", sample.rotation)
        dynamics = robot.compute_task_dynamics(q, np.zeros(robot.nv))
        inertias.append(effective_normal_inertia(dynamics.inertia, surface.normal(point)))
    return inertias


def scenario_cases(scenario: Scenario) -> list[Case]:
    """The two runs of a scenario: Eq. (14) on a perfect model, the DOB on a scaled one."""
    scale = scenario.dob_mass_scale
    return [
        Case(f"{scenario.name}/model-based", "model_based", 1.0, "perfect model, Eq. (14)"),
        Case(f"{scenario.name}/dob", "dob", scale, f"mass x{scale:g}, DOB Eq. (18)"),
    ]


def scenario_controller(
    prepared: PreparedScenario,
    case: Case,
    *,
    rotating_frame_terms: bool = True,
    contact_detection: ContactDetection | None = None,
    tangential_force_feedback: str = "measured",
    fast: bool = True,
) -> HybridImpedanceController:
    """The controller :func:`run_scenario` runs for ``case``: nominal model, gains, law, posture.

    The nominal model is the robot with the case's mass scale; the gains are
    the scenario's, designed for the case's law and model (B_fd in discrete
    time over the W_nn met along the path); a redundant arm gets the
    scenario's null-space posture. The keyword arguments are those of
    :func:`run_scenario`.
    """
    scenario, robot = prepared.scenario, prepared.robot
    nominal = robot if case.mass_scale == 1.0 else robot.with_mass_scale(case.mass_scale)
    posture = None
    if robot.task_dimension < robot.nv:
        posture = NullSpacePosture(nominal, prepared.q_start, scenario.posture)
    gains = prepared.gains
    if case.law != "model_based" or case.mass_scale != 1.0:
        gains, _ = _scenario_gains(
            scenario, prepared.normal_inertia_range, case.law, case.mass_scale
        )
    return HybridImpedanceController(
        nominal,
        scenario.surface,
        gains,
        make_law(case.law, ObserverParams(cutoff_hz=scenario.q_cutoff_hz)),
        control_period=scenario.control_period,
        posture=posture,
        rotating_frame_terms=rotating_frame_terms,
        contact_detection=contact_detection,
        tangential_force_feedback=tangential_force_feedback,
        fast=fast,
    )


def run_scenario(
    prepared: PreparedScenario,
    case: Case,
    *,
    rotating_frame_terms: bool = True,
    substeps: int | None = None,
    integrator: str = "rk4",
    duration_s: float | None = None,
    on_tick: TickCallback | None = None,
    sensor_faults: SensorFaults | None = None,
    contact_detection: ContactDetection | None = None,
    plant: str = "hic",
    friction: float = 0.0,
    friction_slope: float = DEFAULT_FRICTION_SLOPE,
    tangential_force_feedback: str = "measured",
    fast: bool = True,
) -> CaseResult:
    """Simulate one case of a prepared scenario.

    Args:
        prepared: From :func:`prepare_scenario`.
        case: Law and nominal mass scale.
        rotating_frame_terms: Include the Ṙ terms (see :mod:`hic.control.controller`).
        substeps: Plant substeps per control period; the scenario's if None
            (by default the integrator's, :class:`hic.Plant`).
        integrator: hic's plant integrator, ``"rk4"`` (default) or ``"euler"``.
        duration_s: Simulated time [s]; the scenario's if None.
        on_tick: Per-tick callback of :func:`hic.sim.loop.simulate`.
        sensor_faults: Faults of the simulated sensors; ideal if None.
        contact_detection: The controller's contact detection; hic's
            robust default if None.
        plant: The simulated plant, ``"hic"`` or ``"mujoco"``
            (:func:`hic.sim.factory.make_plant`).
        friction: Coulomb coefficient μ of the surface, for both plants
            (:class:`~hic.sim.environment.SpringEnvironment`); 0 is frictionless.
        friction_slope: Slope c of hic's regularised Coulomb law [N s/m].
        tangential_force_feedback: ``"measured"`` (the paper) or
            ``"normal_only"`` (:class:`~hic.control.controller.HybridImpedanceController`).
        fast: Run the controller through the compiled step
            (``HybridImpedanceController(fast=True)``, the default) or,
            False, through the readable reference step; the same torques
            to 1e-12.

    Returns:
        The case, its metrics (steady force error over the sliding window)
        and its log.
    """
    scenario = prepared.scenario
    robot = prepared.robot
    controller = scenario_controller(
        prepared,
        case,
        rotating_frame_terms=rotating_frame_terms,
        contact_detection=contact_detection,
        tangential_force_feedback=tangential_force_feedback,
        fast=fast,
    )
    simulated = make_plant(
        plant,
        robot,
        SpringEnvironment(
            scenario.surface,
            scenario.environment_stiffness,
            friction=friction,
            friction_slope=friction_slope,
        ),
        prepared.q_start,
        control_period=controller.control_period,
        substeps=scenario.substeps if substeps is None else substeps,
        integrator=integrator,
    )
    duration = prepared.duration_s if duration_s is None else duration_s
    sensor = FaultySensor(sensor_faults or SensorFaults(), 3, controller.control_period)
    log = simulate(controller, simulated, prepared.trajectory, duration, sensor, on_tick=on_tick)
    start, end = prepared.steady_interval_s
    interval = (start, min(end, float(log.time[-1])))
    metrics = compute_metrics(
        log, steady_interval_s=interval if interval[0] < interval[1] else None
    )
    return CaseResult(case=case, metrics=metrics, log=log)


# --------------------------------------------------------------------------- the scenarios

_UR5_GUESS = (0.0, -1.4, 1.6, -1.8, -1.57, 0.0)
_PANDA_READY = (0.0, -0.785398, 0.0, -2.35619, 0.0, 1.5707, 0.785398)


def _tilted_plane(point: tuple[float, float, float], tilt_deg: float) -> Plane:
    """A plane through ``point`` whose inward normal is −z tilted by ``tilt_deg`` about x."""
    tilt = math.radians(tilt_deg)
    normal = np.array([0.0, math.sin(tilt), -math.cos(tilt)])
    return Plane(normal, -float(normal @ np.asarray(point)))


def _line_on_plane(
    plane: Plane,
    start: tuple[float, float, float],
    end: tuple[float, float, float],
    depth: float,
    duration: float,
    start_time: float,
    force_normal: float,
) -> PathFactory:
    """A line between two points projected onto the plane and pushed ``depth`` into it."""
    normal = plane.normal(np.zeros(3))

    def project(point: tuple[float, float, float]) -> np.ndarray:
        p = np.asarray(point, dtype=float)
        return p - plane.signed_distance(p) * normal + depth * normal

    def make(rotation: np.ndarray | None) -> Trajectory:
        return LineTrajectory(
            project(start),
            project(end),
            duration,
            start_time=start_time,
            force_normal=force_normal,
            rotation=rotation,
        )

    return make


_UR5_PLANE = _tilted_plane((0.45, 0.15, 0.25), 15.0)
_PANDA_PLANE = _tilted_plane((0.45, 0.0, 0.25), -15.0)
_PANDA_SPHERE = Sphere((0.45, 0.0, 0.20), 0.15)
_PANDA_CYLINDER = Cylinder((0.45, 0.0, 0.12), (1.0, 0.0, 0.0), 0.15)


def _sphere_circle(rotation: np.ndarray | None) -> Trajectory:
    return CircleTrajectory.on_sphere(
        _PANDA_SPHERE.center,
        _PANDA_SPHERE.radius,
        math.radians(40.0),
        4.0,
        depth=0.003,
        start_angle=math.pi,
        start_time=1.7,
        force_normal=20.0,
        rotation=rotation,
    )


CYLINDER_ARC_DURATION_S = 5.5
"""Travel time of the cylinder arc [s] (peak speed 52 mm/s).

Under friction the arm sticks at the start until the path has run
α μλ / K_d ahead (5 mm at μ = 0.5), then breaks away and catches up with
the path at a tangential acceleration of about B_pd Δv / W_tt, Δv being the
path's speed at breakaway. With M_d = W_c the normal row of Eq. (10)
carries W_nt ë_t, so λ moves by about −W_nt ë_t / α. Where this arc starts
the Panda's |W_nt| / W_tt is 0.8 (2.25 kg / 2.84 kg; 0.15–0.22 on the other
Panda scenarios), and the quintic start of a 3 s arc reaches 27 mm/s at
breakaway: λ rose by 0.6 N. Δv falls as 1/duration: 5.5 s brings it
under 0.4 N for μ ≤ 0.5 (docs/friction_notes.md)."""


def _cylinder_arc(rotation: np.ndarray | None) -> Trajectory:
    # An arc over the top of a cylinder lying along x, from 30° on one side of
    # the top to 30° on the other, in the y-z plane.
    return CircleTrajectory(
        _PANDA_CYLINDER.point,
        _PANDA_CYLINDER.axis,
        _PANDA_CYLINDER.radius - 0.003,
        CYLINDER_ARC_DURATION_S,
        reference_direction=(0.0, 0.0, 1.0),
        start_angle=math.radians(30.0),
        turns=-60.0 / 360.0,
        start_time=1.7,
        force_normal=20.0,
        rotation=rotation,
    )


SCENARIOS: dict[str, Scenario] = {
    scenario.name: scenario
    for scenario in (
        Scenario(
            name="ur5_tilted_plane",
            description="UR5, full pose (m = 6): a 20 cm line on a plane tilted 15°, 20 N",
            robot="ur5",
            task_axes="pose",
            surface=_UR5_PLANE,
            make_path=_line_on_plane(
                _UR5_PLANE, (0.40, 0.05, 0.25), (0.50, 0.25, 0.25), 0.003, 2.5, 1.7, 20.0
            ),
            q_guess=_UR5_GUESS,
            damping_position=(80.0, 80.0, 80.0, 0.5, 0.5, 0.5),
            stiffness=(1600.0, 1600.0, 1600.0, 5.0, 5.0, 5.0),
        ),
        Scenario(
            name="panda_tilted_plane",
            description="Panda, full pose (m = 6, 1 redundant joint): a 20 cm line on a "
            "plane tilted 15°, 20 N",
            robot="panda",
            task_axes="pose",
            surface=_PANDA_PLANE,
            make_path=_line_on_plane(
                _PANDA_PLANE, (0.40, -0.10, 0.25), (0.50, 0.10, 0.25), 0.003, 2.5, 1.7, 20.0
            ),
            q_guess=_PANDA_READY,
            damping_position=(80.0, 80.0, 80.0, 0.5, 0.5, 0.5),
            stiffness=(1600.0, 1600.0, 1600.0, 5.0, 5.0, 5.0),
        ),
        Scenario(
            name="panda_sphere_circle",
            description="Panda, position (m = 3, 4 redundant joints): a circle on a "
            "15 cm sphere at up to 0.3 m/s, 20 N",
            robot="panda",
            task_axes="xyz",
            surface=_PANDA_SPHERE,
            make_path=_sphere_circle,
            q_guess=_PANDA_READY,
            # W_nn falls from 2.4 to 1.2 kg along the circle: ζ = 1 is out of
            # reach at 500 Hz over that range (hic.control.stability), 0.8 is not.
            force_damping_ratio=0.8,
        ),
        Scenario(
            name="panda_cylinder_arc",
            description="Panda, position (m = 3): a 60° arc over a 15 cm cylinder lying "
            "along x, 20 N",
            robot="panda",
            task_axes="xyz",
            surface=_PANDA_CYLINDER,
            make_path=_cylinder_arc,
            q_guess=_PANDA_READY,
        ),
    )
}
"""The scenarios of ``hic run``, by name."""


def get_scenario(name: str) -> Scenario:
    """The scenario called ``name``.

    Raises:
        ScenarioNotFound: If there is none (the message lists the scenarios).
    """
    if not isinstance(name, str):
        raise InvalidInput("name", "a scenario name (str)", repr(name))
    if name not in SCENARIOS:
        raise ScenarioNotFound(name, sorted(SCENARIOS))
    return SCENARIOS[name]


__all__ = [
    "SCENARIOS",
    "PreparedScenario",
    "Scenario",
    "get_scenario",
    "prepare_scenario",
    "run_scenario",
    "scenario_cases",
    "scenario_contact_limit",
    "scenario_controller",
]
