"""``hic run <scenario>`` (a spatial-arm scenario with both laws) and ``hic list``."""

from __future__ import annotations

import argparse
import warnings
from typing import TYPE_CHECKING, Any

import numpy as np

from hic._validation import check_count, check_positive
from hic.apps.cli.arguments import (
    _SUBSTEPS_DEFAULT,
    _add_allow_unstable,
    _add_environment_stiffness,
    _add_no_resource_limits,
    _sensor_summary,
    add_output_arguments,
    add_sensor_arguments,
    add_surface_arguments,
    backend_argument,
    sensor_settings,
    surface_settings,
)
from hic.apps.cli.checks import (
    RUN_FLAGS,
    _blame,
    _check_substeps,
    _count_ticks,
    _substeps_estimate,
    flag_names,
)
from hic.apps.cli.outputs import check_outputs, report_results
from hic.apps.cli.views import RunViews
from hic.apps.study import Case
from hic.control.laws import LAW_NAMES
from hic.exceptions import ContactStabilityWarning, UnstableContact
from hic.model.robot import RobotModel
from hic.sim.factory import MUJOCO_SUBSTEPS
from hic.sim.loop import check_run_size, log_bytes_per_tick
from hic.sim.plant import resource_limits

if TYPE_CHECKING:
    from hic.apps.scenarios import PreparedScenario, Scenario


def _add_run_arguments(parser: argparse.ArgumentParser) -> None:
    add = parser.add_argument
    add("scenario", help="scenario name (see 'hic list')")
    add(
        "--law",
        choices=LAW_NAMES,
        default=None,
        help="run one case with this law; without it, both (model-based on a perfect "
        "model, DOB on the scenario's scaled model)",
    )
    add(
        "--mass-scale",
        type=float,
        default=None,
        help="nominal-model masses as a multiple of the true ones (default: 1.0 for "
        "model_based, the scenario's 0.7 for dob)",
    )
    add(
        "--no-rotating-frame-terms",
        action="store_true",
        help="drop the Ṙ terms of the rotating constraint frame (the paper's equations "
        "as printed) to see what they do",
    )
    add("--duration", type=float, default=None, help="simulated time [s] (default: the scenario's)")
    add(
        "--substeps",
        type=int,
        default=None,
        help=f"plant integration steps per control period (default: {_SUBSTEPS_DEFAULT})",
    )
    _add_environment_stiffness(parser, None)
    add("--alpha", type=float, default=None, help="α of Eq. (10) (default: the scenario's)")
    _add_allow_unstable(parser)
    _add_no_resource_limits(parser)
    add_sensor_arguments(parser)
    add_surface_arguments(parser)
    add_output_arguments(parser)


def run_scenario_command(args: argparse.Namespace) -> int:
    """``hic run``: check every flag and output, prepare the scenario, run its cases, report."""
    with flag_names(RUN_FLAGS):
        return _run_scenario(args)


def _scenario_runs(args: argparse.Namespace, scenario: Scenario) -> list[Case]:
    """The cases ``--law`` and ``--mass-scale`` ask for."""
    from hic.apps.scenarios import scenario_cases

    cases = scenario_cases(scenario)
    if args.law is not None:
        default = cases[0] if args.law == "model_based" else cases[1]
        scale = default.mass_scale if args.mass_scale is None else args.mass_scale
        return [Case(f"{scenario.name}/{args.law}-mass-{scale:g}", args.law, scale)]
    if args.mass_scale is not None:
        return [
            cases[0],
            Case(cases[1].name, "dob", args.mass_scale, f"mass x{args.mass_scale:g}"),
        ]
    return cases


def _check_scenario_size(
    args: argparse.Namespace,
    scenario: Scenario,
    duration: float,
    default_duration: float,
    case_count: int,
    robot: RobotModel | None,
) -> None:
    """Refuse a run too large for the resource limits (the log's size once ``robot`` is known)."""
    ticks = _count_ticks(duration, scenario.control_period, ", the scenario's control period")
    if args.no_resource_limits:
        return
    default_substeps = _substeps_estimate(scenario.substeps, args.integrator)
    substeps = default_substeps if args.substeps is None else args.substeps
    _check_substeps("--substeps", substeps)
    factors = {
        "--duration": duration / default_duration,
        "--substeps": substeps / default_substeps,
    }
    bytes_per_tick = 0
    if robot is not None:
        bytes_per_tick = log_bytes_per_tick(
            robot.nq, robot.nv, robot.task_axes.translation_dimension, robot.task_dimension
        )
    check_run_size(
        _blame(factors),
        ticks * case_count,
        substeps,
        bytes_per_tick,
        memory_argument="--duration",
        override="--no-resource-limits",
        detail=f"{case_count} runs × {duration:g} s at {scenario.control_rate_hz:g} Hz",
    )


def _run_scenario(args: argparse.Namespace) -> int:
    import dataclasses

    from hic.apps.scenarios import (
        get_scenario,
        prepare_scenario,
        rough_surface_settings,
        run_scenario,
    )

    scenario = get_scenario(args.scenario)
    if args.stiffness is not None:
        check_positive("--environment-stiffness", args.stiffness)
        scenario = dataclasses.replace(scenario, environment_stiffness=args.stiffness)
    if args.alpha is not None:
        scenario = dataclasses.replace(scenario, alpha=args.alpha)
    if args.substeps is not None:
        check_count("--substeps", args.substeps)
    if args.duration is not None:
        check_positive("--duration", args.duration)
    sensor_settings(args, np.array([0.0, 0.0, 1.0]), 3)  # the flags' values, before any work
    surface_settings(args)
    cases = _scenario_runs(args, scenario)
    path = scenario.make_path(None)  # no IK: its timing gives the default duration
    default_duration = float(getattr(path, "end_time", 0.0)) + scenario.hold_s
    duration = default_duration if args.duration is None else args.duration
    check_outputs(args, [case.name for case in cases], duration)
    # The plant's work now; the log's size once the robot is loaded.
    _check_scenario_size(args, scenario, duration, default_duration, len(cases), None)
    # Reports an unreachable task, and gains that cannot hold contact, before any run.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        prepared = prepare_scenario(scenario)
    duration = prepared.duration_s if args.duration is None else args.duration
    _check_scenario_size(args, scenario, duration, prepared.duration_s, len(cases), prepared.robot)
    if prepared.contact_limit is not None:
        if not args.allow_unstable:
            raise UnstableContact(
                "--environment-stiffness" if args.stiffness is not None else "scenario",
                f"a contact the gains can hold: {prepared.contact_limit}; "
                "or --allow-unstable to run anyway",
                f"k_e = {scenario.environment_stiffness:g} N/m, α = {scenario.alpha:g}",
            )
        print(f"hic: warning: {prepared.contact_limit} (running anyway: --allow-unstable)")
    first_point = prepared.path.sample(prepared.steady_interval_s[0]).position
    faults, detection = sensor_settings(args, scenario.surface.normal(first_point), 3)
    surface_error, surface_mode = surface_settings(args)
    rough: dict[str, Any] = {"contact_detection": detection}
    if surface_error is not None:
        rough = rough_surface_settings(prepared, surface_error, surface_mode, faults, detection)
        print(f"the controller's surface: {rough.get('controller_surface', scenario.surface)!r}")
        detection = rough.get("contact_detection")
    rotating = not args.no_rotating_frame_terms
    if not rotating:
        print("rotating-frame (Ṙ) terms off")
    with (
        resource_limits(not args.no_resource_limits),
        RunViews(args, prepared.robot, scenario.surface, len(cases)) as views,
    ):
        results = [
            views.finish(
                run_scenario(
                    prepared,
                    case,
                    rotating_frame_terms=rotating,
                    substeps=args.substeps,
                    integrator=args.integrator,
                    duration_s=duration,
                    on_tick=views.start(case.name, prepared.trajectory, duration),
                    sensor_faults=faults,
                    plant=args.plant,
                    friction=args.friction,
                    friction_slope=args.friction_slope,
                    tangential_force_feedback=args.tangential_feedback,
                    backend=backend_argument(args),
                    **rough,
                )
            )
            for case in cases
        ]
        start, end = prepared.steady_interval_s
        end = min(end, duration)
        if start < end:
            print(f"steady force error: over the sliding window {start:.2f}-{end:.2f} s")
        else:
            print("steady force error: over the last 0.5 s (the run ends before the window)")
        settings = {
            "scenario": scenario.name,
            "rotating_frame_terms": rotating,
            "integrator": args.integrator,
            "substeps": _scenario_substeps(args, prepared, scenario),
            "duration_s": duration,
            "steady_interval_s": [start, end] if start < end else None,
            "sensor": _sensor_summary(faults, detection),
            "damping_ratios": prepared.damping_ratios,
        }
        if surface_error is not None:
            settings["surface_error"] = {
                "tilt_deg": surface_error.tilt_deg,
                "offset_mm": surface_error.offset_m * 1e3,
                "mode": surface_mode,
            }
        report_results(args, results, prepared.robot.effort_limit.tolist(), settings)
    return 0


def _scenario_substeps(
    args: argparse.Namespace, prepared: PreparedScenario, scenario: Scenario
) -> int:
    """The plant substeps per control period the scenario's runs used."""
    if args.substeps is not None:
        return int(args.substeps)
    if scenario.substeps is not None:
        return int(scenario.substeps)
    if args.plant != "hic":
        return MUJOCO_SUBSTEPS
    from hic.sim.environment import SpringEnvironment
    from hic.sim.plant import default_substeps

    environment = SpringEnvironment(
        scenario.surface,
        scenario.environment_stiffness,
        friction=args.friction,
        friction_slope=args.friction_slope,
    )
    return default_substeps(
        prepared.robot,
        environment,
        prepared.q_start,
        control_period=scenario.control_period,
        integrator=args.integrator,
    )


def list_scenarios() -> int:
    """``hic list``: one line per scenario."""
    from hic.apps.scenarios import SCENARIOS

    width = max(len(name) for name in SCENARIOS)
    for name, scenario in SCENARIOS.items():
        print(f"{name:<{width}}  {scenario.description}")
    return 0
