"""The closed loops that ``hic bench`` measures: the paper's cases, the scenarios, a large arm.

Each :class:`BenchCase` runs its real closed loop through the public API
(:func:`hic.apps.study.run_case`, :func:`hic.apps.scenarios.run_scenario` or
:func:`hic.simulate`) and builds, for the timings, a fresh controller
constructed exactly as that run constructs its own (same nominal model,
gains, law, posture and options), on either backend. The replay
of the recorded inputs checks that the copy is faithful: its torques must
equal the run's (:mod:`hic.apps.bench.recording`).

Besides the paper's three cases and every scenario of ``hic run`` (both
laws), :data:`~hic.apps.bench.large_arm.LARGE_ARM_CASE` is a 19-joint Baxter
(:mod:`hic.apps.bench.large_arm`): the large robot of the growth table.
"""

from __future__ import annotations

import dataclasses
import warnings

from hic.apps.bench.case import BenchCase
from hic.apps.bench.large_arm import LARGE_ARM_CASE, large_arm_case
from hic.apps.scenarios import (
    SCENARIOS,
    PreparedScenario,
    prepare_scenario,
    run_scenario,
    scenario_cases,
    scenario_controller,
)
from hic.apps.study import Case, StudyConfig, case_controller, paper_cases, run_case
from hic.control.controller import HybridImpedanceController
from hic.exceptions import InvalidInput
from hic.model.loading import load_robot
from hic.sim.environment import SpringEnvironment
from hic.sim.loop import TickCallback


def _paper_case(config: StudyConfig, case: Case) -> BenchCase:
    """A case of the paper's study, as :func:`hic.apps.study.run_case` runs it."""
    true_robot = load_robot("planar_2link")

    def make_controller(backend: str) -> HybridImpedanceController:
        return case_controller(config, case, backend=backend)

    def run(plant: str, duration: float | None, on_tick: TickCallback | None) -> None:
        changes: dict[str, object] = {"plant": plant}
        if duration is not None:
            changes["duration_s"] = duration
        run_case(dataclasses.replace(config, **changes), case, on_tick=on_tick)  # type: ignore[arg-type]

    return BenchCase(
        name=case.name,
        group="paper",
        robot="planar_2link xy",
        law=case.law,
        mass_scale=case.mass_scale,
        duration_s=config.duration_s,
        substeps=config.substeps,
        control_period=config.control_period,
        true_robot=true_robot,
        environment=config.environment(),
        make_controller=make_controller,
        run=run,
    )


def _scenario_case(prepared: PreparedScenario, case: Case) -> BenchCase:
    """A case of a scenario, as :func:`hic.apps.scenarios.run_scenario` runs it."""
    scenario, robot = prepared.scenario, prepared.robot

    def make_controller(backend: str) -> HybridImpedanceController:
        return scenario_controller(prepared, case, backend=backend)

    def run(plant: str, duration: float | None, on_tick: TickCallback | None) -> None:
        run_scenario(prepared, case, plant=plant, duration_s=duration, on_tick=on_tick)

    return BenchCase(
        name=case.name,
        group=scenario.name,
        robot=f"{scenario.robot} {scenario.task_axes}",
        law=case.law,
        mass_scale=case.mass_scale,
        duration_s=prepared.duration_s,
        substeps=scenario.substeps,
        control_period=scenario.control_period,
        true_robot=robot,
        environment=SpringEnvironment(scenario.surface, scenario.environment_stiffness),
        make_controller=make_controller,
        run=run,
    )


def case_names() -> list[str]:
    """Every case :func:`build_cases` knows, in table order (cheap: nothing is loaded)."""
    names = [case.name for case in paper_cases()]
    for scenario in SCENARIOS.values():
        names += [case.name for case in scenario_cases(scenario)]
    return [*names, LARGE_ARM_CASE]


def case_groups() -> list[str]:
    """Names that select a group of cases: ``paper``, each scenario, ``baxter_plane``."""
    return ["paper", *SCENARIOS, "baxter_plane"]


def select_cases(selection: list[str] | None) -> list[str]:
    """The case names a selection of case or group names stands for, in table order.

    Args:
        selection: Case names (:func:`case_names`) or group names
            (:func:`case_groups`); None for every case.

    Raises:
        InvalidInput: ``cases``, on an unknown name (the message lists the choices).
    """
    names = case_names()
    if selection is None:
        return names
    groups = {group: [n for n in names if n.split("/")[0] == group] for group in case_groups()}
    groups["paper"] = [case.name for case in paper_cases()]
    chosen: set[str] = set()
    for item in selection:
        if item in names:
            chosen.add(item)
        elif item in groups:
            chosen.update(groups[item])
        else:
            raise InvalidInput(
                "cases", f"case or group names from {names + list(groups)}", repr(item)
            )
    if not chosen:
        raise InvalidInput("cases", "at least one case", "none")
    return [name for name in names if name in chosen]


def build_cases(names: list[str]) -> list[BenchCase]:
    """The cases called ``names`` (from :func:`select_cases`), in that order.

    Scenarios are prepared once each (:func:`hic.apps.scenarios.prepare_scenario`,
    its contact-stability warnings silenced: ``hic run`` reports them).
    """
    built: dict[str, BenchCase] = {}
    config = StudyConfig()
    for case in paper_cases(config.mass_scale):
        if case.name in names:
            built[case.name] = _paper_case(config, case)
    for scenario in SCENARIOS.values():
        cases = [case for case in scenario_cases(scenario) if case.name in names]
        if cases:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                prepared = prepare_scenario(scenario)
            for case in cases:
                built[case.name] = _scenario_case(prepared, case)
    if LARGE_ARM_CASE in names:
        built[LARGE_ARM_CASE] = large_arm_case()
    return [built[name] for name in names]


__all__ = [
    "build_cases",
    "case_groups",
    "case_names",
    "select_cases",
]
