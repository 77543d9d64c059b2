"""``hic paper``: the paper's 2-link study (Section 4) from the command line."""

from __future__ import annotations

import argparse

import numpy as np

from hic._validation import check_force, check_positive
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
    PAPER_FLAGS,
    _blame,
    _check_substeps,
    _count_ticks,
    _substeps_estimate,
    flag_names,
)
from hic.apps.cli.outputs import check_outputs, report_results
from hic.apps.cli.views import RunViews
from hic.apps.study import ELBOW_GUESSES, Case, StudyConfig, paper_cases, run_case, single_case
from hic.control.contact import ContactDetection
from hic.control.laws import LAW_NAMES
from hic.exceptions import InvalidGains, InvalidParameter, InverseKinematicsFailed, UnstableContact
from hic.sim.loop import check_run_size, log_bytes_per_tick
from hic.sim.plant import DEFAULT_SUBSTEPS, resource_limits
from hic.sim.sensing import SensorFaults


def _add_paper_arguments(parser: argparse.ArgumentParser) -> None:
    defaults = StudyConfig()
    add = parser.add_argument
    add(
        "--law",
        choices=LAW_NAMES,
        default=None,
        help="run one case with this law; without it, the paper's three cases",
    )
    add("--alpha", type=float, default=defaults.alpha, help="α of Eq. (10) (default: %(default)s)")
    add(
        "--damping-position",
        type=float,
        default=defaults.damping_position,
        help="B_pd [N s/m] (default: %(default)s)",
    )
    add(
        "--damping-force",
        type=float,
        default=defaults.damping_force,
        help="B_fd [N s/m] (default: %(default)s)",
    )
    add(
        "--impedance-stiffness",
        type=float,
        default=defaults.impedance_stiffness,
        help="K_d [N/m] (default: %(default)s)",
    )
    add(
        "--mass-scale",
        type=float,
        default=None,
        help="nominal-model masses and inertias as a multiple of the true ones "
        "(default: 0.5 for the model-error cases, 1.0 with --law)",
    )
    _add_environment_stiffness(parser, defaults.environment_stiffness)
    add(
        "--elbow",
        choices=sorted(ELBOW_GUESSES),
        default="down",
        help="the arm's branch at the start: the elbow below the shoulder (the paper's "
        "figure) or above it (default: %(default)s)",
    )
    add(
        "--damping-ratio",
        type=float,
        default=None,
        metavar="ZETA",
        help="design B_fd per case in discrete time for this damping ratio of the contact "
        "mode (hic.force_damping_for_ratio) instead of --damping-force",
    )
    _add_allow_unstable(parser)
    _add_no_resource_limits(parser)
    add(
        "--force-desired",
        type=float,
        default=defaults.force_desired,
        help="λ_d [N] (default: %(default)s)",
    )
    add(
        "--control-rate",
        type=float,
        default=defaults.control_rate_hz,
        help="control rate [Hz] (default: %(default)s)",
    )
    add(
        "--substeps",
        type=int,
        default=None,
        help=f"plant integration steps per control period (default: {_SUBSTEPS_DEFAULT})",
    )
    add(
        "--q-cutoff",
        type=float,
        default=defaults.q_cutoff_hz,
        help="Q-filter −3 dB frequency, Eq. (19) [Hz] (default: %(default)s)",
    )
    add(
        "--start",
        type=float,
        nargs=2,
        metavar=("X", "Y"),
        default=defaults.start,
        help="start of the straight path [m] (default: %(default)s)",
    )
    add(
        "--end",
        type=float,
        nargs=2,
        metavar=("X", "Y"),
        default=defaults.end,
        help="end of the straight path, past the surface [m] (default: %(default)s)",
    )
    add(
        "--move-start",
        type=float,
        default=defaults.move_start_s,
        help="time the motion starts [s] (default: %(default)s)",
    )
    add(
        "--move-duration",
        type=float,
        default=defaults.move_duration_s,
        help="travel time along the path [s] (default: %(default)s)",
    )
    add(
        "--duration",
        type=float,
        default=defaults.duration_s,
        help="simulated time [s] (default: %(default)s)",
    )
    add_sensor_arguments(parser)
    add_surface_arguments(parser)
    add_output_arguments(parser)


def _check_paper_size(args: argparse.Namespace, config: StudyConfig, case_count: int) -> None:
    """Refuse, before any work, a study too large for the resource limits."""
    ticks = _count_ticks(config.duration_s, config.control_period, ", 1 / --control-rate")
    if args.no_resource_limits:
        return
    per_tick = _substeps_estimate(config.substeps, config.integrator)
    _check_substeps("--substeps", per_tick)
    defaults = StudyConfig()
    rate = config.control_rate_hz / defaults.control_rate_hz
    duration = config.duration_s / defaults.duration_s
    substeps = per_tick / DEFAULT_SUBSTEPS[config.integrator]
    check_run_size(
        _blame({"--duration": duration, "--control-rate": rate, "--substeps": substeps}),
        ticks * case_count,
        per_tick,
        log_bytes_per_tick(2, 2, 2, 2),
        memory_argument=_blame({"--duration": duration, "--control-rate": rate}),
        override="--no-resource-limits",
        detail=f"{case_count} runs × {config.duration_s:g} s at {config.control_rate_hz:g} Hz",
    )


def _check_paper_path(config: StudyConfig) -> None:
    """``--start`` in free space and reachable within the joint limits, ``--end`` reachable."""
    from hic.apps.study import PAPER_SURFACE
    from hic.model.inverse_kinematics import solve_position_ik
    from hic.model.loading import load_robot

    start = [float(x) for x in config.start]
    distance = PAPER_SURFACE.signed_distance(np.array([*start, 0.0]))
    if distance >= 0.0:
        raise InvalidParameter(
            "--start",
            "a start in free space, off the surface 5x + y - 2 = 0 (φ < 0)",
            f"{start}, {distance * 1e3:.4g} mm inside it",
        )
    robot = load_robot("planar_2link")
    try:
        q_start = solve_position_ik(robot, config.start, config.elbow_guess)
    except InverseKinematicsFailed as err:
        raise InvalidParameter(
            "--start", "a point the 2-link arm reaches within its joint limits", f"{start}: {err}"
        ) from err
    try:
        solve_position_ik(robot, config.end, q_start)
    except InverseKinematicsFailed as err:
        end = [float(x) for x in config.end]
        raise InvalidParameter(
            "--end", "a point the 2-link arm reaches within its joint limits", f"{end}: {err}"
        ) from err


def _paper_config(
    args: argparse.Namespace, faults: SensorFaults, detection: ContactDetection | None
) -> tuple[StudyConfig, list[Case]]:
    """The study and its cases from the flags, every value checked (call in ``flag_names``)."""
    check_force("--force-desired", args.force_desired)
    check_positive("--environment-stiffness", args.stiffness)
    surface_error, surface_mode = surface_settings(args)
    config = StudyConfig(
        alpha=args.alpha,
        damping_position=args.damping_position,
        damping_force=args.damping_force,
        impedance_stiffness=args.impedance_stiffness,
        environment_stiffness=args.stiffness,
        force_desired=args.force_desired,
        control_rate_hz=args.control_rate,
        substeps=args.substeps,
        q_cutoff_hz=args.q_cutoff,
        mass_scale=0.5 if args.mass_scale is None else args.mass_scale,
        start=tuple(args.start),
        end=tuple(args.end),
        move_start_s=args.move_start,
        move_duration_s=args.move_duration,
        duration_s=args.duration,
        sensor_faults=faults,
        contact_detection=detection,
        damping_ratio=args.damping_ratio,
        elbow_guess=ELBOW_GUESSES[args.elbow],
        plant=args.plant,
        integrator=args.integrator,
        friction=args.friction,
        friction_slope=args.friction_slope,
        tangential_force_feedback=args.tangential_feedback,
        surface_tilt_deg=0.0 if surface_error is None else surface_error.tilt_deg,
        surface_offset_mm=0.0 if surface_error is None else surface_error.offset_m * 1e3,
        surface_mode=surface_mode,
    )
    nyquist = 0.5 * config.control_rate_hz
    if config.q_cutoff_hz >= nyquist:
        raise InvalidGains(
            "--q-cutoff",
            f"a Q-filter cut-off below the Nyquist frequency {nyquist:g} Hz of --control-rate "
            f"{config.control_rate_hz:g} Hz",
            f"{config.q_cutoff_hz:g} Hz",
        )
    config.trajectory()  # λ_d, the path and its timing, as the runs will build them
    if args.law is None:
        cases = paper_cases(config.mass_scale)
    else:
        cases = [single_case(args.law, 1.0 if args.mass_scale is None else args.mass_scale)]
    return config, cases


def run_paper(args: argparse.Namespace) -> int:
    """``hic paper``: check every flag and output, run the study, print the table, write files."""
    from hic.apps.study import PAPER_SURFACE
    from hic.model.loading import load_robot

    with flag_names(PAPER_FLAGS):
        faults, detection = sensor_settings(args, PAPER_SURFACE.normal(np.zeros(3)), 2)
        config, cases = _paper_config(args, faults, detection)
        check_outputs(args, [case.name for case in cases], config.duration_s)
        _check_paper_size(args, config, len(cases))
        _check_paper_path(config)
        _check_paper_contact(config, cases, args.allow_unstable)
        robot = load_robot("planar_2link")
        trajectory = config.trajectory()
        with (
            resource_limits(not args.no_resource_limits),
            RunViews(args, robot, PAPER_SURFACE, len(cases)) as views,
        ):
            results = [
                views.finish(
                    run_case(
                        config,
                        case,
                        on_tick=views.start(case.name, trajectory, config.duration_s),
                        backend=backend_argument(args),
                    )
                )
                for case in cases
            ]
            report_results(
                args,
                results,
                robot.effort_limit.tolist(),
                {"sensor": _sensor_summary(faults, detection)},
            )
    return 0


def _check_paper_contact(config: StudyConfig, cases: list[Case], allow_unstable: bool) -> None:
    """Refuse, before any run, a case whose contact hic.control.stability predicts unstable."""
    from hic.apps.study import case_gains, check_case_contact, first_contact_inertia
    from hic.control.stability import describe_impact_limit

    inertia = first_contact_inertia(config)
    impact = describe_impact_limit(config.environment_stiffness, inertia, config.control_period)
    if impact is not None and not allow_unstable:
        raise UnstableContact(
            "--environment-stiffness",
            f"a first impact the loop can catch: {impact}; use a faster --control-rate "
            "or --allow-unstable to run anyway",
            f"k_e = {config.environment_stiffness:g} N/m",
        )
    for case in cases:
        try:
            message = check_case_contact(config, case, inertia)
        except UnstableContact as err:  # --damping-ratio: no stable B_fd exists
            raise UnstableContact("--damping-ratio", err.expected, err.got) from err
        if message is None:
            continue
        if allow_unstable:
            print(f"hic: warning: {case.name}: {message} (running anyway: --allow-unstable)")
            continue
        damping = float(np.max(case_gains(config, case, inertia).damping_force))
        raise UnstableContact(
            "--damping-force" if config.damping_ratio is None else "--damping-ratio",
            f"gains that hold contact: {message}; choose a stable --damping-force, "
            "--damping-ratio 1 to design it, or --allow-unstable to run anyway",
            f"B_fd = {damping:.4g} N s/m for {case.name} at W_nn = {inertia:.3g} kg",
        )
