"""The surface-error study: the runs with the surface known, its prior taken as exact, estimated.

Each target (the paper's arm, or a scenario of ``hic run``) runs both of its
laws three times on the same plant, path, friction and sensor noise; only
what the controller is told of the surface changes
(:data:`~hic.apps.surface_error.SURFACE_MODES`). The runs are measured
against the true surface (:func:`~hic.logs.surface_metrics.surface_metrics`)
over one window for all three: from :data:`SETTLE_AFTER_SLIDE_S` after the
known-surface run begins to slide to the end of the run.

The targets of the issue (docs/surfaces-you-do-not-know.md), with μ = 0.3
and σ = 0.5 N: :data:`STUDY_TARGETS`.
"""

from __future__ import annotations

from dataclasses import dataclass

from hic.apps.scenarios import (
    get_scenario,
    prepare_scenario,
    run_scenario,
    scenario_cases,
    scenario_rough_surface,
)
from hic.apps.study import run_case
from hic.apps.study_cases import Case, CaseResult, paper_cases
from hic.apps.study_config import PAPER_SURFACE, StudyConfig
from hic.apps.surface_error import SURFACE_MODES, SurfaceError
from hic.control.contact import ContactDetection
from hic.exceptions import InvalidInput
from hic.logs.metrics import RunMetrics, compute_metrics
from hic.logs.surface_metrics import SETTLE_AFTER_SLIDE_S, SurfaceMetrics, surface_metrics
from hic.model.surfaces import Surface
from hic.sim.sensing import SensorFaults

PAPER = "paper"
"""The target name of the paper's 2-link arm (the others are scenarios)."""

STUDY_TARGETS: dict[str, SurfaceError] = {
    PAPER: SurfaceError(10.0, 0.02),
    "panda_tilted_plane": SurfaceError(10.0, 0.0),
    "panda_sphere_circle": SurfaceError(0.0, 0.0),
}
"""The issue's runs: the paper's arm with the prior tilted 10° and moved
2 cm; the Panda's tilted plane with the prior tilted 10°; the Panda's
sphere with the prior the tangent plane at the circle's centre (no error on
top of the curvature)."""


@dataclass(frozen=True)
class SurfaceRun:
    """One run of the study.

    Attributes:
        target: ``"paper"`` or a scenario name.
        case: The law and model case.
        mode: What the controller was told (:data:`SURFACE_MODES`).
        error: The prior's error.
        metrics: hic's metrics over the study's window (the force error and
            contact losses are the true ones).
        surface: The metrics against the true surface.
        result: The run (its log).
    """

    target: str
    case: Case
    mode: str
    error: SurfaceError
    metrics: RunMetrics
    surface: SurfaceMetrics
    result: CaseResult

    def row(self) -> dict[str, object]:
        """The run's figures, for a table or JSON."""
        return {
            "target": self.target,
            "case": self.case.name,
            "law": self.case.law,
            "mode": self.mode,
            "tilt_deg": self.error.tilt_deg,
            "offset_mm": self.error.offset_m * 1e3,
            "steady_force_error_n": self.metrics.steady_force_error_n,
            "contact_losses": self.metrics.contact_losses,
            **self.surface.summary(),
        }


@dataclass(frozen=True)
class _Runs:
    """What every run of one target shares."""

    error: SurfaceError
    modes: tuple[str, ...]
    friction: float
    faults: SensorFaults
    detection: ContactDetection | None
    plant: str
    backend: str


RunList = list[tuple[Case, str, CaseResult]]


def _paper_runs(runs: _Runs) -> tuple[RunList, Surface, float]:
    results = []
    for case in paper_cases()[:2]:
        for mode in runs.modes:
            config = StudyConfig(
                friction=runs.friction,
                sensor_faults=runs.faults,
                contact_detection=runs.detection,
                plant=runs.plant,
                surface_tilt_deg=runs.error.tilt_deg,
                surface_offset_mm=runs.error.offset_m * 1e3,
                surface_mode=mode,
            )
            results.append((case, mode, run_case(config, case, backend=runs.backend)))
    return results, PAPER_SURFACE, StudyConfig().duration_s


def _scenario_runs(name: str, runs: _Runs) -> tuple[RunList, Surface, float]:
    prepared = prepare_scenario(get_scenario(name))
    rough = scenario_rough_surface(prepared, runs.error)
    results = []
    for case in scenario_cases(prepared.scenario):
        for mode in runs.modes:
            result = run_scenario(
                prepared,
                case,
                plant=runs.plant,
                friction=runs.friction,
                sensor_faults=runs.faults,
                contact_detection=runs.detection,
                backend=runs.backend,
                controller_surface=rough.controller_surface(mode),
            )
            results.append((case, mode, result))
    return results, prepared.scenario.surface, prepared.duration_s


def run_surface_target(
    target: str,
    error: SurfaceError | None = None,
    *,
    modes: tuple[str, ...] = SURFACE_MODES,
    plant: str = "hic",
    friction: float = 0.3,
    force_noise: float = 0.5,
    seed: int = 0,
    backend: str = "auto",
) -> list[SurfaceRun]:
    """Run ``target``'s two laws in each of ``modes`` and measure them on one window.

    Args:
        target: ``"paper"`` or a scenario of ``hic run``.
        error: The prior's error; None: the target's of :data:`STUDY_TARGETS`
            (no error for another scenario).
        modes: What the controller is told, in order; ``"true"`` must be
            among them (its slide sets the window).
        plant: ``"hic"`` or ``"mujoco"``.
        friction: μ of the surface.
        force_noise: σ of the force sensor [N]. The controllers are told it
            (``ContactDetection(noise_std=σ)``): inside the band of plausible
            surfaces the tare cannot run.
        seed: The noise's seed.
        backend: The controller's step.

    Raises:
        InvalidInput: If ``modes`` lacks ``"true"`` or has an unknown mode.
        ScenarioNotFound: If ``target`` is neither ``"paper"`` nor a scenario.
    """
    if "true" not in modes or any(mode not in SURFACE_MODES for mode in modes):
        raise InvalidInput("modes", f"modes of {list(SURFACE_MODES)} with 'true'", repr(modes))
    if error is None:
        error = STUDY_TARGETS.get(target, SurfaceError())
    faults = SensorFaults(force_noise=force_noise, seed=seed)
    detection = ContactDetection(noise_std=force_noise) if force_noise > 0.0 else None
    shared = _Runs(error, tuple(modes), friction, faults, detection, plant, backend)
    if target == PAPER:
        runs, surface, end = _paper_runs(shared)
    else:
        runs, surface, end = _scenario_runs(target, shared)
    measured = {
        (case.name, mode): surface_metrics(result.log, surface) for case, mode, result in runs
    }
    study = []
    for case, mode, result in runs:
        slide = measured[(case.name, "true")].slide_start_s
        start = (slide if slide is not None else 0.0) + SETTLE_AFTER_SLIDE_S
        window = (start, min(end, float(result.log.time[-1])))
        study.append(
            SurfaceRun(
                target=target,
                case=case,
                mode=mode,
                error=error,
                metrics=compute_metrics(result.log, steady_interval_s=window),
                surface=surface_metrics(result.log, surface, window),
                result=result,
            )
        )
    return study


__all__ = ["PAPER", "STUDY_TARGETS", "SurfaceRun", "run_surface_target"]
