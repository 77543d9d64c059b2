"""``hic bench``: the control step against its Pinocchio floor, the plant, the real-time factor.

Runs :func:`hic.apps.bench.run_benchmark` and prints its Markdown tables
(robot × law, the growth with nv, the machine); ``--json FILE`` writes the
report. Nothing is asserted: the figures are printed.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from hic.exceptions import InvalidInput, InvalidParameter


def add_bench_parser(commands: argparse._SubParsersAction) -> None:
    """Register the ``bench`` sub-command on ``commands`` (imports nothing of hic.apps.bench)."""
    parser = commands.add_parser(
        "bench",
        help="time the control step against its Pinocchio floor, the plant and whole runs",
        description="Record each case's closed loop in contact, replay the inputs into the "
        "readable step, the compiled step (backend native, hic._core) and the bare Pinocchio "
        "floor, interleaved round by round; time hic's plant substep against pin.aba and "
        "whole runs per simulated second (hic's plant and MuJoCo's). Prints medians "
        "[p25–p75] in µs per call; nothing is asserted.",
    )
    add = parser.add_argument
    add(
        "--rounds",
        type=int,
        default=None,
        help="interleaved rounds per timing (default: 15; 3 with --quick)",
    )
    add(
        "--calls",
        type=int,
        default=None,
        help="recorded inputs in contact per case, the calls of a block (default: 400; "
        "40 with --quick)",
    )
    add(
        "--plant-periods",
        type=int,
        default=None,
        help="control periods per plant block (default: 20; 2 with --quick)",
    )
    add(
        "--cases",
        nargs="+",
        default=None,
        metavar="CASE",
        help="cases or groups to run (default: all; 'paper', a scenario's name, "
        "'baxter_plane', or a case such as 'ur5_tilted_plane/dob')",
    )
    add("--seed", type=int, default=0, help="seed of the candidates' order (default: 0)")
    add(
        "--clock",
        choices=("cpu", "wall"),
        default="cpu",
        help="time the blocks in this thread's CPU time (default; robust on a shared machine) "
        "or in wall time",
    )
    add(
        "--quick",
        action="store_true",
        help="few rounds and calls, and 0.4 s real-time runs: checks the command, not the speed",
    )
    add("--no-mujoco", action="store_true", help="skip the closed loop on MuJoCo's plant")
    add(
        "--json",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the report as JSON (an existing file is replaced)",
    )


_FLAGS = {
    "rounds": "--rounds",
    "calls": "--calls",
    "plant_periods": "--plant-periods",
    "cases": "--cases",
    "seed": "--seed",
}


def run_bench_command(args: argparse.Namespace) -> int:
    """Run ``hic bench``: print the tables, write ``--json``; 0 on success."""
    from hic.apps.bench import run_benchmark
    from hic.apps.bench.cases import select_cases
    from hic.apps.cli.outputs import OUTPUT_MIN_FREE_BYTES, _check_output_path, write_atomically

    for name in ("rounds", "calls", "plant_periods"):
        value = getattr(args, name)
        if value is not None and value < 1:
            raise InvalidParameter(_FLAGS[name], "an integer >= 1", repr(value))
    if args.seed < 0:
        raise InvalidParameter("--seed", "an integer >= 0", repr(args.seed))
    try:
        select_cases(args.cases)
    except InvalidInput as err:
        raise InvalidParameter("--cases", err.expected, err.got) from err
    if args.json is not None:
        _check_output_path("--json", args.json, OUTPUT_MIN_FREE_BYTES["--json"])
    report = run_benchmark(
        args.cases,
        rounds=args.rounds,
        calls=args.calls,
        plant_periods=args.plant_periods,
        seed=args.seed,
        clock=args.clock,
        quick=args.quick,
        mujoco=not args.no_mujoco,
        progress=lambda line: print(f"hic bench: {line}", file=sys.stderr, flush=True),
    )
    print(report.format_markdown())
    if args.json is not None:
        text = json.dumps(report.to_dict(), indent=2) + "\n"
        write_atomically("--json", args.json, lambda path: path.write_text(text, encoding="utf-8"))
        print(f"wrote {args.json}")
    return 0


__all__ = ["add_bench_parser", "run_bench_command"]
