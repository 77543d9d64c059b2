"""One cell of a sweep: a base run with some parameters replaced, predicted and simulated.

A *base* is the run every cell starts from (:mod:`hic.apps.sweep.bases`:
the paper's 2-link study, a spatial-arm scenario, or random 3-link planar
arms). Cells simulate with the plant's default integration (RK4, 4 steps per
control period, more for a stiff wall:
:data:`~hic.apps.sweep.bases.PAPER_SUBSTEPS`,
:data:`~hic.apps.sweep.bases.SCENARIO_SUBSTEPS`) over the base's own
duration; ``substeps`` is itself a sweepable parameter.

:func:`run_cell` first asks :mod:`hic.control.stability` (the check ``hic paper``
and ``hic run`` refuse on: the impact limit, then the discrete-time
spectral radius of the contact mode), then simulates, and classifies the
run (:class:`~hic.apps.sweep.bases.OutcomeRule`). It never raises: a cell that fails becomes a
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
from typing import Any

import numpy as np

from hic.apps.scenarios import (
    PreparedScenario,
    Scenario,
    prepare_scenario,
    rough_surface_settings,
    run_scenario,
    scenario_contact_limit,
)
from hic.apps.study import Case, case_gains, first_contact_inertia, run_case
from hic.apps.surface_error import SurfaceError
from hic.apps.sweep.bases import (
    Base,
    OutcomeRule,
    PaperBase,
    ScenarioBase,
)
from hic.apps.sweep.grid import Value
from hic.apps.sweep.parameters import get_parameter
from hic.apps.sweep.planar3 import Planar3Base, run_planar3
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

_PREPARED_CACHE_SIZE = 16
_prepared: OrderedDict[tuple[object, ...], PreparedScenario] = OrderedDict()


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
        **rough_surface_settings(
            prepared,
            SurfaceError(
                float(parts["run"].get("surface_tilt_deg", 0.0)),
                float(parts["run"].get("surface_offset_mm", 0.0)) * 1e-3,
            ),
            str(parts["run"].get("surface_mode", "true")),
            faults,
        ),
    )
    end = prepared.steady_interval_s[1]
    return result.metrics, float(prepared.path.sample(end).force_normal)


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


__all__ = ["run_cell"]
