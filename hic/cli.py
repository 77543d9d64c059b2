"""The ``hic`` command line.

* ``hic paper`` reproduces the paper's 2-link study (Section 4);
* ``hic run <scenario>`` runs a spatial-arm scenario with both laws;
* ``hic list`` lists the scenarios.

Every run command takes ``--json FILE``, ``--plot FILE``, ``--meshcat``
(live view in the browser; the URL is printed) and ``--html FILE`` (a
self-contained recording of each run).
"""

from __future__ import annotations

import argparse
import json
import sys
import warnings
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hic import __version__
from hic.contact import ContactDetection
from hic.exceptions import ContactStabilityWarning, HicError, InvalidParameter, UnstableContact
from hic.laws import LAW_NAMES
from hic.robot import RobotModel
from hic.sensing import SensorFaults, bias_along
from hic.simulation import SimulationLog, TickCallback
from hic.study import (
    Case,
    CaseResult,
    StudyConfig,
    format_table,
    paper_cases,
    run_case,
    single_case,
)
from hic.surfaces import Surface
from hic.trajectory import Trajectory

if TYPE_CHECKING:
    from hic.visualization import Viewer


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
        "--damping-ratio",
        type=float,
        default=None,
        metavar="ZETA",
        help="design B_fd per case in discrete time for this damping ratio of the contact "
        "mode (hic.force_damping_for_ratio) instead of --damping-force",
    )
    _add_allow_unstable(parser)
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
        default=defaults.substeps,
        help="plant integration steps per control period (default: %(default)s)",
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
    add_output_arguments(parser)


class _DeprecatedAlias(argparse.Action):
    """Store the value and warn that ``--stiffness`` is now ``--environment-stiffness``."""

    def __call__(
        self,
        parser: argparse.ArgumentParser,
        namespace: argparse.Namespace,
        values: object,
        option_string: str | None = None,
    ) -> None:
        if option_string == "--stiffness":
            print(
                "hic: warning: --stiffness is deprecated (it is the wall's k_e, not the "
                "impedance K_d): use --environment-stiffness",
                file=sys.stderr,
            )
        setattr(namespace, self.dest, values)


def _add_environment_stiffness(parser: argparse.ArgumentParser, default: float | None) -> None:
    shown = "the scenario's" if default is None else f"{default:g} = 100 N/mm"
    parser.add_argument(
        "--environment-stiffness",
        "--stiffness",
        dest="stiffness",
        type=float,
        default=default,
        action=_DeprecatedAlias,
        metavar="K_E",
        help=f"the wall's stiffness k_e [N/m] (default: {shown}); --stiffness is a "
        "deprecated alias",
    )


def _add_allow_unstable(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--allow-unstable",
        action="store_true",
        help="run even when hic.stability predicts an unstable contact for these gains "
        "(the run is refused otherwise)",
    )


def add_sensor_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the sensor-fault and contact-detection flags to ``parser``."""
    add = parser.add_argument
    add(
        "--force-noise",
        type=float,
        default=0.0,
        metavar="SIGMA",
        help="white noise on each force axis, σ [N] (default: 0, an ideal sensor)",
    )
    add(
        "--force-bias",
        type=float,
        nargs="+",
        default=None,
        metavar="B",
        help="constant force-sensor bias [N]: one value along the surface normal at the "
        "first contact point, or one value per force axis (world frame)",
    )
    add(
        "--sensor-delay",
        type=int,
        default=0,
        metavar="TICKS",
        help="the force arrives this many control ticks late (default: 0)",
    )
    add("--seed", type=int, default=0, help="seed of the sensor noise (default: 0)")
    add(
        "--paper-contact-test",
        action="store_true",
        help="decide contact by the paper's bare sign test σ(λ > 0) instead of hic's "
        "robust detector (tare, hysteresis, distance gate)",
    )


def sensor_settings(
    args: argparse.Namespace, normal: np.ndarray, force_dimension: int
) -> tuple[SensorFaults, ContactDetection | None]:
    """The sensor faults and contact detection the flags of :func:`add_sensor_arguments` ask for.

    Args:
        args: Parsed arguments.
        normal: Surface normal at the first contact point, world frame (for a
            scalar ``--force-bias``).
        force_dimension: k.

    Raises:
        InvalidParameter: Naming the flag, on a bad value.
    """
    bias: float | tuple[float, ...] = 0.0
    if args.force_bias is not None:
        values = list(args.force_bias)
        if len(values) == 1:
            bias = bias_along(normal, values[0], force_dimension)
        elif len(values) == force_dimension:
            bias = tuple(values)
        else:
            raise InvalidParameter(
                "--force-bias",
                f"one value (along the normal) or {force_dimension} values",
                f"{len(values)} values",
            )
    try:
        faults = SensorFaults(
            force_noise=args.force_noise,
            force_bias=bias,
            force_delay_ticks=args.sensor_delay,
            seed=args.seed,
        )
    except InvalidParameter as err:
        flag = {
            "force_noise": "--force-noise",
            "force_bias": "--force-bias",
            "force_delay_ticks": "--sensor-delay",
            "seed": "--seed",
        }.get(err.argument, err.argument)
        raise InvalidParameter(flag, err.expected, err.got) from err
    detection = ContactDetection.paper() if args.paper_contact_test else None
    return faults, detection


def add_output_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--json``, ``--plot``, ``--meshcat``, ``--html`` and ``--host`` to ``parser``.

    Public so that scripts (``examples/``) offer the same flags as ``hic``;
    use with :class:`RunViews` and :func:`report_results`.
    """
    add = parser.add_argument
    add("--json", type=Path, default=None, metavar="FILE", help="write the metrics as JSON")
    add(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="draw the panels of Figs. 5 and 6 (needs matplotlib: pip install 'hic[plot]')",
    )
    add(
        "--meshcat",
        action="store_true",
        help="show the runs live in the browser with MeshCat (prints the URL)",
    )
    add(
        "--html",
        type=Path,
        default=None,
        metavar="FILE",
        help="record each run as a self-contained HTML file that opens offline "
        "(several runs: FILE-<case>.html)",
    )
    add(
        "--host",
        default="127.0.0.1",
        help="interface the MeshCat server binds to (default: %(default)s, this machine only)",
    )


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
        help="plant integration steps per control period (default: the scenario's)",
    )
    _add_environment_stiffness(parser, None)
    add("--alpha", type=float, default=None, help="α of Eq. (10) (default: the scenario's)")
    _add_allow_unstable(parser)
    add_sensor_arguments(parser)
    add_output_arguments(parser)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of the ``hic`` command."""
    parser = argparse.ArgumentParser(
        prog="hic", description="Hybrid impedance control for free and contact motion."
    )
    parser.add_argument("--version", action="version", version=f"hic {__version__}")
    commands = parser.add_subparsers(dest="command", required=True)
    paper = commands.add_parser(
        "paper",
        help="reproduce the paper's 2-link study (Section 4)",
        description="Reproduce the paper's Section 4 study: the 2-link arm moves along a "
        "straight line, meets the surface 5x + y - 2 = 0 and presses λ_d while sliding.",
    )
    _add_paper_arguments(paper)
    run = commands.add_parser(
        "run",
        help="run a spatial-arm scenario (UR5, Panda) with both laws",
        description="Run a scenario: approach the surface along its normal, slide along "
        "the path pressing λ_d, hold. Prints the metrics table of 'hic paper'.",
    )
    _add_run_arguments(run)
    commands.add_parser("list", help="list the scenarios of 'hic run'")
    from hic.cli_stability import add_stability_parser

    add_stability_parser(commands)
    return parser


def run_paper(args: argparse.Namespace) -> int:
    """``hic paper``: run the study, print the table, write JSON and plot."""
    from hic.study import PAPER_SURFACE

    faults, detection = sensor_settings(args, PAPER_SURFACE.normal(np.zeros(3)), 2)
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
    )
    if args.law is None:
        cases = paper_cases(config.mass_scale)
    else:
        cases = [single_case(args.law, 1.0 if args.mass_scale is None else args.mass_scale)]
    _check_paper_contact(config, cases, args.allow_unstable)
    from hic.robots import load_robot

    robot = load_robot("planar_2link")
    trajectory = config.trajectory()
    with RunViews(args, robot, PAPER_SURFACE, len(cases)) as views:
        results = [
            views.finish(
                run_case(
                    config, case, on_tick=views.start(case.name, trajectory, config.duration_s)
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
    """Refuse, before any run, a case whose contact :mod:`hic.stability` predicts unstable."""
    from hic.stability import describe_impact_limit
    from hic.study import case_gains, check_case_contact, first_contact_inertia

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


def run_scenario_command(args: argparse.Namespace) -> int:
    """``hic run``: prepare the scenario, run its cases, report."""
    import dataclasses

    from hic.scenarios import get_scenario, prepare_scenario, run_scenario, scenario_cases
    from hic.study import Case

    scenario = get_scenario(args.scenario)
    if args.stiffness is not None:
        scenario = dataclasses.replace(scenario, environment_stiffness=args.stiffness)
    if args.alpha is not None:
        scenario = dataclasses.replace(scenario, alpha=args.alpha)
    # Reports an unreachable task, and gains that cannot hold contact, before any run.
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)
        prepared = prepare_scenario(scenario)
    if prepared.contact_limit is not None:
        if not args.allow_unstable:
            raise UnstableContact(
                "--environment-stiffness" if args.stiffness is not None else "scenario",
                f"a contact the gains can hold: {prepared.contact_limit}; "
                "or --allow-unstable to run anyway",
                f"k_e = {scenario.environment_stiffness:g} N/m, α = {scenario.alpha:g}",
            )
        print(f"hic: warning: {prepared.contact_limit} (running anyway: --allow-unstable)")
    cases = scenario_cases(scenario)
    if args.law is not None:
        default = cases[0] if args.law == "model_based" else cases[1]
        scale = default.mass_scale if args.mass_scale is None else args.mass_scale
        cases = [Case(f"{scenario.name}/{args.law}-mass-{scale:g}", args.law, scale)]
    elif args.mass_scale is not None:
        cases = [
            cases[0],
            Case(cases[1].name, "dob", args.mass_scale, f"mass x{args.mass_scale:g}"),
        ]
    first_point = prepared.path.sample(prepared.steady_interval_s[0]).position
    faults, detection = sensor_settings(args, scenario.surface.normal(first_point), 3)
    rotating = not args.no_rotating_frame_terms
    if not rotating:
        print("rotating-frame (Ṙ) terms off")
    duration = prepared.duration_s if args.duration is None else args.duration
    with RunViews(args, prepared.robot, scenario.surface, len(cases)) as views:
        results = [
            views.finish(
                run_scenario(
                    prepared,
                    case,
                    rotating_frame_terms=rotating,
                    substeps=args.substeps,
                    duration_s=duration,
                    on_tick=views.start(case.name, prepared.trajectory, duration),
                    sensor_faults=faults,
                    contact_detection=detection,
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
            "substeps": scenario.substeps if args.substeps is None else args.substeps,
            "duration_s": duration,
            "steady_interval_s": [start, end] if start < end else None,
            "sensor": _sensor_summary(faults, detection),
            "damping_ratios": prepared.damping_ratios,
        }
        report_results(args, results, prepared.robot.effort_limit.tolist(), settings)
    return 0


def _sensor_summary(faults: SensorFaults, detection: ContactDetection | None) -> dict[str, object]:
    return {
        "force_noise_n": faults.force_noise,
        "force_bias_n": faults.force_bias,
        "force_delay_ticks": faults.force_delay_ticks,
        "seed": faults.seed,
        "contact_test": "paper" if detection is not None else "hic",
    }


def list_scenarios() -> int:
    """``hic list``: one line per scenario."""
    from hic.scenarios import SCENARIOS

    width = max(len(name) for name in SCENARIOS)
    for name, scenario in SCENARIOS.items():
        print(f"{name:<{width}}  {scenario.description}")
    return 0


def report_results(
    args: argparse.Namespace,
    results: list[CaseResult],
    limits: list[float],
    settings: dict[str, object] | None = None,
) -> None:
    """Print the metrics table; write ``--json`` and ``--plot`` if asked for.

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        results: The runs.
        limits: Actuator limits to draw on the torque panels [N m].
        settings: How the runs were made (scenario, substeps, ...), written
            to the JSON as ``"settings"``.
    """
    print(format_table(results))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        payload: dict[str, object] = {"cases": [result.to_dict() for result in results]}
        if settings:
            payload["settings"] = settings
        args.json.write_text(json.dumps(payload, indent=2) + "\n")
        print(f"wrote {args.json}")
    if args.plot is not None:
        from hic.plotting import plot_study

        print(f"wrote {plot_study(results, args.plot, effort_limit=limits)}")


class RunViews:
    """The ``--meshcat`` live view and the ``--html`` recordings of a command's runs.

    A context manager: MeshCat is imported only when one of the two flags is
    given, and the live server is closed when the block ends, even on an
    error. For each run, pass ``start(...)`` as ``on_tick`` and hand the
    result to ``finish(...)``. At the end of a live view the last run is
    left in the browser as an animation and, on an interactive terminal,
    the server stays up until Enter is pressed (never on a pipe or in CI).

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        robot: The robot shown.
        surface: The contact surface shown.
        case_count: Number of runs (several runs write ``FILE-<case>.html``).
    """

    def __init__(
        self, args: argparse.Namespace, robot: RobotModel, surface: Surface, case_count: int
    ) -> None:
        self.robot = robot
        self.surface = surface
        self.live = bool(args.meshcat)
        self.html: Path | None = args.html
        self.host: str = args.host
        self.case_count = case_count
        self.viewer: Viewer | None = None
        self.last_log: SimulationLog | None = None

    def __enter__(self) -> RunViews:
        if self.html is not None and not self.live:
            # Fail before the first run, not after it, when MeshCat is missing.
            from hic.visualization._server import _import_meshcat

            _import_meshcat()
        if self.live:
            from hic.visualization import Viewer

            self.viewer = Viewer(self.robot, self.surface, host=self.host, verbose=False)
            print(f"MeshCat live view: open {self.viewer.url}")
        return self

    def __exit__(self, exc_type: object, *exc_info: object) -> None:
        if self.viewer is None:
            return
        try:
            if exc_type is None and self.last_log is not None:
                # The open tab gets the last run as an animation (play, pause, slider).
                self.viewer.record(self.last_log)
                if sys.stdin.isatty():
                    try:
                        input(f"viewer at {self.viewer.url}; press Enter to stop it ")
                    except (EOFError, KeyboardInterrupt):
                        print()
        finally:
            self.viewer.close()
            self.viewer = None

    def start(self, name: str, trajectory: Trajectory, duration: float) -> TickCallback | None:
        """The ``on_tick`` callback for a run (None without a live view)."""
        if self.viewer is None:
            return None
        times = np.linspace(0.0, duration, 200)
        self.viewer.show_path(np.array([trajectory.sample(float(t)).position for t in times]))
        print(f"live: {name}")
        return self.viewer.on_tick

    def finish(self, result: CaseResult) -> CaseResult:
        """Write the run's ``--html`` recording, if asked for."""
        self.last_log = result.log
        if self.html is not None:
            from hic.visualization import export_html

            path = self.html
            if self.case_count > 1:
                slug = result.case.name.replace("/", "-")
                path = path.with_name(f"{path.stem}-{slug}{path.suffix or '.html'}")
            path.parent.mkdir(parents=True, exist_ok=True)
            print(f"wrote {export_html(self.robot, self.surface, result.log, path)}")
        return result


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hic`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "paper":
            return run_paper(args)
        if args.command == "run":
            return run_scenario_command(args)
        if args.command == "list":
            return list_scenarios()
        if args.command == "stability":
            from hic.cli_stability import run_stability_command

            return run_stability_command(args)
    except HicError as err:
        print(f"hic: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # --json or --plot could not be written
        print(f"hic: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # the live viewer's server is already closed
        print("hic: interrupted", file=sys.stderr)
        return 130
    parser.error(f"unknown command {args.command!r}")
    return 2


__all__ = ["RunViews", "add_output_arguments", "build_parser", "main", "report_results"]


if __name__ == "__main__":
    sys.exit(main())
