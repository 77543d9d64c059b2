"""The bases of a sweep: the run every cell starts from, and how a simulated cell is classified.

:class:`PaperBase` (the paper's 2-link study, one law and mass scale),
:class:`ScenarioBase` (a spatial-arm scenario of :mod:`hic.apps.scenarios`,
by name or a user's object) or :class:`~hic.apps.sweep.planar3.Planar3Base`
(random 3-link planar arms: ``"planar3"``); :func:`make_base` makes one from
a name; :class:`OutcomeRule` classifies a cell's run
(:mod:`hic.apps.sweep.cells` runs them).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any, ClassVar

from hic.apps.scenarios import Scenario, get_scenario
from hic.apps.study import Case, StudyConfig
from hic.apps.sweep.planar3 import Planar3Base
from hic.exceptions import InvalidParameter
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


__all__ = [
    "OUTCOMES",
    "PAPER_SUBSTEPS",
    "SCENARIO_SUBSTEPS",
    "Base",
    "OutcomeRule",
    "PaperBase",
    "ScenarioBase",
    "make_base",
]
