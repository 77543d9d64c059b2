"""The ``hic`` command line.

* ``hic paper`` reproduces the paper's 2-link study (Section 4);
* ``hic run <scenario>`` runs a spatial-arm scenario with both laws;
* ``hic list`` lists the scenarios.

Every run command takes ``--json FILE``, ``--plot FILE``, ``--meshcat``
(live view in the browser; the URL is printed) and ``--html FILE`` (a
self-contained recording of each run).

Bad input is refused before the first simulation, with exit status 2 and
a message that starts with the flag (``hic: error: --q-cutoff: expected
...``): every parameter and combination (the Q cut-off below the control
rate's Nyquist frequency, a path that starts in free space and is reachable,
a run within the resource limits of :mod:`hic.sim.loop`, which
``--no-resource-limits`` lifts), every output path (see
:func:`check_outputs`) and ``--host``. Outputs are written atomically: a
temporary file in the same directory, then :func:`os.replace`, so a failed
write leaves no half-written file and a symlink is replaced, not followed.

The package, one module per job: :mod:`hic.apps.cli.arguments` (the shared
flags), :mod:`hic.apps.cli.checks` (flag names in errors, run sizes),
:mod:`hic.apps.cli.host` (``--host``), :mod:`hic.apps.cli.outputs` (output paths,
atomic writes, ``--json`` and ``--plot``), :mod:`hic.apps.cli.views` (MeshCat,
``--html``, ``--log``, the progress bar), one module per command
(:mod:`hic.apps.cli.paper`, :mod:`hic.apps.cli.run`, :mod:`hic.apps.cli.plot`,
:mod:`hic.apps.cli.stability`, :mod:`hic.apps.cli.sweep`, :mod:`hic.apps.cli.bench`) and
here :func:`main` and :func:`build_parser`. Every public name is importable
from ``hic.apps.cli``.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from hic._version import __version__
from hic.apps.cli.arguments import (
    add_output_arguments,
    add_sensor_arguments,
    add_surface_arguments,
    sensor_settings,
)
from hic.apps.cli.checks import PAPER_FLAGS, RUN_FLAGS, flag_names
from hic.apps.cli.host import HOST_RESOLVE_TIMEOUT_S, check_host
from hic.apps.cli.outputs import (
    HTML_BYTES_PER_SECOND,
    OUTPUT_MIN_FREE_BYTES,
    check_outputs,
    report_results,
    write_atomically,
)
from hic.apps.cli.paper import _add_paper_arguments, run_paper
from hic.apps.cli.plot import plot_saved_log
from hic.apps.cli.run import _add_run_arguments, list_scenarios, run_scenario_command
from hic.apps.cli.views import PROGRESS_EVERY, RunViews
from hic.exceptions import HicError, PlantDiverged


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
    from hic.apps.cli.stability import add_stability_parser

    add_stability_parser(commands)
    from hic.apps.cli.sweep import add_sweep_parser

    add_sweep_parser(commands)
    from hic.apps.cli.bench import add_bench_parser

    add_bench_parser(commands)
    plot = commands.add_parser(
        "plot",
        help="draw a saved log (--log FILE of hic paper / hic run, or hic.save_log)",
        description="Draw a run saved with --log or hic.save_log: the position error split "
        "into tangential and normal parts, λ and λ_d, the torques against their limits "
        "and, for pose tasks, the orientation error.",
    )
    plot.add_argument("log", type=Path, help="a .npz or .csv log")
    plot.add_argument(
        "-o", "--output", type=Path, default=None, help="the figure (default: LOG with .png)"
    )
    plot.add_argument("--title", default=None, help="the figure's title (default: the file name)")
    plot.add_argument(
        "--robot",
        default=None,
        help="draw this robot's effort limits on the torque panel (e.g. planar_2link, panda)",
    )
    return parser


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
        if args.command == "plot":
            return plot_saved_log(args)
        if args.command == "stability":
            from hic.apps.cli.stability import run_stability_command

            return run_stability_command(args)
        if args.command == "sweep":
            from hic.apps.cli.sweep import run_sweep_command

            return run_sweep_command(args)
        if args.command == "bench":
            from hic.apps.cli.bench import run_bench_command

            return run_bench_command(args)
    except PlantDiverged as err:
        print(
            f"hic: error: {err} (on the command line: more --substeps, or a softer "
            "--environment-stiffness)",
            file=sys.stderr,
        )
        return 2
    except HicError as err:
        print(f"hic: error: {err}", file=sys.stderr)
        return 2
    except OSError as err:  # e.g. a robot file that cannot be read
        print(f"hic: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # the live viewer's server is already closed
        print("hic: interrupted", file=sys.stderr)
        return 130
    parser.error(f"unknown command {args.command!r}")
    return 2


__all__ = [
    "HOST_RESOLVE_TIMEOUT_S",
    "HTML_BYTES_PER_SECOND",
    "OUTPUT_MIN_FREE_BYTES",
    "PAPER_FLAGS",
    "PROGRESS_EVERY",
    "RUN_FLAGS",
    "RunViews",
    "add_output_arguments",
    "add_sensor_arguments",
    "add_surface_arguments",
    "build_parser",
    "check_host",
    "check_outputs",
    "flag_names",
    "list_scenarios",
    "main",
    "plot_saved_log",
    "report_results",
    "run_paper",
    "run_scenario_command",
    "sensor_settings",
    "write_atomically",
]
