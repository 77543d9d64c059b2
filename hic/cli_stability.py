"""Deprecated location of :mod:`hic.cli.stability` (``hic stability``), kept for old imports."""

from hic.cli.stability import (
    PAPER_NORMAL_INERTIA,
    add_stability_parser,
    plot_stability_maps,
    run_stability_command,
)

__all__ = [
    "PAPER_NORMAL_INERTIA",
    "add_stability_parser",
    "plot_stability_maps",
    "run_stability_command",
]
