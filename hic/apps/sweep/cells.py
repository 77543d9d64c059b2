"""One cell of a sweep: a base run with some parameters replaced, predicted and simulated.

A *base* is the run every cell starts from: :class:`PaperBase` (the paper's
2-link study, one law and mass scale), :class:`ScenarioBase` (a spatial-arm
scenario of :mod:`hic.apps.scenarios`, by name or a user's object) or
:class:`~hic.apps.sweep.planar3.Planar3Base` (random 3-link planar arms,
fixed against scheduled gains: ``"planar3"``). Cells
simulate with the plant's default integration (RK4, 4 steps per control
period, more for a stiff wall: :data:`PAPER_SUBSTEPS`,
:data:`SCENARIO_SUBSTEPS`) over the base's own duration; ``substeps`` is
itself a sweepable parameter.

:func:`run_cell` first asks :mod:`hic.control.stability` (the check ``hic paper``
and ``hic run`` refuse on: the impact limit, then the discrete-time
spectral radius of the contact mode), then simulates, and classifies the
run (:class:`OutcomeRule`). It never raises: a cell that fails becomes a
row with the error's text.
"""

from __future__ import annotations

import dataclasses
import os
import socket
import time
import traceback
import warnings
from collections import OrderedDict
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any, ClassVar

import numpy as np

from hic.apps.scenarios import (
    PreparedScenario,
    Scenario,
    get_scenario,
    prepare_scenario,
    run_scenario,
    scenario_contact_limit,
    scenario_rough_surface,
)
from hic.apps.study import Case, StudyConfig, case_gains, first_contact_inertia, run_case
from hic.apps.surface_error import SurfaceError
from hic.apps.sweep.grid import Value
from hic.apps.sweep.parameters import get_parameter
from hic.apps.sweep.planar3 import Planar3Base, run_planar3
from hic.control.contact import ContactDetection
from hic.control.stability import (
    ContactLoop,
    ContactStability,
    contact_stability,
    describe_impact_limit,
    describe_instability,
    design_force_damping,
)
from hic.exceptions import ContactStabilityWarning, InvalidParameter, UnstableContact
from hic.logs.metrics import RunMetrics
from hic.sim.sensing import SensorFaults

PAPER_SUBSTEPS: int | None = None
"""Plant substeps per control period of a paper cell: None, the plant's default
(:func:`hic.sim.plant.default_substeps`: RK4, 4 for the paper's wall, more for a
stiffer one), as ``hic paper``."""

SCENARIO_SUBSTEPS: int | None = None
"""Plant substeps per control period of a scenario cell: None, the plant's default
(as ``hic run``)."""

OUTCOMES = ("settled", "unsettled", "chattering", "contact_lost", "refused", "failed")
"""The outcome classes of a cell (see :class:`OutcomeRule`)."""

_PREPARED_CACHE_SIZE = 16
_prepared: OrderedDict[tuple[object, ...], PreparedScenario] = OrderedDict()


@dataclass(frozen=True)
class OutcomeRule:
    """How a simulated cell is classified.

    ``chattering``: at least ``chatter_losses`` contact losses after first
    contact; ``contact_lost``: fewer but some, or no contact at all;
    ``unsettled``: contact held but the RMS force error over the steady
    window above ``settle_fraction`` λ_d; ``settled`` otherwise. Cells that
    were not simulated are ``refused`` (predicted unstable, with
    ``simulate_refused`` off) or ``failed`` (an exception).

    Attributes:
        chatter_losses: Contact losses that make a run chatter.
        settle_fraction: Largest steady RMS force error, as a fraction of λ_d.
    """

    chatter_losses: int = 3
    settle_fraction: float = 0.1

    def __post_init__(self) -> None:
        if isinstance(self.chatter_losses, bool) or self.chatter_losses < 1:
            raise InvalidParameter("chatter_losses", "an integer >= 1", repr(self.chatter_losses))
        if not 0.0 < self.settle_fraction:
            raise InvalidParameter("settle_fraction", "a fraction > 0", repr(self.settle_fraction))

    def classify(self, metrics: RunMetrics, force_desired: float) -> str:
        """The outcome of a simulated run with these metrics (λ_d [N])."""
        if metrics.first_contact_time_s is None:
            return "contact_lost"
        if metrics.contact_losses >= self.chatter_losses:
            return "chattering"
        if metrics.contact_losses > 0:
            return "contact_lost"
        error = metrics.steady_force_rms_error_n
        if error is None or error > self.settle_fraction * abs(force_desired):
            return "unsettled"
        return "settled"


@dataclass(frozen=True)
class PaperBase:
    """The paper's 2-link study as a sweep's base: one law, one nominal mass scale.

    Attributes:
        config: The study's parameters (cheap: :data:`PAPER_SUBSTEPS`).
        law: ``"model_based"`` or ``"dob"``.
        mass_scale: Nominal-model mass scale of the case.
    """

    kind: ClassVar[str] = "paper"
    config: StudyConfig = field(default_factory=lambda: StudyConfig(substeps=PAPER_SUBSTEPS))
    law: str = "dob"
    mass_scale: float = 0.5

    def __post_init__(self) -> None:
        Case("base", self.law, self.mass_scale)  # validates law and mass scale

    def describe(self) -> dict[str, Any]:
        """JSON form, to recognise the same base when a sweep resumes."""
        return {
            "kind": self.kind,
            "law": self.law,
            "mass_scale": self.mass_scale,
            "config": repr(self.config),
        }


@dataclass(frozen=True)
class ScenarioBase:
    """A spatial-arm scenario as a sweep's base.

    Attributes:
        scenario: The scenario (:data:`hic.apps.scenarios.SCENARIOS` or a user's).
        law: ``"model_based"`` or ``"dob"``.
        mass_scale: Nominal-model mass scale; the scenario's ``dob_mass_scale`` if None.
        substeps: Plant substeps per control period (cheap: :data:`SCENARIO_SUBSTEPS`).
        duration_s: Simulated time [s]; the scenario's if None.
        plant: ``"hic"`` or ``"mujoco"``.
        sensor_faults: The sensor's faults (ideal by default).
    """

    kind: ClassVar[str] = "scenario"
    scenario: Scenario
    law: str = "dob"
    mass_scale: float | None = None
    substeps: int | None = SCENARIO_SUBSTEPS
    duration_s: float | None = None
    plant: str = "hic"
    sensor_faults: SensorFaults = field(default_factory=SensorFaults)

    def __post_init__(self) -> None:
        if not isinstance(self.scenario, Scenario):
            raise InvalidParameter("scenario", "a hic.apps.scenarios.Scenario", repr(self.scenario))
        if self.mass_scale is None:
            object.__setattr__(self, "mass_scale", self.scenario.dob_mass_scale)
        Case("base", self.law, float(self.mass_scale or 1.0))

    def describe(self) -> dict[str, Any]:
        """JSON form, to recognise the same base when a sweep resumes."""
        fields = {
            f.name: repr(getattr(self.scenario, f.name))
            for f in dataclasses.fields(self.scenario)
            if f.name != "make_path"
        }
        return {
            "kind": self.kind,
            "law": self.law,
            "mass_scale": self.mass_scale,
            "substeps": self.substeps,
            "duration_s": self.duration_s,
            "plant": self.plant,
            "sensor_faults": repr(self.sensor_faults),
            "scenario": fields,
        }


Base = PaperBase | ScenarioBase | Planar3Base
"""A sweep's base run."""


def make_base(base: str | Base | Scenario | StudyConfig) -> Base:
    """A base from ``"paper"``, ``"planar3"``, a scenario name, a Scenario, a StudyConfig or a base.

    Raises:
        ScenarioNotFound: For an unknown name (the message lists the scenarios).
    """
    if isinstance(base, (PaperBase, ScenarioBase, Planar3Base)):
        return base
    if base == Planar3Base.kind:
        return Planar3Base()
    if isinstance(base, StudyConfig):
        return PaperBase(config=base, mass_scale=base.mass_scale)
    if isinstance(base, Scenario):
        return ScenarioBase(base)
    if base == "paper":
        return PaperBase()
    return ScenarioBase(get_scenario(base))


def _split(base: Base, values: Mapping[str, Value]) -> dict[str, dict[str, Value]]:
    """The cell's values grouped by the part of the run they land in."""
    parts: dict[str, dict[str, Value]] = {
        p: {} for p in ("config", "scenario", "case", "faults", "run")
    }
    for name, value in values.items():
        target = get_parameter(name, base.kind).target(base.kind)
        if target is None:  # get_parameter has checked it
            raise InvalidParameter("grid", f"a parameter of a {base.kind} base", repr(name))
        parts[target[0]][target[1]] = value
    return parts


def _substeps(value: object) -> int | None:
    """A cell's plant substeps: a swept count, or None for the plant's default."""
    return None if value is None else int(value)  # type: ignore[call-overload]


def _worst(loops: list[ContactLoop]) -> ContactStability:
    return max((contact_stability(loop) for loop in loops), key=lambda s: s.spectral_radius)


def _paper(
    base: PaperBase, parts: dict[str, dict[str, Value]], row: dict[str, Any], simulate: bool
) -> tuple[RunMetrics, float] | None:
    faults = dataclasses.replace(base.config.sensor_faults, **parts["faults"])  # type: ignore[arg-type]
    config = dataclasses.replace(base.config, **parts["config"], sensor_faults=faults)  # type: ignore[arg-type]
    law = str(parts["case"].get("law", base.law))
    scale = float(parts["case"].get("mass_scale", base.mass_scale))
    case = Case(f"{law}-mass-{scale:g}", law, scale)
    inertia = first_contact_inertia(config)
    row["normal_inertia"] = inertia
    refusal = describe_impact_limit(config.environment_stiffness, inertia, config.control_period)
    try:
        gains = case_gains(config, case, inertia)
    except UnstableContact as err:
        refusal = refusal or str(err)
    else:
        row["damping_force_used"] = float(np.max(gains.damping_force))
        stability = _worst(
            [
                ContactLoop(
                    config.control_period,
                    config.environment_stiffness,
                    gains.alpha,
                    row["damping_force_used"],
                    inertia,
                    law=law,
                    nominal_inertia_ratio=scale,
                    q_cutoff_hz=config.q_cutoff_hz,
                    delay_ticks=faults.force_delay_ticks,
                )
            ]
        )
        row.update(spectral_radius=stability.spectral_radius, margin=stability.margin)
        refusal = refusal or (None if stability.stable else describe_instability(stability))
    row["refusal"] = refusal
    if refusal is not None and not simulate:
        return None
    return run_case(config, case).metrics, config.force_desired


def _prepare(scenario: Scenario, token: str, changes: Mapping[str, Value]) -> PreparedScenario:
    """prepare_scenario, cached per worker process by the base's token and the changes."""
    key = (token, scenario.name, tuple(sorted(changes.items())))
    if key in _prepared:
        _prepared.move_to_end(key)
        return _prepared[key]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ContactStabilityWarning)  # judged per cell below
        prepared = prepare_scenario(scenario)
    _prepared[key] = prepared
    while len(_prepared) > _PREPARED_CACHE_SIZE:
        _prepared.popitem(last=False)
    return prepared


def _scenario(
    base: ScenarioBase,
    parts: dict[str, dict[str, Value]],
    row: dict[str, Any],
    simulate: bool,
    token: str,
) -> tuple[RunMetrics, float] | None:
    scenario = dataclasses.replace(base.scenario, **parts["scenario"])  # type: ignore[arg-type]
    faults = dataclasses.replace(base.sensor_faults, **parts["faults"])  # type: ignore[arg-type]
    law = str(parts["case"].get("law", base.law))
    scale = float(parts["case"].get("mass_scale", base.mass_scale or 1.0))
    prepared = _prepare(scenario, token, parts["scenario"])
    low, high = prepared.normal_inertia_range
    row["normal_inertia"] = low
    k_e, period = scenario.environment_stiffness, scenario.control_period
    refusal: str | None = None
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactStabilityWarning)
            design = design_force_damping(
                scenario.force_damping_ratio,
                scenario.alpha,
                k_e,
                (low, high),
                period,
                law=law,
                nominal_inertia_ratio=scale,
                q_cutoff_hz=scenario.q_cutoff_hz,
            )
    except UnstableContact as err:
        refusal = describe_impact_limit(k_e, low, period) or str(err)
    else:
        refusal = scenario_contact_limit(scenario, (low, high), law, design)
        row["damping_force_used"] = design.damping_force
        stability = _worst(
            [
                ContactLoop(
                    period,
                    k_e,
                    scenario.alpha,
                    design.damping_force,
                    w,
                    law=law,
                    nominal_inertia_ratio=scale,
                    q_cutoff_hz=scenario.q_cutoff_hz,
                    delay_ticks=faults.force_delay_ticks,
                )
                for w in (low, high)
            ]
        )
        row.update(spectral_radius=stability.spectral_radius, margin=stability.margin)
        refusal = refusal or (None if stability.stable else describe_instability(stability))
    row["refusal"] = refusal
    if refusal is not None and not simulate:
        return None
    result = run_scenario(
        prepared,
        Case(f"{scenario.name}/{law}", law, scale),
        substeps=_substeps(parts["run"].get("substeps", base.substeps)),
        duration_s=parts["run"].get("duration_s", base.duration_s),  # type: ignore[arg-type]
        sensor_faults=faults,
        plant=str(parts["run"].get("plant", base.plant)),
        friction=float(parts["run"].get("friction", 0.0)),
        **_surface_settings(prepared, parts["run"], faults),
    )
    end = prepared.steady_interval_s[1]
    return result.metrics, float(prepared.path.sample(end).force_normal)


def _surface_settings(
    prepared: PreparedScenario, run: dict[str, Value], faults: SensorFaults
) -> dict[str, Any]:
    """The controller's surface and detection of a scenario cell's surface parameters."""
    mode = str(run.get("surface_mode", "true"))
    if mode == "true":
        return {}
    error = SurfaceError(
        float(run.get("surface_tilt_deg", 0.0)), float(run.get("surface_offset_mm", 0.0)) * 1e-3
    )
    settings: dict[str, Any] = {
        "controller_surface": scenario_rough_surface(prepared, error).controller_surface(mode)
    }
    if faults.force_noise > 0.0:
        settings["contact_detection"] = ContactDetection(noise_std=faults.force_noise)
    return settings


def run_cell(
    base: Base,
    values: Mapping[str, Value],
    *,
    rule: OutcomeRule | None = None,
    simulate_refused: bool = True,
    token: str = "",
) -> dict[str, Any]:
    """Predict and simulate one cell; never raises.

    Args:
        base: The base run.
        values: The cell's parameter values, by name.
        rule: How to classify the run; :class:`OutcomeRule` () if None.
        simulate_refused: Simulate cells that :mod:`hic.control.stability` refuses
            too (to compare prediction and simulation); if False they are
            ``refused`` without a run.
        token: Identifies the base's content, for the per-process cache of
            prepared scenarios (the runner passes a hash of the base).

    Returns:
        A row of the results table (:data:`hic.apps.sweep.results.COLUMNS`
        without the parameters and ``cell``/``key``, which the runner adds).
    """
    start = time.perf_counter()
    row: dict[str, Any] = {"refusal": None, "error": None}
    try:
        parts = _split(base, values)
        if isinstance(base, PaperBase):
            outcome = _paper(base, parts, row, simulate_refused)
        elif isinstance(base, Planar3Base):
            changes = {**parts["run"], **parts["case"]}
            outcome = run_planar3(base, changes, row, simulate_refused)
        else:
            outcome = _scenario(base, parts, row, simulate_refused, token)
        row["predicted_stable"] = row["refusal"] is None
        if outcome is None:
            row["outcome"] = "refused"
        else:
            metrics, force_desired = outcome
            row["outcome"] = (rule or OutcomeRule()).classify(metrics, force_desired)
            fields = metrics.to_dict()
            fields["peak_torque_nm"] = max(metrics.peak_torque_nm)
            row.update(fields)
    except Exception as err:  # one failed cell never stops the sweep
        row["outcome"] = "failed"
        row["error"] = f"{type(err).__name__}: {err}"
        row["traceback"] = traceback.format_exc(limit=6)
    row["wall_time_s"] = time.perf_counter() - start
    row["worker"] = f"{socket.gethostname()}:{os.getpid()}"
    return row


__all__ = [
    "OUTCOMES",
    "PAPER_SUBSTEPS",
    "SCENARIO_SUBSTEPS",
    "Base",
    "OutcomeRule",
    "PaperBase",
    "ScenarioBase",
    "make_base",
    "run_cell",
]
