"""``hic plot``: draw a log saved with ``--log`` or :func:`hic.save_log`."""

from __future__ import annotations

import argparse

from hic.apps.cli.checks import flag_names
from hic.apps.cli.outputs import write_atomically
from hic.exceptions import InvalidParameter


def plot_saved_log(args: argparse.Namespace) -> int:
    """``hic plot``: draw a saved log with :func:`hic.apps.plotting.plot_log`."""
    from hic.apps.plotting import plot_log
    from hic.logs.io import load_log

    output = args.output if args.output is not None else args.log.with_suffix(".png")
    limits = None
    if args.robot is not None:
        from hic.model.loading import load_robot

        with flag_names({"name": "--robot"}):
            limits = load_robot(args.robot).effort_limit
    with flag_names({"path": "LOG"}):
        log = load_log(args.log)
    if limits is not None and limits.shape[0] != log.tau.shape[1]:
        raise InvalidParameter(
            "--robot",
            f"a robot with the log's {log.tau.shape[1]} joints",
            f"{args.robot!r} with {limits.shape[0]}",
        )
    write_atomically(
        "--output",
        output,
        lambda path: plot_log(log, path, effort_limit=limits, title=args.title or args.log.name),
    )
    print(f"wrote {output}")
    return 0
