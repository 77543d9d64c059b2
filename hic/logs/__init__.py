"""Logs of control loops: the log, its recorder, its files, and figures of merit.

Imports :mod:`hic.control` (what a step outputs) and below; a loop of your
own records with :class:`LogRecorder` without :mod:`hic.sim`.
"""

from hic.logs.io import load_log, save_log
from hic.logs.log import SimulationLog
from hic.logs.metrics import RunMetrics, compute_metrics
from hic.logs.recording import LogRecorder
from hic.logs.stiffness import StiffnessEstimate, estimate_contact_stiffness
from hic.logs.surface_fit import fit_surface, fit_surface_from_log
from hic.logs.surface_metrics import SurfaceMetrics, surface_metrics

__all__ = [
    "LogRecorder",
    "RunMetrics",
    "SimulationLog",
    "StiffnessEstimate",
    "SurfaceMetrics",
    "compute_metrics",
    "estimate_contact_stiffness",
    "fit_surface",
    "fit_surface_from_log",
    "load_log",
    "save_log",
    "surface_metrics",
]
