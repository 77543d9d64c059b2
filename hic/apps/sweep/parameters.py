"""The parameters a sweep can vary, and where each one lands in a run.

A cell of a sweep is a base run (:mod:`hic.apps.sweep.cells`) with some of its
parameters replaced. Each sweepable parameter is one :class:`Parameter` row
of :data:`PARAMETERS`: its name (the ``--grid NAME=...`` of ``hic sweep``),
its type and unit, and its *target* in each kind of base, a dotted path
``part.field``:

- ``config.F``: field ``F`` of the paper's :class:`~hic.apps.study.StudyConfig`;
- ``scenario.F``: field ``F`` of a :class:`~hic.apps.scenarios.Scenario`;
- ``case.F``: field ``F`` of the :class:`~hic.apps.study.Case` (law, mass scale);
- ``faults.F``: field ``F`` of the :class:`~hic.sim.sensing.SensorFaults`;
- ``run.F``: keyword ``F`` of the run itself (substeps, duration, plant).

A base kind without a target does not support the parameter (the scenarios
run at a fixed 500 Hz, so ``control_rate_hz`` is the paper's only). Adding a
new field, e.g. a friction coefficient, is one row here. The ``planar3``
base (random 3-link arms, :mod:`hic.apps.sweep.planar3`) takes its own
fields as ``run.F`` and the law as ``case.law``.
"""

from __future__ import annotations

from dataclasses import dataclass

from hic.apps.surface_error import SURFACE_MODES
from hic.exceptions import InvalidParameter

BASE_KINDS = ("paper", "scenario", "planar3")
"""The kinds of base run: the paper's 2-link study, a spatial-arm scenario, or
random 3-link planar arms (:mod:`hic.apps.sweep.planar3`)."""

PARTS = ("config", "scenario", "case", "faults", "run")
"""The parts of a run a target can name (see the module docstring)."""


@dataclass(frozen=True)
class Parameter:
    """One sweepable parameter.

    Attributes:
        name: Name on the command line and in the results table.
        kind: ``"float"``, ``"int"`` or ``"str"`` (the values' type).
        unit: Unit for labels, e.g. ``"N/m"`` ("" if none).
        label: Symbol or short text for figure axes.
        paper: Target in the paper's base, ``part.field``, or None.
        scenario: Target in a scenario base, ``part.field``, or None.
        choices: The allowed values of a ``"str"`` parameter, or None.
        planar3: Target in a planar3 base, ``part.field``, or None.
    """

    name: str
    kind: str
    unit: str
    label: str
    paper: str | None
    scenario: str | None
    choices: tuple[str, ...] | None = None
    planar3: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in ("float", "int", "str"):
            raise InvalidParameter("kind", "'float', 'int' or 'str'", repr(self.kind))
        for base in BASE_KINDS:
            target = getattr(self, base)
            if target is not None and (target.count(".") != 1 or target.split(".")[0] not in PARTS):
                raise InvalidParameter(base, f"'part.field' with part in {list(PARTS)}", target)

    def target(self, base_kind: str) -> tuple[str, str] | None:
        """``(part, field)`` of this parameter in a base of ``base_kind``, or None."""
        target = getattr(self, base_kind)
        if target is None:
            return None
        part, name = target.split(".")
        return part, name

    def axis_label(self) -> str:
        """``label [unit]`` for a figure axis."""
        return f"{self.label} [{self.unit}]" if self.unit else self.label

    def convert(self, value: object) -> float | int | str:
        """``value`` as this parameter's type.

        Raises:
            InvalidParameter: Naming the parameter, if it cannot be converted
                or is not one of ``choices``.
        """
        try:
            if self.kind == "str":
                text = str(value)
                if self.choices is not None and text not in self.choices:
                    raise ValueError(text)
                return text
            if isinstance(value, bool):
                raise ValueError(value)
            if self.kind == "int":
                number = float(value)  # type: ignore[arg-type]
                if not number.is_integer():
                    raise ValueError(value)
                return int(number)
            return float(value)  # type: ignore[arg-type]
        except (TypeError, ValueError) as err:
            expected = (
                f"one of {list(self.choices)}" if self.choices else f"a value of type {self.kind}"
            )
            raise InvalidParameter(self.name, expected, repr(value)) from err


PARAMETERS: dict[str, Parameter] = {
    p.name: p
    for p in (
        Parameter(
            "environment_stiffness",
            "float",
            "N/m",
            "k_e",
            "config.environment_stiffness",
            "scenario.environment_stiffness",
            planar3="run.environment_stiffness",
        ),
        Parameter("alpha", "float", "", "α", "config.alpha", "scenario.alpha", planar3="run.alpha"),
        Parameter("damping_force", "float", "N s/m", "B_fd", "config.damping_force", None),
        Parameter(
            "damping_ratio",
            "float",
            "",
            "ζ",
            "config.damping_ratio",
            "scenario.force_damping_ratio",
        ),
        Parameter("impedance_stiffness", "float", "N/m", "K_d", "config.impedance_stiffness", None),
        Parameter("damping_position", "float", "N s/m", "B_pd", "config.damping_position", None),
        Parameter(
            "force_desired",
            "float",
            "N",
            "λ_d",
            "config.force_desired",
            None,
            planar3="run.force_desired",
        ),
        Parameter("mass_scale", "float", "", "mass scale", "case.mass_scale", "case.mass_scale"),
        Parameter(
            "law",
            "str",
            "",
            "law",
            "case.law",
            "case.law",
            choices=("model_based", "dob"),
            planar3="case.law",
        ),
        Parameter(
            "q_cutoff_hz", "float", "Hz", "Q cut-off", "config.q_cutoff_hz", "scenario.q_cutoff_hz"
        ),
        Parameter(
            "control_rate_hz",
            "float",
            "Hz",
            "control rate",
            "config.control_rate_hz",
            "scenario.control_rate_hz",
        ),
        Parameter(
            "force_noise", "float", "N", "noise σ", "faults.force_noise", "faults.force_noise"
        ),
        Parameter("force_bias", "float", "N", "bias", "faults.force_bias", "faults.force_bias"),
        Parameter(
            "force_delay_ticks",
            "int",
            "ticks",
            "delay",
            "faults.force_delay_ticks",
            "faults.force_delay_ticks",
        ),
        Parameter("seed", "int", "", "noise seed", "faults.seed", "faults.seed"),
        Parameter(
            "substeps",
            "int",
            "",
            "substeps",
            "config.substeps",
            "run.substeps",
            planar3="run.substeps",
        ),
        Parameter(
            "duration_s",
            "float",
            "s",
            "duration",
            "config.duration_s",
            "run.duration_s",
            planar3="run.duration_s",
        ),
        Parameter(
            "plant", "str", "", "plant", "config.plant", "run.plant", choices=("hic", "mujoco")
        ),
        Parameter("friction", "float", "", "μ", "config.friction", "run.friction"),
        Parameter(
            "surface_tilt_deg",
            "float",
            "deg",
            "prior tilt",
            "config.surface_tilt_deg",
            "run.surface_tilt_deg",
        ),
        Parameter(
            "surface_offset_mm",
            "float",
            "mm",
            "prior offset",
            "config.surface_offset_mm",
            "run.surface_offset_mm",
        ),
        Parameter(
            "surface_mode",
            "str",
            "",
            "surface",
            "config.surface_mode",
            "run.surface_mode",
            choices=SURFACE_MODES,
        ),
        Parameter("arm_seed", "int", "", "arm", None, None, planar3="run.arm_seed"),
        Parameter("path", "int", "", "path", None, None, planar3="run.path"),
        Parameter(
            "gains",
            "str",
            "",
            "gains",
            None,
            None,
            choices=("fixed", "scheduled"),
            planar3="run.gains",
        ),
    )
}
"""The sweepable parameters, by name (see the module docstring)."""


def get_parameter(name: str, base_kind: str) -> Parameter:
    """The parameter called ``name``, checked to apply to a base of ``base_kind``.

    Raises:
        InvalidParameter: If there is no such parameter, or the base does
            not support it; the message lists those it does.
    """
    supported = sorted(n for n, p in PARAMETERS.items() if p.target(base_kind) is not None)
    parameter = PARAMETERS.get(name)
    if parameter is None or parameter.target(base_kind) is None:
        raise InvalidParameter(
            "grid", f"a parameter of a {base_kind} base, one of {supported}", repr(name)
        )
    return parameter


__all__ = ["BASE_KINDS", "PARAMETERS", "PARTS", "Parameter", "get_parameter"]
