"""The ``hic`` command line: ``hic paper`` reproduces the paper's study."""

from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

from hic import __version__
from hic.exceptions import HicError
from hic.laws import LAW_NAMES
from hic.study import StudyConfig, format_table, paper_cases, run_study, single_case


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
    add(
        "--stiffness",
        type=float,
        default=defaults.environment_stiffness,
        help="environment stiffness k_e [N/m] (default: %(default)g = 100 N/mm)",
    )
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
    add("--json", type=Path, default=None, metavar="FILE", help="write the metrics as JSON")
    add(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="draw the panels of Figs. 5 and 6 (needs matplotlib: pip install 'hic[plot]')",
    )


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
    return parser


def run_paper(args: argparse.Namespace) -> int:
    """``hic paper``: run the study, print the table, write JSON and plot."""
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
    )
    if args.law is None:
        cases = paper_cases(config.mass_scale)
    else:
        cases = [single_case(args.law, 1.0 if args.mass_scale is None else args.mass_scale)]
    results = run_study(config, cases)
    print(format_table(results))
    if args.json is not None:
        args.json.parent.mkdir(parents=True, exist_ok=True)
        payload = {"cases": [result.to_dict() for result in results]}
        args.json.write_text(json.dumps(payload, indent=2) + "\n")
        print(f"wrote {args.json}")
    if args.plot is not None:
        from hic.plotting import plot_study
        from hic.robots import load_robot

        limits = load_robot("planar_2link").effort_limit.tolist()
        print(f"wrote {plot_study(results, args.plot, effort_limit=limits)}")
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``hic`` console script."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        if args.command == "paper":
            return run_paper(args)
    except HicError as err:
        print(f"hic: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # --json or --plot could not be written
        print(f"hic: error: {err}", file=sys.stderr)
        return 2
    parser.error(f"unknown command {args.command!r}")
    return 2


if __name__ == "__main__":
    sys.exit(main())
