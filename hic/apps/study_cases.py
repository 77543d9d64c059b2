"""The cases of the paper's study (law and model error) and the result of a run."""

from __future__ import annotations

from dataclasses import dataclass

from hic._validation import check_positive
from hic.control.laws import LAW_NAMES
from hic.exceptions import InvalidInput
from hic.logs.metrics import RunMetrics
from hic.sim.loop import SimulationLog


@dataclass(frozen=True)
class Case:
    """One run of the study.

    Attributes:
        name: Identifier used in tables and JSON.
        law: ``"model_based"`` or ``"dob"``.
        mass_scale: Nominal-model mass scale (1 = perfect model).
        description: One line for the table.
    """

    name: str
    law: str
    mass_scale: float
    description: str = ""

    def __post_init__(self) -> None:
        if self.law not in LAW_NAMES:
            raise InvalidInput("law", f"one of {list(LAW_NAMES)}", repr(self.law))
        check_positive("mass_scale", self.mass_scale)


@dataclass(frozen=True)
class CaseResult:
    """A case, its metrics and its log."""

    case: Case
    metrics: RunMetrics
    log: SimulationLog

    def to_dict(self) -> dict[str, object]:
        """JSON form: ``name``, ``law``, ``mass_scale`` and the metrics."""
        return {
            "name": self.case.name,
            "law": self.case.law,
            "mass_scale": self.case.mass_scale,
            "description": self.case.description,
            **self.metrics.to_dict(),
        }


def paper_cases(mass_scale: float = 0.5) -> list[Case]:
    """The three cases of the study (see :mod:`hic.apps.study`)."""
    return [
        Case("ideal-model-based", "model_based", 1.0, "perfect model, Eq. (14)"),
        Case("dob-model-error", "dob", mass_scale, f"mass x{mass_scale:g}, DOB Eq. (18)"),
        Case(
            "model-based-model-error",
            "model_based",
            mass_scale,
            f"mass x{mass_scale:g}, Eq. (14)",
        ),
    ]


def single_case(law: str, mass_scale: float = 1.0) -> Case:
    """A single case with the given law and nominal mass scale."""
    label = "Eq. (14)" if law == "model_based" else "DOB Eq. (18)"
    return Case(f"{law}-mass-{mass_scale:g}", law, mass_scale, f"mass x{mass_scale:g}, {label}")


__all__ = ["Case", "CaseResult", "paper_cases", "single_case"]
