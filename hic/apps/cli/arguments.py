"""The flags several ``hic`` commands share, and how the sensor flags are read.

:func:`add_output_arguments` (``--json``, ``--plot``, ``--meshcat``,
``--html``, ``--log``, ...) is public so that scripts offer the same flags
as ``hic``; :func:`add_sensor_arguments` and :func:`add_surface_arguments`
add the sensor-fault and surface flags of ``hic paper`` and ``hic run``.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

from hic.apps.surface_error import SURFACE_MODES, SurfaceError
from hic.control.contact import ContactDetection
from hic.control.controller import TANGENTIAL_FORCE_FEEDBACK
from hic.control.step import BACKENDS
from hic.exceptions import InvalidParameter
from hic.sim.environment import DEFAULT_FRICTION_SLOPE
from hic.sim.factory import PLANTS
from hic.sim.plant import DEFAULT_INTEGRATOR, INTEGRATORS, MAX_SUBSTEPS_PER_PERIOD
from hic.sim.sensing import SensorFaults, bias_along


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
        help="run even when hic.control.stability predicts an unstable contact for these gains "
        "(the run is refused otherwise)",
    )


def _add_no_resource_limits(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--no-resource-limits",
        action="store_true",
        help="run even when the run is estimated to exceed hic's resource limits "
        f"(plant substeps in total, log memory, {MAX_SUBSTEPS_PER_PERIOD:,} substeps per "
        "control period: see hic.sim.loop); the run is refused before it starts otherwise",
    )


def add_surface_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the flags of the surface: friction, a wrong prior, the tangential feedback."""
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
        "--surface-error",
        default=None,
        metavar="TILT_DEG,OFFSET_MM",
        help="give the controller a prior of the surface that is wrong by this much: its "
        "tangent plane at the path's centre tilted TILT_DEG and moved OFFSET_MM into the "
        "material (hic.apps.surface_error); the plant keeps the true one",
    )
    add(
        "--surface-mode",
        choices=SURFACE_MODES,
        default="estimate",
        help="with --surface-error, what the controller does with the prior: estimate the "
        "surface online from force and motion (hic.EstimatedSurface), take the prior as exact, "
        "or ignore it and know the true surface (default: %(default)s)",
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


def surface_settings(args: argparse.Namespace) -> tuple[SurfaceError | None, str]:
    """``--surface-error`` parsed (None without it) and the mode it runs in ("true" without it).

    Raises:
        InvalidInput: Naming ``--surface-error``, if it is not TILT_DEG,OFFSET_MM.
        InvalidParameter: Naming it, if the tilt is 80 degrees or more.
    """
    if args.surface_error is None:
        return None, "true"
    try:
        error = SurfaceError.parse(args.surface_error)
    except InvalidParameter as err:
        raise InvalidParameter("--surface-error", err.expected, err.got) from err
    return error, str(args.surface_mode)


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
        "--backend",
        choices=BACKENDS,
        default="auto",
        help="the controller's step: the compiled one (hic._core) wherever it runs the "
        "controller, or the readable Python step it is tested against; the same torques to "
        "1e-12 (HybridImpedanceController(backend=...); default: %(default)s)",
    )
    add(  # deprecated since 0.2: --backend native / --backend python
        "--fast",
        action=argparse.BooleanOptionalAction,
        default=None,
        help=argparse.SUPPRESS,
    )
    add(
        "--host",
        default="127.0.0.1",
        help="interface the MeshCat server binds to: an IP address or host name of this "
        "machine, 0.0.0.0 for every interface (default: %(default)s, this machine only)",
    )


def backend_argument(args: argparse.Namespace) -> str:
    """``--backend``, or what the deprecated ``--fast`` / ``--no-fast`` asked for (with a note)."""
    if args.fast is None:
        return str(args.backend)
    backend = "native" if args.fast else "python"
    flag = "--fast" if args.fast else "--no-fast"
    print(f"hic: {flag} is deprecated: use --backend {backend}", file=sys.stderr)
    return backend


_SUBSTEPS_DEFAULT = (
    "the integrator's: rk4 4, more when the wall is stiff, with friction or joint damping "
    "(omega dt <= 0.3, c dt / W <= 1 at the start: hic.sim.plant.default_substeps); euler 100"
)


def _sensor_summary(faults: SensorFaults, detection: ContactDetection | None) -> dict[str, object]:
    return {
        "force_noise_n": faults.force_noise,
        "force_bias_n": faults.force_bias,
        "force_delay_ticks": faults.force_delay_ticks,
        "seed": faults.seed,
        "contact_test": "paper" if detection is not None else "hic",
    }
