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
a run within the resource limits of :mod:`hic.simulation`, which
``--no-resource-limits`` lifts), every output path (see
:func:`check_outputs`) and ``--host``. Outputs are written atomically: a
temporary file in the same directory, then :func:`os.replace`, so a failed
write leaves no half-written file and a symlink is replaced, not followed.
"""

from __future__ import annotations

import argparse
import importlib.util
import ipaddress
import json
import os
import re
import shutil
import socket
import sys
import tempfile
import threading
import warnings
from collections.abc import Callable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from hic import __version__
from hic._validation import check_count, check_force, check_positive
from hic.contact import ContactDetection
from hic.controller import TANGENTIAL_FORCE_FEEDBACK
from hic.environment import DEFAULT_FRICTION_SLOPE
from hic.exceptions import (
    ContactStabilityWarning,
    HicError,
    InvalidGains,
    InvalidInput,
    InvalidParameter,
    InverseKinematicsFailed,
    MissingDependency,
    OutputPathError,
    PlantDiverged,
    ResourceLimitExceeded,
    UnstableContact,
)
from hic.laws import LAW_NAMES
from hic.log_io import SUFFIXES as LOG_SUFFIXES
from hic.plant import (
    DEFAULT_INTEGRATOR,
    DEFAULT_SUBSTEPS,
    INTEGRATORS,
    MAX_SUBSTEPS_PER_PERIOD,
    resource_limits,
)
from hic.plants import MUJOCO_SUBSTEPS, PLANTS
from hic.robot import RobotModel
from hic.sensing import SensorFaults, bias_along
from hic.simulation import SimulationLog, Tick, TickCallback, check_run_size, log_bytes_per_tick
from hic.study import (
    ELBOW_GUESSES,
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
    from tqdm import tqdm

    from hic.scenarios import PreparedScenario, Scenario
    from hic.visualization import Viewer

PROGRESS_EVERY = 25
"""The progress bar is updated every this many control ticks."""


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


def _add_no_resource_limits(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--no-resource-limits",
        action="store_true",
        help="run even when the run is estimated to exceed hic's resource limits "
        f"(plant substeps in total, log memory, {MAX_SUBSTEPS_PER_PERIOD:,} substeps per "
        "control period: see hic.simulation); the run is refused before it starts otherwise",
    )


def add_surface_arguments(parser: argparse.ArgumentParser) -> None:
    """Add ``--friction``, ``--friction-slope`` and ``--tangential-feedback`` to ``parser``."""
    add = parser.add_argument
    add(
        "--friction",
        type=float,
        default=0.0,
        metavar="MU",
        help="Coulomb friction coefficient μ of the surface, both plants (default: 0, "
        "frictionless as in the paper)",
    )
    add(
        "--friction-slope",
        type=float,
        default=DEFAULT_FRICTION_SLOPE,
        metavar="C",
        help="slope of hic's regularised Coulomb law [N s/m] (default: %(default)g, stiff)",
    )
    add(
        "--tangential-feedback",
        choices=TANGENTIAL_FORCE_FEEDBACK,
        default="measured",
        help="the force the tangential rows feed back: the full measured one (the paper; "
        "the target impedance yields to friction) or its normal component only (the DOB "
        "rejects friction as a disturbance) (default: %(default)s)",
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
    use with :func:`check_outputs` (before the runs), :class:`RunViews` and
    :func:`report_results`. Missing parent directories of an output are
    created when it is written; an existing file or symlink is replaced.
    """
    add = parser.add_argument
    add(
        "--json",
        type=Path,
        default=None,
        metavar="FILE",
        help="write the metrics as JSON (missing parent directories are created; an "
        "existing file or symlink is replaced, never followed)",
    )
    add(
        "--plot",
        type=Path,
        default=None,
        metavar="FILE",
        help="draw the panels of Figs. 5 and 6; the extension chooses the format (.png, "
        ".pdf, .svg, ...; needs matplotlib: pip install 'hic[plot]')",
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
        "--log",
        type=Path,
        default=None,
        metavar="FILE",
        help="save each run's log, every column, as .npz or .csv (several runs: "
        "FILE-<case>.npz); 'hic plot FILE' draws it",
    )
    add(
        "--log-every",
        type=int,
        default=1,
        metavar="N",
        help="save one control tick in N to --log (ticks 0, N, 2N, ...; the metrics "
        "still see every tick; default: %(default)s, every tick)",
    )
    add(
        "--quiet",
        action="store_true",
        help="no progress bar (it is shown only on a terminal anyway)",
    )
    add(
        "--plant",
        choices=PLANTS,
        default="hic",
        help="the simulated plant: hic's own (Pinocchio ABA and a spring) or MuJoCo's "
        "(pip install 'hic[mujoco]') (default: %(default)s)",
    )
    add(
        "--integrator",
        choices=INTEGRATORS,
        default=DEFAULT_INTEGRATOR,
        help="hic's plant integrator: classical RK4 (4 steps per control period, more for a "
        "stiff wall or friction) or semi-implicit Euler (100 substeps, the paper's) "
        "(default: %(default)s)",
    )
    add(
        "--fast",
        action="store_true",
        help="run the controller through the compiled step (HybridImpedanceController(fast=True);"
        " needs numba: pip install 'hic[fast]'; the first use on a machine compiles it, about "
        "10 s, then it is cached); the same torques as the readable step to 1e-12",
    )
    add(
        "--host",
        default="127.0.0.1",
        help="interface the MeshCat server binds to: an IP address or host name of this "
        "machine, 0.0.0.0 for every interface (default: %(default)s, this machine only)",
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
        help=f"plant integration steps per control period (default: {_SUBSTEPS_DEFAULT})",
    )
    _add_environment_stiffness(parser, None)
    add("--alpha", type=float, default=None, help="α of Eq. (10) (default: the scenario's)")
    _add_allow_unstable(parser)
    _add_no_resource_limits(parser)
    add_sensor_arguments(parser)
    add_surface_arguments(parser)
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
    from hic.cli_sweep import add_sweep_parser

    add_sweep_parser(commands)
    from hic.cli_bench import add_bench_parser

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


# ----------------------------------------------------------- flags in errors
_SENSOR_FLAGS = {
    "force_noise": "--force-noise",
    "force_bias": "--force-bias",
    "force_delay_ticks": "--sensor-delay",
    "seed": "--seed",
}

PAPER_FLAGS: Mapping[str, str] = {
    **_SENSOR_FLAGS,
    "alpha": "--alpha",
    "damping_position": "--damping-position",
    "damping_force": "--damping-force",
    "stiffness": "--impedance-stiffness",  # StudyConfig's K_d; k_e is checked by name
    "impedance_stiffness": "--impedance-stiffness",
    "environment_stiffness": "--environment-stiffness",
    "force_desired": "--force-desired",
    "force_normal": "--force-desired",
    "control_rate_hz": "--control-rate",
    "control_period": "--control-rate",
    "substeps": "--substeps",
    "q_cutoff_hz": "--q-cutoff",
    "cutoff_hz": "--q-cutoff",
    "mass_scale": "--mass-scale",
    "start": "--start",
    "end": "--end",
    "move_start_s": "--move-start",
    "start_time": "--move-start",
    "move_duration_s": "--move-duration",
    "duration_s": "--duration",
    "duration": "--duration",
    "damping_ratio": "--damping-ratio",
    "friction": "--friction",
    "friction_slope": "--friction-slope",
}
"""The library's argument names and the ``hic paper`` flag each comes from."""

RUN_FLAGS: Mapping[str, str] = {
    **_SENSOR_FLAGS,
    "friction": "--friction",
    "friction_slope": "--friction-slope",
    "alpha": "--alpha",
    "environment_stiffness": "--environment-stiffness",
    "mass_scale": "--mass-scale",
    "substeps": "--substeps",
    "duration_s": "--duration",
    "duration": "--duration",
}
"""The library's argument names and the ``hic run`` flag each comes from."""


def _with_argument(err: InvalidInput, flag: str) -> InvalidInput:
    """A copy of ``err`` (same class and fields) whose argument, and message, is ``flag``."""
    renamed = type(err).__new__(type(err))
    renamed.__dict__.update(err.__dict__)
    renamed.argument = flag
    Exception.__init__(renamed, f"{flag}: expected {err.expected}, got {err.got}")
    return renamed


def _with_flag_prefix(err: HicError, flag: str) -> HicError:
    """``err`` with its message prefixed by ``flag`` (for errors without an argument)."""
    if not str(err).startswith(flag):
        message = f"{flag}: {err}"
        err.args = (message, *err.args[1:])
        if isinstance(err, ImportError):  # its str() is its msg
            err.msg = message
    return err


@contextmanager
def flag_names(flags: Mapping[str, str]) -> Iterator[None]:
    """Re-raise an :class:`~hic.exceptions.InvalidInput` naming the flag of its argument.

    The library names its arguments (``force_normal``); inside this block an
    error whose ``argument`` is a key of ``flags`` is raised again, same class
    and fields, naming the flag instead (``--force-desired``).
    """
    try:
        yield
    except InvalidInput as err:
        flag = flags.get(err.argument)
        if flag is None:
            raise
        raise _with_argument(err, flag) from err


# ------------------------------------------------------------- output files
OUTPUT_MIN_FREE_BYTES: Mapping[str, int] = {
    "--json": 1 << 20,
    "--plot": 4 << 20,
    "--html": 16 << 20,
}
"""Free space an output's filesystem must have before the runs start [bytes].

A floor, not a size: the metrics JSON is a few kB, a figure some 100 kB, a
recording about 1 MB for the 2-link arm and a few MB with meshes, plus
:data:`HTML_BYTES_PER_SECOND` per simulated second. A write that fails
anyway is reported naming the flag, and leaves no file.
"""

HTML_BYTES_PER_SECOND = 128 << 10
"""Extra free space asked for per simulated second of an ``--html`` recording [bytes]."""

HOST_RESOLVE_TIMEOUT_S = 2.0
"""Longest wait for a ``--host`` name to resolve before it is refused [s]."""

_HOST_LABEL = re.compile(r"(?!-)[A-Za-z0-9-]{1,63}(?<!-)")


def _html_path(html: Path, case_name: str, case_count: int) -> Path:
    """The ``--html`` file of one run: ``FILE`` for a single run, ``FILE-<case>.html`` else."""
    if case_count == 1:
        return html
    slug = case_name.replace("/", "-")
    return html.with_name(f"{html.stem}-{slug}{html.suffix or '.html'}")


def _kind_of(path: Path) -> str:
    """What a path that is not a regular file or symlink is, in words."""
    import stat

    mode = path.lstat().st_mode
    for test, name in (
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISFIFO, "a named pipe"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def _check_output_path(flag: str, path: Path, free_bytes: int) -> None:
    """Refuse an output path that cannot be written atomically (see :func:`check_outputs`)."""
    expected = "a writable file path"
    if path.is_symlink():
        pass  # replaced by the write, never followed
    elif path.is_dir():
        raise OutputPathError(flag, "a file path, not a directory", f"{str(path)!r}, a directory")
    elif os.path.lexists(path) and not path.is_file():
        raise OutputPathError(
            flag,
            "a regular file or a new path (the output replaces it)",
            f"{str(path)!r}, {_kind_of(path)}",
        )
    # The nearest directory that exists: the missing ones are created at the write.
    ancestor = path.parent
    while not os.path.lexists(ancestor) and ancestor != ancestor.parent:
        ancestor = ancestor.parent
    if not ancestor.is_dir():
        raise OutputPathError(
            flag,
            f"{expected} (its parent directories are created)",
            f"{str(path)!r}: {str(ancestor)!r} is a file, not a directory",
        )
    try:
        handle, probe = tempfile.mkstemp(dir=ancestor, prefix=".hic-probe-")
        os.close(handle)
        os.unlink(probe)
    except OSError as err:
        raise OutputPathError(
            flag,
            expected,
            f"{str(path)!r}: cannot create a file in {str(ancestor)!r} ({err.strerror or err})",
        ) from err
    free = shutil.disk_usage(ancestor).free
    if free < free_bytes:
        raise OutputPathError(
            flag,
            f"at least {free_bytes / 2**20:.3g} MiB free on the output's filesystem "
            "(hic.cli.OUTPUT_MIN_FREE_BYTES)",
            f"{free / 2**20:.3g} MiB free in {str(ancestor)!r}",
        )


def _check_plot_format(path: Path) -> None:
    """``--plot``'s extension names a format matplotlib writes (matplotlib installed)."""
    try:
        from matplotlib.backend_bases import FigureCanvasBase
    except ImportError as err:
        from hic.exceptions import MissingDependency

        raise _with_flag_prefix(MissingDependency("matplotlib", "plot"), "--plot") from err
    formats = sorted(FigureCanvasBase.get_supported_filetypes())
    extension = path.suffix.lstrip(".").lower()
    if extension not in formats:
        raise OutputPathError(
            "--plot",
            f"a file name whose extension is an image format: one of {', '.join(formats)}",
            repr(str(path)),
        )


def _check_meshcat(flag: str) -> None:
    from hic.visualization._server import _import_meshcat

    try:
        _import_meshcat()
    except HicError as err:
        raise _with_flag_prefix(err, flag) from err


def _resolve(host: str) -> list[tuple[int, tuple[object, ...]]] | None:
    """``host``'s (family, socket address) pairs, or None if it does not resolve in time."""
    found: list[list[tuple[int, tuple[object, ...]]]] = []

    def lookup() -> None:
        try:
            infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)
        except (OSError, UnicodeError):
            return
        found.append([(int(info[0]), tuple(info[4])) for info in infos])

    worker = threading.Thread(target=lookup, daemon=True)  # a slow resolver is left behind
    worker.start()
    worker.join(HOST_RESOLVE_TIMEOUT_S)
    return found[0] if found and found[0] else None


def check_host(host: str, flag: str = "--host") -> None:
    """Refuse a MeshCat ``--host`` that is not an address of this machine, at once.

    Accepted: an IP address (IPv4 or IPv6, ``0.0.0.0`` or ``""`` for every
    interface) or a host name (letters, digits, ``-``, ``.``) that resolves
    within :data:`HOST_RESOLVE_TIMEOUT_S`, and to which a socket can be
    bound here. Without this, a bad address shows only after the server's
    start-up timeout, as a busy port.

    Raises:
        InvalidParameter: Naming ``flag``.
    """
    expected = (
        "an IP address or host name of this machine (127.0.0.1, localhost, 0.0.0.0 for "
        "every interface)"
    )
    if host == "":
        host = "0.0.0.0"
    try:
        ipaddress.ip_address(host.split("%", 1)[0])
    except ValueError:
        if re.fullmatch(r"[0-9.]+", host):
            raise InvalidParameter(
                flag, expected, f"{host!r}, not an IPv4 address (four numbers 0-255)"
            ) from None
        labels = host[:-1].split(".") if host.endswith(".") else host.split(".")
        if len(host) > 253 or not all(_HOST_LABEL.fullmatch(label) for label in labels):
            raise InvalidParameter(
                flag, expected, f"{host!r}, neither an IP address nor a valid host name"
            ) from None
        addresses = _resolve(host)
        if addresses is None:
            raise InvalidParameter(
                flag,
                expected,
                f"{host!r}, which does not resolve (within {HOST_RESOLVE_TIMEOUT_S:g} s)",
            ) from None
    else:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM, flags=socket.AI_NUMERICHOST)
        addresses = [(int(info[0]), tuple(info[4])) for info in infos]
    reason = "no address"
    for family, address in addresses:
        try:
            with socket.socket(family, socket.SOCK_STREAM) as probe:
                probe.bind(address)
            return
        except OSError as err:
            reason = err.strerror or str(err)
    raise InvalidParameter(
        flag, expected, f"{host!r}, not an address of this machine (bind: {reason})"
    )


def check_outputs(args: argparse.Namespace, case_names: Sequence[str], duration: float) -> None:
    """Check every output of :func:`add_output_arguments`'s flags before the first run.

    Each output path (``--json``, ``--plot``, each ``--html`` file) must not
    be a directory or another output's path; an existing file must be a
    regular file (or a symlink, which the write replaces, never follows);
    its nearest existing ancestor must be a directory where a file can be
    created (missing parents are created at the write) with
    :data:`OUTPUT_MIN_FREE_BYTES` free. ``--plot`` needs matplotlib and an
    image extension, ``--html`` and ``--meshcat`` need meshcat, and
    ``--host`` must be an address of this machine (:func:`check_host`).
    Nothing is created.

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        case_names: Names of the runs (several runs write ``FILE-<case>.html``).
        duration: Simulated time of each run [s] (sizes the recordings).

    Raises:
        OutputPathError: Naming the flag, for a path.
        InvalidInput: ``--log-every``, if not an integer >= 1 or given without ``--log``.
        InvalidParameter: ``--host``.
        MissingDependency: Prefixed with the flag, for a missing extra.
    """
    outputs: list[tuple[str, Path, int]] = []
    if args.json is not None:
        outputs.append(("--json", args.json, OUTPUT_MIN_FREE_BYTES["--json"]))
    if args.plot is not None:
        outputs.append(("--plot", args.plot, OUTPUT_MIN_FREE_BYTES["--plot"]))
    log = getattr(args, "log", None)
    log_every = check_count("--log-every", getattr(args, "log_every", 1))
    if log_every > 1 and log is None:
        raise InvalidInput("--log-every", "--log FILE with it (it thins the saved log)", "no --log")
    if log is not None:
        if log.suffix.lower() not in LOG_SUFFIXES:
            raise OutputPathError(
                "--log", f"a file ending in {' or '.join(LOG_SUFFIXES)}", repr(str(log))
            )
        outputs += [
            ("--log", _html_path(log, name, len(case_names)), OUTPUT_MIN_FREE_BYTES["--json"])
            for name in case_names
        ]
    if args.html is not None:
        size = OUTPUT_MIN_FREE_BYTES["--html"] + int(HTML_BYTES_PER_SECOND * max(duration, 0.0))
        outputs += [
            ("--html", _html_path(args.html, name, len(case_names)), size) for name in case_names
        ]
    seen: dict[str, str] = {}
    for flag, path, free_bytes in outputs:
        key = os.path.normcase(os.path.abspath(path))
        if key in seen:
            raise OutputPathError(
                flag, "a file no other output writes", f"{str(path)!r}, also {seen[key]}'s"
            )
        seen[key] = flag
        _check_output_path(flag, path, free_bytes)
    if args.plot is not None:
        _check_plot_format(args.plot)
    if args.html is not None:
        _check_meshcat("--html")
    if args.meshcat:
        _check_meshcat("--meshcat")
    if getattr(args, "plant", "hic") == "mujoco":
        try:
            import mujoco  # noqa: F401
        except ImportError as err:
            raise _with_flag_prefix(MissingDependency("mujoco", "mujoco"), "--plant") from err
    if getattr(args, "fast", False) and importlib.util.find_spec("numba") is None:
        raise _with_flag_prefix(MissingDependency("numba", "fast"), "--fast")
    check_host(args.host)


def _file_mode() -> int:
    """Permissions of a new file under the current umask."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def write_atomically(flag: str, target: Path, write: Callable[[Path], object]) -> Path:
    """Write ``target`` through a temporary file in its directory, then rename it.

    ``write(temporary)`` writes the content; the temporary file keeps the
    target's extension (matplotlib chooses the format by it). Missing parent
    directories are created. :func:`os.replace` then puts the file in place
    in one step: a symlink at ``target`` is replaced, not followed, and a
    write that fails (a full disk) leaves no file behind.

    Raises:
        OutputPathError: Naming ``flag``, if the file cannot be written.
    """
    temporary: Path | None = None
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        handle, name = tempfile.mkstemp(
            dir=target.parent, prefix=f".{target.name}.", suffix=f".tmp{target.suffix}"
        )
        os.close(handle)
        temporary = Path(name)
        write(temporary)
        os.chmod(temporary, _file_mode())
        os.replace(temporary, target)
        temporary = None
    except OSError as err:
        raise OutputPathError(
            flag,
            "a file that can be written",
            f"{str(target)!r}: {err.strerror or err} (nothing was written)",
        ) from err
    finally:
        if temporary is not None:
            temporary.unlink(missing_ok=True)
    return target


# ------------------------------------------------------- run size and paths
def _blame(factors: Mapping[str, float]) -> str:
    """The flag that grew the run most over its default (the first on a tie)."""
    return max(factors, key=lambda flag: factors[flag])


_SUBSTEPS_DEFAULT = (
    "the integrator's: rk4 4, more when the wall is stiff, with friction or joint damping "
    "(omega dt <= 0.3, c dt / W <= 1 at the start: hic.plant.default_substeps); euler 100"
)


def _substeps_estimate(substeps: int | None, integrator: str) -> int:
    """The substeps a run will use, at least: the flag's, or the integrator's default."""
    return DEFAULT_SUBSTEPS[integrator] if substeps is None else substeps


def _check_substeps(flag: str, substeps: int) -> None:
    if substeps > MAX_SUBSTEPS_PER_PERIOD:
        raise ResourceLimitExceeded(
            flag,
            f"at most {MAX_SUBSTEPS_PER_PERIOD:,} substeps per control period "
            "(hic.plant.MAX_SUBSTEPS_PER_PERIOD; --no-resource-limits to go past it)",
            f"{substeps:,}",
        )


def _count_ticks(duration: float, period: float, rate_flag: str) -> int:
    ticks = round(duration / period)
    if ticks < 1:
        raise InvalidParameter(
            "--duration",
            f"at least one control period ({period:g} s{rate_flag})",
            f"{duration:g} s",
        )
    return ticks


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
    from hic.kinematics import solve_position_ik
    from hic.robots import load_robot
    from hic.study import PAPER_SURFACE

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
    from hic.robots import load_robot
    from hic.study import PAPER_SURFACE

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
                        fast=args.fast,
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
    """``hic run``: check every flag and output, prepare the scenario, run its cases, report."""
    with flag_names(RUN_FLAGS):
        return _run_scenario(args)


def _scenario_runs(args: argparse.Namespace, scenario: Scenario) -> list[Case]:
    """The cases ``--law`` and ``--mass-scale`` ask for."""
    from hic.scenarios import scenario_cases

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

    from hic.scenarios import get_scenario, prepare_scenario, run_scenario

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
                    contact_detection=detection,
                    plant=args.plant,
                    friction=args.friction,
                    friction_slope=args.friction_slope,
                    tangential_force_feedback=args.tangential_feedback,
                    fast=args.fast,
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
    from hic.environment import SpringEnvironment
    from hic.plant import default_substeps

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


def _sensor_summary(faults: SensorFaults, detection: ContactDetection | None) -> dict[str, object]:
    return {
        "force_noise_n": faults.force_noise,
        "force_bias_n": faults.force_bias,
        "force_delay_ticks": faults.force_delay_ticks,
        "seed": faults.seed,
        "contact_test": "paper" if detection is not None else "hic",
    }


def plot_saved_log(args: argparse.Namespace) -> int:
    """``hic plot``: draw a saved log with :func:`hic.plotting.plot_log`."""
    from hic.log_io import load_log
    from hic.plotting import plot_log

    output = args.output if args.output is not None else args.log.with_suffix(".png")
    limits = None
    if args.robot is not None:
        from hic.robots import load_robot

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

    Each file is written atomically (:func:`write_atomically`); check the
    paths before the runs with :func:`check_outputs`.

    Args:
        args: Parsed arguments with the flags of :func:`add_output_arguments`.
        results: The runs.
        limits: Actuator limits to draw on the torque panels [N m].
        settings: How the runs were made (scenario, substeps, ...), written
            to the JSON as ``"settings"``.
    """
    print(format_table(results))
    if args.json is not None:
        payload: dict[str, object] = {"cases": [result.to_dict() for result in results]}
        if settings:
            payload["settings"] = settings
        text = json.dumps(payload, indent=2) + "\n"
        write_atomically("--json", args.json, lambda path: path.write_text(text))
        print(f"wrote {args.json}")
    if args.plot is not None:
        from hic.plotting import plot_study

        write_atomically(
            "--plot", args.plot, lambda path: plot_study(results, path, effort_limit=limits)
        )
        print(f"wrote {args.plot}")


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
        self.log: Path | None = getattr(args, "log", None)
        self.log_every: int = getattr(args, "log_every", 1)
        self.progress = not getattr(args, "quiet", False) and sys.stderr.isatty()
        self._bar: tqdm | None = None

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
        """The ``on_tick`` callback for a run: the live view and the progress bar, or None."""
        callbacks: list[TickCallback] = []
        if self.viewer is not None:
            times = np.linspace(0.0, duration, 200)
            self.viewer.show_path(np.array([trajectory.sample(float(t)).position for t in times]))
            print(f"live: {name}")
            callbacks.append(self.viewer.on_tick)
        if self.progress:
            callbacks.append(self._progress_bar(name, duration))
        if not callbacks:
            return None
        if len(callbacks) == 1:
            return callbacks[0]

        def both(tick: Tick) -> None:
            for callback in callbacks:
                callback(tick)

        return both

    def _progress_bar(self, name: str, duration: float) -> TickCallback:
        """A tqdm bar over simulated time, updated every :data:`PROGRESS_EVERY` ticks."""
        from tqdm import tqdm

        self._bar = tqdm(
            total=round(duration, 6),
            desc=name,
            unit="s",
            file=sys.stderr,
            leave=False,
            bar_format="{desc}: {percentage:3.0f}%|{bar}| {n:.2f}/{total:.2f} s "
            "[{elapsed}<{remaining}]",
        )
        bar = self._bar

        def update(tick: Tick) -> None:
            if tick.index % PROGRESS_EVERY == 0:
                bar.update(tick.state.time - bar.n)

        return update

    def finish(self, result: CaseResult) -> CaseResult:
        """Close the progress bar; write the run's ``--log`` and ``--html`` (atomically)."""
        if self._bar is not None:
            self._bar.close()
            self._bar = None
        self.last_log = result.log
        if self.log is not None:
            from hic.log_io import save_log

            target = _html_path(self.log, result.case.name, self.case_count)
            log = result.log.every(self.log_every)
            write_atomically("--log", target, lambda path: save_log(log, path))
            print(f"wrote {target}")
        if self.html is not None:
            from hic.visualization import export_html

            path = _html_path(self.html, result.case.name, self.case_count)
            log = result.log
            write_atomically(
                "--html", path, lambda target: export_html(self.robot, self.surface, log, target)
            )
            print(f"wrote {path}")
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
        if args.command == "plot":
            return plot_saved_log(args)
        if args.command == "stability":
            from hic.cli_stability import run_stability_command

            return run_stability_command(args)
        if args.command == "sweep":
            from hic.cli_sweep import run_sweep_command

            return run_sweep_command(args)
        if args.command == "bench":
            from hic.cli_bench import run_bench_command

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
    "RUN_FLAGS",
    "RunViews",
    "add_output_arguments",
    "build_parser",
    "check_host",
    "check_outputs",
    "flag_names",
    "main",
    "report_results",
    "write_atomically",
]


if __name__ == "__main__":
    sys.exit(main())
