"""Flag names in the library's errors, and the run-size checks of the run commands.

Inside :func:`flag_names` an error naming a library argument
(``force_normal``) is raised again naming the flag (``--force-desired``);
the helpers below estimate a run's plant work before it starts.
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping
from contextlib import contextmanager

from hic.exceptions import HicError, InvalidInput, InvalidParameter, ResourceLimitExceeded
from hic.sim.plant import DEFAULT_SUBSTEPS, MAX_SUBSTEPS_PER_PERIOD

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


def _blame(factors: Mapping[str, float]) -> str:
    """The flag that grew the run most over its default (the first on a tie)."""
    return max(factors, key=lambda flag: factors[flag])


def _substeps_estimate(substeps: int | None, integrator: str) -> int:
    """The substeps a run will use, at least: the flag's, or the integrator's default."""
    return DEFAULT_SUBSTEPS[integrator] if substeps is None else substeps


def _check_substeps(flag: str, substeps: int) -> None:
    if substeps > MAX_SUBSTEPS_PER_PERIOD:
        raise ResourceLimitExceeded(
            flag,
            f"at most {MAX_SUBSTEPS_PER_PERIOD:,} substeps per control period "
            "(hic.sim.plant.MAX_SUBSTEPS_PER_PERIOD; --no-resource-limits to go past it)",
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
