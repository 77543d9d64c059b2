"""Running a prepared scenario: its two cases, their controllers and the simulation."""

from __future__ import annotations

from typing import Any

from hic.apps.scenarios.design import _scenario_gains
from hic.apps.scenarios.preparation import PreparedScenario
from hic.apps.scenarios.scenario import Scenario
from hic.apps.study_cases import Case, CaseResult
from hic.apps.surface_error import RoughSurface, SurfaceError
from hic.control.contact import ContactDetection
from hic.control.controller import HybridImpedanceController
from hic.control.gains import ObserverParams
from hic.control.laws import make_law
from hic.control.posture import NullSpacePosture
from hic.logs.metrics import compute_metrics
from hic.model.surfaces import Surface
from hic.sim.environment import DEFAULT_FRICTION_SLOPE, SpringEnvironment
from hic.sim.factory import make_plant
from hic.sim.loop import TickCallback, simulate
from hic.sim.sensing import FaultySensor, SensorFaults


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
    backend: str = "auto",
    controller_surface: Surface | None = None,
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
        scenario.surface if controller_surface is None else controller_surface,
        gains,
        make_law(case.law, ObserverParams(cutoff_hz=scenario.q_cutoff_hz)),
        control_period=scenario.control_period,
        posture=posture,
        rotating_frame_terms=rotating_frame_terms,
        contact_detection=contact_detection,
        tangential_force_feedback=tangential_force_feedback,
        backend=backend,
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
    backend: str = "auto",
    controller_surface: Surface | None = None,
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
        backend: The controller's step: ``"auto"`` (the compiled one where
            it runs, the default), ``"native"`` or ``"python"`` (the readable
            reference; the same torques to 1e-12), as
            :class:`~hic.control.controller.HybridImpedanceController`.
        controller_surface: What the controller is told of the surface (a
            prior, an :class:`~hic.model.estimated_surface.EstimatedSurface`;
            :func:`scenario_rough_surface`); None: the scenario's, known. The
            plant keeps the scenario's.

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
        backend=backend,
        controller_surface=controller_surface,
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


def scenario_rough_surface(prepared: PreparedScenario, error: SurfaceError) -> RoughSurface:
    """The prior that ``error`` makes of the scenario's surface, pivoting on its path."""
    k = prepared.robot.task_axes.translation_dimension
    return RoughSurface.of(prepared.scenario.surface, prepared.path, error, k)


def rough_surface_settings(
    prepared: PreparedScenario,
    error: SurfaceError,
    mode: str,
    faults: SensorFaults,
    contact_detection: ContactDetection | None = None,
) -> dict[str, Any]:
    """The :func:`run_scenario` keywords of a run whose controller has a wrong prior.

    ``controller_surface``: what ``mode`` makes of the prior of ``error``
    (:meth:`~hic.apps.surface_error.RoughSurface.controller_surface`);
    ``contact_detection``: the one given, or, when the controller does not
    know the surface and the sensor is noisy, one told the noise (the band
    may cover where the tare would run). Empty for ``mode="true"``.
    """
    if mode == "true":
        return {} if contact_detection is None else {"contact_detection": contact_detection}
    settings: dict[str, Any] = {
        "controller_surface": scenario_rough_surface(prepared, error).controller_surface(mode)
    }
    if contact_detection is None and faults.force_noise > 0.0:
        contact_detection = ContactDetection(noise_std=faults.force_noise)
    if contact_detection is not None:
        settings["contact_detection"] = contact_detection
    return settings


__all__ = [
    "rough_surface_settings",
    "run_scenario",
    "scenario_cases",
    "scenario_controller",
    "scenario_rough_surface",
]
